"""gramian: model order reduction of control systems, with a Rust core.

The matrix-equation kernels are in :mod:`gramian.linalg` (drop-in replacements for
their scipy.linalg namesakes); :func:`scipy_backend` routes scipy.linalg to them.
Systems are :class:`StateSpace` objects (python-control and scipy.signal systems
and ``(A, B, C[, D])`` tuples are accepted everywhere); every reduction method
returns a :class:`Reduction`.
"""

from . import exceptions, linalg
from ._backend import scipy_backend
from ._core import __version__
from .bilinear import BilinearSystem, StateAffine, bilinear_bt, state_affine_bt
from .compensator import compensator_reduction
from .dominant import dominant_pole_truncation
from .hankel import hankel_norm_approximation
from .lqg import lqg_bt, lqg_characteristic_values
from .modal import modal_truncation
from .norms import h2_norm, hinf_norm
from .plant import FixedPointWarning, plant_reduction
from .reduction import Reduction, balanced_truncation, hsv, schur_bt, singular_perturbation
from .shifted import shifted_bt
from .spectral import stable_spectral_factor
from .systems import StateSpace, as_statespace
from .unstable import additive_decomposition, unstable_bt
from .weighted import frequency_weighted_bt
from .weighted_error import weighted_error

__all__ = [
    "StateSpace",
    "as_statespace",
    "Reduction",
    "hsv",
    "balanced_truncation",
    "singular_perturbation",
    "schur_bt",
    "dominant_pole_truncation",
    "hankel_norm_approximation",
    "unstable_bt",
    "modal_truncation",
    "frequency_weighted_bt",
    "shifted_bt",
    "additive_decomposition",
    "lqg_bt",
    "lqg_characteristic_values",
    "stable_spectral_factor",
    "h2_norm",
    "hinf_norm",
    "weighted_error",
    "compensator_reduction",
    "plant_reduction",
    "StateAffine",
    "BilinearSystem",
    "state_affine_bt",
    "bilinear_bt",
    "FixedPointWarning",
    "linalg",
    "exceptions",
    "scipy_backend",
    "__version__",
]
