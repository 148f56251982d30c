//! The static elastic tensor of every state of a run, `RUN/elastic.json`:
//! one sparse solve of each state's contact network with sliding
//! suppressed (crate `elastic`). It characterises every state, the
//! isotropic one included, and gives the elastic strain of the probes when
//! the scene asks for `probes.elastic = "static"`.

use dem_cell::Assembly;
use loading::StageError;
use loading::programme::StateRecord;
use plasticity::flow::Compliance;
use rayon::prelude::*;
use run_folder::{RunDir, read_json, write_json};
use serde::{Deserialize, Serialize};
use statics::ElasticTensor;

/// One state's entry of `RUN/elastic.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateElastic {
    /// The state.
    pub state: String,
    /// Its stress ratio.
    pub eta: f64,
    /// Its elastic tensor, or `None` where the network has none.
    pub tensor: Option<ElasticTensor>,
    /// Why it has none (a mechanism, an unstable or empty network).
    pub error: Option<String>,
    /// Steps a shear wave takes to cross the cell (see
    /// [`wave_crossing_steps`]), where the state has a tensor.
    #[serde(default)]
    pub wave_crossing_steps: Option<f64>,
}

/// The steps a shear wave takes to cross the cell of `a`: the cell's width
/// `√A` over the shear-wave speed `√(G/ρ)`, with `G` the smaller of the
/// tensor's two shear moduli (the slower wave, the one equilibrium waits
/// for) and `ρ` the discs' mass per unit area of the cell. A quasi-static
/// ramp of the stress lasts several of these. `None` where the tensor has
/// no positive shear modulus.
pub fn wave_crossing_steps(a: &Assembly, t: &ElasticTensor) -> Option<f64> {
    let g = t.moduli.shear_dev.min(t.moduli.shear_xy);
    if g.is_nan() || g <= 0.0 {
        return None;
    }
    let area = a.cell.area();
    let rho = a.state.discs.mass.iter().sum::<f64>() / area;
    let crossing_time = area.sqrt() / (g / rho).sqrt();
    Some(crossing_time / a.state.params.dt)
}

/// The elastic tensor of one stored state, from its checkpoint.
pub fn state_tensor(
    run: &RunDir,
    name: &str,
) -> Result<Result<ElasticTensor, statics::StaticError>, StageError> {
    Ok(state_elastic(run, name)?.map(|(t, _)| t))
}

/// The elastic tensor of one stored state and its wave-crossing steps.
fn state_elastic(
    run: &RunDir,
    name: &str,
) -> Result<Result<(ElasticTensor, Option<f64>), statics::StaticError>, StageError> {
    let a = Assembly::load(&run.state(name))?;
    Ok(
        statics::elastic_tensor(&a.state, &a.cell.h, a.kbar()).map(|t| {
            let crossing = wave_crossing_steps(&a, &t);
            (t, crossing)
        }),
    )
}

/// The elastic tensors of `records`, read from `RUN/elastic.json` when it
/// holds these states, else computed (in parallel over states) and written.
pub fn elastic_tensors(
    run: &RunDir,
    records: &[StateRecord],
) -> Result<Vec<StateElastic>, StageError> {
    let path = run.elastic_json();
    if path.exists() {
        let old: Vec<StateElastic> = read_json(&path)?;
        // A state without a tensor is tried again: the solve is cheap next
        // to a probe stage.
        if old.len() == records.len()
            && old.iter().zip(records).all(|(o, r)| {
                o.state == r.name && o.tensor.is_some() && o.wave_crossing_steps.is_some()
            })
        {
            return Ok(old);
        }
    }
    let all = records
        .par_iter()
        .map(|r| {
            let t = state_elastic(run, &r.name)?;
            Ok(StateElastic {
                state: r.name.clone(),
                eta: r.eta,
                error: t.as_ref().err().map(|e| format!("state {}: {e}", r.name)),
                wave_crossing_steps: t.as_ref().ok().and_then(|(_, c)| *c),
                tensor: t.ok().map(|(t, _)| t),
            })
        })
        .collect::<Result<Vec<_>, StageError>>()?;
    write_json(&path, &all)?;
    Ok(all)
}

/// The static compliance of `state` among `tensors`; an error naming the
/// state where its network has none.
pub fn compliance_of<'a>(
    tensors: &'a [StateElastic],
    state: &str,
) -> Result<&'a Compliance, StageError> {
    let e = tensors
        .iter()
        .find(|t| t.state == state)
        .ok_or_else(|| StageError::Scene(format!("no static elastic tensor of state {state}")))?;
    e.tensor.as_ref().map(|t| &t.compliance).ok_or_else(|| {
        StageError::Scene(format!(
            "probes.elastic = \"static\" needs the elastic tensor of state {state}, which has none: {}",
            e.error.as_deref().unwrap_or("unknown")
        ))
    })
}

/// The static elastic solve of the benchmark packing of `n` discs, timed
/// (`noncoax bench --elastic`): the network's size, the wall times of
/// building its tangent and of the factorizations and condensation, and the
/// solve's quality.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticTiming {
    /// Discs.
    pub n: usize,
    /// Unknowns of the network.
    pub unknowns: usize,
    /// Contacts.
    pub contacts: usize,
    /// Rattlers (discs left out).
    pub rattlers: usize,
    /// Wall time of the tangent (s).
    pub build_s: f64,
    /// Wall time of the factorizations and condensation (s).
    pub solve_s: f64,
    /// Wall time of the whole solve (s).
    pub total_s: f64,
    /// Condition number of the condensed stiffness.
    pub condition: f64,
    /// Relative residual.
    pub residual: f64,
    /// Relative asymmetry of the tensor.
    pub symmetry_defect: f64,
}

/// Time the static elastic solve of the benchmark packing of `n` discs
/// ([`loading::bench::packing`]), on the calling thread.
pub fn time_static(n: usize) -> Result<StaticTiming, StageError> {
    let a = loading::bench::packing(n, &loading::bench::cache_dir())?;
    let t0 = std::time::Instant::now();
    let net = statics::Network::build(&a.state, &a.cell.h, statics::NetworkOptions::default())
        .map_err(|e| StageError::Scene(format!("static network: {e}")))?;
    let build_s = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let e = statics::elastic_tensor(&a.state, &a.cell.h, a.kbar())
        .map_err(|e| StageError::Scene(format!("static solve: {e}")))?;
    let total_s = t1.elapsed().as_secs_f64();
    Ok(StaticTiming {
        n,
        unknowns: net.n_dof,
        contacts: net.contacts,
        rattlers: net.rattlers,
        build_s,
        solve_s: (total_s - build_s).max(0.0),
        total_s,
        condition: e.condition,
        residual: e.residual,
        symmetry_defect: e.symmetry_defect,
    })
}
