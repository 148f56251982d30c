//! The loading programme (`docs/physics.md`): packing, frictionless
//! isotropic compaction, isobaric deviatoric loading and stored states.

use crate::checkpointed::{Checkpoint, Measured};
use crate::recipe::{CurveRow, Recipe};
use crate::{StageError, progress};
use bincode::{Decode, Encode};
use dem_cell::{
    Assembly, Cell, CellDim, Control, Servo, ServoConfig, Stage, StageOutcome, Target, Tensor,
};
use dem_core::pack::loose;
use dem_core::{
    ContactLaw, Discs, Execution, Friction, Params, Particles, Request, State, Stepper, Three, Two,
    critical_time_step,
};
use plasticity::Sym2;
use run_folder::{FolderError, RunDir, write_csv, write_json};
use scene::keys::format_float as fmt;
use scene::{PackingSource, Scene, state_name};
use serde::{Deserialize, Serialize};

use scene::{IMPORTED, ISOTROPIC};

/// One row of the loading curve. Strains from the compacted state, stresses
/// tension positive; `axial_strain = −ε_yy` and `volumetric_strain =
/// −(ε_xx + ε_yy)` are positive in compression.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Encode, Decode)]
pub struct LoadingRow {
    /// Step count.
    pub step: u64,
    /// `−ε_yy`.
    pub axial_strain: f64,
    /// `−(ε_xx + ε_yy)`.
    pub volumetric_strain: f64,
    /// `ε_xx`.
    pub eps_xx: f64,
    /// `ε_yy`.
    pub eps_yy: f64,
    /// `ε_xy` (tensor component).
    pub eps_xy: f64,
    /// `σ_xx`.
    pub sigma_xx: f64,
    /// `σ_yy`.
    pub sigma_yy: f64,
    /// `σ_xy`.
    pub sigma_xy: f64,
    /// Pressure `p`.
    pub p: f64,
    /// `q`.
    pub q: f64,
    /// `η = q/p`.
    pub eta: f64,
    /// Porosity.
    pub porosity: f64,
    /// Coordination number.
    pub coordination: f64,
    /// Coordination number without rattlers.
    pub coordination_no_rattlers: f64,
    /// Fabric anisotropy `a`.
    pub anisotropy: f64,
    /// Unbalanced-force ratio.
    pub unbalanced: f64,
    /// Kinetic energy over `p0·A` (a measure of how quasi-static the loading is).
    pub kinetic_ratio: f64,
    /// Name of the state stored at this row, or empty.
    pub stored: String,
}

/// What `states.json` holds for each state (`C`: the stress components,
/// three in the plane, six in space).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateRecord<C = [f64; 3]> {
    /// Name (`iso`, `eta015`, …).
    pub name: String,
    /// Stress ratio `q/p`.
    pub eta: f64,
    /// Pressure.
    pub p: f64,
    /// `q`.
    pub q: f64,
    /// Stress, tensor components `[xx, yy, xy]` (in space `[xx, yy, zz,
    /// yz, xz, xy]`).
    pub sigma: C,
    /// Porosity.
    pub porosity: f64,
    /// Coordination number.
    pub coordination: f64,
    /// Coordination number without rattlers.
    pub coordination_no_rattlers: f64,
    /// Fabric anisotropy `a = 2(Φ1 − Φ2)` (in space
    /// `15/2·sqrt(3/2·dev Φ:dev Φ)`).
    pub anisotropy: f64,
    /// Unbalanced-force ratio at the end of the stage.
    pub unbalanced: f64,
    /// Steps of the stage that brought it to equilibrium.
    pub steps: u64,
    /// Whether that stage reached equilibrium.
    pub converged: bool,
    /// Step count of the assembly at the state.
    pub step: u64,
    /// Axial strain `−ε_yy` from the compacted state.
    pub axial_strain: f64,
    /// Stiffness scale `k̄ = E·r̄`.
    pub kbar: f64,
    /// Mobilised friction of the contacts (how close the state is to
    /// sliding); absent for frictionless states and in older run folders.
    #[serde(default)]
    pub mobilisation: Option<dem_cell::Mobilisation>,
}

dem_core::codec!([C: ::bincode::Encode] StateRecord<C> {
    name: String,
    eta: f64,
    p: f64,
    q: f64,
    sigma: C,
    porosity: f64,
    coordination: f64,
    coordination_no_rattlers: f64,
    anisotropy: f64,
    unbalanced: f64,
    steps: u64,
    converged: bool,
    step: u64,
    axial_strain: f64,
    kbar: f64,
    mobilisation: Option<dem_cell::Mobilisation>,
});

impl StateRecord {
    /// The record of a state known by its stress and `k̄` alone: `η`, `p`,
    /// `q` and `σ` from the stress, a converged state, and the measures of
    /// the packing (porosity, coordination, fabric, steps) zero, for the
    /// caller to fill in where it knows them.
    pub fn of_stress(name: &str, sigma: &Sym2, kbar: f64) -> StateRecord {
        StateRecord::of_tensor::<Two, 3>(name, sigma, kbar)
    }
}

impl<C> StateRecord<C> {
    /// [`StateRecord::of_stress`] in any dimension.
    pub fn of_tensor<D: Recipe<K, Components = C>, const K: usize>(
        name: &str,
        sigma: &D::Sym,
        kbar: f64,
    ) -> StateRecord<C> {
        StateRecord {
            name: name.to_owned(),
            eta: sigma.eta().unwrap_or(0.0),
            p: sigma.pressure(),
            q: sigma.q(),
            sigma: D::stress_components(sigma),
            porosity: 0.0,
            coordination: 0.0,
            coordination_no_rattlers: 0.0,
            anisotropy: 0.0,
            unbalanced: 0.0,
            steps: 0,
            converged: true,
            step: 0,
            axial_strain: 0.0,
            kbar,
            mobilisation: None,
        }
    }
}

/// Everything needed to resume the loading.
#[derive(Debug, Clone, PartialEq)]
struct Progress<D: Recipe<K> = Two, const K: usize = 3> {
    assembly: Assembly<D, K>,
    /// Index of the next stored ratio.
    next: usize,
    rows: Vec<D::Row>,
    records: Vec<StateRecord<D::Components>>,
    /// True once the loading stage has been configured (a resumed run must
    /// not configure it again: that would reset the servo's estimates).
    started: bool,
    /// True when the programme is complete.
    done: bool,
}

dem_core::codec!([D: Recipe<K>, const K: usize] Progress<D, K> {
    assembly: Assembly<D, K>,
    next: usize,
    rows: Vec<D::Row>,
    records: Vec<StateRecord<D::Components>>,
    started: bool,
    done: bool,
});

impl<D: Recipe<K>, const K: usize> crate::checkpointed::Progress for Progress<D, K> {
    const KIND: &'static str = D::LOADING_KIND;
    const VERSION: u32 = 1;
}

/// The loading's checkpoint in `run`, saved with the loading curve and the
/// list of states every `loading.checkpoint_interval` steps.
fn checkpoint<'a, D: Recipe<K>, const K: usize>(
    scene: &Scene,
    run: &'a RunDir,
) -> Checkpoint<'a, Progress<D, K>> {
    Checkpoint::new(
        run.loading_checkpoint(),
        Box::new(move |p: &Progress<D, K>| {
            write_csv(&run.loading_csv(), &p.rows)?;
            Ok(write_json(&run.states_json(), &p.records)?)
        }),
        scene.loading.checkpoint_interval,
    )
}

/// The engine execution a scene of this size should use: one thread per
/// run for small packings, the rayon pool for large ones (the results are the
/// same either way).
pub fn execution_for(n: usize) -> Execution {
    if n >= 8000 {
        Execution::Parallel
    } else {
        Execution::Serial
    }
}

/// The servo configuration of the scene at a rate cap given as an inertial
/// number, with stress tolerance `stress_tol`.
pub fn servo_config(scene: &Scene, max_inertial: f64, stress_tol: f64) -> ServoConfig {
    ServoConfig {
        gain: scene.servo.gain,
        max_rate: scene.strain_rate(max_inertial),
        stiffness_interval: scene.servo.stiffness_interval,
        stiffness_floor: 1e-4 * scene.contact.young,
        stress_tol,
        stall_steps: scene.servo.stall_steps,
    }
}

/// Full stress control with fixed targets.
pub fn stress_controls(sigma: &Sym2) -> [Control; 3] {
    controls_of(sigma)
}

/// [`stress_controls`] in any dimension.
pub fn controls_of<S: Tensor<K>, const K: usize>(sigma: &S) -> [Control; K] {
    sigma
        .components()
        .map(|c| Control::Stress(Target::Fixed(c)))
}

/// The loose packing of the scene, at rest, with compaction friction and
/// an isotropic target.
pub fn loose_assembly<D: Recipe<K>, const K: usize>(
    scene: &Scene,
) -> Result<Assembly<D, K>, StageError> {
    let p = &scene.packing;
    let loose = loose::<D>(p.n, p.r_min, p.r_max, p.loose_fraction, scene.seed)
        .map_err(|e| StageError::Scene(format!("packing: {e}")))?;
    let particles = Particles::<D>::at_rest(&loose.centres, &loose.radii, p.density);
    Ok(assembly_in(
        scene,
        particles,
        Cell::at_rest(D::square(loose.side)),
    ))
}

/// The discs `discs` in `cell` under the scene's contact law (compaction
/// friction), time step, damping and skin, with the compaction's isotropic
/// target at `p0`: the start of the compaction, for a random packing and
/// for an imported one alike.
pub fn assembly_of(scene: &Scene, discs: Discs, cell: Cell) -> Assembly {
    assembly_in(scene, discs, cell)
}

/// [`assembly_of`] in any dimension.
pub fn assembly_in<D: CellDim<K>, const K: usize>(
    scene: &Scene,
    discs: Particles<D>,
    cell: Cell<D>,
) -> Assembly<D, K> {
    let law = ContactLaw {
        young: scene.contact.young,
        stiffness_ratio: scene.contact.stiffness_ratio,
        friction: friction(scene.friction.compaction.friction()),
    };
    let dt = scene.integration.dt_safety
        * critical_time_step(&law, discs.min_mass(), discs.max_radius());
    let params = Params {
        law,
        dt,
        damping: scene.integration.damping,
        skin: scene.integration.skin * scene.mean_radius(),
    };
    let iso = D::Sym::isotropic(-scene.p0());
    Assembly::new(
        State::new(discs, params),
        cell,
        Servo::new(
            controls_of(&iso),
            servo_config(
                scene,
                scene.servo.max_inertial_compaction,
                scene.compaction.stress_tol,
            ),
        ),
    )
}

/// The packing `noncoax import` stored in `run` (`RUN/import.bin`), with
/// the scene's parameters and the compaction's target as in
/// [`assembly_of`], its contact forces as imported; and the stress the
/// import gave it to relax at (its servo's fixed stress targets), if any.
pub fn imported_assembly(
    scene: &Scene,
    run: &RunDir,
) -> Result<(Assembly, Option<Sym2>), StageError> {
    let path = run.require(run_folder::File::Import, &[])?;
    let imported = Assembly::load(&path)?;
    let target = fixed_stress(&imported.servo.controls);
    let mut a = assembly_of(scene, imported.state.discs, imported.cell);
    a.state.contacts = imported.state.contacts;
    Ok((a, target))
}

/// The stress of three fixed stress targets (as [`stress_controls`] sets
/// them), or `None`.
fn fixed_stress(controls: &[Control; 3]) -> Option<Sym2> {
    match controls {
        [
            Control::Stress(Target::Fixed(xx)),
            Control::Stress(Target::Fixed(yy)),
            Control::Stress(Target::Fixed(xy)),
        ] => Some(Sym2::new(*xx, *yy, *xy)),
        _ => None,
    }
}

/// The start of the compaction: the random loose packing, or the imported
/// one (`packing.source = "imported-packing"`, discs only).
fn initial_assembly<D: Recipe<K>, const K: usize>(
    scene: &Scene,
    run: &RunDir,
) -> Result<Assembly<D, K>, StageError> {
    match scene.packing.source {
        PackingSource::Random => loose_assembly(scene),
        PackingSource::ImportedPacking | PackingSource::ImportedState => D::imported(scene, run),
    }
}

fn friction(f: Option<Friction>) -> Friction {
    f.expect("scene validated")
}

/// The loose packing of `scene`, compacted isotropically to `p0` with the
/// compaction friction until equilibrium.
pub fn compacted<D: Recipe<K>, const K: usize>(
    scene: &Scene,
    stepper: &mut Stepper<D>,
) -> Result<(Assembly<D, K>, StageOutcome), StageError> {
    compact(scene, loose_assembly(scene)?, stepper)
}

/// The imported packing of `run` relaxed at its own stress with the
/// shearing friction, under full stress control, until equilibrium by the
/// loading's tolerances. Its own stress is the one the import gave it (the
/// file's, or the Love–Weber stress of its contact forces as imported).
pub(crate) fn relaxed_import(
    scene: &Scene,
    run: &RunDir,
    stepper: &mut Stepper,
) -> Result<(Assembly, StageOutcome), StageError> {
    let (mut a, target) = imported_assembly(scene, run)?;
    let l = &scene.loading;
    let sigma = target.unwrap_or_else(|| a.stress().0);
    if sigma.pressure().is_nan() || sigma.pressure() <= 0.0 {
        return Err(StageError::Scene(format!(
            "the imported packing carries no compressive stress (p = {}): it has no stress of its own to relax at; import it with `--as packing` to compact it",
            fmt(sigma.pressure())
        )));
    }
    let shearing = friction(scene.friction.shearing.friction());
    a.set_friction(shearing);
    a.servo.config = servo_config(scene, scene.servo.max_inertial, l.stress_tol);
    let stage = Stage {
        friction: shearing,
        controls: stress_controls(&sigma),
        max_steps: l.max_steps,
        check_interval: scene.compaction.check_interval,
        unbalanced_tol: l.unbalanced_tol,
        min_steps: 0,
    };
    let bar = progress::stage_bar("relaxing the imported state", l.max_steps);
    let out = a.run_stage(stepper, &stage, |a, _| {
        bar.set_position(a.state.step);
        true
    })?;
    bar.finish_and_clear();
    if !out.converged {
        return Err(StageError::NotConverged {
            stage: "relaxation of the imported state".into(),
            detail: format!(
                "it {out}, against loading.unbalanced_tol = {} and loading.stress_tol = {}; raise loading.max_steps ({}) or loosen those tolerances",
                fmt(l.unbalanced_tol),
                fmt(l.stress_tol),
                l.max_steps
            ),
        });
    }
    Ok((a, out))
}

/// `a` compacted isotropically to `p0` with the compaction friction until
/// equilibrium.
fn compact<D: Recipe<K>, const K: usize>(
    scene: &Scene,
    mut a: Assembly<D, K>,
    stepper: &mut Stepper<D>,
) -> Result<(Assembly<D, K>, StageOutcome), StageError> {
    let p0 = scene.p0();
    let c = &scene.compaction;
    let stage = Stage {
        friction: friction(scene.friction.compaction.friction()),
        controls: controls_of(&D::Sym::isotropic(-p0)),
        max_steps: c.max_steps,
        check_interval: c.check_interval,
        unbalanced_tol: c.unbalanced_tol,
        min_steps: 0,
    };
    let bar = progress::stage_bar("compaction", c.max_steps);
    let out = a.run_stage(stepper, &stage, |a, m| {
        bar.set_position(a.state.step);
        bar.set_message(format!(
            "p/p0 {:.4}  unbalanced {:.1e}",
            a.servo
                .measured_stress::<D::Sym>()
                .map_or(0.0, |s| s.pressure() / p0),
            m.unbalanced().unwrap_or(f64::NAN)
        ));
        true
    })?;
    bar.finish_and_clear();
    if !out.converged {
        return Err(StageError::NotConverged {
            stage: "compaction".into(),
            detail: format!(
                "it {out}, against compaction.unbalanced_tol = {} and compaction.stress_tol = {}; raise compaction.max_steps ({}) or loosen those tolerances",
                fmt(c.unbalanced_tol),
                fmt(c.stress_tol),
                c.max_steps
            ),
        });
    }
    Ok((a, out))
}

/// The stress at ratio `eta` on the isobaric path: `p = p0`, `σxy = 0`,
/// y the major (more compressed) direction.
pub fn target_stress(p0: f64, eta: f64) -> Sym2 {
    Two::target_stress(p0, eta, 0.0)
}

/// The record of the state `a`, stored as `name` after the stage `out`
/// that brought it to equilibrium.
pub(crate) fn record<D: Recipe<K>, const K: usize>(
    a: &Assembly<D, K>,
    name: &str,
    out: &StageOutcome,
) -> StateRecord<D::Components> {
    let (sigma, _) = a.stress();
    let s = a.summary();
    StateRecord {
        porosity: s.porosity,
        coordination: s.coordination,
        coordination_no_rattlers: s.coordination_no_rattlers,
        anisotropy: s.anisotropy,
        unbalanced: out.unbalanced.unwrap_or(f64::MAX).min(f64::MAX),
        steps: out.steps,
        converged: out.converged,
        step: a.state.step,
        axial_strain: D::axial_strain(&a.strain()),
        mobilisation: dem_cell::mobilisation(&a.state),
        ..StateRecord::of_tensor::<D, K>(name, &sigma, a.kbar())
    }
}

fn row<D: Recipe<K>, const K: usize>(
    a: &Assembly<D, K>,
    unbalanced: f64,
    p0: f64,
    stored: &str,
) -> D::Row {
    D::row(&Measured::of(a, p0), unbalanced, stored)
}

/// What `prepare` did.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    /// Every state stored, the compacted one first.
    pub states: Vec<StateRecord>,
    /// True when the run was already complete and nothing was computed.
    pub resumed_complete: bool,
    /// Rows of the loading curve.
    pub rows: usize,
}

/// Run the loading programme of `scene` into `run`, resuming from its last
/// checkpoint if the folder holds one. Writes `scene.toml`, `loading.csv`,
/// `states.json` and `states/<name>.bin`.
pub fn prepare(scene: &Scene, run: &RunDir) -> Result<Prepared, StageError> {
    scene::memory::check(scene, 1, "to prepare", scene::memory::total())?;
    std::fs::create_dir_all(run.root()).map_err(|source| FolderError::Io {
        path: run.root().to_owned(),
        error: source,
    })?;
    crate::check_scene_matches(scene, run)?;
    run_folder::write_atomic(&run.scene(), scene.to_toml().as_bytes())?;
    if scene.is_3d() {
        prepare_in::<Three, 6>(scene, run)
    } else {
        prepare_in::<Two, 3>(scene, run)
    }
}

/// [`prepare`] in the scene's dimension.
fn prepare_in<D: Recipe<K>, const K: usize>(
    scene: &Scene,
    run: &RunDir,
) -> Result<Prepared, StageError> {
    let mut stepper = Stepper::<D>::new(execution_for(scene.packing.n));
    let p0 = scene.p0();
    let mut ck = checkpoint::<D, K>(scene, run);
    let mut started = false;
    let mut prog = ck.load_or_start(|| {
        // Packing and compaction, or the imported state relaxed: then the
        // programme is complete.
        let only_state = scene.packing.source == PackingSource::ImportedState;
        let (mut a, out, name) = if only_state {
            let (a, out) = D::relaxed_import(scene, run, &mut stepper)?;
            (a, out, IMPORTED)
        } else {
            let start = initial_assembly(scene, run)?;
            let (a, out) = compact(scene, start, &mut stepper)?;
            (a, out, ISOTROPIC)
        };
        a.save(&run.state(name))?;
        let rec = record(&a, name, &out);
        a.reset_reference();
        let rows = vec![row(&a, out.unbalanced.unwrap_or(0.0), p0, name)];
        started = true;
        Ok(Progress {
            assembly: a,
            next: 0,
            rows,
            records: vec![rec],
            started: false,
            done: only_state,
        })
    })?;
    if started {
        ck.save(&prog)?;
    }
    if prog.done {
        return Ok(Prepared {
            rows: prog.rows.len(),
            states: D::plane_records(&prog.records),
            resumed_complete: !started,
        });
    }
    load_and_store(scene, run, &mut stepper, &mut prog, &mut ck)?;
    prog.done = true;
    ck.save(&prog)?;
    Ok(Prepared {
        rows: prog.rows.len(),
        states: D::plane_records(&prog.records),
        resumed_complete: false,
    })
}

/// The loading controls at stress ratio `eta` on the way to the stored ratio
/// `next`: `loading.inertial_number` within `loading.slow_window` of it, or
/// with no faster rate set; `loading.fast_inertial_number` below that.
fn loading_controls<D: Recipe<K>, const K: usize>(
    scene: &Scene,
    eta: f64,
    next: Option<f64>,
) -> [Control; K] {
    let l = &scene.loading;
    if fast_at(l, eta, next) {
        loading_at::<D, K>(scene, l.fast_inertial_number)
    } else {
        loading_at::<D, K>(scene, l.inertial_number)
    }
}

/// Whether the loading at stress ratio `eta`, heading for the stored ratio
/// `next`, is far enough below it for `loading.fast_inertial_number`.
fn fast_at(l: &scene::Loading, eta: f64, next: Option<f64>) -> bool {
    l.fast_inertial_number > 0.0 && next.is_some_and(|r| eta < r - l.slow_window)
}

/// Isobaric loading at the rate of inertial number `inertial`
/// ([`Recipe::loading_at`]): in the plane `σxx` following `p0`, `yy`
/// compressed, no shear.
fn loading_at<D: Recipe<K>, const K: usize>(scene: &Scene, inertial: f64) -> [Control; K] {
    D::loading_at(scene.p0(), scene.strain_rate(inertial), scene.lode())
}

fn load_and_store<D: Recipe<K>, const K: usize>(
    scene: &Scene,
    run: &RunDir,
    stepper: &mut Stepper<D>,
    prog: &mut Progress<D, K>,
    ck: &mut Checkpoint<'_, Progress<D, K>>,
) -> Result<(), StageError> {
    let l = &scene.loading;
    let p0 = scene.p0();
    let ratios = &l.stored_ratios;
    let shearing = friction(scene.friction.shearing.friction());
    if !prog.started {
        let a = &mut prog.assembly;
        a.set_friction(shearing);
        a.servo.config = servo_config(scene, scene.servo.max_inertial, l.stress_tol);
        let eta = a.stress().0.eta().unwrap_or(0.0);
        a.servo
            .set_controls(loading_controls::<D, K>(scene, eta, storing_next(l, 0)));
        prog.started = true;
    }
    let target_eta = ratios.last().copied().unwrap_or(0.0);
    let bar = progress::stage_bar("loading", 1000);
    let storing = !l.curve_only;
    let slow = loading_at::<D, K>(scene, l.inertial_number);
    let continued = loading_at::<D, K>(scene, l.continue_inertial_number);
    loop {
        if storing && prog.next >= ratios.len() {
            // Every state is stored: the curve goes on, faster, to
            // `continue_to_strain` (the controls are part of the checkpoint,
            // so a resumed continuation keeps its rate).
            let a = &mut prog.assembly;
            let ended = prog.rows.last().is_some_and(|r| {
                r.stored().is_empty()
                    && r.axial_strain() >= l.continue_to_strain.min(l.max_axial_strain)
            });
            if l.continue_to_strain <= 0.0 || ended {
                break;
            }
            if a.servo.controls != continued {
                a.servo.set_controls(continued);
                if let Some(safety) = l.continue_dt_safety.own() {
                    a.state.params.dt = safety * a.state.critical_time_step();
                }
            }
        }
        let a = &mut prog.assembly;
        let record_now = a.state.step % l.record_interval == 0;
        let req = Request {
            balance: record_now,
            ..Request::NONE
        };
        let m = a.step(stepper, req)?;
        ck.tick();
        let sigma = a
            .servo
            .measured_stress::<D::Sym>()
            .expect("loading is stress controlled");
        let eta = sigma.eta().unwrap_or(0.0);
        let axial = D::axial_strain(&a.strain());
        // Fast far from the next stored ratio, slow over the window before
        // it; once slow, slow until it is stored (no switching back on the
        // stress ratio's fluctuations).
        let heading = storing_next(l, prog.next);
        if heading.is_some() && a.servo.controls != slow && !fast_at(l, eta, heading) {
            a.servo.set_controls(slow);
        }
        if record_now {
            prog.rows
                .push(row(a, m.unbalanced().unwrap_or(0.0), p0, ""));
            bar.set_position((1000.0 * (eta / target_eta.max(1e-9)).min(1.0)) as u64);
            bar.set_message(format!("η {eta:.3}  axial strain {axial:.4}"));
        }
        if storing && prog.next < ratios.len() && eta >= ratios[prog.next] {
            let name = state_name(ratios[prog.next]);
            let target = D::target_stress(p0, ratios[prog.next], scene.lode());
            let stage = Stage {
                friction: shearing,
                controls: controls_of(&target),
                max_steps: l.max_steps,
                check_interval: scene.compaction.check_interval,
                unbalanced_tol: l.unbalanced_tol,
                min_steps: 0,
            };
            bar.set_message(format!("storing {name}"));
            let out = a.run_stage(stepper, &stage, |_, _| true)?;
            if !out.converged {
                return Err(StageError::NotConverged {
                    stage: format!("stored state {name}"),
                    detail: format!(
                        "it {out}, against loading.unbalanced_tol = {} and loading.stress_tol = {}; raise loading.max_steps ({}) or loosen those tolerances",
                        fmt(l.unbalanced_tol),
                        fmt(l.stress_tol),
                        l.max_steps
                    ),
                });
            }
            a.save(&run.state(&name))?;
            prog.records.push(record(a, &name, &out));
            prog.rows
                .push(row(a, out.unbalanced.unwrap_or(0.0), p0, &name));
            prog.next += 1;
            let stored = prog.records.last().expect("just stored").eta;
            a.servo.set_controls(loading_controls::<D, K>(
                scene,
                stored,
                storing_next(l, prog.next),
            ));
            ck.save(prog)?;
            continue;
        }
        if axial > l.max_axial_strain {
            if !storing || prog.next >= ratios.len() {
                break;
            }
            let peak = prog.rows.iter().map(|r| r.eta()).fold(eta, f64::max);
            return Err(StageError::PeakBelowTarget {
                peak,
                target: ratios[prog.next],
                strain: axial,
            });
        }
        ck.save_if_due(prog)?;
    }
    bar.finish_and_clear();
    Ok(())
}

/// The stored ratio the loading is heading for after `next` states are
/// stored, if it stores states and has one left.
fn storing_next(l: &scene::Loading, next: usize) -> Option<f64> {
    (!l.curve_only)
        .then(|| l.stored_ratios.get(next).copied())
        .flatten()
}

/// The part of `scene` that decides what `prepare` makes: everything but
/// its name and the settings of the later stages (probes, fit, rotation,
/// report). Two scenes with equal parts prepare identical states.
pub fn prepare_part(scene: &Scene) -> Scene {
    Scene {
        name: String::new(),
        probes: Default::default(),
        rotation: Default::default(),
        report: Default::default(),
        fit: Default::default(),
        ..scene.clone()
    }
}

/// The files `prepare` writes besides `scene.toml` (the loading curve, its
/// checkpoint, the list of states) and the state checkpoints.
fn prepared_files<C>(run: &RunDir, states: &[StateRecord<C>]) -> Vec<std::path::PathBuf> {
    let mut files = vec![
        run.loading_csv(),
        run.loading_checkpoint(),
        run.states_json(),
    ];
    files.extend(states.iter().map(|s| run.state(&s.name)));
    files
}

/// Give `run` the prepared states of the run `source`, where the two scenes
/// differ only in the later stages' settings (see [`prepare_part`]): the
/// files are linked (copied where links are impossible), `run` gets
/// `scene`'s own `scene.toml`, and its `prepare` then finds the loading
/// complete. A sweep of probe settings thus probes the very same states
/// without loading them again. Returns false, changing nothing, where `run`
/// already holds a loading of its own.
pub fn share_prepared(scene: &Scene, source: &RunDir, run: &RunDir) -> Result<bool, StageError> {
    let path = source.scene();
    let text = std::fs::read_to_string(&path).map_err(|error| FolderError::Io {
        path: path.clone(),
        error,
    })?;
    let theirs = Scene::from_toml(&text, &path.display().to_string())?;
    if prepare_part(&theirs) != prepare_part(scene) {
        let detail = crate::first_difference(&prepare_part(&theirs), &prepare_part(scene));
        return Err(StageError::Scene(format!(
            "the states of {} were prepared differently ({detail}): they cannot be shared",
            source.root().display()
        )));
    }
    let done = if scene.is_3d() {
        Checkpoint::<Progress<dem_core::Three, 6>>::read(&source.loading_checkpoint())?
            .is_some_and(|p| p.done)
    } else {
        Checkpoint::<Progress>::read(&source.loading_checkpoint())?.is_some_and(|p| p.done)
    };
    if !done {
        return Err(StageError::Scene(format!(
            "{} has not finished preparing: run `noncoax prepare` there first",
            source.root().display()
        )));
    }
    if run.loading_checkpoint().exists() {
        return Ok(false);
    }
    crate::check_scene_matches(scene, run)?;
    // The states' names (their stress components are not read here).
    let records: Vec<StateRecord<Vec<f64>>> = stored_states_of(source)?;
    let states_dir = run.state(ISOTROPIC);
    let states_dir = states_dir.parent().expect("a state file lies in a folder");
    std::fs::create_dir_all(states_dir).map_err(|error| FolderError::Io {
        path: states_dir.to_owned(),
        error,
    })?;
    run_folder::write_atomic(&run.scene(), scene.to_toml().as_bytes())?;
    // The checkpoint of the loading last: its presence marks the share done.
    let mut files: Vec<_> = prepared_files(source, &records)
        .into_iter()
        .zip(prepared_files(run, &records))
        .collect();
    files.sort_by_key(|(from, _)| *from == source.loading_checkpoint());
    for (from, to) in files {
        if std::fs::hard_link(&from, &to).is_err() {
            std::fs::copy(&from, &to).map_err(|error| FolderError::Io { path: to, error })?;
        }
    }
    Ok(true)
}

/// The stored states of a run folder, as `RUN/states.json` lists them.
pub fn stored_states(run: &RunDir) -> Result<Vec<StateRecord>, StageError> {
    stored_states_of(run)
}

/// The stored states of `run` with their stress components `C` (`[f64; 6]`
/// for a 3D run).
pub fn stored_states_of<C: serde::de::DeserializeOwned>(
    run: &RunDir,
) -> Result<Vec<StateRecord<C>>, StageError> {
    Ok(run_folder::read_json(&run.states_json())?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stage_that_misses_equilibrium_says_so_in_words() {
        let mut scene = Scene::resolve("quick").unwrap();
        scene.packing.n = 50;
        scene.compaction.max_steps = 10;
        let err = compacted::<Two, 3>(&scene, &mut Stepper::new(Execution::Serial))
            .expect_err("ten steps do not compact a packing")
            .to_string();
        assert!(
            err.starts_with("compaction did not reach equilibrium: it reached its step cap after 10 steps (unbalanced-force ratio ")
                && err.contains("compaction.unbalanced_tol = 1e-4")
                && err.contains("raise compaction.max_steps (10)"),
            "{err}"
        );
        assert!(
            !err.contains("StageOutcome") && !err.contains("StepCap"),
            "{err}"
        );
    }
}
