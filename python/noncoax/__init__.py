"""noncoax from Python: the calibrated flow rule of a 2D granular assembly,
its stress frame, its fit to probe results, and a run folder's tables.

Conventions (those of the run folders): tension and extension positive,
``p = -tr(sigma)/2``; a tensor is a NumPy array ``[xx, yy, xy]`` of tensor
components (shear not doubled), a batch of them an array of shape ``(n, 3)``;
a 3x3 compliance or stiffness is in Mandel components (``[A11, A22,
sqrt(2)*A12]``); the directions ``N1`` and ``M1`` of a rule are ``[d, s, q]``
components on the frame ``(d, s, q)`` of the stress.

The model, ``dε_p = K1·N1·<M1:dσ> + K2·dσ_q``:

>>> import noncoax
>>> rule = noncoax.Rule(k1=2.0, k2=0.5, n1=[0.3, 1.0, 0.0], m1=[0.1, 0.9, 0.4])
>>> sigma = [-0.8, -1.2, 0.1]
>>> rule.plastic_strain(sigma, [1e-3, -2e-3, 5e-4]).shape
(3,)

The numerical work is done by the Rust crates ``plasticity``, ``calib``
and ``baselines`` of the noncoax workspace, through ``noncoax._native``.
"""

from ._native import __version__
from .fitting import FIT_FORMS, compare_models, fit, fit_options, fit_rule
from .frame import Frame, components, frame, from_components, split
from .model import Material, PathResult, Rule, SpaceRule, StressUpdate, Zone, rotation_path
from .run import Run, read_run
from .run import columns as probe_columns

__all__ = [
    "__version__",
    "FIT_FORMS",
    "Frame",
    "Material",
    "PathResult",
    "Rule",
    "Run",
    "SpaceRule",
    "StressUpdate",
    "Zone",
    "compare_models",
    "components",
    "fit",
    "fit_options",
    "fit_rule",
    "frame",
    "from_components",
    "probe_columns",
    "read_run",
    "rotation_path",
    "split",
]
