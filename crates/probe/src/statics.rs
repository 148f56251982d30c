//! The static elastic tensor of every state of a run, `RUN/elastic.json`:
//! one sparse solve of each state's contact network with sliding
//! suppressed (crate `elastic`). It characterises every state, the
//! isotropic one included, and gives the elastic strain of the probes when
//! the scene asks for `probes.elastic = "static"`.

use crate::ProbeError;
use crate::programme::StateRecord;
use crate::run::{RunDir, read_json, write_json};
use dem_cell::Assembly;
use elastic::ElasticTensor;
use plasticity::flow::Compliance;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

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
}

/// The elastic tensor of one stored state, from its checkpoint.
pub fn state_tensor(
    run: &RunDir,
    name: &str,
) -> Result<Result<ElasticTensor, elastic::StaticError>, ProbeError> {
    let a = Assembly::load(&run.state(name))?;
    Ok(elastic::elastic_tensor(&a.state, &a.cell.h, a.kbar()))
}

/// The elastic tensors of `records`, read from `RUN/elastic.json` when it
/// holds these states, else computed (in parallel over states) and written.
pub fn elastic_tensors(
    run: &RunDir,
    records: &[StateRecord],
) -> Result<Vec<StateElastic>, ProbeError> {
    let path = run.elastic_json();
    if path.exists() {
        let old: Vec<StateElastic> = read_json(&path)?;
        // A state without a tensor is tried again: the solve is cheap next
        // to a probe stage.
        if old.len() == records.len()
            && old
                .iter()
                .zip(records)
                .all(|(o, r)| o.state == r.name && o.tensor.is_some())
        {
            return Ok(old);
        }
    }
    let all = records
        .par_iter()
        .map(|r| {
            let t = state_tensor(run, &r.name)?;
            Ok(StateElastic {
                state: r.name.clone(),
                eta: r.eta,
                error: t.as_ref().err().map(|e| format!("state {}: {e}", r.name)),
                tensor: t.ok(),
            })
        })
        .collect::<Result<Vec<_>, ProbeError>>()?;
    write_json(&path, &all)?;
    Ok(all)
}

/// The static compliance of `state` among `tensors`; an error naming the
/// state where its network has none.
pub fn compliance_of<'a>(
    tensors: &'a [StateElastic],
    state: &str,
) -> Result<&'a Compliance, ProbeError> {
    let e = tensors
        .iter()
        .find(|t| t.state == state)
        .ok_or_else(|| ProbeError::Scene(format!("no static elastic tensor of state {state}")))?;
    e.tensor.as_ref().map(|t| &t.compliance).ok_or_else(|| {
        ProbeError::Scene(format!(
            "probes.elastic = \"static\" needs the elastic tensor of state {state}, which has none: {}",
            e.error.as_deref().unwrap_or("unknown")
        ))
    })
}
