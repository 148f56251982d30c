"""The package against the Rust crates on the same inputs, to the bit: a
package built from other sources than the tree's fails here."""

import numpy as np

import noncoax


def test_rule_and_material_match_rust(reference):
    for case in reference["materials"]:
        rule = noncoax.Rule(*case["rule"])
        assert [rule.k1, rule.k2, rule.n1.tolist(), rule.m1.tolist()] == case["rule"]
        model = noncoax.Material(rule, case["compliance"], measured_at=case["measured_at"])
        assert rule.plastic_strain(case["sigma"], case["dsigma"]).tolist() == case["plastic"]
        e, p = model.strain(case["sigma"], case["dsigma"])
        assert e.tolist() == case["strain_elastic"]
        assert p.tolist() == case["strain_plastic"]
        u = model.stress_increment(case["sigma"], case["deps"])
        assert u.dsigma.tolist() == case["update_dsigma"]
        assert u.tangent.tolist() == case["update_tangent"]
        assert [u.zone.loading, u.zone.dsigma_q_nonnegative] == case["update_zone"]
        assert [[z.loading, z.dsigma_q_nonnegative] for z in u.zones] == case["update_zones"]
        path = case["path"]
        stresses = noncoax.rotation_path(path["p"], path["q"], path["theta0"], path["theta1"], path["steps"])
        assert stresses.tolist() == path["sigma"]
        result = model.integrate(stresses)
        assert result.eps_elastic.tolist() == path["eps_elastic"]
        assert result.eps_plastic.tolist() == path["eps_plastic"]


def test_the_state_fit_and_the_comparison_match_rust(reference):
    f = reference["fit"]
    args = (f["sigma"], np.array(f["dsigma"]), np.array(f["deps"]), np.array(f["deps_e"]), f["converged"])
    row = noncoax.fit(*args, kbar=f["kbar"], state="synthetic", **f["options"])
    assert row == f["row"]
    table = noncoax.compare_models(*args, kbar=f["kbar"], state="synthetic", **f["options"])
    # None where a model has no such parameter: NaN in the table.
    records = table.astype(object).where(table.notna(), None).to_dict("records")
    assert records == f["baselines"]
