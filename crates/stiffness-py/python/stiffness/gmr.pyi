from collections.abc import Sequence
from typing import Any, Literal, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]

@overload
def predict(gmm: Any, X: npt.ArrayLike, inputs: Sequence[int], return_cov: Literal[False] = False) -> F64: ...
@overload
def predict(gmm: Any, X: npt.ArrayLike, inputs: Sequence[int], return_cov: Literal[True]) -> Tuple[F64, F64]: ...
