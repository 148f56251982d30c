//! The rotation of the principal stress axes at constant mean pressure and
//! deviator, from a stored state, under full stress control: the targets
//! follow `σ(θ) = −p·δ + q·(cos 2θ, −cos 2θ, sin 2θ)`
//! ([`Sym2::from_p_q_axis`]) at the state's `p` and `q`, `θ` rising from 0
//! (the stored states have y the more compressed axis, the least
//! compressive principal axis along x) to the final angle and, if the scene
//! asks, back to 0.
//!
//! The path is run as a chain of linear ramps of the three stress targets
//! (the servo's [`Target::Ramp`], as a probe moves its target), each between
//! two angles at most `rotation.step_deg` apart; a row of
//! `RUN/rotation/<state>.csv` is recorded at the end of each, and the run is
//! checkpointed every `rotation.checkpoint_rows` rows, so an interrupted
//! rotation resumes where it stopped and gives the same rows bit for bit.
//! A chord of `Δθ` between two points of the circle lies inside it by
//! `q·(1 − cos(Δθ/2))`: 1e-5·q at the default 1°.
//!
//! **Rate.** The stress moves along its circle at `|dσ/dt| = k̄·ε̇(I)`
//! (Mandel norm), `ε̇(I)` the strain rate of the inertial number
//! `rotation.inertial_number` at `p0` ([`Scene::strain_rate`]): the rate
//! at which an elastic response of stiffness `k̄` strained at `ε̇(I)` would
//! change the stress. The axes then turn at `θ̇ = k̄·ε̇(I)/(2√2·q)`, since the
//! deviator `√2·q` turns by `2θ` in Mandel space.

use crate::checkpointed::{Checkpoint, Measured};
use crate::programme::{StateRecord, execution_for, servo_config, stress_controls};
use crate::{StageError, progress};
use bincode::{Decode, Encode};
use dem_cell::{Assembly, Control, Stage, Target};
use dem_core::{Request, Stepper};
use plasticity::Sym2;
use rayon::prelude::*;
use run_folder::{FolderError, RunDir, read_json, write_csv, write_json};
use scene::Scene;
use serde::{Deserialize, Serialize};

/// One row of `RUN/rotation/<state>.csv`, at the end of a ramp of the
/// targets. Stresses and strains as tensor components (xy unscaled), in the
/// units of the scene, tension and extension positive; strains from the
/// stored state's cell. Angles in degrees counter-clockwise from x, each
/// brought within ±90° of `theta_deg` (principal axes are lines).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Encode, Decode)]
pub struct RotationRow {
    /// Row index (0 at the stored state).
    pub row: usize,
    /// Steps from the stored state.
    pub step: u64,
    /// The angle `θ` of the targets.
    pub theta_deg: f64,
    /// Target `σ_xx`.
    pub target_xx: f64,
    /// Target `σ_yy`.
    pub target_yy: f64,
    /// Target `σ_xy`.
    pub target_xy: f64,
    /// Measured `σ_xx`.
    pub sigma_xx: f64,
    /// Measured `σ_yy`.
    pub sigma_yy: f64,
    /// Measured `σ_xy`.
    pub sigma_xy: f64,
    /// Measured `p`.
    pub p: f64,
    /// Measured `q`.
    pub q: f64,
    /// Measured `η = q/p`.
    pub eta: f64,
    /// Axis of the least compressive principal stress (`θ` when the servo
    /// is exact).
    pub sigma_axis_deg: f64,
    /// Largest error of a stress component against its target, relative
    /// to `p`.
    pub stress_error: f64,
    /// `ε_xx`.
    pub eps_xx: f64,
    /// `ε_yy`.
    pub eps_yy: f64,
    /// `ε_xy`.
    pub eps_xy: f64,
    /// Porosity.
    pub porosity: f64,
    /// Coordination number.
    pub coordination: f64,
    /// Coordination number without rattlers.
    pub coordination_no_rattlers: f64,
    /// Fabric anisotropy `a = 2(Φ1 − Φ2)`.
    pub anisotropy: f64,
    /// Minor principal axis of the fabric, the direction with the fewest
    /// contact normals (for a fabric coaxial with the stress, the axis of
    /// the least compressive stress).
    pub fabric_axis_deg: f64,
    /// Unbalanced-force ratio.
    pub unbalanced: f64,
    /// Kinetic energy over `p0·A`.
    pub kinetic_ratio: f64,
}

impl RotationRow {
    /// The measured stress.
    pub fn sigma(&self) -> Sym2 {
        Sym2::new(self.sigma_xx, self.sigma_yy, self.sigma_xy)
    }
    /// The target stress.
    pub fn target(&self) -> Sym2 {
        Sym2::new(self.target_xx, self.target_yy, self.target_xy)
    }
    /// The strain from the stored state.
    pub fn eps(&self) -> Sym2 {
        Sym2::new(self.eps_xx, self.eps_yy, self.eps_xy)
    }
}

/// The path of one state: the angles of the ends of the ramps and the steps
/// of each ramp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Encode, Decode)]
pub struct Plan {
    /// `p` of the targets (the state's).
    pub p: f64,
    /// `q` of the targets (the state's).
    pub q: f64,
    /// Angles `θ` (degrees) of the row ends, from 0.
    pub angles_deg: Vec<f64>,
    /// Steps of each ramp.
    pub steps_per_ramp: u64,
    /// The rate `θ̇` (radians per unit time).
    pub rate: f64,
}

impl Plan {
    /// The plan of `scene` for the stored state `record`, with the engine's
    /// time step `dt`.
    pub fn new(scene: &Scene, record: &StateRecord, dt: f64) -> Plan {
        let r = &scene.rotation;
        let (angles, d) = angles(r);
        let rate = scene.kbar() * scene.strain_rate(r.inertial_number)
            / (2.0 * std::f64::consts::SQRT_2 * record.q);
        let steps = (d.to_radians() / (rate * dt)).round().max(1.0) as u64;
        Plan {
            p: record.p,
            q: record.q,
            angles_deg: angles,
            steps_per_ramp: steps,
            rate,
        }
    }

    /// The target at angle `theta_deg`.
    pub fn target(&self, theta_deg: f64) -> Sym2 {
        Sym2::from_p_q_axis(self.p, self.q, theta_deg.to_radians())
    }

    /// Ramps of the plan (rows after the first).
    pub fn ramps(&self) -> usize {
        self.angles_deg.len().saturating_sub(1)
    }
}

/// The angles (degrees) of the row ends of a rotation, `0, Δ, 2Δ, …` to the
/// final angle (and back), with `Δ` the largest angle of at most
/// `step_deg` that divides the final angle evenly; and `Δ`.
fn angles(r: &scene::Rotation) -> (Vec<f64>, f64) {
    let d = r.row_step_deg();
    let n = (r.final_angle_deg / d).round() as usize;
    let mut angles: Vec<f64> = (0..=n).map(|k| k as f64 * d).collect();
    if r.back {
        angles.extend((0..n).rev().map(|k| k as f64 * d));
    }
    (angles, d)
}

/// Everything needed to resume a rotation.
#[derive(Debug, Clone, PartialEq, Encode, Decode)]
struct Progress {
    plan: Plan,
    assembly: Assembly,
    /// Step count of the assembly at the stored state.
    start_step: u64,
    rows: Vec<RotationRow>,
}

impl crate::checkpointed::Progress for Progress {
    const KIND: &'static str = "noncoax/rotation";
    const VERSION: u32 = 1;
}

/// What a rotation of one state did.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The state.
    pub state: String,
    /// Its plan.
    pub plan: Plan,
    /// Its rows so far.
    pub rows: Vec<RotationRow>,
    /// Ramps run by this call.
    pub ran: usize,
}

impl Outcome {
    /// True when every ramp of the plan is done.
    pub fn complete(&self) -> bool {
        self.rows.len() == self.plan.angles_deg.len()
    }
}

/// The states a scene rotates: those of `records` named by
/// `rotation.states`, or every stored state (never the isotropic one).
pub fn rotated_states<'a>(scene: &Scene, records: &'a [StateRecord]) -> Vec<&'a StateRecord> {
    let names = scene.named_or_all(&scene.rotation.states);
    records.iter().filter(|r| names.contains(&r.name)).collect()
}

/// `angle` (radians) as degrees within ±90° of `near_deg` (principal axes
/// are lines: an angle is defined modulo 180°).
fn axis_near(angle: f64, near_deg: f64) -> f64 {
    near_deg + plasticity::tensor::axial_difference_deg(angle.to_degrees(), near_deg)
}

fn row(
    a: &Assembly,
    index: usize,
    start: u64,
    theta_deg: f64,
    target: &Sym2,
    p0: f64,
    unbalanced: f64,
) -> RotationRow {
    let m = Measured::of(a, p0);
    let (sigma, eps, s) = (m.sigma, m.eps, m.summary);
    let error = [
        sigma.xx - target.xx,
        sigma.yy - target.yy,
        sigma.xy - target.xy,
    ]
    .iter()
    .fold(0.0_f64, |m, e| m.max(e.abs()))
        / target.pressure();
    RotationRow {
        row: index,
        step: m.step - start,
        theta_deg,
        target_xx: target.xx,
        target_yy: target.yy,
        target_xy: target.xy,
        sigma_xx: sigma.xx,
        sigma_yy: sigma.yy,
        sigma_xy: sigma.xy,
        p: m.p,
        q: m.q,
        eta: m.eta,
        sigma_axis_deg: axis_near(sigma.principal_angle(), theta_deg),
        stress_error: error,
        eps_xx: eps.xx,
        eps_yy: eps.yy,
        eps_xy: eps.xy,
        porosity: s.porosity,
        coordination: s.coordination,
        coordination_no_rattlers: s.coordination_no_rattlers,
        anisotropy: s.anisotropy,
        fabric_axis_deg: axis_near(
            s.fabric_angle.expect("a disc state has a fabric axis") - std::f64::consts::FRAC_PI_2,
            theta_deg,
        ),
        unbalanced,
        kinetic_ratio: m.kinetic_ratio,
    }
}

/// Rotate the principal axes of the stored state `record` of `run` (or
/// resume its rotation), running at most `max_ramps` ramps in this call
/// (`None`: to the end). Writes `RUN/rotation/<state>.csv` and its
/// checkpoint.
pub fn rotate_state(
    scene: &Scene,
    run: &RunDir,
    record: &StateRecord,
    max_ramps: Option<usize>,
) -> Result<Outcome, StageError> {
    rotate_state_counted(
        scene,
        run,
        record,
        max_ramps,
        &indicatif::ProgressBar::hidden(),
    )
}

/// [`rotate_state`], counting ramps on `bar`.
fn rotate_state_counted(
    scene: &Scene,
    run: &RunDir,
    record: &StateRecord,
    max_ramps: Option<usize>,
    bar: &indicatif::ProgressBar,
) -> Result<Outcome, StageError> {
    let name = &record.name;
    // Saved with the rotation's table every `rotation.checkpoint_rows` rows
    // and at the last.
    let mut ck = Checkpoint::new(
        run.rotation_checkpoint(name),
        Box::new(|p: &Progress| Ok(write_csv(&run.rotation_csv(name), &p.rows)?)),
        scene.rotation.checkpoint_rows as u64,
    );
    let mut prog: Progress = ck.load_or_start(|| {
        let path = run.require(run_folder::File::StateCheckpoint, &[name])?;
        let mut a = Assembly::load(&path)?;
        let friction = scene.friction.shearing.friction().expect("scene validated");
        a.set_friction(friction);
        a.servo.config = servo_config(scene, scene.servo.max_inertial, scene.probes.stress_tol);
        a.reset_reference();
        let plan = Plan::new(scene, record, a.state.params.dt);
        let start = a.state.step;
        let first = row(
            &a,
            0,
            start,
            0.0,
            &plan.target(0.0),
            scene.p0(),
            record.unbalanced,
        );
        Ok(Progress {
            plan,
            assembly: a,
            start_step: start,
            rows: vec![first],
        })
    })?;
    let plan = Plan::new(scene, record, prog.assembly.state.params.dt);
    if plan != prog.plan {
        return Err(FolderError::Format {
            path: ck.path().to_owned(),
            detail: format!(
                "the rotation in progress follows another plan (final angle, step, rate or state) than the scene's [rotation]: {:?} there, {:?} here; remove the file to start again",
                prog.plan, plan
            ),
        }
        .into());
    }
    bar.inc((prog.rows.len() - 1) as u64);
    let stores = reprobe_rows(scene);
    let mut stepper = Stepper::new(execution_for(scene.packing.n));
    let mut ran = 0;
    while prog.rows.len() < plan.angles_deg.len() && max_ramps.is_none_or(|m| ran < m) {
        let k = prog.rows.len();
        let a = &mut prog.assembly;
        // The first ramp starts from the stored state's measured stress, as
        // a probe does; the others from the previous target.
        let from = if k == 1 {
            a.servo.stress().unwrap_or_else(|| a.stress().0)
        } else {
            plan.target(plan.angles_deg[k - 1])
        };
        let to = plan.target(plan.angles_deg[k]);
        let start = a.state.step;
        let ramp = |f: f64, t: f64| {
            Control::Stress(Target::Ramp {
                from: f,
                to: t,
                start,
                steps: plan.steps_per_ramp,
            })
        };
        a.servo.set_controls([
            ramp(from.xx, to.xx),
            ramp(from.yy, to.yy),
            ramp(from.xy, to.xy),
        ]);
        let mut unbalanced = f64::NAN;
        for n in 1..=plan.steps_per_ramp {
            let last = n == plan.steps_per_ramp;
            let request = Request {
                balance: last,
                ..Request::NONE
            };
            let m = a.step(&mut stepper, request)?;
            if last {
                unbalanced = m.unbalanced().unwrap_or(f64::NAN);
            }
        }
        let r = row(
            a,
            k,
            prog.start_step,
            plan.angles_deg[k],
            &to,
            scene.p0(),
            unbalanced,
        );
        prog.rows.push(r);
        if let Some(&(_, angle)) = stores.iter().find(|(row, _)| *row == k) {
            store_rotated(scene, run, name, &prog.assembly, &to, angle)?;
        }
        ran += 1;
        ck.tick();
        bar.inc(1);
        if ck.due() || prog.rows.len() == plan.angles_deg.len() {
            ck.save(&prog)?;
        }
    }
    ck.finish(&prog)?;
    Ok(Outcome {
        state: name.clone(),
        plan,
        rows: prog.rows,
        ran,
    })
}

/// The rows of the outward path at which the rotating assembly is stored
/// to be probed again (`rotation.reprobe_deg`), with their angles.
fn reprobe_rows(scene: &Scene) -> Vec<(usize, f64)> {
    let d = scene.rotation.row_step_deg();
    scene
        .rotation
        .reprobe_deg
        .iter()
        .map(|&a| ((a / d).round() as usize, a))
        .collect()
}

/// Serialises the updates of the re-probed runs' `states.json`, which the
/// states rotating in parallel share.
static STATES_JSON: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Store a copy of the rotating assembly `a` of state `name`, relaxed at
/// the target stress `target` of angle `angle` as `prepare` relaxes a
/// stored state (`loading.unbalanced_tol`, `loading.max_steps`), as state
/// `name` of the run folder `RUN/rotation/at<angle>/` with its record in
/// that folder's `states.json`. The rotation itself goes on from `a`
/// untouched, so its rows do not depend on what is stored. A state already
/// stored there (a resumed rotation replaying its last rows) is kept.
fn store_rotated(
    scene: &Scene,
    run: &RunDir,
    name: &str,
    a: &Assembly,
    target: &Sym2,
    angle: f64,
) -> Result<(), StageError> {
    let dir = run.rotated_run(angle);
    let records_path = dir.states_json();
    let stored = || -> Result<bool, StageError> {
        Ok(dir.state(name).exists()
            && records_path.exists()
            && read_json::<Vec<StateRecord>>(&records_path)?
                .iter()
                .any(|r| r.name == name))
    };
    if stored()? {
        return Ok(());
    }
    let l = &scene.loading;
    let mut c = a.clone();
    let stage = Stage {
        friction: scene.friction.shearing.friction().expect("scene validated"),
        controls: stress_controls(target),
        max_steps: l.max_steps,
        check_interval: scene.compaction.check_interval,
        unbalanced_tol: l.unbalanced_tol,
        min_steps: 0,
    };
    let mut stepper = Stepper::new(execution_for(scene.packing.n));
    let out = c.run_stage(&mut stepper, &stage, |_, _| true)?;
    if !out.converged {
        return Err(StageError::NotConverged {
            stage: format!("state {name} rotated to {angle}°"),
            detail: format!(
                "it {out}, against loading.unbalanced_tol = {} and loading.stress_tol = {}; raise loading.max_steps ({}) or loosen those tolerances",
                l.unbalanced_tol, l.stress_tol, l.max_steps
            ),
        });
    }
    c.save(&dir.state(name))?;
    let record = crate::programme::record(&c, name, &out);
    let _guard = STATES_JSON.lock().unwrap_or_else(|e| e.into_inner());
    let mut records: Vec<StateRecord> = if records_path.exists() {
        read_json(&records_path)?
    } else {
        Vec::new()
    };
    records.retain(|r| r.name != name);
    records.push(record);
    let order = scene.state_names();
    records.sort_by_key(|r| order.iter().position(|n| *n == r.name));
    Ok(write_json(&records_path, &records)?)
}

/// Rotate every state the scene rotates ([`rotated_states`]), in parallel
/// on the current rayon pool, each to the end of its plan (resuming).
pub fn rotate(
    scene: &Scene,
    run: &RunDir,
    records: &[StateRecord],
) -> Result<Vec<Outcome>, StageError> {
    let states = rotated_states(scene, records);
    if states.is_empty() {
        return Err(StageError::MissingState(format!(
            "{} holds none of the states to rotate ({:?}): run `noncoax prepare` first",
            run.root().display(),
            scene.named_or_all(&scene.rotation.states)
        )));
    }
    let total = states.len() * (angles(&scene.rotation).0.len() - 1);
    let bar = progress::stage_bar("rotation", total as u64);
    let out = states
        .par_iter()
        .map(|r| rotate_state_counted(scene, run, r, None, &bar))
        .collect::<Result<Vec<_>, _>>()?;
    bar.finish_and_clear();
    Ok(out)
}

/// The scene of the re-probed run folders `RUN/rotation/at<angle>/`: the
/// run's own, probing the direction set of `rotation.reprobe_rings` ×
/// `rotation.reprobe_per_ring` (with the pole where the run's set has it)
/// at the probe settings of the run, without the doubled and null probes,
/// and neither rotating nor drawing.
pub fn reprobe_scene(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    let r = &scene.rotation;
    s.probes.rings = r.reprobe_rings;
    s.probes.per_ring = r.reprobe_per_ring;
    s.probes.directions.clear();
    s.probes.states.clear();
    s.probes.homogeneity_directions = 0;
    s.probes.null_probe = false;
    s.rotation.enabled = false;
    s.rotation.reprobe_deg.clear();
    s.report.figures = false;
    s.report.vtk = false;
    s
}

/// The re-probed run folders of `run` in the order of their angles, 0°
/// first: `RUN/rotation/at0/` holds the rotated stored states themselves
/// (linked, or copied where links are impossible), the others what
/// [`rotate`] stored at `rotation.reprobe_deg`; each gets the
/// [`reprobe_scene`]. Call it once the rotations are complete.
pub fn reprobe_runs(
    scene: &Scene,
    run: &RunDir,
    records: &[StateRecord],
) -> Result<Vec<(f64, RunDir)>, StageError> {
    let r = &scene.rotation;
    if r.reprobe_deg.is_empty() {
        return Ok(Vec::new());
    }
    let sub = reprobe_scene(scene);
    let at0 = run.rotated_run(0.0);
    let rotated: Vec<StateRecord> = rotated_states(scene, records)
        .into_iter()
        .cloned()
        .collect();
    for rec in &rotated {
        let (from, to) = (run.state(&rec.name), at0.state(&rec.name));
        if !to.exists() {
            let dir = to.parent().expect("a state file lies in a folder");
            std::fs::create_dir_all(dir).map_err(|error| FolderError::Io {
                path: dir.to_owned(),
                error,
            })?;
            if std::fs::hard_link(&from, &to).is_err() {
                std::fs::copy(&from, &to).map_err(|error| FolderError::Io { path: to, error })?;
            }
        }
    }
    write_json(&at0.states_json(), &rotated)?;
    let mut out = vec![(0.0, at0)];
    out.extend(r.reprobe_deg.iter().map(|&a| (a, run.rotated_run(a))));
    for (angle, dir) in &out {
        let have = crate::stored_states(dir)?;
        if let Some(m) = rotated
            .iter()
            .find(|rec| !have.iter().any(|h| h.name == rec.name))
        {
            return Err(StageError::MissingState(format!(
                "{} holds no state {} rotated to {angle}°: run `noncoax rotate {}` to the end first",
                dir.root().display(),
                m.name,
                run.root().display()
            )));
        }
        crate::check_scene_matches(&sub, dir)?;
        run_folder::write_atomic(&dir.scene(), sub.to_toml().as_bytes())?;
    }
    Ok(out)
}
