from collections.abc import Sequence
from os import PathLike
from typing import Any, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import gmr as gmr
from . import riccati as riccati

__version__: str

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]

class GaussianMixture:
    n_components: int
    covariance_type: str
    tol: float
    reg_covar: float
    max_iter: int
    n_init: int
    init_params: str
    weights_init: Optional[ArrayLike]
    means_init: Optional[ArrayLike]
    precisions_init: Optional[ArrayLike]
    random_state: Optional[int]
    def __init__(
        self,
        n_components: int = 1,
        *,
        covariance_type: str = "full",
        tol: float = 1e-3,
        reg_covar: float = 1e-6,
        max_iter: int = 100,
        n_init: int = 1,
        init_params: str = "kmeans",
        weights_init: Optional[ArrayLike] = None,
        means_init: Optional[ArrayLike] = None,
        precisions_init: Optional[ArrayLike] = None,
        random_state: Optional[int] = None,
    ) -> None: ...
    def fit(self, X: ArrayLike, y: Any = None) -> "GaussianMixture": ...
    def fit_predict(self, X: ArrayLike, y: Any = None) -> I64: ...
    def predict(self, X: ArrayLike) -> I64: ...
    def predict_proba(self, X: ArrayLike) -> F64: ...
    def score(self, X: ArrayLike, y: Any = None) -> float: ...
    def score_samples(self, X: ArrayLike) -> F64: ...
    def bic(self, X: ArrayLike) -> float: ...
    def aic(self, X: ArrayLike) -> float: ...
    def sample(self, n_samples: int = 1) -> Tuple[F64, I64]: ...
    def get_params(self, deep: bool = True) -> dict[str, Any]: ...
    @property
    def weights_(self) -> F64: ...
    @property
    def means_(self) -> F64: ...
    @property
    def covariances_(self) -> F64: ...
    @property
    def precisions_(self) -> F64: ...
    @property
    def converged_(self) -> bool: ...
    @property
    def n_iter_(self) -> int: ...
    @property
    def lower_bound_(self) -> float: ...
    @property
    def n_features_in_(self) -> int: ...

class Model:
    def gains_at(self, t: float, s: float) -> Tuple[F64, F64, F64, F64]: ...
    def gains(self, t: ArrayLike, s: ArrayLike) -> Tuple[F64, F64, F64, F64]: ...
    def mean_at(self, t: float, s: float) -> Tuple[F64, F64]: ...
    def gains_grid(self) -> dict[str, F64]: ...
    def save(self, path: Union[str, "PathLike[str]"], format: str = "cbor") -> None: ...
    def to_bytes(self, format: str = "cbor") -> bytes: ...
    # perturb "NAME=VALUE[,...][@S0:S1][@t=T]" (angles within +-pi, dl
    # within +-0.5 link rest lengths); system "time" or "arm-index";
    # max_memory bytes or a size ("4G"), 1M to 1024T, None: half the
    # machine's memory. Returns the CSV's columns time, marker (int64), x, y, z.
    def reproduce(
        self,
        *,
        perturb: str = "",
        system: str = "time",
        max_memory: Union[int, str, None] = None,
    ) -> dict[str, npt.NDArray[Any]]: ...
    def report(self, path: Union[str, "PathLike[str]"], *, figures: bool = False) -> None: ...
    @property
    def grid_t(self) -> F64: ...
    @property
    def grid_s(self) -> F64: ...
    @property
    def mean(self) -> F64: ...
    @property
    def std(self) -> F64: ...
    @property
    def links(self) -> int: ...
    @property
    def rest_length(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def demos(self) -> int: ...
    @property
    def markers(self) -> int: ...
    @property
    def components(self) -> int: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def warnings(self) -> list[str]: ...

def load_model(path: Union[str, "PathLike[str]"]) -> Model: ...

# Defaults and ranges: help(stiffness.learn) (the command line's
# `stiffness learn --help`, the same values).
def learn(
    demos: Union[str, "PathLike[str]", Sequence[Union[str, "PathLike[str]"]], Any],
    /,
    *,
    seed: int = ...,
    links: int = ...,
    components: Union[int, str] = ...,
    align: str = ...,
    align_band: float = ...,
    degree: Optional[int] = ...,
    smoother: str = ...,
    segments_t: int = ...,
    segments_s: int = ...,
    horizon: str = ...,
    terminal: str = ...,
    r: float = ...,
    grid_t: int = ...,
    train_s: int = ...,
    norm: str = ...,
    rest_length: Optional[float] = ...,
    explore_end: Optional[float] = ...,
    max_iter: int = ...,
    tol: float = ...,
    reg: float = ...,
    n_init: int = ...,
    boundary_band: float = ...,
    base_frame: Union[str, Sequence[float]] = ...,
    drop_markers: Union[Sequence[int], str, None] = None,
    drop_demos: Union[Sequence[int], str, None] = None,
    markers: Union[Sequence[str], str, None] = None,
    units: Optional[str] = None,
    threads: Optional[int] = None,
    max_memory: Union[int, str, None] = None,
) -> Model: ...
