"""The double-mechanism flow rule and the elasto-plastic material model.

The rule, ``dε_p = K1·N1·<M1:dσ> + K2·dσ_q``: mechanism 1 flows along
``N1`` (in-plane) when ``M1:dσ > 0``; mechanism 2 is the non-coaxial one,
a compliance ``K2`` on the part of the stress increment that turns the
principal axes. ``N1`` and ``M1`` are ``[d, s, q]`` on the frame of the
current stress, so the rule turns with the stress. Its evaluation mirrors
``M1``'s ``q`` component for ``dσ_q < 0`` (the two senses of rotation are
alike).

A :class:`Material` adds an elastic compliance and is driven either by
stress increments (:meth:`Material.strain`) or by strain increments
(:meth:`Material.stress_increment`, with the consistent tangent), as a
finite-element or material-point code drives it.
"""

from dataclasses import dataclass

import numpy as np

from . import _native
from ._arrays import direction, matrix, tensor, tensors


@dataclass(frozen=True)
class Zone:
    """One of the four zones of stress-increment space where the model is
    linear: mechanism 1 loading or not, and the sign of ``dσ_q``."""

    loading: bool
    dsigma_q_nonnegative: bool

    @classmethod
    def _of(cls, t):
        return None if t is None else cls(bool(t[0]), bool(t[1]))

    def __str__(self):
        m = "loading" if self.loading else "unloading"
        q = "dσ_q ≥ 0" if self.dsigma_q_nonnegative else "dσ_q < 0"
        return f"{m}, {q}"


class Rule:
    """The calibrated rule. ``k1``, ``k2``: strain per unit stress, ``>= 0``;
    ``n1``, ``m1``: ``[d, s, q]`` directions (normalised here; ``n1`` must be
    in-plane, ``n1[2] == 0``)."""

    def __init__(self, k1, k2, n1, m1):
        k1, k2, n1, m1 = _native.rule_new((float(k1), float(k2), direction("n1", n1), direction("m1", m1)))
        self.k1, self.k2 = k1, k2
        self.n1, self.m1 = np.array(n1), np.array(m1)

    @classmethod
    def from_fit(cls, row, kbar):
        """The rule of a row of ``fits.json`` (a dict, or a row of
        :attr:`Run.fits`): the row's moduli are ``K·k̄``, so they are divided
        by ``kbar``; a negative fitted ``K2`` is taken as 0, as the study's
        rule takes it."""
        return cls(row["k1_kbar"] / kbar, max(row["k2_kbar"], 0.0) / kbar, row["n1"], row["m1"])

    def _tuple(self):
        return (self.k1, self.k2, self.n1.tolist(), self.m1.tolist())

    def plastic_strain(self, sigma, dsigma):
        """``dε_p`` of the stress increment ``dsigma`` (one, or rows of an
        ``(n, 3)`` array) at the stress ``sigma``."""
        sig = tensor("sigma", sigma)
        rows, single = tensors("dsigma", dsigma)
        r = self._tuple()
        out = np.array([_native.plastic_strain(r, sig, x) for x in rows.tolist()])
        return out[0] if single else out

    def __repr__(self):
        return f"Rule(k1={self.k1!r}, k2={self.k2!r}, n1={self.n1.tolist()!r}, m1={self.m1.tolist()!r})"


class SpaceRule:
    """The rule of a 3D state, ``dε_p = Σ Kᵢ·(N̂ᵢ + tᵢ)·<M̂ᵢ:dσ̃> + K_q·dσ_q``
    on its principal frame ``(d, s, w, q23, q13, q12)``: the ``rule`` of a
    row of a 3D run's ``fits.json`` (a dict), whose moduli are in ``d̄/k̄``
    (``K·k̄/d̄``), as are its strains per unit stress."""

    def __init__(self, rule):
        import json

        self._json = json.dumps(rule)
        self.rule = rule

    @classmethod
    def from_fit(cls, row):
        """The rule of a row of a 3D run's ``fits.json``."""
        return cls(row["rule"])

    def plastic_strain(self, dsigma):
        """``dε_p`` of the frame stress increment ``dsigma`` (six numbers)."""
        return np.array(_native.space_plastic_strain(self._json, [float(v) for v in dsigma]))

    def stress_increment(self, elastic, deps):
        """The stress increment of the frame strain increment ``deps`` with the
        6×6 elastic compliance ``elastic`` (rows, on the frame):
        ``(dsigma, tangent, loading)``."""
        e = [[float(v) for v in row] for row in np.asarray(elastic)]
        ds, tangent, loading = _native.space_stress_increment(self._json, e, [float(v) for v in deps])
        return np.array(ds), np.array(tangent), tuple(loading)


@dataclass(frozen=True)
class StressUpdate:
    """The result of a strain-driven update."""

    dsigma: np.ndarray
    """The stress increment ``[xx, yy, xy]``."""
    zone: Zone
    """Its zone (the first, where it lies on a boundary)."""
    zones: tuple
    """Every zone it is consistent with: more than one on a boundary."""
    tangent: np.ndarray
    """The consistent tangent (3x3, Mandel): ``dσ = D·dε`` in that zone."""


@dataclass(frozen=True)
class PathResult:
    """A stress path integrated by :meth:`Material.integrate`: row ``i`` is
    point ``i`` of the path; strains accumulate from zero at the first."""

    sigma: np.ndarray
    eps_elastic: np.ndarray
    eps_plastic: np.ndarray
    zone: tuple
    """The zone of the step that ends at each point (``None`` at the first)."""

    @property
    def eps(self):
        """The total strain ``ε_e + ε_p``."""
        return self.eps_elastic + self.eps_plastic


class Material:
    """A material model: the elastic ``compliance`` (3x3, Mandel) and a
    :class:`Rule`.

    Without ``measured_at`` the compliance is fixed in ``x, y``; with the
    stress it was measured at, it is restated in that stress's frame and
    turns with the stress, like the rule's directions."""

    def __init__(self, rule, compliance, measured_at=None):
        if not isinstance(rule, Rule):
            raise TypeError("rule must be a noncoax.Rule")
        self.rule = rule
        self.compliance = np.array(matrix("compliance", compliance))
        self.measured_at = None if measured_at is None else np.array(tensor("measured_at", measured_at))
        # A compliance that is not positive definite, or a measured_at
        # stress without a frame, is refused here.
        _native.material_check(*self._args())

    def _args(self):
        at = None if self.measured_at is None else self.measured_at.tolist()
        return (self.rule._tuple(), self.compliance.tolist(), at)

    def strain(self, sigma, dsigma):
        """``(dε_e, dε_p)`` of the stress increment ``dsigma`` (one, or rows)
        at ``sigma``."""
        sig = tensor("sigma", sigma)
        rows, single = tensors("dsigma", dsigma)
        parts = [_native.strain(*self._args(), sig, x) for x in rows.tolist()]
        e = np.array([p[0] for p in parts])
        p = np.array([p[1] for p in parts])
        return (e[0], p[0]) if single else (e, p)

    def stress_increment(self, sigma, deps):
        """The strain-driven update at ``sigma``: the stress increment that
        gives the strain increment ``deps``, its zone and the consistent
        tangent (:class:`StressUpdate`)."""
        d, z, zs, t = _native.stress_increment(*self._args(), tensor("sigma", sigma), tensor("deps", deps))
        return StressUpdate(np.array(d), Zone._of(z), tuple(Zone._of(x) for x in zs), np.array(t))

    def integrate(self, path):
        """The strains along the stresses ``path`` (an ``(n, 3)`` array), each
        step evaluated in the frame of its midpoint stress
        (:class:`PathResult`)."""
        rows, _ = tensors("path", path)
        e, p, z = _native.integrate(*self._args(), rows.tolist())
        return PathResult(rows, np.array(e), np.array(p), tuple(Zone._of(x) for x in z))


def rotation_path(p, q, theta0, theta1, steps):
    """``steps + 1`` stresses at constant ``p`` and ``q`` whose principal axes
    turn evenly from ``theta0`` to ``theta1`` (radians; at ``θ = 0`` the y
    axis is the more compressed one), as an ``(steps + 1, 3)`` array."""
    return np.array(_native.rotation_path(float(p), float(q), float(theta0), float(theta1), int(steps)))
