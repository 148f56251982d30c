//! A coaxial state (η = 0.3, σxy = 0) of a real 1,000-disc packing probed
//! over the whole sphere of stress directions: what the study exists to
//! show (plastic strain out of the plane of the stress, and in it, under a
//! pure rotation of the principal axes), and the mirror symmetry on which
//! its rule for `dσ_q < 0` rests.
//!
//! About 8 s on two cores: prepare, 14 directions × 2 twins, a null probe.

use calib::FitRow;
use dem_cell::Assembly;
use dem_core::{Mat2, TrackedPair, Vec2};
use plasticity::{Components, StressBasis, Sym2};
use probe::probes::{self, Kind, ProbeRow, Task, Twin};
use run_folder::RunDir;
use run_folder::read_csv;
use scene::Scene;
use std::path::Path;
use std::sync::OnceLock;

use crate::common;

struct Fixture {
    scene: Scene,
    run: RunDir,
    basis: StressBasis,
    rows: Vec<ProbeRow>,
    fit: FitRow,
    /// `|dε|` of the null probe: how far the state drifts in a probe's time.
    drift: f64,
}

/// One packing of 1,000 discs (seed 7), stored at η = 0.3, probed on the
/// rings φ = 0°, ±45° (four azimuths each) and at both poles.
fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let mut scene = common::small_scene("sphere", 1000, &[0.3]);
        scene.probes.full_sphere = true;
        scene.probes.homogeneity_directions = 0;
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("coaxial-state");
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).unwrap();
        let file = common::write_scene(&root, &scene);
        let loaded = scene::load_scene(file.to_str().unwrap()).unwrap();
        let run = RunDir::new(root.join("run"));
        study::stages::prepare(&loaded, &run).unwrap();
        common::probe(&run).unwrap();
        let (fits, _) = study::stages::fit(&run).unwrap();
        let states = loading::stored_states(&run).unwrap();
        let state = states.iter().find(|s| s.name == "eta030").unwrap();
        let sigma = Sym2::from_array(state.sigma);
        assert!(sigma.xy.abs() < 1e-6 * sigma.norm(), "coaxial: {sigma:?}");
        let null = probes::read_result(&run, &task(Kind::Null, 0, Twin::Total)).unwrap();
        Fixture {
            basis: StressBasis::of(&sigma).unwrap(),
            rows: read_csv(&run.probe_csv("eta030")).unwrap(),
            fit: fits.into_iter().next().unwrap(),
            drift: Sym2::from_array(null.deps).norm(),
            scene: loaded.scene,
            run,
        }
    })
}

fn task(kind: Kind, direction: usize, twin: Twin) -> Task {
    Task {
        state: "eta030".into(),
        kind,
        direction,
        twin,
    }
}

impl Fixture {
    fn row(&self, elevation: f64, azimuth: f64) -> &ProbeRow {
        self.rows
            .iter()
            .find(|r| r.elevation_deg == elevation && r.azimuth_deg == azimuth)
            .unwrap_or_else(|| panic!("no probe at φ = {elevation}, θ = {azimuth}"))
    }

    /// Plastic strain of a probe in the frame `(d̂, ŝ, q̂)`.
    fn plastic(&self, r: &ProbeRow) -> Components {
        self.basis
            .components(&plasticity::Sym2::from_array(r.plastic_strain().unwrap()))
    }

    /// The probes that load (plastic strain above a tenth of the largest),
    /// with elevation `φ > 0`, and their mirror images `(−φ, θ)`.
    fn mirror_pairs(&self) -> Vec<(&ProbeRow, &ProbeRow)> {
        let largest = self
            .rows
            .iter()
            .map(|r| self.plastic(r).norm())
            .fold(0.0, f64::max);
        self.rows
            .iter()
            .filter(|r| r.elevation_deg > 0.0)
            .map(|r| (r, self.row(-r.elevation_deg, r.azimuth_deg)))
            .filter(|(a, b)| {
                self.plastic(a).norm() > 0.1 * largest || self.plastic(b).norm() > 0.1 * largest
            })
            .collect()
    }

    /// The packing's own departure from mirror symmetry: over the loading
    /// mirror pairs, the largest of |odd part|/|even part| of the in-plane
    /// plastic strain and |even part|/|odd part| of the out-of-plane one
    /// (0 for an exactly mirror-symmetric response; a response of the wrong
    /// parity gives more than 1).
    fn mirror_departure(&self) -> f64 {
        self.mirror_pairs()
            .iter()
            .map(|(a, b)| {
                let (p, m) = (self.plastic(a), self.plastic(b));
                let even = (p + m) * 0.5;
                let odd = (p - m) * 0.5;
                let in_plane = odd.in_plane().norm() / even.in_plane().norm();
                let out = even.q.abs() / odd.q.abs();
                in_plane.max(out)
            })
            .fold(0.0, f64::max)
    }
}

#[test]
fn the_pole_rotates_the_axes_and_strains_plastically_in_and_out_of_plane() {
    // The study's main result. A pure rotation of the principal stress axes
    // (the pole, dσ along q̂ only) strains the packing plastically out of the
    // plane of the stress, with the sign of dσ_q (K2 > 0), and also in it,
    // along N̂1 (M̂1 has a q̂ component); both far above the drift of the
    // state over a probe's time, the run's noise floor.
    let f = fixture();
    let n1 = Components::new(f.fit.n1[0], f.fit.n1[1], f.fit.n1[2]);
    let pole = f.plastic(f.row(90.0, 0.0));
    assert!(
        pole.q > 20.0 * f.drift,
        "out of plane {pole:?}, drift {:e}",
        f.drift
    );
    assert!(
        pole.in_plane().norm() > 20.0 * f.drift,
        "in plane {pole:?}, drift {:e}",
        f.drift
    );
    assert!(
        pole.in_plane().dot(&n1) > 0.99 * pole.in_plane().norm(),
        "{pole:?} vs N̂1 {n1:?}"
    );
    // K2 and K2/K1 positive with their whole bootstrap intervals.
    let [lo, _] = f.fit.k2_kbar_ci.unwrap();
    assert!(
        lo > 0.0,
        "K2·k̄ = {} in {:?}",
        f.fit.k2_kbar,
        f.fit.k2_kbar_ci
    );
    assert!(
        f.fit.k2_over_k1_ci.unwrap()[0] > 0.0,
        "{:?}",
        f.fit.k2_over_k1_ci
    );
    assert!(
        f.fit.m1[2] > 0.0,
        "M̂1 couples q̂ into the plane: {:?}",
        f.fit.m1
    );
}

#[test]
fn in_plane_probes_give_no_out_of_plane_plastic_strain() {
    // At a coaxial state an in-plane increment is its own mirror image, so a
    // mirror-symmetric material answers it with no out-of-plane strain. A
    // finite packing is mirror symmetric only statistically; its departure
    // shows on the mirror pairs of the same run (the even part of their
    // out-of-plane response, the odd part of their in-plane one), and the
    // in-plane probes must stay within it. A frame or sign error mixing q̂
    // into the plane would give a ratio near 1.
    let f = fixture();
    let departure = f.mirror_departure();
    assert!(departure < 0.5, "mirror departure {departure}");
    let loading: Vec<&ProbeRow> = f
        .rows
        .iter()
        .filter(|r| r.elevation_deg == 0.0 && f.plastic(r).s > 0.0)
        .filter(|r| f.plastic(r).norm() > 0.2 * f.plastic(f.row(0.0, 90.0)).norm())
        .collect();
    assert!(
        loading.len() >= 2,
        "{} loading in-plane probes",
        loading.len()
    );
    for r in loading {
        let dp = f.plastic(r);
        let ratio = dp.q.abs() / dp.in_plane().norm();
        assert!(
            ratio < departure,
            "θ = {}: |dε_p,q|/|dε_p,p| = {ratio:.3}, the packing's mirror departure {departure:.3}",
            r.azimuth_deg
        );
    }
}

#[test]
fn plastic_strains_collapse_on_one_in_plane_direction() {
    // Whatever the direction of a loading increment, its in-plane plastic
    // strain points along N̂1 (one mechanism): every loading probe within
    // a few degrees of it, and almost all of the in-plane plastic strain on
    // the line.
    let f = fixture();
    let n1 = Components::new(f.fit.n1[0], f.fit.n1[1], 0.0);
    let largest = f
        .rows
        .iter()
        .map(|r| f.plastic(r).in_plane().norm())
        .fold(0.0, f64::max);
    let mut checked = 0;
    for r in &f.rows {
        let p = f.plastic(r).in_plane();
        if p.norm() > 0.1 * largest {
            checked += 1;
            let sin = (p.d * n1.s - p.s * n1.d).abs() / p.norm();
            assert!(
                sin < 0.1 && p.dot(&n1) > 0.0,
                "φ = {}, θ = {}: in-plane plastic strain {p:?} {:.1}° off N̂1 {n1:?}",
                r.elevation_deg,
                r.azimuth_deg,
                sin.asin().to_degrees()
            );
        }
    }
    assert!(checked >= 6, "{checked} loading probes");
    let line = f.fit.n1_line_fraction;
    assert!(line > 0.99, "fraction on the N̂1 line {line}");
}

#[test]
fn the_lower_half_of_the_sphere_mirrors_the_upper_half() {
    // dσ_q → −dσ_q: the in-plane plastic strain keeps its direction and its
    // size (even), the out-of-plane one changes sign (odd). The packing
    // departs from this by its own sampling asymmetry: over five packings of
    // 1,000 discs (seeds 1–4 and 7) the departure measured as in
    // `mirror_departure` is at most 0.29 (this fixture with `scene.seed`
    // set to each); the bound 0.5 leaves room for other packings while a
    // response of the wrong parity gives more than 1.
    let f = fixture();
    let pairs = f.mirror_pairs();
    assert!(pairs.len() >= 3, "{} loading mirror pairs", pairs.len());
    for (a, b) in pairs {
        let (p, m) = (f.plastic(a), f.plastic(b));
        let (pp, mp) = (p.in_plane(), m.in_plane());
        let cos = pp.dot(&mp) / (pp.norm() * mp.norm());
        assert!(
            cos > 0.99,
            "φ = ±{}, θ = {}: in-plane {pp:?} vs {mp:?}",
            a.elevation_deg,
            a.azimuth_deg
        );
        assert!(
            p.q > 0.0 && m.q < 0.0,
            "out-of-plane parts {} and {}",
            p.q,
            m.q
        );
        let odd = (pp - mp).norm() / (pp + mp).norm();
        let even = (p.q + m.q).abs() / (p.q - m.q).abs();
        assert!(
            odd < 0.5 && even < 0.5,
            "φ = ±{}, θ = {}: odd in-plane part {odd:.2}, even out-of-plane part {even:.2}",
            a.elevation_deg,
            a.azimuth_deg
        );
    }
}

/// The mirror image `x → −x` of an assembly: positions, velocities, spins,
/// cell and contact histories reflected. The cell `H` becomes `R·H·R`
/// (`R = diag(−1, 1)`, so that its area keeps its sign), which turns the
/// image offset `[i, j]` of a pair into `[−i, j]`; a tangential force along
/// `t = e_z × n` changes sign, since a reflection turns `e_z × n` into
/// `−e_z × (R·n)`. The servo starts afresh (its estimates are remade at the
/// first step).
fn mirrored(a: &Assembly) -> Assembly {
    let reflect = |v: Vec2| Vec2::new(-v.x, v.y);
    let conj = |h: Mat2| Mat2::new(h.xx, -h.xy, -h.yx, h.yy);
    let mut m = a.clone();
    let d = &mut m.state.discs;
    for i in 0..d.len() {
        d.pos[i] = reflect(d.pos[i]);
        d.vel[i] = reflect(d.vel[i]);
        d.force[i] = reflect(d.force[i]);
        d.spin[i] = -d.spin[i];
        d.angle[i] = -d.angle[i];
        d.torque[i] = -d.torque[i];
    }
    m.cell.h = conj(m.cell.h);
    m.cell.l = conj(m.cell.l);
    m.reference = conj(m.reference);
    let c = &mut m.state.contacts;
    let pairs = (0..c.len())
        .map(|k| {
            let p = c.pair(k);
            TrackedPair {
                image: [-p.image[0], p.image[1]],
                ft: -p.ft,
                ..p
            }
        })
        .collect();
    c.set_pairs(pairs);
    m.servo = dem_cell::Servo::new(m.servo.controls, m.servo.config);
    m
}

#[test]
fn the_mirror_image_of_a_state_answers_with_the_mirror_image() {
    // The rule for dσ_q < 0 takes the mirror image of the probed half. In the
    // DEM that rests on the engine, the servo and the probe being blind to
    // handedness: probing the mirror image of a stored state with the
    // mirror image of an increment must give the mirror image of the
    // response. Checked on the real code path (`run_task`) for both poles
    // and a ±45° pair, total and elastic twins. (Equal bit for bit in
    // practice; the tolerance only allows for summation order.)
    let f = fixture();
    let original = Assembly::load(&f.run.state("eta030")).unwrap();
    let copy = |name: &str, a: &Assembly| {
        let root = f.run.root().with_file_name(name);
        let _ = std::fs::remove_dir_all(&root);
        for file in ["scene.toml", "states.json"] {
            std::fs::create_dir_all(&root).unwrap();
            std::fs::copy(f.run.root().join(file), root.join(file)).unwrap();
        }
        let run = RunDir::new(root);
        std::fs::create_dir_all(run.state("eta030").parent().unwrap()).unwrap();
        a.save(&run.state("eta030")).unwrap();
        run
    };
    // Both start from the same footing: a fresh servo and a fresh pair list.
    let mut plain = original.clone();
    plain.servo = dem_cell::Servo::new(plain.servo.controls, plain.servo.config);
    plain.state.contacts.invalidate();
    let (a, b) = (copy("plain", &plain), copy("mirror", &mirrored(&original)));
    let index = |phi: f64, theta: f64| f.row(phi, theta).index;
    for (up, down) in [
        (index(90.0, 0.0), index(-90.0, 0.0)),
        (index(45.0, 90.0), index(-45.0, 90.0)),
        (index(-45.0, 90.0), index(45.0, 90.0)),
    ] {
        for twin in [Twin::Total, Twin::Elastic] {
            // In the mirrored frame q̂ turns into −R·q̂·R, so the mirror image
            // of direction (φ, θ) is direction (−φ, θ) there.
            let r = probes::run_task(&f.scene, &a, &task(Kind::Direction, up, twin)).unwrap();
            let m = probes::run_task(&f.scene, &b, &task(Kind::Direction, down, twin)).unwrap();
            assert_eq!((r.steps, r.converged), (m.steps, m.converged));
            for (x, y) in [(r.deps, m.deps), (r.dsigma, m.dsigma)] {
                let (x, y) = (Sym2::from_array(x), Sym2::from_array(y).mirrored());
                assert!(
                    (x - y).norm() <= 1e-12 * x.norm(),
                    "direction {up} ({twin:?}): {x:?} vs mirrored {y:?}"
                );
            }
        }
    }
    // The check can fail: the response to the unreflected increment differs.
    let r = probes::run_task(
        &f.scene,
        &a,
        &task(Kind::Direction, index(90.0, 0.0), Twin::Total),
    )
    .unwrap();
    let same = probes::run_task(
        &f.scene,
        &b,
        &task(Kind::Direction, index(90.0, 0.0), Twin::Total),
    )
    .unwrap();
    let (x, y) = (
        Sym2::from_array(r.deps),
        Sym2::from_array(same.deps).mirrored(),
    );
    assert!((x - y).norm() > 1e-3 * x.norm(), "{x:?} vs {y:?}");
}

/// The assembly turned counter-clockwise as a rigid body by the rotation
/// `q`: positions, velocities, forces and the cell `H → Q·H` (so that every
/// image offset stays), its velocity gradient and reference `Q·L·Qᵀ` and
/// `Q·H_ref`. In 2D the tangential force along `t = e_z × n` and the spins
/// are unchanged by a rotation, and so is every pair with its image. The
/// servo starts afresh.
fn rotated(a: &Assembly, q: Mat2) -> Assembly {
    let mut m = a.clone();
    let d = &mut m.state.discs;
    for i in 0..d.len() {
        d.pos[i] = q.apply(d.pos[i]);
        d.vel[i] = q.apply(d.vel[i]);
        d.force[i] = q.apply(d.force[i]);
    }
    m.cell.h = q.mul_mat(&m.cell.h);
    m.cell.l = q.mul_mat(&m.cell.l).mul_mat(&q.transpose());
    m.reference = q.mul_mat(&m.reference);
    m.servo = dem_cell::Servo::new(m.servo.controls, m.servo.config);
    m
}

fn rotation(theta: f64) -> Mat2 {
    let (s, c) = theta.sin_cos();
    Mat2::new(c, -s, s, c)
}

#[test]
fn the_rotated_state_answers_with_the_rotated_response() {
    // Nothing in the contact law, the cell, the servo or the probe has a
    // preferred direction. Cundall's local damping has one: it acts on each
    // Cartesian component of a disc's acceleration apart (as in YADE), so
    // the path to equilibrium depends on how the packing sits in the axes,
    // and a probe ends anywhere within its equilibrium tolerance
    // (`probes.unbalanced_tol = 1e-4`) of the end state. Measured here:
    // - turned by exactly 90° (no rounding: x → −y, y → x), where the
    //   damping is the same, the responses agree to 3e-6 (total) and 3e-8
    //   (elastic twins): the summation order of the forces alone differs;
    // - turned by 37°, the elastic twins agree to 5e-5 and the total
    //   responses to 4e-4, against 3e-6 for the rounding of the turn (the
    //   state turned by 37° and back).
    // The bounds are three times those; a preferred direction in the cell,
    // the servo or the probe would show at the per-cent level (the
    // response not turned differs by more than 1e-2).
    let f = fixture();
    let original = Assembly::load(&f.run.state("eta030")).unwrap();
    let copy = |name: &str, a: &Assembly| {
        let root = f.run.root().with_file_name(name);
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).unwrap();
        for file in ["scene.toml", "states.json"] {
            std::fs::copy(f.run.root().join(file), root.join(file)).unwrap();
        }
        let run = RunDir::new(root);
        std::fs::create_dir_all(run.state("eta030").parent().unwrap()).unwrap();
        a.save(&run.state("eta030")).unwrap();
        run
    };
    let theta = 37f64.to_radians();
    let quarter = Mat2::new(0.0, -1.0, 1.0, 0.0);
    let mut plain = original.clone();
    plain.servo = dem_cell::Servo::new(plain.servo.controls, plain.servo.config);
    let turned = rotated(&original, rotation(theta));
    let back = rotated(&turned, rotation(-theta));
    // The stored stress turns with the state.
    let (s0, s1) = (original.stress().0, turned.stress().0);
    assert!((s0.rotated(theta) - s1).norm() < 1e-12 * s0.norm());
    let runs = [
        copy("plain-rot", &plain),
        copy("turned", &turned),
        copy("back", &back),
        copy("quarter", &rotated(&original, quarter)),
    ];
    // The preparation's time step and damping and a 2,000-step ramp, at
    // which the figures above were measured: at 0.5 / 0.4 (the probes'
    // defaults) and 1,200 steps every probe ends within its tolerance of a
    // less sharply defined end state, and the rounding of the turn alone
    // moved it by up to 5e-5 (total) and 3e-6 (elastic), as much as the
    // turns.
    let mut scene = f.scene.clone();
    scene.probes.dt_safety = scene::Inherited::INTEGRATION;
    scene.probes.damping = scene::Inherited::INTEGRATION;
    scene.probes.ramp_steps = 2000;
    let run = |run: &RunDir, k: usize, twin: Twin| {
        let r = probes::run_task(&scene, run, &task(Kind::Direction, k, twin)).unwrap();
        assert!(r.converged);
        [Sym2::from_array(r.deps), Sym2::from_array(r.dsigma)]
    };
    let mut report = Vec::new();
    let mut ok = true;
    for (phi, az) in [(90.0, 0.0), (-90.0, 0.0), (0.0, 90.0), (45.0, 180.0)] {
        let k = f.row(phi, az).index;
        for twin in [Twin::Total, Twin::Elastic] {
            let [x, y, z, w] = [0, 1, 2, 3].map(|i| run(&runs[i], k, twin));
            for i in 0..2 {
                let e = |a: Sym2, b: Sym2| (a - b).norm() / x[i].norm();
                let turning = e(x[i].rotated(theta), y[i]);
                let rounding = e(x[i], z[i]);
                let quarter = e(x[i].rotated(std::f64::consts::FRAC_PI_2), w[i]);
                let total = twin == Twin::Total;
                ok &= quarter < if total { 1e-5 } else { 1e-7 };
                ok &= turning < if total { 1.2e-3 } else { 1.5e-4 };
                ok &= rounding < 1e-5;
                report.push(format!(
                    "direction {k} {twin:?} {}: 90° {quarter:.1e}, 37° {turning:.1e}, rounding {rounding:.1e}",
                    ["dε", "dσ"][i]
                ));
            }
        }
    }
    assert!(ok, "{}", report.join("\n"));
    eprintln!("{}", report.join("\n"));
    // The check can fail: the response not turned is another.
    let k = f.row(0.0, 90.0).index;
    let (x, y) = (
        run(&runs[0], k, Twin::Total)[0],
        run(&runs[1], k, Twin::Total)[0],
    );
    assert!((x - y).norm() > 1e-2 * x.norm(), "{x:?} vs {y:?}");
}
