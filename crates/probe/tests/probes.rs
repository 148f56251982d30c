//! The stress probes of `probe::probes` on their own: the task list and its
//! file names, the setup of each run against the scene's numbers, a
//! dynamic and a static probe of a rectangular lattice whose response is
//! solved by hand, the fall-back of a static probe that fails, the
//! resumption of a set, and the probe table and self-checks of a state
//! against results written by hand.

use dem_cell::{Assembly, Cell, Control, Servo, Target};
use dem_core::{ContactLaw, Discs, Execution, Friction, Params, Request, State, Stepper, Vec2};
use loading::StateRecord;
use loading::programme::servo_config;
use plasticity::Sym2;
use plasticity::flow::Compliance;
use probe::probes::{
    self, Job, Kind, ProbeResult, ProbeRow, Task, Twin, basic_checks, gather_state, read_result,
    run_jobs, run_task, setup, tasks,
};
use run_folder::RunDir;
use run_folder::{read_csv, write_json};
use scene::Scene;
use scene::{ElasticMethod, Inherited, ProbeMethod, StaticFallback};

/// Discs along each side of the lattice.
const SIDE: usize = 4;
/// The lattice's name as a stored state.
const STATE: &str = "lattice";

/// The `quick` scene cut down to the lattice: its disc count, the in-plane
/// ring at θ = 0°, 90°, 180°, 270° and the pole (five directions), one
/// doubled direction (θ = 0°) and the null probe.
fn scene() -> Scene {
    let mut s = Scene::resolve("quick").unwrap();
    s.packing.n = SIDE * SIDE;
    s.probes.rings = 1;
    s.probes.per_ring = 4;
    s.probes.pole = true;
    s.probes.homogeneity_directions = 1;
    s
}

/// A rectangular lattice of `SIDE × SIDE` equal discs of the scene's mean
/// radius `r`, each touching its four neighbours, at spacings `ax = 2r − δx`
/// and `ay = 2r − δy` in a periodic cell `SIDE·ax × SIDE·ay`, in the
/// scene's units. With `k_n = E·r`, each of the `SIDE²` contacts along x
/// carries `k_n·(2r − ax)` over a branch `ax`, so the Love–Weber stress is
/// `σxx = −k_n·(2r − ax)/ay` and `σyy = −k_n·(2r − ay)/ax` (compression
/// negative), about 1.2 and 0.8 times the scene's pressure.
struct Lattice {
    assembly: Assembly,
    ax: f64,
    ay: f64,
    r: f64,
    kn: f64,
}

fn lattice(scene: &Scene) -> Lattice {
    let r = scene.mean_radius();
    let kn = scene.contact.young * r;
    let p0 = scene.p0();
    let (dx, dy) = (1.2 * p0 * 2.0 * r / kn, 0.8 * p0 * 2.0 * r / kn);
    let (ax, ay) = (2.0 * r - dx, 2.0 * r - dy);
    let mut centres = Vec::new();
    for j in 0..SIDE {
        for i in 0..SIDE {
            centres.push(Vec2::new((i as f64 + 0.5) * ax, (j as f64 + 0.5) * ay));
        }
    }
    let discs = Discs::at_rest(&centres, &[r; SIDE * SIDE], scene.packing.density);
    let law = ContactLaw {
        young: scene.contact.young,
        stiffness_ratio: scene.contact.stiffness_ratio,
        friction: Friction::Coulomb(0.5),
    };
    let mut state = State::new(
        discs,
        Params {
            law,
            dt: 1.0,
            damping: 0.2,
            skin: 0.1 * r,
        },
    );
    state.params.dt = 0.1 * state.critical_time_step();
    let servo = Servo::new(
        [Control::StrainRate(0.0); 3],
        servo_config(scene, scene.servo.max_inertial, scene.probes.stress_tol),
    );
    let mut assembly = Assembly::new(
        state,
        Cell::rectangle(SIDE as f64 * ax, SIDE as f64 * ay),
        servo,
    );
    // One step measures the forces; nothing moves (the lattice is balanced).
    assembly
        .step(&mut Stepper::new(Execution::Serial), Request::ALL)
        .unwrap();
    Lattice {
        assembly,
        ax,
        ay,
        r,
        kn,
    }
}

impl Lattice {
    /// The lattice's strain under the stress `sigma` (diagonal), by hand:
    /// `σxx·ay' = −k_n·(2r − ax')` and `σyy·ax' = −k_n·(2r − ay')` are two
    /// linear equations in the new spacings, `k_n·ax' − σxx·ay' = 2r·k_n`
    /// and `−σyy·ax' + k_n·ay' = 2r·k_n`; the strain is `ax'/ax − 1`,
    /// `ay'/ay − 1`.
    fn strain_at(&self, sigma: &Sym2) -> [f64; 3] {
        let (k, b) = (self.kn, 2.0 * self.r * self.kn);
        let det = k * k - sigma.xx * sigma.yy;
        let ax = (b * k + sigma.xx * b) / det;
        let ay = (k * b + sigma.yy * b) / det;
        [ax / self.ax - 1.0, ay / self.ay - 1.0, 0.0]
    }

    /// Store the lattice as the run's one state.
    fn store(&self, run: &RunDir) -> StateRecord {
        let path = run.state(STATE);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        self.assembly.save(&path).unwrap();
        let sigma = self.assembly.stress().0;
        let record = StateRecord::of_stress(STATE, &sigma, self.kn);
        write_json(&run.states_json(), std::slice::from_ref(&record)).unwrap();
        record
    }
}

fn task(kind: Kind, direction: usize, twin: Twin) -> Task {
    Task {
        state: STATE.into(),
        kind,
        direction,
        twin,
    }
}

#[test]
fn the_tasks_of_a_state_are_its_directions_twins_doubles_and_null_in_order() {
    let s = scene();
    let record = StateRecord::of_stress(STATE, &Sym2::new(-1.2, -0.8, 0.0), 1.0);
    let list = tasks(&s, &[&record]);
    let mut want = Vec::new();
    for d in 0..5 {
        want.push(task(Kind::Direction, d, Twin::Total));
        want.push(task(Kind::Direction, d, Twin::Elastic));
    }
    want.push(task(Kind::Double, 0, Twin::Total));
    want.push(task(Kind::Null, 0, Twin::Total));
    assert_eq!(list, want);
    assert_eq!(scene::directions::runs_per_state(&s), 12);
    // Two states: the same list for each, one after the other.
    let other = StateRecord::of_stress("other", &Sym2::new(-1.0, -0.9, 0.0), 1.0);
    let two = tasks(&s, &[&record, &other]);
    assert_eq!(two.len(), 24);
    assert_eq!(two[12].state, "other");
    assert_eq!(two[..12], want[..]);
    // Without elastic twins (a static compliance instead), a subset of
    // directions, three doubled and no null probe.
    let mut t = scene();
    t.probes.elastic = ElasticMethod::Static;
    t.probes.directions = vec![1, 3, 4];
    t.probes.homogeneity_directions = 3;
    t.probes.null_probe = false;
    let list = tasks(&t, &[&record]);
    let want = vec![
        task(Kind::Direction, 1, Twin::Total),
        task(Kind::Direction, 3, Twin::Total),
        task(Kind::Direction, 4, Twin::Total),
        task(Kind::Double, 1, Twin::Total),
        task(Kind::Double, 3, Twin::Total),
        task(Kind::Double, 4, Twin::Total),
    ];
    assert_eq!(list, want);
    assert_eq!(scene::directions::runs_per_state(&t), 6);
    // Elastic twins asked for but not run dynamically: none in the count.
    t.probes.elastic_twin = false;
    t.probes.elastic = ElasticMethod::Dynamic;
    assert_eq!(scene::directions::runs_per_state(&t), 6);
    assert_eq!(tasks(&t, &[&record]).len(), 6);
}

#[test]
fn each_run_has_its_own_result_file() {
    assert_eq!(
        task(Kind::Direction, 7, Twin::Total).file_name(),
        "d0007-total.json"
    );
    assert_eq!(
        task(Kind::Direction, 150, Twin::Elastic).file_name(),
        "d0150-elastic.json"
    );
    assert_eq!(
        task(Kind::Double, 12, Twin::Total).file_name(),
        "h0012-total.json"
    );
    assert_eq!(
        task(Kind::Null, 0, Twin::Total).file_name(),
        "null-total.json"
    );
    let run = RunDir::new("/runs/a");
    assert_eq!(
        task(Kind::Double, 3, Twin::Total).result_path(&run),
        std::path::Path::new("/runs/a/probes/lattice/h0003-total.json")
    );
}

#[test]
fn the_probed_states_are_the_stored_ratios_or_the_scenes_list() {
    let mut s = scene();
    s.loading.stored_ratios = vec![0.15, 0.3];
    let records: Vec<StateRecord> = ["iso", "eta015", "eta030"]
        .iter()
        .map(|n| StateRecord::of_stress(n, &Sym2::new(-1.0, -1.0, 0.0), 1.0))
        .collect();
    let names = |s: &Scene| -> Vec<String> {
        probes::probed_states(s, &records)
            .iter()
            .map(|r| r.name.clone())
            .collect()
    };
    assert_eq!(names(&s), ["eta015", "eta030"]);
    s.probes.states = vec!["iso".into(), "eta030".into()];
    assert_eq!(names(&s), ["iso", "eta030"]);
}

#[test]
fn the_setup_of_a_run_is_the_scenes_increment_ramp_caps_and_numerics() {
    let s = scene();
    let l = lattice(&s);
    let a = &l.assembly;
    let sigma0 = a.stress().0;
    let p = sigma0.pressure();
    let size = s.probes.size * p;
    let h = std::f64::consts::FRAC_1_SQRT_2;
    // The frame by hand: d̂ = I/√2; ŝ the unit deviator, here (σxx more
    // compressive) [−1, 1, 0]/√2; q̂ the pure shear of sign σxx − σyy < 0.
    let directions = [
        Sym2::new(h, h, 0.0),
        Sym2::new(-h, h, 0.0),
        Sym2::new(-h, -h, 0.0),
        Sym2::new(h, -h, 0.0),
        Sym2::new(0.0, 0.0, -h),
    ];
    for (d, unit) in directions.iter().enumerate() {
        let got = setup(&s, &task(Kind::Direction, d, Twin::Total), a).unwrap();
        assert_eq!(got.sigma0, sigma0);
        let want = *unit * size;
        assert!(
            (got.target - want).norm() < 1e-12 * size,
            "direction {d}: {:?} against {want:?}",
            got.target
        );
        let double = setup(&s, &task(Kind::Double, d, Twin::Total), a).unwrap();
        assert!((double.target - want * 2.0).norm() < 1e-12 * size);
        // Each component ramps linearly from the state's stress to the
        // target over `ramp_steps`, from the state's step.
        let ends = [
            (sigma0.xx, want.xx),
            (sigma0.yy, want.yy),
            (sigma0.xy, want.xy),
        ];
        for (c, (from, inc)) in got.stage.controls.iter().zip(ends) {
            let Control::Stress(Target::Ramp {
                from: f,
                to,
                start,
                steps,
            }) = *c
            else {
                panic!("a probe ramps its stress: {c:?}");
            };
            assert_eq!(f, from);
            assert!((to - (from + inc)).abs() < 1e-12 * size);
            assert_eq!(start, a.state.step);
            assert_eq!(steps, s.probes.ramp_steps);
        }
        assert_eq!(got.stage.friction, s.friction.shearing.friction().unwrap());
        assert_eq!(got.stage.max_steps, s.probes.max_steps);
        assert_eq!(
            got.stage.min_steps,
            s.probes.ramp_steps + s.probes.hold_steps
        );
        assert_eq!(got.stage.unbalanced_tol, s.probes.unbalanced_tol);
        assert_eq!(got.stage.check_interval, s.probes.check_interval);
        assert_eq!(got.servo.stress_tol, s.probes.stress_tol);
        // `quick` sets the probes' own time step (half the critical one)
        // and damping (0.4), not those of the state.
        assert_eq!(got.dt, 0.5 * a.state.critical_time_step());
        assert_eq!(got.damping, 0.4);
    }
    // The elastic twin suppresses sliding.
    let twin = setup(&s, &task(Kind::Direction, 0, Twin::Elastic), a).unwrap();
    assert_eq!(twin.stage.friction, Friction::NoSliding);
    // The null probe holds the state's stress for four ramps, whatever its
    // equilibrium.
    let null = setup(&s, &task(Kind::Null, 0, Twin::Total), a).unwrap();
    assert_eq!(null.target, Sym2::new(0.0, 0.0, 0.0));
    assert_eq!(probes::null_steps(&s), 4 * s.probes.ramp_steps);
    assert_eq!(null.stage.max_steps, 4 * s.probes.ramp_steps);
    assert_eq!(null.stage.min_steps, 4 * s.probes.ramp_steps);
    assert_eq!(null.stage.unbalanced_tol, 0.0);
    // Following `[integration]`: the state's own step and damping; a
    // hold after the ramp lengthens the shortest probe.
    let mut t = scene();
    t.probes.hold_steps = 300;
    let held = setup(&t, &task(Kind::Direction, 0, Twin::Total), a).unwrap();
    assert_eq!(held.stage.min_steps, t.probes.ramp_steps + 300);
    t.probes.dt_safety = Inherited::INTEGRATION;
    t.probes.damping = Inherited::INTEGRATION;
    let own = setup(&t, &task(Kind::Direction, 0, Twin::Total), a).unwrap();
    assert_eq!(own.dt, a.state.params.dt);
    assert_eq!(own.damping, a.state.params.damping);
    // A cosine ramp has the same ends.
    t.probes.ramp_shape = scene::RampShape::Cosine;
    let cos = setup(&t, &task(Kind::Direction, 1, Twin::Total), a).unwrap();
    let Control::Stress(Target::CosineRamp {
        from, to, steps, ..
    }) = cos.stage.controls[1]
    else {
        panic!("{:?}", cos.stage.controls[1]);
    };
    assert_eq!(from, sigma0.yy);
    assert!((to - (sigma0.yy + h * size)).abs() < 1e-12 * size);
    assert_eq!(steps, t.probes.ramp_steps);
    // A direction outside the set is refused, naming it.
    let err = setup(&s, &task(Kind::Direction, 5, Twin::Total), a).unwrap_err();
    assert!(
        err.to_string().contains("direction 5 not in the set of 5"),
        "{err}"
    );
}

#[test]
fn an_isotropic_state_is_probed_in_the_frame_of_the_loading_to_come() {
    let s = scene();
    let tol = s.compaction.stress_tol;
    let iso = Sym2::new(-1.0, -1.0, 0.0);
    assert!(probes::is_isotropic(&iso, tol));
    // η below the tolerance is isotropic, η above it is not.
    let at = |eta: f64| Sym2::new(-1.0 - eta, -1.0 + eta, 0.0);
    assert!(probes::is_isotropic(&at(0.5 * tol), tol));
    assert!(!probes::is_isotropic(&at(2.0 * tol), tol));
    // A stress with no pressure has no ratio: it is taken as isotropic.
    assert!(probes::is_isotropic(&Sym2::new(1.0, -1.0, 0.0), tol));
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let b = probes::probe_basis(&at(0.5 * tol), &s).unwrap();
    let s_hat = b.tensor(&plasticity::Components::new(0.0, 1.0, 0.0));
    assert!((s_hat - Sym2::new(h, -h, 0.0)).norm() < 1e-15, "{s_hat:?}");
    // Beyond the tolerance, the state's own deviator: here σxx is the more
    // compressive, so ŝ points the other way.
    let b = probes::probe_basis(&at(2.0 * tol), &s).unwrap();
    let s_hat = b.tensor(&plasticity::Components::new(0.0, 1.0, 0.0));
    assert!((s_hat - Sym2::new(-h, h, 0.0)).norm() < 1e-12, "{s_hat:?}");
}

/// The largest component of `a − b` relative to the largest of `b`.
fn relative(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (0..3).fold(0.0f64, |m, k| m.max((a[k] - b[k]).abs())) / scale
}

/// The stress `a + b` of two tensors as `[xx, yy, xy]`.
fn sum(a: &[f64; 3], b: &[f64; 3]) -> Sym2 {
    Sym2::from_array(*a) + Sym2::from_array(*b)
}

#[test]
fn a_dynamic_probe_of_the_lattice_gives_its_strain_by_hand() {
    // The in-plane directions: the pole shears the lattice, whose response
    // has no hand value here.
    let mut s = scene();
    s.probes.directions = vec![0, 1, 2, 3];
    let l = lattice(&s);
    let tmp = tempfile::tempdir().unwrap();
    let run = RunDir::new(tmp.path());
    let record = l.store(&run);
    let list = tasks(&s, &[&record]);
    // A result already on disk is not run again: the marker survives.
    let null = task(Kind::Null, 0, Twin::Total);
    let mut marker = run_task(&s, &run, &null).unwrap();
    marker.steps = 123_456;
    write_json(&null.result_path(&run), &marker).unwrap();
    let jobs: Vec<Job<'_>> = list
        .iter()
        .map(|t| Job {
            scene: &s,
            run: &run,
            task: t,
        })
        .collect();
    assert_eq!(run_jobs(&s, &jobs).unwrap(), list.len() - 1);
    assert_eq!(read_result(&run, &null).unwrap().steps, 123_456);
    assert_eq!(run_jobs(&s, &jobs).unwrap(), 0, "all done");
    let p = record.p;
    for t in &list {
        let r = read_result(&run, t).unwrap();
        assert_eq!(&r.task, t);
        assert!(r.converged, "{t:?}: {r:?}");
        assert_eq!(r.statics, None);
        assert_eq!(r.sigma0, record.sigma);
        // The target is reached within the servo's tolerance.
        for k in 0..3 {
            assert!(
                (r.dsigma[k] - r.target[k]).abs() <= s.probes.stress_tol * p,
                "{t:?}: {:?} against {:?}",
                r.dsigma,
                r.target
            );
        }
        if t.kind != Kind::Null {
            assert!(r.steps >= s.probes.ramp_steps + s.probes.hold_steps);
            assert!(r.stress_error <= s.probes.stress_tol, "{r:?}");
        }
    }
    // The strain of every probe (and of the doubled one) is the lattice's
    // at the stress it reached. The lattice is balanced at every step, so
    // the equilibrium test passes at its first chance, the end of the ramp
    // (`hold_steps = 0`), while the cell still moves at the ramp's rate:
    // the strain is then one step past the stress measured before the
    // step's move, 1/ramp_steps of the increment too large (6.7e-4 here,
    // measured for every direction and size).
    let one_step = 1.0 / s.probes.ramp_steps as f64;
    for t in list.iter().filter(|t| t.kind != Kind::Null) {
        let r = read_result(&run, t).unwrap();
        let want = l.strain_at(&sum(&r.sigma0, &r.dsigma));
        assert!(
            relative(&r.deps, &want) < 1.5 * one_step,
            "{t:?}: {:?} against {want:?}",
            r.deps
        );
    }
    // The table: no contact slides, so the plastic strain is the
    // difference of two equal runs; the self-checks see a linear response
    // and no drift.
    let rows = gather_state(&s, &run, STATE, None).unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let total = [r.deps_xx, r.deps_yy, r.deps_xy];
        let dp = r.plastic_strain().unwrap();
        let scale = total.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(dp.iter().all(|v| v.abs() < 1e-6 * scale), "{r:?}");
    }
    let checks = basic_checks(&s, &run, STATE, &rows).unwrap();
    let ratio = checks.homogeneity_ratio.unwrap();
    assert!((ratio - 1.0).abs() < 0.02, "{ratio}");
    assert!(checks.null_drift_ratio.unwrap() < 1e-6, "{checks:?}");
    assert_eq!(checks.null_steps, Some(123_456));
    assert_eq!((checks.n_probes, checks.n_converged), (4, 4));
}

#[test]
fn a_static_probe_of_the_lattice_gives_its_strain_by_hand_and_a_failed_one_falls_back() {
    let mut s = scene();
    s.probes.method = ProbeMethod::Static;
    let l = lattice(&s);
    let tmp = tempfile::tempdir().unwrap();
    let run = RunDir::new(tmp.path());
    let record = l.store(&run);
    for d in 0..4 {
        let r = run_task(&s, &run, &task(Kind::Direction, d, Twin::Total)).unwrap();
        let st = r.statics.as_ref().expect("a static probe says how it went");
        assert!(r.converged && st.outcome.converged(), "{r:?}");
        assert!(!st.fell_back);
        assert_eq!(r.steps, 0);
        assert_eq!(r.unbalanced, None);
        assert_eq!((st.sliding, st.opening), (0, 0));
        assert!(st.passes >= 1 && st.factorisations >= 1, "{st:?}");
        // The solve reaches its target far within the servo's tolerance,
        // and its error is the largest component missed over the pressure.
        let miss = (0..3).fold(0.0f64, |m, k| m.max((r.dsigma[k] - r.target[k]).abs()));
        assert_eq!(r.stress_error, miss / record.p);
        assert!(
            r.stress_error < 1e-3 * s.probes.stress_tol,
            "{}",
            r.stress_error
        );
        let want = l.strain_at(&sum(&r.sigma0, &r.dsigma));
        // The sub-increments follow the lattice's geometry: 6e-12 measured.
        assert!(
            relative(&r.deps, &want) < 1e-9,
            "direction {d}: {:?} against {want:?}",
            r.deps
        );
    }
    // The elastic twin of a static scene is still a dynamic run.
    let twin = run_task(&s, &run, &task(Kind::Direction, 0, Twin::Elastic)).unwrap();
    assert!(twin.statics.is_none() && twin.steps > 0);
    // An increment that takes the lattice out of compression (along +d̂,
    // 1.5 times the pressure in each normal component) opens every
    // contact: the static solve fails and is flagged, and with
    // `static_unstable = "dynamic"` the probe is run dynamically instead.
    s.probes.size = 1.5 * std::f64::consts::SQRT_2;
    let open = task(Kind::Direction, 0, Twin::Total);
    let flagged = run_task(&s, &run, &open).unwrap();
    let st = flagged.statics.clone().unwrap();
    assert!(!flagged.converged && !st.outcome.converged(), "{flagged:?}");
    assert!(!st.fell_back && flagged.steps == 0);
    s.probes.static_unstable = StaticFallback::Dynamic;
    s.probes.max_steps = 20_000;
    let fell = run_task(&s, &run, &open).unwrap();
    let fst = fell.statics.clone().unwrap();
    assert!(fst.fell_back, "{fell:?}");
    assert_eq!(fst.outcome, st.outcome);
    assert!(fell.steps > 0, "run dynamically: {fell:?}");
    assert_ne!(fell.deps, flagged.deps);
    assert_eq!(fell.sigma0, record.sigma);
    // The scene's sub-increments and friction reach the solve. The y
    // contacts open where σyy reaches zero, 0.8/1.5 = 0.533 of the
    // increment, and the x contacts at 1.2/1.5 = 0.8: with 8 sub-increments
    // the solve fails in one of sub-increments 4 to 6 (from 0), with the
    // default 4 in 2 or 3.
    let failed = |substeps: usize| {
        let mut e = s.clone();
        e.probes.static_substeps = substeps;
        let r = run_task(&e, &run, &open).unwrap();
        r.statics.unwrap().failed_substep.unwrap()
    };
    assert!((2..=3).contains(&failed(4)), "{}", failed(4));
    assert!((4..=6).contains(&failed(8)), "{}", failed(8));
    // The pole shears the lattice by 1e-2·p/√2, carried by tangential
    // forces of about 0.007/1.2 = 0.006 of the normal ones: with μ = 0.003
    // contacts slide, with the scene's μ = 0.577 none does.
    let pole = task(Kind::Direction, 4, Twin::Total);
    let mut e = scene();
    e.probes.method = ProbeMethod::Static;
    let sliding = |e: &Scene| run_task(e, &run, &pole).unwrap().statics.unwrap().sliding;
    assert_eq!(sliding(&e), 0);
    e.friction.shearing = scene::Mu::Value(0.003);
    assert!(sliding(&e) > 0);
}

/// A result written by hand: the given strains, converged unless `fails`.
fn result(t: Task, dsigma: [f64; 3], deps: [f64; 3], steps: u64, fails: bool) -> ProbeResult {
    ProbeResult {
        task: t,
        sigma0: [-1.2, -0.8, 0.0],
        target: dsigma,
        dsigma,
        deps,
        steps,
        converged: !fails,
        unbalanced: Some(1e-5),
        stress_error: 1e-5,
        statics: None,
    }
}

#[test]
fn the_table_and_the_self_checks_of_a_state_are_those_of_its_results() {
    let s = scene();
    let tmp = tempfile::tempdir().unwrap();
    let run = RunDir::new(tmp.path());
    let sigma = Sym2::new(-1.2, -0.8, 0.0);
    write_json(
        &run.states_json(),
        &[StateRecord::of_stress(STATE, &sigma, 1.0)],
    )
    .unwrap();
    // Direction d: dσ = (d + 1)·[1, 2, 3]·1e-3, a total strain of norm
    // 5·(d + 1)e-4, an elastic one of a third of it; the twin of direction
    // 3 did not converge.
    let ds = |d: usize| [1e-3, 2e-3, 3e-3].map(|v| v * (d + 1) as f64);
    let total = |d: usize| [3e-4, -4e-4, 0.0].map(|v| v * (d + 1) as f64);
    let elastic = |d: usize| total(d).map(|v| v / 3.0);
    for d in 0..5 {
        let t = task(Kind::Direction, d, Twin::Total);
        let e = task(Kind::Direction, d, Twin::Elastic);
        let steps = [700, 300, 900, 500, 100][d];
        write_json(
            &t.result_path(&run),
            &result(t.clone(), ds(d), total(d), steps, false),
        )
        .unwrap();
        let mut twin = result(
            e.clone(),
            ds(d).map(|v| 0.5 * v),
            elastic(d),
            2 * steps,
            d == 3,
        );
        twin.sigma0 = [0.0; 3];
        write_json(&e.result_path(&run), &twin).unwrap();
    }
    // The doubled direction 0: 2.2 times its strain; the null probe: a
    // drift of 1e-6 in xx alone.
    let h = task(Kind::Double, 0, Twin::Total);
    let double = [6.6e-4, -8.8e-4, 0.0];
    write_json(
        &h.result_path(&run),
        &result(h.clone(), ds(0), double, 1, false),
    )
    .unwrap();
    let n = task(Kind::Null, 0, Twin::Total);
    write_json(
        &n.result_path(&run),
        &result(n.clone(), [0.0; 3], [1e-6, 0.0, 0.0], 6000, false),
    )
    .unwrap();

    let rows = gather_state(&s, &run, STATE, None).unwrap();
    let written: Vec<ProbeRow> = read_csv(&run.probe_csv(STATE)).unwrap();
    assert_eq!(written, rows);
    let h2 = std::f64::consts::FRAC_1_SQRT_2;
    // On the state's frame, by hand: a:d̂ = (axx + ayy)/√2,
    // a:ŝ = (ayy − axx)/√2, a:q̂ = −√2·axy (σxx < σyy).
    let frame = |a: [f64; 3]| [(a[0] + a[1]) * h2, (a[1] - a[0]) * h2, -2f64.sqrt() * a[2]];
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1e-3);
    let dirs = scene::directions::all(&s.probes);
    for (d, r) in rows.iter().enumerate() {
        assert_eq!(r.index, d);
        assert_eq!(r.ring, dirs[d].ring);
        assert_eq!(
            (r.elevation_deg, r.azimuth_deg),
            (dirs[d].elevation_deg, dirs[d].azimuth_deg)
        );
        assert_eq!([r.dsig_xx, r.dsig_yy, r.dsig_xy], ds(d));
        assert_eq!(
            [r.target_dsig_xx, r.target_dsig_yy, r.target_dsig_xy],
            ds(d)
        );
        assert_eq!([r.deps_xx, r.deps_yy, r.deps_xy], total(d));
        assert_eq!(r.elastic_strain(), Some(elastic(d)));
        let dp = r.plastic_strain().unwrap();
        for k in 0..3 {
            assert!(close(dp[k], total(d)[k] - elastic(d)[k]), "{dp:?}");
        }
        assert_eq!(
            [r.dsig_e_xx, r.dsig_e_yy, r.dsig_e_xy],
            ds(d).map(|v| Some(0.5 * v))
        );
        let steps = [700, 300, 900, 500, 100][d];
        assert_eq!((r.steps, r.steps_elastic), (steps, Some(2 * steps)));
        assert_eq!(r.converged_elastic, Some(d != 3));
        assert_eq!(r.converged_all(), d != 3);
        let f = [
            (r.dsig_d, frame(ds(d))[0]),
            (r.dsig_s, frame(ds(d))[1]),
            (r.dsig_q, frame(ds(d))[2]),
            (r.deps_d, frame(total(d))[0]),
            (r.deps_s, frame(total(d))[1]),
            (r.deps_q, frame(total(d))[2]),
            (r.deps_p_d, frame(dp)[0]),
            (r.deps_p_s, frame(dp)[1]),
            (r.deps_p_q, frame(dp)[2]),
        ];
        for (got, want) in f {
            assert!(
                close(got.unwrap(), want),
                "direction {d}: {got:?} against {want}"
            );
        }
    }
    // The self-checks: the doubled probe's strain over twice the single
    // one's, 2.2/2; the null strain over the median of 5, 10, 15, 20 and
    // 25e-4 (15e-4); the median of the steps 100 … 900 (500); four of the
    // five converged with their twins.
    let c = basic_checks(&s, &run, STATE, &rows).unwrap();
    assert!((c.homogeneity_ratio.unwrap() - 1.1).abs() < 1e-12, "{c:?}");
    assert!(
        (c.null_drift_ratio.unwrap() - 1e-6 / 15e-4).abs() < 1e-15,
        "{c:?}"
    );
    assert_eq!(c.null_steps, Some(6000));
    assert_eq!(c.median_steps, 500);
    assert_eq!((c.n_probes, c.n_converged), (5, 4));
    // The median is the upper one of an even count: without the last row,
    // that of 5, 10, 15 and 20e-4 is 15e-4 and of the steps 300, 500, 700,
    // 900 is 700.
    let c4 = basic_checks(&s, &run, STATE, &rows[..4]).unwrap();
    assert!(
        (c4.null_drift_ratio.unwrap() - 1e-6 / 15e-4).abs() < 1e-15,
        "{c4:?}"
    );
    assert_eq!(c4.median_steps, 700);
    // Without the doubled direction's single probe, no ratio.
    let c1 = basic_checks(&s, &run, STATE, &rows[1..]).unwrap();
    assert_eq!(c1.homogeneity_ratio, None);
    // Two doubled directions, 0 and 2 (every 5/2-th of the five): the mean
    // of their ratios, 1.1 and 1.3.
    let mut two = scene();
    two.probes.homogeneity_directions = 2;
    let second = task(Kind::Double, 2, Twin::Total);
    let double2 = total(2).map(|v| 2.6 * v);
    write_json(
        &second.result_path(&run),
        &result(second.clone(), ds(2), double2, 1, false),
    )
    .unwrap();
    let c2 = basic_checks(&two, &run, STATE, &rows).unwrap();
    assert!(
        (c2.homogeneity_ratio.unwrap() - 1.2).abs() < 1e-12,
        "{c2:?}"
    );
    // Strains of zero divide nothing: a single probe of no strain gives no
    // ratio, a median of none no drift.
    let mut still = rows.clone();
    for r in &mut still {
        (r.deps_xx, r.deps_yy, r.deps_xy) = (0.0, 0.0, 0.0);
    }
    let cz = basic_checks(&s, &run, STATE, &still).unwrap();
    assert_eq!((cz.homogeneity_ratio, cz.null_drift_ratio), (None, None));
    assert_eq!(cz.null_steps, Some(6000));
    // Without doubled directions or a null probe, neither check.
    let mut bare = scene();
    bare.probes.homogeneity_directions = 0;
    bare.probes.null_probe = false;
    let c0 = basic_checks(&bare, &run, STATE, &rows).unwrap();
    assert_eq!(
        (c0.homogeneity_ratio, c0.null_drift_ratio, c0.null_steps),
        (None, None, None)
    );

    // With a static compliance, the elastic strain is C:dσ of the achieved
    // increment and there is no twin: C = diag(2, 3, 5) in Mandel
    // components gives [2·dσxx, 3·dσyy, 5·dσxy].
    let mut st = scene();
    st.probes.elastic = ElasticMethod::Static;
    let c = Compliance::new([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 5.0]]);
    let rows = gather_state(&st, &run, STATE, Some(&c)).unwrap();
    for (d, r) in rows.iter().enumerate() {
        let e = r.elastic_strain().unwrap();
        let want = [2.0 * ds(d)[0], 3.0 * ds(d)[1], 5.0 * ds(d)[2]];
        for k in 0..3 {
            assert!((e[k] - want[k]).abs() < 1e-15, "{e:?} against {want:?}");
        }
        assert_eq!(
            (r.dsig_e_xx, r.steps_elastic, r.converged_elastic),
            (None, None, None)
        );
        assert!(r.converged_all());
    }
    // A state that `states.json` does not have is named.
    let err = gather_state(&s, &run, "eta099", None).unwrap_err();
    assert!(err.to_string().contains("no state eta099"), "{err}");
    // A result that is missing is named by its file.
    std::fs::remove_file(task(Kind::Direction, 2, Twin::Elastic).result_path(&run)).unwrap();
    let err = gather_state(&s, &run, STATE, None).unwrap_err();
    assert!(err.to_string().contains("d0002-elastic.json"), "{err}");
}
