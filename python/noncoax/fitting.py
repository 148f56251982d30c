"""The double-mechanism rule fitted to probe results, and the comparison
models on the same probes.

A probe set is four columns of one row per probe: the achieved stress
increment ``dsigma``, the total strain increment ``deps`` and the elastic
strain increment ``deps_e`` (each ``(n, 3)``, tensor components), and
whether the probe converged (the fit uses the converged ones unless
``use_unconverged=True``). The plastic strain is ``deps - deps_e``.

The fit is the study's (``noncoax fit``): ``N1`` by total least squares of
the in-plane plastic strains, ``K1·M1`` by the hinge regression with an
exhaustive search over loading zones, ``K2`` as the slope of ``dε_p:q``
against ``dσ:q``, bootstrap intervals. The same inputs give the same
numbers as the command line, to the bit.

Options (keyword arguments, the ``[fit]`` keys of a scene): ``bootstrap``
(resamples, 0 for none), ``seed``, ``confidence``, ``use_unconverged``,
``max_iterations``, ``k2_bins``, ``cv_folds``.
"""

import json

import numpy as np
import pandas as pd

from . import _native
from ._arrays import tensor, tensors
from .model import Rule

#: The forms of :func:`fit_rule`: ``(M1 in-plane, with K2)``.
FIT_FORMS = {
    "non_coaxial": (False, True),
    "in_plane_loading": (True, True),
    "coaxial": (True, False),
}


def fit_options(**options):
    """The fit options: the defaults, with ``options`` in their place. An
    unknown key is a ``ValueError`` that names it."""
    opts = json.loads(_native.default_fit_options())
    opts.update(options)
    return opts


def _probes(state, sigma, dsigma, deps, deps_e, converged):
    """The probe set as the native module takes it: the state's name and
    stress, then the columns as lists."""
    cols = []
    for name, v in (("dsigma", dsigma), ("deps", deps), ("deps_e", deps_e)):
        rows, _ = tensors(name, v)
        cols.append(rows.tolist())
    n = len(cols[0])
    conv = [True] * n if converged is None else [bool(c) for c in np.asarray(converged).ravel()]
    return (str(state), tensor("sigma", sigma), *cols, conv)


def fit(sigma, dsigma, deps, deps_e, converged=None, *, kbar=1.0, state="state", **options):
    """The state fit as the row ``fits.json`` holds for it (a dict):
    ``k1_kbar``, ``k2_kbar``, ``k2_over_k1``, ``m1``, ``n1`` (``[d, s, q]``),
    their intervals (``*_ci``), R², probe counts. Compliances are given
    times ``kbar`` (``k̄ = E·r̄`` of the state; 1 keeps them in the units of
    the input)."""
    row = _native.fit_state(
        _probes(state, sigma, dsigma, deps, deps_e, converged),
        float(kbar),
        json.dumps(fit_options(**options)),
    )
    return json.loads(row)


def fit_rule(sigma, dsigma, deps, deps_e, converged=None, *, form="non_coaxial", **options):
    """The rule alone in one of :data:`FIT_FORMS`: ``"non_coaxial"`` (``M1``
    free, ``K2`` fitted), ``"in_plane_loading"`` (``M1`` in-plane) or
    ``"coaxial"`` (``M1`` in-plane, ``K2 = 0``), as a :class:`Rule`."""
    if form not in FIT_FORMS:
        raise ValueError(f"form must be one of {sorted(FIT_FORMS)}, got {form!r}")
    m1_in_plane, with_k2 = FIT_FORMS[form]
    k1, k2, n1, m1 = _native.fit_rule(
        _probes("state", sigma, dsigma, deps, deps_e, converged),
        m1_in_plane,
        with_k2,
        json.dumps(fit_options(**options)),
    )
    return Rule(k1, k2, n1, m1)


def compare_models(sigma, dsigma, deps, deps_e, converged=None, *, kbar=1.0, state="state", **options):
    """Every model of the study (the double-mechanism rule, coaxial
    plasticity, Tsutsumi–Hashiguchi, double shearing) fitted to the same
    probes and scored on them, in sample and cross-validated over probe
    directions: the rows of ``baselines.json``, as a DataFrame."""
    rows = _native.compare_models(
        _probes(state, sigma, dsigma, deps, deps_e, converged),
        float(kbar),
        json.dumps(fit_options(**options)),
    )
    return pd.DataFrame(json.loads(rows))
