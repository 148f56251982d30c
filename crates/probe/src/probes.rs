//! Stress probes (`docs/physics.md`): from a stored state, move the stress target
//! linearly from `σ` to `σ + dσ`, hold it until equilibrium, and record the
//! achieved stress increment and the strain increment; the same with sliding
//! suppressed gives the elastic twin.
//!
//! Every probe run is an independent [`Task`] that reads the state's
//! checkpoint and writes one result file atomically; a task whose result
//! exists is not run again, so an interrupted set resumes where it stopped,
//! and the results are the same whatever the number of threads or machines.

use dem_cell::{Assembly, Control, Stage, Target, Tensor};
use dem_core::{Stepper, Three, Two};
use loading::programme::{StateRecord, execution_for, servo_config};
use loading::recipe::Recipe;
use loading::{StageError, progress};
use plasticity::flow::Compliance;
use plasticity::{ProbeDirection, StressBasis, StressBasis3, Sym2, Sym3};
use rayon::prelude::*;
use run_folder::{RunDir, read_json, write_csv, write_json};
use scene::directions;
use scene::{ProbeMethod, RampShape, Scene, StaticFallback};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Which friction a probe run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Twin {
    /// The real friction: total strain.
    Total,
    /// Sliding suppressed: elastic strain.
    Elastic,
}

/// What a probe run is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A direction of the set, at the probe size.
    Direction,
    /// A direction of the set at twice the probe size (homogeneity check).
    Double,
    /// `dσ = 0` for a fixed duration (drift).
    Null,
}

/// One probe run to do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Task {
    /// Stored state it starts from.
    pub state: String,
    /// What it is for.
    pub kind: Kind,
    /// Index of the direction in the scene's whole set (0 for a null probe).
    pub direction: usize,
    /// Friction.
    pub twin: Twin,
}

impl Task {
    /// File name of its result, unique within the state.
    pub fn file_name(&self) -> String {
        let twin = match self.twin {
            Twin::Total => "total",
            Twin::Elastic => "elastic",
        };
        match self.kind {
            Kind::Direction => format!("d{:04}-{twin}.json", self.direction),
            Kind::Double => format!("h{:04}-{twin}.json", self.direction),
            Kind::Null => format!("null-{twin}.json"),
        }
    }

    /// Path of its result.
    pub fn result_path(&self, run: &RunDir) -> PathBuf {
        run.probe_result(&self.state, &self.file_name())
    }
}

/// The outcome of one probe run. Stresses and strains as tensor components
/// `C`: `[xx, yy, xy]` in the plane, `[xx, yy, zz, yz, xz, xy]` in space;
/// strain from the cell at the start of the probe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeResult<C = [f64; 3]> {
    /// The task.
    pub task: Task,
    /// Stress at the start (measured).
    pub sigma0: C,
    /// Target stress increment.
    pub target: C,
    /// Achieved stress increment (measured).
    pub dsigma: C,
    /// Strain increment.
    pub deps: C,
    /// Steps taken.
    pub steps: u64,
    /// Whether equilibrium was reached within the step cap.
    pub converged: bool,
    /// Unbalanced-force ratio at the end.
    pub unbalanced: Option<f64>,
    /// Largest stress error at the end, relative to the pressure.
    pub stress_error: f64,
    /// How the static solve went, for a probe of `probes.method =
    /// "static"` (absent for a dynamic one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub statics: Option<StaticProbe>,
}

/// The record of a static probe's incremental solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticProbe {
    /// How it ended.
    pub outcome: statics::Outcome,
    /// The sub-increment of its first failure.
    pub failed_substep: Option<usize>,
    /// Solves of the active set.
    pub passes: usize,
    /// Sparse factorisations of the network among them (the others are
    /// low-rank updates of one).
    #[serde(default)]
    pub factorisations: usize,
    /// Contacts at the Coulomb limit in the state.
    pub at_limit: usize,
    /// Contacts sliding over the last sub-increment.
    pub sliding: usize,
    /// Contacts opening over the last sub-increment.
    pub opening: usize,
    /// Smallest normalised second-order work `dσ:dε/(|dσ||dε|)` of the
    /// sub-increments (none for a null probe).
    pub second_order_work: Option<f64>,
    /// The probe was then run dynamically (`probes.static_unstable =
    /// "dynamic"`): the strain of the result is the dynamic one.
    pub fell_back: bool,
}

/// The states a scene probes: those of `records` named by `probes.states`
/// (which may include the compacted state `iso`), or all stored ones.
pub fn probed_states<'a, C>(
    scene: &Scene,
    records: &'a [StateRecord<C>],
) -> Vec<&'a StateRecord<C>> {
    let names = scene.named_or_all(&scene.probes.states);
    records.iter().filter(|r| names.contains(&r.name)).collect()
}

/// The names of the states of `run` that its scene probes, from
/// `RUN/states.json` in the scene's dimension.
pub fn probed_names(scene: &Scene, run: &RunDir) -> Result<Vec<String>, StageError> {
    fn names<C>(scene: &Scene, records: &[StateRecord<C>]) -> Vec<String> {
        probed_states(scene, records)
            .iter()
            .map(|r| r.name.clone())
            .collect()
    }
    Ok(if scene.is_3d() {
        names(scene, &loading::stored_states_of::<[f64; 6]>(run)?)
    } else {
        names(scene, &loading::stored_states(run)?)
    })
}

/// Every probe run of the scene for the given states, in a fixed order.
pub fn tasks<C>(scene: &Scene, states: &[&StateRecord<C>]) -> Vec<Task> {
    let p = &scene.probes;
    let twins: &[Twin] = if scene.runs_twins() {
        &[Twin::Total, Twin::Elastic]
    } else {
        &[Twin::Total]
    };
    let mut out = Vec::new();
    for s in states {
        for direction in directions::selected_indices(scene) {
            for &twin in twins {
                out.push(Task {
                    state: s.name.clone(),
                    kind: Kind::Direction,
                    direction,
                    twin,
                });
            }
        }
        for direction in directions::homogeneity_indices(scene) {
            out.push(Task {
                state: s.name.clone(),
                kind: Kind::Double,
                direction,
                twin: Twin::Total,
            });
        }
        if p.null_probe {
            out.push(Task {
                state: s.name.clone(),
                kind: Kind::Null,
                direction: 0,
                twin: Twin::Total,
            });
        }
    }
    out
}

/// Steps of a null probe: the ramp and three times as long again, the span
/// of a typical probe.
pub fn null_steps(scene: &Scene) -> u64 {
    4 * scene.probes.ramp_steps
}

/// Everything one probe run does to a state, fixed before its first step:
/// the stress increment it aims at, the stage it runs (friction, ramped
/// stress controls, step cap, equilibrium test) and the servo's gains. The
/// probe of [`run_task`] and the export of a probe plan to another DEM code
/// both take it from here.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeSetup<S = Sym2, const K: usize = 3> {
    /// Stress at the start (the servo's last measurement).
    pub sigma0: S,
    /// Target stress increment.
    pub target: S,
    /// The stage: friction, controls, step cap, equilibrium test.
    pub stage: Stage<K>,
    /// The servo's gains, caps and tolerances during the probe.
    pub servo: dem_cell::ServoConfig,
    /// Time step of the probe (`probes.dt_safety`; the state's own where it
    /// follows `[integration]`).
    pub dt: f64,
    /// Cundall damping of the probe (`probes.damping`, or the state's own).
    pub damping: f64,
}

/// A dimension's part of a probe: the direction set of its states and the
/// stress increment of a direction.
pub trait Probed<const K: usize>: Recipe<K> {
    /// The tensor of a result's components.
    fn tensor(c: &Self::Components) -> Self::Sym;
    /// The increment of size `size` (a stress, `|dσ|`) along direction
    /// `index` of the scene's set, on a state of stress `sigma0`; an error
    /// in words where the state has no probe frame or the set no such
    /// direction.
    fn increment(
        scene: &Scene,
        sigma0: &Self::Sym,
        index: usize,
        size: f64,
    ) -> Result<Self::Sym, String>;
}

impl Probed<3> for Two {
    fn tensor(c: &[f64; 3]) -> Sym2 {
        Sym2::from_array(*c)
    }
    fn increment(scene: &Scene, sigma0: &Sym2, index: usize, size: f64) -> Result<Sym2, String> {
        let basis = probe_basis(sigma0, scene).map_err(|e| e.to_string())?;
        let all = directions::all(&scene.probes);
        let dir: &ProbeDirection = all
            .get(index)
            .ok_or_else(|| format!("direction {index} not in the set of {}", all.len()))?;
        Ok(dir.increment(&basis, size))
    }
}

impl Probed<6> for Three {
    fn tensor(c: &[f64; 6]) -> Sym3 {
        Sym3::from_components(*c)
    }
    fn increment(scene: &Scene, sigma0: &Sym3, index: usize, size: f64) -> Result<Sym3, String> {
        let basis = probe_basis3(sigma0, scene).map_err(|e| e.to_string())?;
        let all = directions::space(scene);
        let dir = all
            .get(index)
            .ok_or_else(|| format!("direction {index} not in the set of {}", all.len()))?;
        Ok(dir.increment(&basis, size))
    }
}

/// The principal frame in which a 3D state is probed: that of its stress,
/// or at an isotropic state (`η` within the compaction's stress tolerance)
/// that of the loading to come (`zz` the major principal stress, `xx` the
/// intermediate one at the scene's Lode parameter).
pub fn probe_basis3(sigma: &Sym3, scene: &Scene) -> Result<StressBasis3, plasticity::BasisError> {
    if sigma
        .eta()
        .is_none_or(|eta| eta <= scene.compaction.stress_tol)
    {
        StressBasis3::of(&Three::target_stress(1.0, 0.5, scene.lode()))
    } else {
        StressBasis3::of(sigma)
    }
}

/// The setup of `task` on the stored state `a` (loaded, not yet stepped).
pub fn setup(scene: &Scene, task: &Task, a: &Assembly) -> Result<ProbeSetup, StageError> {
    setup_in(scene, task, a)
}

/// [`setup`] in either dimension.
pub fn setup_in<D: Probed<K>, const K: usize>(
    scene: &Scene,
    task: &Task,
    a: &Assembly<D, K>,
) -> Result<ProbeSetup<D::Sym, K>, StageError> {
    let p = &scene.probes;
    let sigma0 = a
        .servo
        .measured_stress::<D::Sym>()
        .unwrap_or_else(|| a.stress().0);
    let pressure = sigma0.pressure();
    let size = match task.kind {
        Kind::Direction => p.size * pressure,
        Kind::Double => 2.0 * p.size * pressure,
        Kind::Null => 0.0,
    };
    let target = D::increment(scene, &sigma0, task.direction, size)
        .map_err(|e| StageError::Scene(format!("state {} cannot be probed: {e}", task.state)))?;
    let friction = match task.twin {
        Twin::Total => scene.friction.shearing,
        Twin::Elastic => scene.friction.elastic,
    }
    .friction()
    .expect("scene validated");
    let start = a.state.step;
    let ramp = |c: f64, d: f64| {
        let (from, to, steps) = (c, c + d, p.ramp_steps);
        Control::Stress(match p.ramp_shape {
            RampShape::Linear => Target::Ramp {
                from,
                to,
                start,
                steps,
            },
            RampShape::Cosine => Target::CosineRamp {
                from,
                to,
                start,
                steps,
            },
        })
    };
    let (from, by) = (sigma0.components(), target.components());
    let controls = std::array::from_fn(|i| ramp(from[i], by[i]));
    let (max_steps, min_steps, tol) = match task.kind {
        Kind::Null => (null_steps(scene), null_steps(scene), 0.0),
        _ => (p.max_steps, p.ramp_steps + p.hold_steps, p.unbalanced_tol),
    };
    let params = &a.state.params;
    let dt = p
        .dt_safety
        .own()
        .map_or(params.dt, |safety| safety * a.state.critical_time_step());
    Ok(ProbeSetup {
        dt,
        damping: p.damping.or(params.damping),
        sigma0,
        target,
        stage: Stage {
            friction,
            controls,
            max_steps,
            check_interval: p.check_interval,
            unbalanced_tol: tol,
            min_steps,
        },
        servo: servo_config(scene, scene.servo.max_inertial, p.stress_tol),
    })
}

/// Run one probe from the state checkpoint in `run` and return its result
/// (not written): dynamically, or by the static incremental solve where the
/// scene asks for it.
pub fn run_task(scene: &Scene, run: &RunDir, task: &Task) -> Result<ProbeResult, StageError> {
    if scene.probes.method == ProbeMethod::Static && task.twin == Twin::Total {
        let r = run_static(scene, run, task)?;
        let unstable = r.statics.as_ref().is_some_and(|s| !s.outcome.converged());
        if unstable && scene.probes.static_unstable == StaticFallback::Dynamic {
            let mut d = run_dynamic(scene, run, task)?;
            d.statics = r.statics.map(|s| StaticProbe {
                fell_back: true,
                ..s
            });
            return Ok(d);
        }
        return Ok(r);
    }
    run_dynamic(scene, run, task)
}

/// A probe by the static incremental solve of the state's network
/// (`statics::stress_increment`), every stress component controlled as in
/// the dynamic probe. A null probe is zero by construction.
fn run_static(scene: &Scene, run: &RunDir, task: &Task) -> Result<ProbeResult, StageError> {
    let path = run.require(run_folder::File::StateCheckpoint, &[&task.state])?;
    let a = Assembly::load(&path)?;
    let ProbeSetup { sigma0, target, .. } = setup(scene, task, &a)?;
    let mu = scene
        .friction
        .shearing
        .friction()
        .expect("scene validated")
        .mu();
    let opts = statics::IncrementOptions {
        mu,
        substeps: scene.probes.static_substeps,
        ..Default::default()
    };
    let r = statics::stress_increment(&a.state, &a.cell.h, target.to_array(), &opts)
        .map_err(|e| StageError::Scene(format!("state {} has no static probe: {e}", task.state)))?;
    let dsigma = Sym2::from_array(r.dsigma);
    let pressure = sigma0.pressure().abs();
    let miss = dsigma - target;
    let stress_error = [miss.xx, miss.yy, miss.xy]
        .iter()
        .map(|v| v.abs())
        .fold(0.0, f64::max)
        / pressure;
    Ok(ProbeResult {
        task: task.clone(),
        sigma0: sigma0.to_array(),
        target: target.to_array(),
        dsigma: r.dsigma,
        deps: r.deps,
        steps: 0,
        converged: r.outcome.converged(),
        unbalanced: None,
        stress_error,
        statics: Some(StaticProbe {
            outcome: r.outcome,
            failed_substep: r.failed_substep,
            passes: r.passes,
            factorisations: r.factorisations,
            at_limit: r.at_limit,
            sliding: r.branches.slide,
            opening: r.branches.open,
            second_order_work: r.second_order_work,
            fell_back: false,
        }),
    })
}

/// A probe by a dynamic run of the packing.
fn run_dynamic(scene: &Scene, run: &RunDir, task: &Task) -> Result<ProbeResult, StageError> {
    run_dynamic_in::<Two, 3>(scene, run, task)
}

/// A probe by a dynamic run of the packing, in either dimension (in space
/// every probe is dynamic).
pub fn run_dynamic_in<D: Probed<K>, const K: usize>(
    scene: &Scene,
    run: &RunDir,
    task: &Task,
) -> Result<ProbeResult<D::Components>, StageError> {
    let path = run.require(run_folder::File::StateCheckpoint, &[&task.state])?;
    let mut a = Assembly::<D, K>::open(&path)?;
    let ProbeSetup {
        sigma0,
        target,
        stage,
        servo,
        dt,
        damping,
    } = setup_in(scene, task, &a)?;
    a.servo.config = servo;
    a.state.params.dt = dt;
    a.state.params.damping = damping;
    a.reset_reference();
    let mut stepper = Stepper::new(execution_for(scene.packing.n));
    let out = a.run_stage(&mut stepper, &stage, |_, _| true)?;
    let sigma1: D::Sym = a
        .servo
        .measured_stress()
        .expect("probes are stress controlled");
    let (s1, s0) = (sigma1.components(), sigma0.components());
    let dsigma = D::Sym::from_components(std::array::from_fn(|i| s1[i] - s0[i]));
    Ok(ProbeResult {
        task: task.clone(),
        sigma0: D::stress_components(&sigma0),
        target: D::stress_components(&target),
        dsigma: D::stress_components(&dsigma),
        deps: D::stress_components(&a.strain()),
        steps: out.steps,
        // A null probe runs for its fixed duration by design.
        converged: out.converged || task.kind == Kind::Null,
        unbalanced: out.unbalanced,
        stress_error: out.stress_error,
        statics: None,
    })
}

/// The deviatoric direction that stands in for `ŝ` at an isotropic state:
/// that of the isobaric loading to come (x extended, y compressed),
/// `ŝ = [1, −1, 0]/√2`.
pub const ISOTROPIC_REFERENCE: Sym2 = Sym2::new(1.0, -1.0, 0.0);

/// True when `sigma` is isotropic to within the servo's tolerance `tol`
/// (`η ≤ tol`): its deviator is control noise and defines no direction.
pub fn is_isotropic(sigma: &Sym2, tol: f64) -> bool {
    sigma.eta().is_none_or(|eta| eta <= tol)
}

/// The frame `(d̂, ŝ, q̂)` in which a state is probed: that of its stress, or
/// at an isotropic state (see [`is_isotropic`], with the compaction's stress
/// tolerance) the one with [`ISOTROPIC_REFERENCE`].
pub fn probe_basis(sigma: &Sym2, scene: &Scene) -> Result<StressBasis, plasticity::BasisError> {
    if is_isotropic(sigma, scene.compaction.stress_tol) {
        StressBasis::with_reference(&ISOTROPIC_REFERENCE)
    } else {
        StressBasis::of(sigma)
    }
}

/// One probe run to make: the scene and run folder it belongs to, and the
/// task. The probes of any set of runs (one run, or every member of an
/// ensemble) are a list of jobs for [`run_jobs`].
#[derive(Debug, Clone, Copy)]
pub struct Job<'a> {
    /// The scene of the run the task belongs to.
    pub scene: &'a Scene,
    /// That run's folder.
    pub run: &'a RunDir,
    /// The probe run.
    pub task: &'a Task,
}

impl Job<'_> {
    /// The job's result file.
    pub fn result_path(&self) -> std::path::PathBuf {
        self.task.result_path(self.run)
    }
}

/// Run the given jobs not yet done, all on the current rayon pool at once
/// (so the pool stays busy to the last probe), each result written as soon
/// as it is known; the memory of the runs in flight is checked first
/// against `scene` (the jobs' scenes differ at most in their seed).
/// Returns how many ran.
pub fn run_jobs(scene: &Scene, jobs: &[Job<'_>]) -> Result<usize, StageError> {
    let todo: Vec<&Job<'_>> = jobs.iter().filter(|j| !j.result_path().exists()).collect();
    if todo.is_empty() {
        return Ok(0);
    }
    let in_flight = rayon::current_num_threads().min(todo.len());
    scene::memory::check(scene, in_flight, "to probe", scene::memory::total())?;
    let bar = progress::probe_bar("probes", jobs.len() as u64);
    bar.set_position((jobs.len() - todo.len()) as u64);
    todo.par_iter()
        .map(|j| {
            if j.scene.is_3d() {
                let r = run_dynamic_in::<Three, 6>(j.scene, j.run, j.task)?;
                write_json(&j.result_path(), &r)?;
            } else {
                write_json(&j.result_path(), &run_task(j.scene, j.run, j.task)?)?;
            }
            bar.inc(1);
            Ok(())
        })
        .collect::<Result<Vec<()>, StageError>>()?;
    bar.finish_and_clear();
    Ok(todo.len())
}

/// Read the result of a task.
pub fn read_result(run: &RunDir, task: &Task) -> Result<ProbeResult, StageError> {
    read_result_of(run, task)
}

/// Read the result of a task, with stress components `C` (`[f64; 6]` in
/// space).
pub fn read_result_of<C: serde::de::DeserializeOwned>(
    run: &RunDir,
    task: &Task,
) -> Result<ProbeResult<C>, StageError> {
    Ok(read_json(&task.result_path(run))?)
}

/// One row of `RUN/probes/<state>.csv`: a direction with its total and
/// elastic runs. Stress and strain as tensor components (xy unscaled), in
/// the units of the scene; `dsig` is the achieved increment of the total run.
/// The last columns repeat the achieved `dσ`, the total `dε` and the
/// plastic `dε_p` as components on the frame `(d̂, ŝ, q̂)` of the state's
/// stress in `states.json` (`A_d = A:d̂`, …, with Mandel vectors), the
/// frame of the fits and the figures; they are absent from tables written before they were added.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeRow {
    /// Direction index in the scene's set.
    pub index: usize,
    /// Ring number.
    pub ring: usize,
    /// Elevation `φ` (degrees).
    pub elevation_deg: f64,
    /// Azimuth `θ` (degrees).
    pub azimuth_deg: f64,
    /// Target `dσ_xx`.
    pub target_dsig_xx: f64,
    /// Target `dσ_yy`.
    pub target_dsig_yy: f64,
    /// Target `dσ_xy`.
    pub target_dsig_xy: f64,
    /// Achieved `dσ_xx`.
    pub dsig_xx: f64,
    /// Achieved `dσ_yy`.
    pub dsig_yy: f64,
    /// Achieved `dσ_xy`.
    pub dsig_xy: f64,
    /// Total strain `dε_xx`.
    pub deps_xx: f64,
    /// Total strain `dε_yy`.
    pub deps_yy: f64,
    /// Total strain `dε_xy`.
    pub deps_xy: f64,
    /// Elastic strain `dε^e_xx`: of the elastic twin, or the static
    /// compliance applied to the achieved `dσ` (empty without either).
    pub deps_e_xx: Option<f64>,
    /// Elastic strain `dε^e_yy`.
    pub deps_e_yy: Option<f64>,
    /// Elastic strain `dε^e_xy`.
    pub deps_e_xy: Option<f64>,
    /// Plastic strain `dε^p_xx = dε_xx − dε^e_xx` (empty without twins).
    pub deps_p_xx: Option<f64>,
    /// Plastic strain `dε^p_yy`.
    pub deps_p_yy: Option<f64>,
    /// Plastic strain `dε^p_xy`.
    pub deps_p_xy: Option<f64>,
    /// Achieved `dσ` of the elastic twin, xx (empty without twins).
    pub dsig_e_xx: Option<f64>,
    /// Achieved `dσ` of the elastic twin, yy.
    pub dsig_e_yy: Option<f64>,
    /// Achieved `dσ` of the elastic twin, xy.
    pub dsig_e_xy: Option<f64>,
    /// Steps of the total run.
    pub steps: u64,
    /// Steps of the elastic run (empty without twins).
    pub steps_elastic: Option<u64>,
    /// The total run reached equilibrium.
    pub converged: bool,
    /// The elastic run reached equilibrium (empty without twins).
    pub converged_elastic: Option<bool>,
    /// Achieved `dσ:d̂` (volumetric part).
    #[serde(default)]
    pub dsig_d: Option<f64>,
    /// Achieved `dσ:ŝ` (coaxial deviatoric part).
    #[serde(default)]
    pub dsig_s: Option<f64>,
    /// Achieved `dσ:q̂` (out-of-plane part: rotation of the principal axes).
    #[serde(default)]
    pub dsig_q: Option<f64>,
    /// Total strain `dε:d̂`.
    #[serde(default)]
    pub deps_d: Option<f64>,
    /// Total strain `dε:ŝ`.
    #[serde(default)]
    pub deps_s: Option<f64>,
    /// Total strain `dε:q̂`.
    #[serde(default)]
    pub deps_q: Option<f64>,
    /// Plastic strain `dε_p:d̂` (empty without twins).
    #[serde(default)]
    pub deps_p_d: Option<f64>,
    /// Plastic strain `dε_p:ŝ`.
    #[serde(default)]
    pub deps_p_s: Option<f64>,
    /// Plastic strain `dε_p:q̂`.
    #[serde(default)]
    pub deps_p_q: Option<f64>,
}

/// What a row of the probe table is made of; [`ProbeRow::new`] derives the
/// plastic strain and the frame columns from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowParts {
    /// Direction index.
    pub index: usize,
    /// Ring number.
    pub ring: usize,
    /// Elevation `φ` (degrees).
    pub elevation_deg: f64,
    /// Azimuth `θ` (degrees).
    pub azimuth_deg: f64,
    /// Target `dσ`, `[xx, yy, xy]`.
    pub target: [f64; 3],
    /// Achieved `dσ` of the total run.
    pub dsigma: [f64; 3],
    /// Total strain `dε`.
    pub deps: [f64; 3],
    /// Elastic strain `dε_e`, where known.
    pub deps_e: Option<[f64; 3]>,
    /// The elastic twin's achieved `dσ`, steps and convergence, where run.
    pub twin: Option<([f64; 3], u64, bool)>,
    /// Steps of the total run.
    pub steps: u64,
    /// The total run reached equilibrium.
    pub converged: bool,
}

impl ProbeRow {
    /// The row of `parts`: the plastic strain `dε − dε_e` where the elastic
    /// strain is known, and the achieved `dσ`, `dε` and `dε_p` on the frame
    /// `basis` of the state's stress.
    pub fn new(parts: RowParts, basis: &StressBasis) -> ProbeRow {
        let RowParts {
            target,
            dsigma,
            deps,
            deps_e,
            twin,
            ..
        } = parts;
        let frame = |a: &[f64; 3]| basis.components(&Sym2::from_array(*a));
        let de_p = deps_e.map(|de| [0, 1, 2].map(|k| deps[k] - de[k]));
        let ds_e = twin.map(|t| t.0);
        let ds_f = frame(&dsigma);
        let de_f = frame(&deps);
        let dp_f = de_p.map(|p| frame(&p));
        ProbeRow {
            index: parts.index,
            ring: parts.ring,
            elevation_deg: parts.elevation_deg,
            azimuth_deg: parts.azimuth_deg,
            target_dsig_xx: target[0],
            target_dsig_yy: target[1],
            target_dsig_xy: target[2],
            dsig_xx: dsigma[0],
            dsig_yy: dsigma[1],
            dsig_xy: dsigma[2],
            deps_xx: deps[0],
            deps_yy: deps[1],
            deps_xy: deps[2],
            deps_e_xx: deps_e.map(|v| v[0]),
            deps_e_yy: deps_e.map(|v| v[1]),
            deps_e_xy: deps_e.map(|v| v[2]),
            deps_p_xx: de_p.map(|v| v[0]),
            deps_p_yy: de_p.map(|v| v[1]),
            deps_p_xy: de_p.map(|v| v[2]),
            dsig_e_xx: ds_e.map(|v| v[0]),
            dsig_e_yy: ds_e.map(|v| v[1]),
            dsig_e_xy: ds_e.map(|v| v[2]),
            steps: parts.steps,
            steps_elastic: twin.map(|t| t.1),
            converged: parts.converged,
            converged_elastic: twin.map(|t| t.2),
            dsig_d: Some(ds_f.d),
            dsig_s: Some(ds_f.s),
            dsig_q: Some(ds_f.q),
            deps_d: Some(de_f.d),
            deps_s: Some(de_f.s),
            deps_q: Some(de_f.q),
            deps_p_d: dp_f.map(|c| c.d),
            deps_p_s: dp_f.map(|c| c.s),
            deps_p_q: dp_f.map(|c| c.q),
        }
    }

    /// The elastic strain `[xx, yy, xy]`, if the probe has an elastic twin.
    pub fn elastic_strain(&self) -> Option<[f64; 3]> {
        Some([self.deps_e_xx?, self.deps_e_yy?, self.deps_e_xy?])
    }

    /// The plastic strain `[xx, yy, xy]`, if the probe has an elastic twin.
    pub fn plastic_strain(&self) -> Option<[f64; 3]> {
        Some([self.deps_p_xx?, self.deps_p_yy?, self.deps_p_xy?])
    }

    /// The total run, and the elastic twin where there is one, reached
    /// equilibrium.
    pub fn converged_all(&self) -> bool {
        self.converged && self.converged_elastic.unwrap_or(true)
    }
}

/// Gather the results of a state into its table (one row per direction) and
/// write `RUN/probes/<state>.csv`. Every result must exist. With a static
/// compliance `elastic`, the elastic strain of a probe is `C·dσ` of its
/// achieved increment; without, it is that of its elastic twin, if any.
pub fn gather_state(
    scene: &Scene,
    run: &RunDir,
    state: &str,
    elastic: Option<&Compliance>,
) -> Result<Vec<ProbeRow>, StageError> {
    // The frame of the state's stress as `states.json` records it: the one
    // the fits and the report use.
    let records = loading::stored_states(run)?;
    let record = records
        .iter()
        .find(|r| r.name == state)
        .ok_or_else(|| StageError::MissingState(format!("no state {state} in states.json")))?;
    let basis = probe_basis(&Sym2::from_array(record.sigma), scene)
        .map_err(|e| StageError::Scene(format!("state {state} has no probe frame: {e}")))?;
    let mut rows = Vec::new();
    for d in directions::selected(&scene.probes) {
        let task = |twin| Task {
            state: state.to_owned(),
            kind: Kind::Direction,
            direction: d.index,
            twin,
        };
        let t = read_result(run, &task(Twin::Total))?;
        let e = if scene.runs_twins() {
            Some(read_result(run, &task(Twin::Elastic))?)
        } else {
            None
        };
        let de_e = match elastic {
            Some(c) => Some(c.apply(&Sym2::from_array(t.dsigma)).to_array()),
            None => e.as_ref().map(|e| e.deps),
        };
        rows.push(ProbeRow::new(
            RowParts {
                index: d.index,
                ring: d.ring,
                elevation_deg: d.elevation_deg,
                azimuth_deg: d.azimuth_deg,
                target: t.target,
                dsigma: t.dsigma,
                deps: t.deps,
                deps_e: de_e,
                twin: e.as_ref().map(|e| (e.dsigma, e.steps, e.converged)),
                steps: t.steps,
                converged: t.converged,
            },
            &basis,
        ));
    }
    write_csv(&run.probe_csv(state), &rows)?;
    Ok(rows)
}

/// The engine self-checks of a state that need no fitting: first-order
/// homogeneity and drift. (Elastic linearity needs a least-squares fit and
/// is added by the caller.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasicChecks {
    /// Mean over the doubled directions of `|dε(2Δσ)| / (2·|dε(Δσ)|)`
    /// (1 for a first-order homogeneous response); `None` without doubled
    /// probes.
    pub homogeneity_ratio: Option<f64>,
    /// `|dε_null| / median |dε|` over the total probes; `None` without a
    /// null probe.
    pub null_drift_ratio: Option<f64>,
    /// Steps of the null probe.
    pub null_steps: Option<u64>,
    /// Median steps of the total probes.
    pub median_steps: u64,
    /// Probes in the table.
    pub n_probes: usize,
    /// Probes whose total and elastic runs both converged.
    pub n_converged: usize,
}

/// One object of `RUN/checks.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    /// State.
    pub state: String,
    /// Its stress ratio.
    pub eta: f64,
    /// R² of a constant compliance fitted to the elastic twins.
    pub elastic_r2: Option<f64>,
    /// Asymmetry `|C − Cᵀ|/(2|C|)` of that compliance.
    pub elastic_asymmetry: Option<f64>,
    /// `‖C_static − C_twins‖/‖C_twins‖`: the static elastic compliance of
    /// the state against the constant compliance fitted to its elastic twins
    /// (only where both exist).
    #[serde(default)]
    pub static_vs_twins: Option<f64>,
    /// `|dε(2Δσ)|/(2|dε(Δσ)|)`, 1 when first-order homogeneous.
    pub homogeneity_ratio: Option<f64>,
    /// Null-probe strain over the median probe strain.
    pub null_drift_ratio: Option<f64>,
    /// Probes in the table.
    pub n_probes: usize,
    /// Probes whose runs converged.
    pub n_converged: usize,
    /// Steps of the null probe.
    pub null_steps: Option<u64>,
    /// Median steps of a probe.
    pub median_steps: u64,
    /// The probe ramp (`probes.ramp_steps`) in shear-wave crossings of the
    /// state's cell (where its static elastic tensor is known).
    #[serde(default)]
    pub ramp_crossings: Option<f64>,
}

/// Homogeneity and drift checks of a state from its results.
pub fn basic_checks(
    scene: &Scene,
    run: &RunDir,
    state: &str,
    rows: &[ProbeRow],
) -> Result<BasicChecks, StageError> {
    let norm = |a: &[f64; 3]| Sym2::from_array(*a).norm();
    let table: Vec<RowCheck> = rows
        .iter()
        .map(|r| RowCheck {
            index: r.index,
            strain: norm(&[r.deps_xx, r.deps_yy, r.deps_xy]),
            steps: r.steps,
            converged: r.converged_all(),
        })
        .collect();
    basic_checks_in::<Two, 3>(scene, run, state, &table)
}

/// What the basic checks read of a row of a probe table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowCheck {
    /// The direction index.
    pub index: usize,
    /// `|dε|` of its total run.
    pub strain: f64,
    /// Steps of its total run.
    pub steps: u64,
    /// Its total run, and its elastic twin where there is one, reached
    /// equilibrium.
    pub converged: bool,
}

/// [`basic_checks`] in either dimension, from the rows' strains.
pub fn basic_checks_in<D: Probed<K>, const K: usize>(
    scene: &Scene,
    run: &RunDir,
    state: &str,
    rows: &[RowCheck],
) -> Result<BasicChecks, StageError> {
    let norm = |a: &D::Components| D::tensor(a).norm();
    let mut ratios = Vec::new();
    for index in directions::homogeneity_indices(scene) {
        let single = rows.iter().find(|r| r.index == index);
        let double = read_result_of::<D::Components>(
            run,
            &Task {
                state: state.to_owned(),
                kind: Kind::Double,
                direction: index,
                twin: Twin::Total,
            },
        )?;
        if let Some(r) = single {
            if r.strain > 0.0 {
                ratios.push(norm(&double.deps) / (2.0 * r.strain));
            }
        }
    }
    let mut sizes: Vec<f64> = rows.iter().map(|r| r.strain).collect();
    sizes.sort_by(f64::total_cmp);
    let median = sizes.get(sizes.len() / 2).copied().unwrap_or(0.0);
    let mut steps: Vec<u64> = rows.iter().map(|r| r.steps).collect();
    steps.sort_unstable();
    let (null_drift_ratio, null_steps) = if scene.probes.null_probe {
        let null = read_result_of::<D::Components>(
            run,
            &Task {
                state: state.to_owned(),
                kind: Kind::Null,
                direction: 0,
                twin: Twin::Total,
            },
        )?;
        (
            (median > 0.0).then(|| norm(&null.deps) / median),
            Some(null.steps),
        )
    } else {
        (None, None)
    };
    Ok(BasicChecks {
        homogeneity_ratio: (!ratios.is_empty())
            .then(|| ratios.iter().sum::<f64>() / ratios.len() as f64),
        null_drift_ratio,
        null_steps,
        median_steps: steps.get(steps.len() / 2).copied().unwrap_or(0),
        n_probes: rows.len(),
        n_converged: rows.iter().filter(|r| r.converged).count(),
    })
}
