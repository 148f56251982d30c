//! Spheres in space: the same engine as the discs, in three dimensions
//! (`Stepper<Three>`). Two spheres head-on rebound with the restitution of
//! the local damping; an oblique collision slides at the Coulomb cap and
//! spins both spheres alike; a rigid rotation of a sheared assembly and its
//! lattice gives the rotated answer; energy is conserved without friction
//! and damping, and the energy a frictional sheared cell loses is the work
//! of sliding; results do not depend on the thread count; a checkpoint
//! resumes bit for bit.

use dem_core::pack::loose;
use dem_core::{
    ContactLaw, Execution, Friction, Lattice, Mat3, OpenSpace, Params, Particles, Request,
    SphereMotion, Spheres, State, Stepper, Three, Vec3, checkpoint,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type State3 = State<Three>;

fn law(friction: Friction) -> ContactLaw {
    ContactLaw {
        young: 1.0,
        stiffness_ratio: 1.0,
        friction,
    }
}

/// Two spheres of radius 1 and density 1, at rest.
fn pair(xa: Vec3, xb: Vec3, friction: Friction, dt: f64, damping: f64) -> State3 {
    let spheres = Spheres::at_rest(&[xa, xb], &[1.0, 1.0], 1.0);
    State::new(
        spheres,
        Params {
            law: law(friction),
            dt,
            damping,
            skin: 0.2,
        },
    )
}

#[test]
fn mass_and_inertia_are_those_of_solid_spheres() {
    let s: Spheres = Particles::at_rest(&[Vec3::ZERO], &[0.5], 2.0);
    let m = 2.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.125;
    assert!((s.mass[0] - m).abs() < 1e-15 * m);
    assert!((s.inertia[0] - 0.4 * m * 0.25).abs() < 1e-15 * m);
    assert!((s.solid_measure() - m / 2.0).abs() < 1e-15);
}

/// The velocity of each sphere after a head-on collision at `v` each, with
/// local damping `lambda`.
fn rebound(lambda: f64) -> f64 {
    let v = 0.01;
    let mut s = pair(
        Vec3::ZERO,
        Vec3::new(2.05, 0.0, 0.0),
        Friction::Coulomb(0.5),
        0.005,
        lambda,
    );
    s.discs.vel[0] = Vec3::new(v, 0.0, 0.0);
    s.discs.vel[1] = Vec3::new(-v, 0.0, 0.0);
    let mut stepper = Stepper::new(Execution::Serial);
    // Contact lasts about π·sqrt(m/2k) ≈ 4.5; the approach about 2.5.
    for _ in 0..4000 {
        stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
    }
    assert_eq!(s.contacts.n_active(), 0, "the spheres separated");
    let (va, vb) = (s.discs.vel[0], s.discs.vel[1]);
    assert!(va.y.abs() + va.z.abs() + vb.y.abs() + vb.z.abs() < 1e-15);
    assert!(s.discs.spin.iter().all(|w| w.norm() < 1e-15), "no spin");
    (vb.x - va.x) / (2.0 * v)
}

#[test]
fn head_on_spheres_rebound_with_the_restitution_of_the_local_damping() {
    // Local damping scales the force by 1 + λ while the spheres approach
    // and by 1 − λ while they part: e = sqrt((1 − λ)/(1 + λ)).
    for lambda in [0.0, 0.2, 0.4] {
        let e = rebound(lambda);
        let expected = ((1.0 - lambda) / (1.0 + lambda)).sqrt();
        assert!(
            (e - expected).abs() < 2e-3,
            "λ = {lambda}: restitution {e}, expected {expected}"
        );
    }
}

#[test]
fn an_oblique_collision_slides_at_the_coulomb_cap_and_spins_both_spheres_alike() {
    // Sliding throughout (the tangential speed 0.01 exceeds the 7·μ·v_n it
    // loses), the spring sits on the cap at every step of the contact, and
    // each sphere takes the spin J_t·r'/I about n × t, J_t = μ·J_n. The
    // angular momentum of the pair, orbital plus spin, is conserved: the
    // torques and the lever arms of the contact force agree.
    let (mu, vn, vt) = (0.1, 0.01, 0.01);
    let mut s = pair(
        Vec3::ZERO,
        Vec3::new(2.02, 0.0, 0.0),
        Friction::Coulomb(mu),
        0.002,
        0.0,
    );
    s.discs.vel[0] = Vec3::new(vn / 2.0, -vt / 2.0, 0.0);
    s.discs.vel[1] = Vec3::new(-vn / 2.0, vt / 2.0, 0.0);
    let momentum = |s: &State3| {
        let d = &s.discs;
        (0..2)
            .map(|i| d.pos[i].cross(d.vel[i] * d.mass[i]) + d.spin[i] * d.inertia[i])
            .fold(Vec3::ZERO, |a, b| a + b)
    };
    let l0 = momentum(&s);
    let mut stepper = Stepper::new(Execution::Serial);
    let (mut jn, mut jt_arm, mut steps_in_contact) = (0.0, 0.0, 0);
    for _ in 0..8000 {
        stepper.step(&mut s, &mut OpenSpace, Request::NONE).unwrap();
        let c = &s.contacts;
        if c.n_active() > 0 {
            let (f_n, f_t) = (c.normal_force[0], c.ft[0].norm());
            assert!((f_t - mu * f_n).abs() <= 1e-12 * f_n, "not on the cap");
            let overlap = 2.0 - c.branch(0, &s.discs.pos, &Mat3::IDENTITY).norm();
            jn += f_n * s.params.dt;
            jt_arm += f_t * (1.0 - overlap / 2.0) * s.params.dt;
            steps_in_contact += 1;
        }
    }
    assert!(
        steps_in_contact > 1000 && s.contacts.n_active() == 0,
        "they touched and parted"
    );
    // Elastic in the normal direction: J_n = m·v_n, up to the turn of the
    // normal (about 0.03 rad) as the spheres slide past each other.
    let m = s.discs.mass[1];
    assert!(
        (jn / (m * vn) - 1.0).abs() < 0.05,
        "J_n = {jn}, m·v_n = {}",
        m * vn
    );
    let spin = jt_arm / s.discs.inertia[1];
    for w in &s.discs.spin {
        assert!(
            (w.z / spin - 1.0).abs() < 2e-3,
            "spin {w:?}, expected {spin}"
        );
        assert!(w.x.abs() + w.y.abs() < 1e-9 * spin, "spin {w:?}");
    }
    let l1 = momentum(&s);
    assert!(
        (l1 - l0).norm() < 1e-10 * l0.norm(),
        "angular momentum {l0:?} to {l1:?}"
    );
}

/// A dense triply periodic packing of `n` spheres (radii in [0.5, 1]):
/// random loose placement, then an affine compression with damping to the
/// solid fraction `fraction`; the lattice is then held fixed.
fn compressed(n: usize, seed: u64, fraction: f64, friction: Friction) -> (State3, Lattice<Mat3>) {
    compressed_over(n, seed, fraction, friction, 4000)
}

/// [`compressed`] over `steps` steps (then a quarter of them at rest).
fn compressed_over(
    n: usize,
    seed: u64,
    fraction: f64,
    friction: Friction,
    steps: usize,
) -> (State3, Lattice<Mat3>) {
    let p = loose::<Three>(n, 0.5, 1.0, 0.3, seed).unwrap();
    let spheres = Spheres::at_rest(&p.centres, &p.radii, 1.0);
    let params = Params {
        law: law(friction),
        dt: 0.1 * spheres.min_mass().sqrt(),
        damping: 0.4,
        skin: 0.2,
    };
    let mut state = State::new(spheres, params);
    let side_end = (state.discs.solid_measure() / fraction).cbrt();
    let rate = (side_end / p.side).ln() / (steps as f64 * params.dt);
    let mut space = Lattice {
        h: Mat3::diag(p.side, p.side, p.side),
        l: Mat3::diag(rate, rate, rate),
    };
    let mut stepper = Stepper::new(Execution::Serial);
    for _ in 0..steps {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    space.l = Mat3::ZERO;
    for _ in 0..steps / 4 {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    (state, space)
}

/// Random velocities and spins of up to `v`.
fn shake(state: &mut State3, v: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draw = || {
        Vec3::new(
            rng.random_range(-v..v),
            rng.random_range(-v..v),
            rng.random_range(-v..v),
        )
    };
    for i in 0..state.discs.len() {
        state.discs.vel[i] = draw();
        state.discs.spin[i] = draw();
    }
}

fn bytes(state: &State3) -> Vec<u8> {
    bincode::encode_to_vec(state, bincode::config::standard()).unwrap()
}

/// The rotation by `angle` about the unit `axis`.
fn rotation(axis: Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let k = Mat3::new([
        [0.0, -axis.z, axis.y],
        [axis.z, 0.0, -axis.x],
        [-axis.y, axis.x, 0.0],
    ]);
    Mat3::IDENTITY + k * s + k.mul_mat(&k) * (1.0 - c)
}

#[test]
fn a_rigid_rotation_of_a_sheared_assembly_and_its_lattice_gives_the_rotated_answer() {
    // Undamped: local damping acts on each component of the acceleration
    // in the frame of the lattice, and is not invariant under a rotation.
    let (mut a, mut space_a) = compressed(300, 11, 0.6, Friction::Coulomb(0.5));
    a.params.damping = 0.0;
    shake(&mut a, 0.005, 12);
    space_a.l = Mat3::new([[0.0, 2e-4, 0.0], [0.0, 0.0, -1e-4], [1e-4, 0.0, 0.0]]);
    let r = rotation(Vec3::new(2.0, -1.0, 2.0) * (1.0 / 3.0), 0.7);
    let rt = r.transpose();
    let mut b = a.clone();
    let d = &mut b.discs;
    for i in 0..d.len() {
        d.pos[i] = r.apply(d.pos[i]);
        d.vel[i] = r.apply(d.vel[i]);
        d.spin[i] = r.apply(d.spin[i]);
    }
    for f in &mut b.contacts.ft {
        *f = r.apply(*f);
    }
    b.contacts.invalidate();
    a.contacts.invalidate();
    let mut space_b = Lattice {
        h: r.mul_mat(&space_a.h),
        l: r.mul_mat(&space_a.l).mul_mat(&rt),
    };
    let (mut sa, mut sb) = (
        Stepper::new(Execution::Serial),
        Stepper::new(Execution::Serial),
    );
    let mut sliding = 0;
    for _ in 0..400 {
        let ma = sa.step(&mut a, &mut space_a, Request::ALL).unwrap();
        let mb = sb.step(&mut b, &mut space_b, Request::ALL).unwrap();
        let rotated = r.mul_mat(&ma.moment.unwrap()).mul_mat(&rt);
        let scale = rotated.norm();
        assert!((mb.moment.unwrap() - rotated).norm() < 1e-9 * scale);
        sliding += (0..a.contacts.len())
            .filter(|&k| {
                let cap = 0.5 * a.contacts.normal_force[k];
                cap > 0.0 && a.contacts.ft[k].norm() > (1.0 - 1e-12) * cap
            })
            .count();
    }
    assert!(sliding > 100, "contacts slid {sliding} times");
    assert_eq!(a.contacts.len(), b.contacts.len(), "the same pairs");
    let size = space_a.h.norm();
    for i in 0..a.discs.len() {
        assert!((r.apply(a.discs.pos[i]) - b.discs.pos[i]).norm() < 1e-11 * size);
        let v = a.discs.vel[i].norm() + 1e-6;
        assert!((r.apply(a.discs.vel[i]) - b.discs.vel[i]).norm() < 1e-7 * v);
        let w = a.discs.spin[i].norm() + 1e-6;
        assert!((r.apply(a.discs.spin[i]) - b.discs.spin[i]).norm() < 1e-7 * w);
    }
}

#[test]
fn an_undamped_frictionless_sphere_packing_conserves_energy() {
    let (mut state, mut space) = compressed(300, 1, 0.62, Friction::Frictionless);
    state.params.damping = 0.0;
    shake(&mut state, 0.02, 2);
    let mut stepper = Stepper::new(Execution::Serial);
    let mut energies = Vec::new();
    for _ in 0..5000 {
        let m = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
        energies.push(m.kinetic.unwrap() + m.elastic.unwrap());
    }
    let e0 = energies[1];
    let drift = energies
        .iter()
        .skip(1)
        .map(|e| (e - e0).abs())
        .fold(0.0, f64::max);
    assert!(drift < 2e-3 * e0, "energy drift {drift:e} of {e0:e}");
}

/// The sliding loss of one step: for each pair in contact after it whose
/// spring was cut back to the Coulomb cap, `μ·f_n·|trial − capped|/k_t`,
/// the trial spring the law gives without the cap (from the state `before`
/// the step, on the lattice `h` at the velocity gradient `l`); and the
/// energy `|f_t|²/(2k_t)` of the springs of contacts that opened.
fn sliding_loss(before: &State3, after: &State3, h: &Mat3, l: &Mat3, mu: f64) -> (f64, f64) {
    let (d, c) = (&before.discs, &after.contacts);
    let free = ContactLaw {
        friction: Friction::NoSliding,
        ..before.params.law
    };
    let old = &before.contacts;
    let find = |a: u32, b: u32, img: [i32; 3]| {
        (0..old.len()).find(|&k| old.a()[k] == a && old.b()[k] == b && old.image()[k] == img)
    };
    let (mut slid, mut dropped) = (0.0, 0.0);
    for k in 0..c.len() {
        let (a, b, img) = (c.a()[k], c.b()[k], c.image()[k]);
        let ko = find(a, b, img);
        let ft_old = ko.map_or(Vec3::ZERO, |k| old.ft[k]);
        let branch = dem_core::contacts::branch::<Three>(&d.pos, h, a, b, img);
        let (ia, ib) = (a as usize, b as usize);
        let motion = || SphereMotion {
            vrel: d.vel[ib] - d.vel[ia] + l.apply(branch),
            spin_a: d.spin[ia],
            spin_b: d.spin[ib],
        };
        let trial = free.sphere_sphere(
            d.radius[ia],
            d.radius[ib],
            branch,
            ft_old,
            before.params.dt,
            motion,
        );
        match trial {
            Some(t) if c.normal_force[k] > 0.0 => {
                let cut = (t.f_t - c.ft[k]).norm();
                if cut > 0.0 {
                    slid += mu * c.normal_force[k] * cut / t.k_t;
                }
            }
            _ => {
                let kt = free.normal_stiffness(d.radius[ia], d.radius[ib]);
                dropped += 0.5 * ft_old.norm2() / kt;
            }
        }
    }
    (slid, dropped)
}

#[test]
fn the_energy_a_sheared_frictional_sphere_cell_loses_is_the_work_of_sliding() {
    // Undamped, so the boundary work −M:L·dt goes into the elastic and
    // kinetic energy, sliding and the springs of opening contacts, up to
    // the first-order split of a sliding step's work.
    let mu = 0.5;
    let (mut state, mut space) = compressed(300, 3, 0.6, Friction::Coulomb(mu));
    state.params.damping = 0.0;
    let steps = 1500;
    let rate = 0.01 / (steps as f64 * state.params.dt);
    space.l = Mat3::new([[1.0, 0.6, 0.0], [0.0, -0.5, 0.3], [0.2, 0.0, -0.6]]) * rate;
    let mut stepper = Stepper::new(Execution::Serial);
    let energy = |m: &dem_core::Measures<Three>| m.kinetic.unwrap() + m.elastic.unwrap();
    let ddot = |a: &Mat3, b: &Mat3| {
        let mut s = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                s += a.m[i][j] * b.m[i][j];
            }
        }
        s
    };
    let mut m = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
    let e0 = energy(&m);
    let (mut work, mut slid, mut dropped) = (0.0, 0.0, 0.0);
    for _ in 0..steps {
        work -= ddot(&m.moment.unwrap(), &space.l) * state.params.dt;
        let before = state.clone();
        let h = space.h;
        m = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
        let (s, d) = sliding_loss(&before, &state, &h, &space.l, mu);
        slid += s;
        dropped += d;
    }
    let imbalance = work - (energy(&m) - e0) - slid - dropped;
    assert!(
        work > 0.0 && slid > 0.1 * work,
        "work {work:e}, sliding {slid:e}"
    );
    assert!(
        imbalance.abs() < 0.02 * slid,
        "work {work:e} = ΔE {:e} + sliding {slid:e} + dropped {dropped:e} leaves {imbalance:e}",
        energy(&m) - e0
    );
}

fn run_on_pool(threads: usize, exec: Execution) -> Vec<u8> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        // More spheres than a block of the force stage, so that pairs
        // cross blocks; a brisk compression (the test runs in the dev
        // profile too).
        let (mut state, mut space) = compressed_over(2100, 5, 0.6, Friction::Coulomb(0.5), 800);
        shake(&mut state, 0.01, 6);
        let mut stepper = Stepper::new(exec);
        let rebuilds = state.contacts.rebuilds;
        for _ in 0..600 {
            stepper.step(&mut state, &mut space, Request::ALL).unwrap();
        }
        assert!(
            state.contacts.rebuilds > rebuilds,
            "the run rebuilds its pair list"
        );
        bytes(&state)
    })
}

#[test]
fn spheres_are_bitwise_identical_for_any_thread_count_and_resume_from_a_checkpoint() {
    let one = run_on_pool(1, Execution::Parallel);
    assert!(
        one == run_on_pool(2, Execution::Parallel),
        "1 and 2 threads differ"
    );
    assert!(
        one == run_on_pool(2, Execution::Serial),
        "serial and parallel differ"
    );

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spheres.bin");
    let (mut a, mut space_a) = compressed(300, 7, 0.6, Friction::Coulomb(0.5));
    shake(&mut a, 0.01, 8);
    let mut stepper = Stepper::new(Execution::Serial);
    for _ in 0..200 {
        stepper.step(&mut a, &mut space_a, Request::NONE).unwrap();
    }
    checkpoint::save(&path, "dem-core/spheres", 1, &a).unwrap();
    let (mut b, _): (State3, u32) = checkpoint::load(&path, "dem-core/spheres", 1).unwrap();
    let mut space_b = space_a;
    let mut fresh = Stepper::new(Execution::Serial);
    for _ in 0..300 {
        stepper.step(&mut a, &mut space_a, Request::NONE).unwrap();
        fresh.step(&mut b, &mut space_b, Request::NONE).unwrap();
    }
    assert!(bytes(&a) == bytes(&b), "continuing after a reload differs");
}
