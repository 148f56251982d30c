//! The probe directions a scene asks for.

use crate::schema::Probes;
use plasticity::{ProbeDirection, probe_directions};

/// The whole direction set of the scene (before any subset is taken).
pub fn all(p: &Probes) -> Vec<ProbeDirection> {
    probe_directions(p.rings, p.per_ring, p.pole, p.full_sphere)
}

/// Size of the whole direction set.
pub fn count(p: &Probes) -> usize {
    all(p).len()
}

/// The directions to probe: the scene's subset, or all.
pub fn selected(p: &Probes) -> Vec<ProbeDirection> {
    let all = all(p);
    if p.directions.is_empty() {
        all
    } else {
        p.directions.iter().map(|&i| all[i]).collect()
    }
}

/// The directions also probed at twice the size: `k` directions spread over
/// the selected set (every `n/k`-th).
pub fn homogeneity(p: &Probes) -> Vec<ProbeDirection> {
    let sel = selected(p);
    let k = p.homogeneity_directions.min(sel.len());
    (0..k).map(|i| sel[i * sel.len() / k.max(1)]).collect()
}

/// Probe runs per probed state: each selected direction (twice with
/// elastic twins), the doubled directions and the null probe, as
/// `probe::probes::tasks` lists them.
pub fn runs_per_state(p: &Probes) -> usize {
    let twins = if p.elastic_twin && p.elastic == crate::ElasticMethod::Dynamic {
        2
    } else {
        1
    };
    selected(p).len() * twins + homogeneity(p).len() + usize::from(p.null_probe)
}
