//! The contact law of two spheres (`ContactLaw::sphere_sphere`): in the
//! plane it is the disc law; its tangential spring is carried in the
//! tangent plane as the pair turns, at its length, by the normal's turn and
//! by the spin about the normal, with an error of first order in the time
//! step; a rigid motion loads nothing; the Coulomb cap acts along the
//! spring's own direction; frictionless contacts read no velocities.

use dem_core::{ContactLaw, Friction, PairMotion, SphereMotion, Vec2, Vec3};

fn law(friction: Friction) -> ContactLaw {
    ContactLaw {
        young: 1.0,
        stiffness_ratio: 0.7,
        friction,
    }
}

/// `v` turned about the unit `axis` by `angle` (Rodrigues).
fn turn(v: Vec3, axis: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

#[test]
fn in_the_plane_it_is_the_disc_law() {
    let law = law(Friction::Coulomb(0.5));
    let (ra, rb) = (0.8, 1.1);
    for (branch, vrel, wa, wb, ft) in [
        (
            Vec2::new(1.85, 0.2),
            Vec2::new(-0.01, 0.03),
            0.02,
            -0.05,
            0.001,
        ),
        (
            Vec2::new(-0.3, 1.8),
            Vec2::new(0.2, -0.1),
            -0.3,
            0.1,
            -0.004,
        ),
        (Vec2::new(1.2, -1.3), Vec2::new(0.0, 0.0), 0.0, 0.0, 0.2),
    ] {
        let dt = 0.05;
        let disc = law
            .disc_disc(ra, rb, branch, ft, dt, || PairMotion {
                vrel,
                spin_a: wa,
                spin_b: wb,
            })
            .unwrap();
        let t = disc.tangent;
        let sphere = law
            .sphere_sphere(
                ra,
                rb,
                Vec3::new(branch.x, branch.y, 0.0),
                Vec3::new(t.x, t.y, 0.0) * ft,
                dt,
                || SphereMotion {
                    vrel: Vec3::new(vrel.x, vrel.y, 0.0),
                    spin_a: Vec3::new(0.0, 0.0, wa),
                    spin_b: Vec3::new(0.0, 0.0, wb),
                },
            )
            .unwrap();
        assert!((sphere.f_n - disc.f_n).abs() < 1e-15);
        let expected = Vec3::new(t.x, t.y, 0.0) * disc.f_t;
        assert!(
            (sphere.f_t - expected).norm() < 1e-15,
            "{:?} against {:?}",
            sphere.f_t,
            expected
        );
        // The torques about z are the disc law's −r'·f_t.
        let (ta, tb) = sphere.torques();
        assert!((ta.z + disc.arm_a * disc.f_t).abs() < 1e-15 && ta.x == 0.0 && ta.y == 0.0);
        assert!((tb.z + disc.arm_b * disc.f_t).abs() < 1e-15);
    }
}

/// A pair turning rigidly at `spin` for `angle` in `steps` steps, its
/// spring `ft0` at the start: the spring at the end, checked in the tangent
/// plane and at its length at every step.
fn rigid_turn(spin: Vec3, angle: f64, steps: usize, ft0: Vec3) -> (Vec3, Vec3) {
    let law = law(Friction::NoSliding);
    let w = spin.norm();
    let (axis, dt) = (spin * (1.0 / w), angle / w / steps as f64);
    let l0 = Vec3::new(1.97, 0.0, 0.0);
    let mut ft = ft0;
    for k in 1..=steps {
        let l = turn(l0, axis, w * dt * k as f64);
        let c = law
            .sphere_sphere(1.0, 1.0, l, ft, dt, || SphereMotion {
                vrel: spin.cross(l),
                spin_a: spin,
                spin_b: spin,
            })
            .unwrap();
        ft = c.f_t;
        assert!(
            ft.dot(c.normal).abs() < 1e-13 * ft0.norm(),
            "step {k}: off the plane"
        );
        assert!(
            (ft.norm() / ft0.norm() - 1.0).abs() < 1e-12,
            "step {k}: length"
        );
    }
    (ft, turn(ft0, axis, angle))
}

#[test]
fn a_rigid_turn_carries_the_spring_with_the_pair() {
    // About an axis oblique to the line of centres: both the normal's turn
    // and the spin about the normal act.
    let spin = Vec3::new(0.3, -0.5, 0.8);
    let ft0 = Vec3::new(0.0, 2e-3, -1e-3);
    let error = |steps| {
        let (got, want) = rigid_turn(spin, 1.0, steps, ft0);
        (got - want).norm() / ft0.norm()
    };
    let (coarse, fine) = (error(500), error(1000));
    assert!(coarse < 5e-3, "{coarse}");
    // First order in the time step: half the step, half the error.
    let order = (coarse / fine).log2();
    assert!(
        (order - 1.0).abs() < 0.1,
        "order {order} ({coarse:e}, {fine:e})"
    );
}

#[test]
fn a_spin_about_the_line_of_centres_turns_the_spring_exactly() {
    // The normal stays put: only the twist acts, and it is a rotation.
    let spin = Vec3::new(0.4, 0.0, 0.0);
    let ft0 = Vec3::new(0.0, 1e-3, 0.5e-3);
    let (got, want) = rigid_turn(spin, 0.8, 100, ft0);
    assert!((got - want).norm() < 1e-14, "{got:?} against {want:?}");
    // Without the twist the spring would be left behind: it has turned.
    assert!((got - ft0).norm() > 0.3 * ft0.norm());
}

#[test]
fn sliding_is_capped_along_the_spring_and_frictionless_reads_nothing() {
    let mu = 0.3;
    let l = Vec3::new(0.0, 0.0, 1.9);
    let c = law(Friction::Coulomb(mu))
        .sphere_sphere(1.0, 1.0, l, Vec3::ZERO, 1.0, || SphereMotion {
            vrel: Vec3::new(3.0, 4.0, -0.2),
            spin_a: Vec3::ZERO,
            spin_b: Vec3::ZERO,
        })
        .unwrap();
    assert!((c.f_t.norm() - mu * c.f_n).abs() < 1e-15);
    // Opposite to the tangential sliding velocity (3, 4, 0)/5.
    let dir = c.f_t * (1.0 / c.f_t.norm());
    assert!((dir - Vec3::new(-0.6, -0.8, 0.0)).norm() < 1e-15, "{dir:?}");
    let free = law(Friction::Frictionless)
        .sphere_sphere(1.0, 1.0, l, Vec3::new(1.0, 0.0, 0.0), 1.0, || {
            panic!("a frictionless contact reads no velocities")
        })
        .unwrap();
    assert_eq!(free.f_t, Vec3::ZERO);
    // An open pair carries nothing.
    let open = law(Friction::NoSliding).sphere_sphere(1.0, 1.0, l * 1.1, Vec3::ZERO, 1.0, || {
        panic!("an open pair reads no velocities")
    });
    assert!(open.is_none());
}
