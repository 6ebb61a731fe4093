"""Learn the stiffness of a soft continuum arm from demonstrations, and the
building blocks under the names their users know.

* ``stiffness.GaussianMixture``: scikit-learn's ``GaussianMixture``
  (``covariance_type="full"``), fitted in Rust.
* ``stiffness.gmr.predict``: Gaussian mixture regression, as the gmr
  package's ``GMM.predict``.
* ``stiffness.riccati``: SciPy's ``solve_continuous_are`` and
  ``solve_discrete_are``, and the finite-horizon recursions.
* ``stiffness.learn``: the command line's ``stiffness learn``: from a
  DEMOS.csv path or its columns to a ``Model``, with the same settings.
* ``stiffness.load_model`` / ``stiffness.Model``: a learned model (the
  command line's ``model.cbor``/``model.json``): gains at any (t, s) in
  physical units, mean and spread of the joint variables, the maps.

Long calls release the GIL; ``GaussianMixture.fit`` honours Ctrl-C.
"""

from ._native import GaussianMixture, Model, load_model, __version__
from ._learn import learn
from . import gmr, riccati

__all__ = ["GaussianMixture", "Model", "learn", "load_model", "gmr", "riccati", "__version__"]
