//! Spurious plastic strain on unloading: over the probes that clearly
//! unload mechanism 1 (`M̂1:dσ̂ < −0.5`), the mean `|dε_p|` over the mean
//! `|dε|`, with the elastic strain of the twins and with that of the static
//! tensor (`dε − C·dσ`). Elastic unloading should leave next to none.

use crate::data::RunData;
use anyhow::Result;
use probe::elastic::StateElastic;
use run_folder::read_json;

/// One state's share of plastic strain on its unloading probes.
#[derive(Debug, Clone, PartialEq)]
pub struct UnloadingShare {
    /// The state.
    pub state: String,
    /// Its converged probes that unload mechanism 1 clearly.
    pub probes: usize,
    /// `|dε_p|/|dε|` with the twins' elastic strains (none where a probe
    /// has no twin).
    pub twins: Option<f64>,
    /// `|dε − C·dσ|/|dε|` with the static tensor's compliance `C`.
    pub static_tensor: f64,
}

/// The share of every probed state with a static tensor and unloading
/// probes; empty for a run without `RUN/elastic.json`.
pub fn unloading(d: &RunData) -> Result<Vec<UnloadingShare>> {
    let path = d.run.elastic_json();
    if !path.exists() || d.probed.is_empty() {
        return Ok(Vec::new());
    }
    let tensors: Vec<StateElastic> = read_json(&path)?;
    let mut out = Vec::new();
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
        out.push(UnloadingShare {
            state: s.record.name.clone(),
            probes: n,
            twins: have_twins.then(|| twins / total),
            static_tensor: stat / total,
        });
    }
    Ok(out)
}
