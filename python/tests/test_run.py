"""A run folder as tables."""

import numpy as np
import pytest

import noncoax


def test_the_tables_of_a_run(paper_run):
    run = paper_run
    assert list(run.states.index) == ["iso", "eta015", "eta030", "eta040"]
    assert run.states.loc["eta030", "sigma_xy"] == run.states.loc["eta030", "sigma"][2]
    # 151 directions on each of the three loaded states.
    assert run.probes.groupby("state").size().to_dict() == {"eta015": 151, "eta030": 151, "eta040": 151}
    assert len(run.probes_of("eta040")) == 151
    assert run.loading["eta"].iloc[-1] == pytest.approx(0.4, abs=0.01)
    assert run.scene["probes"]["rings"] == 6


def test_the_fitted_rule_and_material_of_a_state(paper_run):
    run = paper_run
    s = run.states.loc["eta030"]
    rule = run.rule("eta030")
    assert rule.k1 * s["kbar"] == pytest.approx(run.fits.loc["eta030", "k1_kbar"], rel=1e-15)
    m = run.material("eta030")
    # The rule's own plastic strain, and the static elastic compliance.
    probe = run.probes_of("eta030").iloc[40]
    dsigma = probe[["dsig_xx", "dsig_yy", "dsig_xy"]].to_numpy(float)
    e, p = m.strain(s["sigma"], dsigma)
    assert p.tolist() == rule.plastic_strain(s["sigma"], dsigma).tolist()
    compliance = np.array(run.elastic["eta030"]["tensor"]["compliance"]["rows"])
    assert e * [1, 1, np.sqrt(2)] == pytest.approx(compliance @ (dsigma * [1, 1, np.sqrt(2)]), rel=1e-12)


def test_what_is_not_a_run_folder(tmp_path, paper_run):
    with pytest.raises(FileNotFoundError, match="no scene.toml"):
        noncoax.read_run(tmp_path)
    with pytest.raises(KeyError, match="no state 'eta050'"):
        paper_run.fit("eta050")
    with pytest.raises(KeyError, match="has no fit"):
        paper_run.rule("iso")
