"""The rule and the material model, against values worked by hand."""

import math

import numpy as np
import pytest

import noncoax

A = 1 / math.sqrt(2)
SIGMA = [-0.7, -1.3, 0.0]  # frame: d = [A, A, 0], s = [A, −A, 0], q = [0, 0, A]
S_HAT = np.array([A, -A, 0.0])
Q_HAT = np.array([0.0, 0.0, A])


def test_the_rule_by_hand():
    rule = noncoax.Rule(k1=2.0, k2=0.5, n1=[0.0, 1.0, 0.0], m1=[0.0, 0.6, 0.8])
    # Along +s: M1:dσ = 0.6·0.01, plastic strain K1·0.006 along N1 = s.
    assert rule.plastic_strain(SIGMA, 0.01 * S_HAT) == pytest.approx(2.0 * 0.006 * S_HAT, abs=1e-15)
    # Along −s: M1:dσ < 0, mechanism 1 is unloading and dσ_q = 0: nothing.
    assert rule.plastic_strain(SIGMA, -0.01 * S_HAT) == pytest.approx([0, 0, 0], abs=1e-18)
    # Along +q: M1:dσ = 0.8·0.01; K2·dσ_q along q.
    expected = 2.0 * 0.008 * S_HAT + 0.5 * 0.01 * Q_HAT
    assert rule.plastic_strain(SIGMA, 0.01 * Q_HAT) == pytest.approx(expected, abs=1e-15)
    # Along −q, M1's q component is mirrored: M1:dσ = (−0.8)·(−0.01) > 0.
    expected = 2.0 * 0.008 * S_HAT - 0.5 * 0.01 * Q_HAT
    assert rule.plastic_strain(SIGMA, -0.01 * Q_HAT) == pytest.approx(expected, abs=1e-15)
    # A batch gives the rows one by one.
    batch = rule.plastic_strain(SIGMA, np.array([0.01 * S_HAT, 0.01 * Q_HAT]))
    assert batch.shape == (2, 3)


def test_the_rule_is_normalised_and_checked():
    rule = noncoax.Rule(1.0, 0.0, [0.0, 3.0, 0.0], [0.0, 0.0, 2.0])
    assert rule.n1.tolist() == [0.0, 1.0, 0.0] and rule.m1.tolist() == [0.0, 0.0, 1.0]
    with pytest.raises(ValueError, match="n1"):
        noncoax.Rule(1.0, 0.0, [0.0, 1.0, 0.5], [0.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="k1"):
        noncoax.Rule(-1.0, 0.0, [0.0, 1.0, 0.0], [0.0, 1.0, 0.0])


def model():
    rule = noncoax.Rule(k1=3.0, k2=0.7, n1=[0.2, 0.98, 0.0], m1=[0.35, 0.9, 0.25])
    compliance = [[1.3, -0.2, 0.05], [-0.2, 1.1, 0.02], [0.04, 0.03, 1.6]]
    return noncoax.Material(rule, compliance, measured_at=[-0.9, -1.1, 0.05])


def mandel(t):
    return np.array([t[0], t[1], math.sqrt(2) * t[2]])


def test_the_strain_driven_update_inverts_the_stress_driven_one():
    m = model()
    sigma = [-0.8, -1.25, 0.12]
    rng = np.random.default_rng(11)
    zones = set()
    for dsigma in rng.normal(scale=1e-2, size=(40, 3)):
        e, p = m.strain(sigma, dsigma)
        u = m.stress_increment(sigma, e + p)
        assert u.dsigma == pytest.approx(dsigma, rel=1e-10, abs=1e-16)
        # The tangent of its zone maps the strain increment back.
        assert u.tangent @ mandel(e + p) == pytest.approx(mandel(dsigma), rel=1e-10, abs=1e-16)
        zones.add((u.zone.loading, u.zone.dsigma_q_nonnegative))
    # Every one of the four zones was reached.
    assert zones == {(a, b) for a in (False, True) for b in (False, True)}


def test_a_coaxial_rule_does_not_flow_under_a_pure_rotation():
    rule = noncoax.Rule(k1=3.0, k2=0.0, n1=[0.2, 0.98, 0.0], m1=[0.35, 0.9, 0.0])
    m = noncoax.Material(rule, np.eye(3))
    path = noncoax.rotation_path(1.0, 0.4, 0.0, math.radians(80), 40)
    result = m.integrate(path)
    # Each step is out-of-plane at its midpoint, so M1:dσ is zero up to
    # rounding: the plastic strain is rounding against K1·|Δσ| summed.
    scale = 3.0 * np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert np.abs(result.eps_plastic).max() < 1e-13 * scale


def test_the_non_coaxial_mechanism_accumulates_k2_times_the_chords():
    # Each step of a rotation at constant p, q is out-of-plane at its
    # midpoint: the deviator, of norm √2·q, turns by 2·Δθ in the deviatoric
    # plane, a chord |Δσ| = 2·√2·q·sin(Δθ). The plastic strain of the step
    # is K2 times it.
    k2, q, steps, turn = 0.7, 0.4, 30, math.radians(60)
    rule = noncoax.Rule(k1=3.0, k2=k2, n1=[0.2, 0.98, 0.0], m1=[0.35, 0.9, 0.0])
    m = noncoax.Material(rule, np.eye(3))
    result = m.integrate(noncoax.rotation_path(1.0, q, 0.0, turn, steps))
    chords = np.linalg.norm(np.diff(result.eps_plastic, axis=0) * [1, 1, math.sqrt(2)], axis=1)
    assert chords == pytest.approx(k2 * 2 * math.sqrt(2) * q * math.sin(turn / steps), rel=1e-12)


def test_a_compliance_that_is_not_positive_definite_is_refused():
    rule = noncoax.Rule(1.0, 0.0, [0.0, 1.0, 0.0], [0.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="positive"):
        noncoax.Material(rule, np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="compliance"):
        noncoax.Material(rule, np.eye(2))


def test_the_3d_rule_by_hand_and_driven_back_by_strain():
    rule = noncoax.SpaceRule(
        {
            "mechanisms": [{"k": 2.0, "n": [0.0, 1.0, 0.0], "m": [0.0, 0.6, 0.0, 0.8, 0.0, 0.0], "t": [0.0, 0.0, 0.0]}],
            "kq": [[0.5, 0.0, 0.0], [0.0, 0.4, 0.0], [0.0, 0.0, 0.3]],
        }
    )
    # Along +s: M:dσ̃ = 0.6·0.01, plastic strain K·0.006 along ŝ.
    assert rule.plastic_strain([0, 0.01, 0, 0, 0, 0]) == pytest.approx([0, 0.012, 0, 0, 0, 0], abs=1e-15)
    # Along −q23 the shear is taken by magnitude: the mechanism loads as
    # along +q23, and the non-coaxial strain turns with the shear.
    assert rule.plastic_strain([0, 0, 0, -0.01, 0, 0]) == pytest.approx([0, 0.016, 0, -0.005, 0, 0], abs=1e-15)
    elastic = np.diag([1.0, 2.0, 2.0, 2.0, 2.0, 2.0])
    ds = np.array([0.001, 0.01, -0.002, 0.003, -0.001, 0.002])
    de = elastic @ ds + rule.plastic_strain(ds)
    back, tangent, loading = rule.stress_increment(elastic, de)
    assert back == pytest.approx(ds, abs=1e-14)
    assert tangent @ de == pytest.approx(ds, abs=1e-14)
    assert loading == (True, False)
