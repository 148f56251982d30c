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

/// The table of [`results::unloading::unloading`]: the share of plastic
/// strain the probes that clearly unload mechanism 1 show, with the twins'
/// and with the static tensor's elastic strain.
pub fn unloading(d: &RunData) -> Result<Option<Pair>> {
    let shares = results::unloading::unloading(d)?;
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
    for u in &shares {
        md.push(vec![
            u.state.clone(),
            u.probes.to_string(),
            opt(u.twins),
            num(u.static_tensor),
        ]);
        csv.push(vec![
            u.state.clone(),
            u.probes.to_string(),
            full(u.twins),
            full(Some(u.static_tensor)),
        ]);
    }
    Ok((!md.rows.is_empty()).then_some(Pair {
        name: "unloading",
        md,
        csv,
    }))
}
