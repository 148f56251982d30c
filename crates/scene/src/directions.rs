//! The probe directions a scene asks for.
//!
//! In the plane the set is rings of directions on the unit sphere of
//! `(d̂, ŝ, q̂)` ([`all`]); in space, the coaxial sphere of the state's
//! principal frame and the directions leaning from it towards each
//! principal plane's shear ([`space`]). Either way a direction is an index into the
//! whole set, and the selection of a subset, the doubled directions and the
//! count of runs are the same for both ([`selected_indices`],
//! [`homogeneity_indices`], [`runs_per_state`]).

use crate::Scene;
use crate::schema::Probes;
use plasticity::{ProbeDirection, SpaceDirection, probe_directions, space_directions};

/// The unit tensors of a 3D state's principal frame, the axes its probe
/// tables give components on, in this order: `d̂`, `ŝ`, `ŵ` (coaxial:
/// isotropic, deviatoric, Lode) and `q̂₂₃`, `q̂₁₃`, `q̂₁₂` (non-coaxial: the
/// shears of the principal planes).
pub const SPACE: [&str; 6] = ["d", "s", "w", "q23", "q13", "q12"];

/// The whole direction set of a 3D scene (before any subset is taken), on
/// the principal frame of each state (`plasticity::SpaceDesign`).
pub fn space(scene: &Scene) -> Vec<SpaceDirection> {
    space_directions(&scene.space_design())
}

/// The whole direction set of a plane scene (before any subset is taken).
pub fn all(p: &Probes) -> Vec<ProbeDirection> {
    probe_directions(p.rings, p.per_ring, p.pole, p.full_sphere)
}

/// Size of the whole direction set of a plane scene.
pub fn count(p: &Probes) -> usize {
    all(p).len()
}

/// Size of the whole direction set of `scene`, in its dimension.
pub fn size(scene: &Scene) -> usize {
    if scene.is_3d() {
        space(scene).len()
    } else {
        count(&scene.probes)
    }
}

/// Indices of the directions to probe: the scene's subset, or all.
pub fn selected_indices(scene: &Scene) -> Vec<usize> {
    pick(&scene.probes, size(scene))
}

/// Indices of the directions also probed at twice the size: `k` directions
/// spread over the selected set (every `n/k`-th).
pub fn homogeneity_indices(scene: &Scene) -> Vec<usize> {
    doubled(&scene.probes, size(scene))
}

/// The directions to probe in the plane: the scene's subset, or all.
pub fn selected(p: &Probes) -> Vec<ProbeDirection> {
    let all = all(p);
    pick(p, all.len()).into_iter().map(|i| all[i]).collect()
}

/// The plane directions also probed at twice the size (see
/// [`homogeneity_indices`]).
pub fn homogeneity(p: &Probes) -> Vec<ProbeDirection> {
    let all = all(p);
    doubled(p, all.len()).into_iter().map(|i| all[i]).collect()
}

/// `probes.directions` of a set of `n`, or all of it.
fn pick(p: &Probes, n: usize) -> Vec<usize> {
    if p.directions.is_empty() {
        (0..n).collect()
    } else {
        p.directions.clone()
    }
}

/// `probes.homogeneity_directions` of the picked ones, evenly spread.
fn doubled(p: &Probes, n: usize) -> Vec<usize> {
    let sel = pick(p, n);
    let k = p.homogeneity_directions.min(sel.len());
    (0..k).map(|i| sel[i * sel.len() / k.max(1)]).collect()
}

/// Probe runs per probed state: each selected direction (twice with
/// elastic twins), the doubled directions and the null probe, as
/// `probe::probes::tasks` lists them.
pub fn runs_per_state(scene: &Scene) -> usize {
    let twins = if scene.runs_twins() { 2 } else { 1 };
    selected_indices(scene).len() * twins
        + homogeneity_indices(scene).len()
        + usize::from(scene.probes.null_probe)
}
