//! The report's tables of what each state is made of beyond fabric: its
//! static elastic tensor (`RUN/elastic.json`) and how close its contacts
//! are to sliding (the mobilised friction of `states.json`).

use super::tables::{Pair, Table, full, num, opt};
use anyhow::Result;
use probe::elastic::StateElastic;
use results::data::RunData;
use run_folder::read_json;

/// The static elastic tensor of each state, where the probe stage computed
/// it; `None` for a run without `RUN/elastic.json`.
pub fn elastic(d: &RunData) -> Result<Option<Pair>> {
    let path = d.run.elastic_json();
    if !path.exists() {
        return Ok(None);
    }
    let tensors: Vec<StateElastic> = read_json(&path)?;
    let mut md = Table::new(&[
        "state",
        "K/k̄",
        "G_dev/k̄",
        "G_xy/k̄",
        "symmetry defect",
        "vs twins",
        "condition",
        "unknowns",
        "rattlers",
    ]);
    let mut csv = Table::new(&[
        "state",
        "bulk_kbar",
        "shear_dev_kbar",
        "shear_xy_kbar",
        "symmetry_defect",
        "static_vs_twins",
        "condition",
        "unknowns",
        "rattlers",
        "c11",
        "c12",
        "c13",
        "c21",
        "c22",
        "c23",
        "c31",
        "c32",
        "c33",
        "error",
    ]);
    for t in &tensors {
        let twins = d
            .checks
            .iter()
            .find(|c| c.state == t.state)
            .and_then(|c| c.static_vs_twins);
        match &t.tensor {
            Some(e) => {
                let m = e.moduli;
                md.push(vec![
                    t.state.clone(),
                    num(m.bulk),
                    num(m.shear_dev),
                    num(m.shear_xy),
                    num(e.symmetry_defect),
                    opt(twins),
                    format!("{:.1e}", e.condition),
                    e.unknowns.to_string(),
                    e.rattlers.to_string(),
                ]);
                let c = e.compliance.rows();
                let mut row = vec![
                    t.state.clone(),
                    full(Some(m.bulk)),
                    full(Some(m.shear_dev)),
                    full(Some(m.shear_xy)),
                    full(Some(e.symmetry_defect)),
                    full(twins),
                    full(Some(e.condition)),
                    e.unknowns.to_string(),
                    e.rattlers.to_string(),
                ];
                row.extend(c.iter().flatten().map(|v| full(Some(*v))));
                row.push(String::new());
                csv.push(row);
            }
            None => {
                let why = t.error.clone().unwrap_or_default();
                let mut row = vec![t.state.clone()];
                row.extend((0..7).map(|_| "–".to_owned()));
                row.push(format!("**none**: {why}"));
                md.push(row);
                let mut row = vec![t.state.clone()];
                row.extend((0..17).map(|_| String::new()));
                row.push(why);
                csv.push(row);
            }
        }
    }
    Ok(Some(Pair {
        name: "elastic",
        md,
        csv,
    }))
}

/// The mobilised friction `|f_t|/(μ·f_n)` of each state's contacts.
pub fn mobilisation(d: &RunData) -> Option<Pair> {
    if d.states.iter().all(|s| s.mobilisation.is_none()) {
        return None;
    }
    let mut md = Table::new(&["state", "μ", "contacts", "at the limit", "≥ 0.9", "mean"]);
    let mut head = vec![
        "state",
        "mu",
        "contacts",
        "sliding_fraction",
        "near_limit_fraction",
        "mean",
    ];
    let bins: Vec<String> = (0..10)
        .map(|k| format!("bin_{:.1}_{:.1}", 0.1 * k as f64, 0.1 * (k + 1) as f64))
        .collect();
    head.extend(bins.iter().map(String::as_str));
    let mut csv = Table::new(&head);
    for s in &d.states {
        let Some(m) = &s.mobilisation else { continue };
        md.push(vec![
            s.name.clone(),
            num(m.mu),
            m.contacts.to_string(),
            num(m.sliding_fraction),
            num(m.near_limit_fraction),
            num(m.mean),
        ]);
        let mut row = vec![
            s.name.clone(),
            full(Some(m.mu)),
            m.contacts.to_string(),
            full(Some(m.sliding_fraction)),
            full(Some(m.near_limit_fraction)),
            full(Some(m.mean)),
        ];
        row.extend(m.histogram.iter().map(|v| full(Some(*v))));
        csv.push(row);
    }
    Some(Pair {
        name: "mobilisation",
        md,
        csv,
    })
}

/// Spurious plastic strain on unloading: over the probes that clearly
/// unload mechanism 1 (`M̂1:dσ̂ < −0.5`), the mean `|dε_p|` over the mean
/// `|dε|`, with the elastic strain of the twins and with that of the static
/// tensor (`dε − C·dσ`). Elastic unloading should leave next to none.
pub fn unloading(d: &RunData) -> Result<Option<Pair>> {
    let path = d.run.elastic_json();
    if !path.exists() || d.probed.is_empty() {
        return Ok(None);
    }
    let tensors: Vec<StateElastic> = read_json(&path)?;
    let mut md = Table::new(&[
        "state",
        "unloading probes",
        "|dε_p|/|dε| with twins",
        "with the static tensor",
    ]);
    let mut csv = Table::new(&[
        "state",
        "n_unloading",
        "plastic_share_twins",
        "plastic_share_static",
    ]);
    for s in &d.probed {
        let Some(c) = tensors
            .iter()
            .find(|t| t.state == s.record.name)
            .and_then(|t| t.tensor.as_ref())
            .map(|t| t.compliance)
        else {
            continue;
        };
        let m1 = s.fit.m1;
        let (mut n, mut total, mut twins, mut stat) = (0usize, 0.0, 0.0, 0.0);
        let mut have_twins = true;
        for r in &s.rows {
            let ds = plasticity::Sym2::new(r.dsig_xx, r.dsig_yy, r.dsig_xy);
            let k = s.basis.components(&ds);
            let load = (m1[0] * k.d + m1[1] * k.s + m1[2] * k.q) / ds.norm().max(f64::MIN_POSITIVE);
            if load >= -0.5 || !r.converged {
                continue;
            }
            let de = plasticity::Sym2::new(r.deps_xx, r.deps_yy, r.deps_xy);
            n += 1;
            total += de.norm();
            stat += (de - c.apply(&ds)).norm();
            match (r.steps_elastic, r.plastic_strain()) {
                (Some(_), Some(p)) => twins += plasticity::Sym2::from_array(p).norm(),
                _ => have_twins = false,
            }
        }
        if n == 0 {
            continue;
        }
        let twins = have_twins.then(|| twins / total);
        md.push(vec![
            s.record.name.clone(),
            n.to_string(),
            opt(twins),
            num(stat / total),
        ]);
        csv.push(vec![
            s.record.name.clone(),
            n.to_string(),
            full(twins),
            full(Some(stat / total)),
        ]);
    }
    Ok((!md.rows.is_empty()).then_some(Pair {
        name: "unloading",
        md,
        csv,
    }))
}
