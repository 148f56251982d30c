"""The fit: a committed run of the command line refitted from its tables
to the bit, a known rule recovered from noise-free probes, bad input."""

import math

import numpy as np
import pytest

import noncoax


def test_a_run_refitted_from_its_tables_gives_its_fits_and_baselines(paper_run):
    run = paper_run
    assert list(run.fits.index) == ["eta015", "eta030", "eta040"]
    for state in run.fits.index:
        row = run.fit(state)
        assert row == run.fits.loc[state].to_dict()
        table = run.compare(state)
        expected = run.baselines[run.baselines["state"] == state].reset_index(drop=True)
        assert table.astype(object).where(table.notna(), None).to_dict("records") == expected.astype(
            object
        ).where(expected.notna(), None).to_dict("records")


def test_a_refit_on_the_in_plane_ring_differs_and_says_so(paper_run):
    ring = paper_run.probes_of("eta030")
    ring = ring[ring["elevation_deg"] == 0.0]
    row = paper_run.fit("eta030", probes=ring, bootstrap=0)
    assert row["n_probes"] == len(ring) == 25
    assert row["k1_kbar_ci"] is None
    assert row["k1_kbar"] != paper_run.fits.loc["eta030", "k1_kbar"]


def synthetic(k1, k2, n1, m1, n=120, seed=5):
    """Probes of the rule generated here, independently of the package:
    the frame of σ = diag(−0.7, −1.3)·1e-2 written out, dε_p by the rule's
    formula with M1's q component mirrored for dσ_q < 0."""
    a = 1 / math.sqrt(2)
    d, s, q = np.array([a, a, 0.0]), np.array([a, -a, 0.0]), np.array([0.0, 0.0, a])
    n1, m1 = np.array(n1) / np.linalg.norm(n1), np.array(m1) / np.linalg.norm(m1)
    rng = np.random.default_rng(seed)
    c = rng.normal(size=(n, 3))
    c *= 1e-4 / np.linalg.norm(c, axis=1, keepdims=True)
    dsigma = c[:, :1] * d + c[:, 1:2] * s + c[:, 2:3] * q
    m = np.where(c[:, 2:3] >= 0, m1, m1 * [1, 1, -1])
    load = np.maximum((m * c).sum(axis=1), 0.0)
    plastic = k1 * load[:, None] * (n1[0] * d + n1[1] * s) + k2 * c[:, 2:3] * q
    compliance = np.array([[1.2, -0.3, 0.0], [-0.3, 1.2, 0.0], [0.0, 0.0, 1.5]])
    mandel = dsigma * [1, 1, math.sqrt(2)]
    elastic = (mandel @ compliance.T) / [1, 1, math.sqrt(2)]
    return [-0.7e-2, -1.3e-2, 0.0], dsigma, elastic + plastic, elastic


def test_a_known_rule_is_recovered():
    k1, k2, n1, m1 = 40.0, 9.0, [-0.3, 0.95, 0.0], [0.3, 0.93, 0.2]
    sigma, dsigma, deps, deps_e = synthetic(k1, k2, n1, m1)
    row = noncoax.fit(sigma, dsigma, deps, deps_e, bootstrap=0)
    assert row["k1_kbar"] == pytest.approx(k1, rel=1e-9)
    assert row["k2_kbar"] == pytest.approx(k2, rel=1e-9)
    assert row["n1"] == pytest.approx(np.array(n1) / np.linalg.norm(n1), abs=1e-9)
    assert row["m1"] == pytest.approx(np.array(m1) / np.linalg.norm(m1), abs=1e-9)
    # kbar scales the compliances it reports.
    assert noncoax.fit(sigma, dsigma, deps, deps_e, kbar=0.5, bootstrap=0)["k1_kbar"] == pytest.approx(k1 / 2)
    rule = noncoax.fit_rule(sigma, dsigma, deps, deps_e, bootstrap=0)
    assert rule.k1 == pytest.approx(k1, rel=1e-9)
    # The coaxial form has no K2 and an in-plane M1.
    coaxial = noncoax.fit_rule(sigma, dsigma, deps, deps_e, form="coaxial", bootstrap=0)
    assert coaxial.k2 == 0.0 and coaxial.m1[2] == 0.0


def test_unconverged_probes_are_left_out():
    sigma, dsigma, deps, deps_e = synthetic(40.0, 9.0, [-0.3, 0.95, 0.0], [0.3, 0.93, 0.2])
    converged = np.ones(len(dsigma), bool)
    converged[:10] = False
    row = noncoax.fit(sigma, dsigma, deps, deps_e, converged, bootstrap=0)
    assert (row["n_probes"], row["n_converged"], row["n_used"]) == (120, 110, 110)


def test_bad_input_is_refused_by_name():
    sigma, dsigma, deps, deps_e = synthetic(40.0, 9.0, [-0.3, 0.95, 0.0], [0.3, 0.93, 0.2])
    with pytest.raises(ValueError, match="unknown field `bootstrapp`"):
        noncoax.fit(sigma, dsigma, deps, deps_e, bootstrapp=0)
    with pytest.raises(ValueError, match="confidence"):
        noncoax.fit(sigma, dsigma, deps, deps_e, confidence=1.5)
    with pytest.raises(ValueError, match="deps has 119 rows, dsigma has 120"):
        noncoax.fit(sigma, dsigma, deps[1:], deps_e)
    bad = deps.copy()
    bad[7, 1] = np.inf
    with pytest.raises(ValueError, match="deps is not finite in row 7"):
        noncoax.fit(sigma, dsigma, bad, deps_e)
    with pytest.raises(ValueError, match="form must be one of"):
        noncoax.fit_rule(sigma, dsigma, deps, deps_e, form="double")
