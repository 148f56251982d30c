//! The block-parallel force stage against a plain loop over the pairs, on a
//! packing of several blocks of discs (the stage splits discs into blocks
//! of 2,048 and defers the forces of pairs that reach into a later block).

use crate::common;

use common::{bytes, compressed, shake};
use dem_core::{Discs, Execution, Friction, Mat2, Request, State, Stepper, Vec2};

/// Discs per block of the force stage.
const BLOCK: u32 = 2048;

/// The resultant force and moment on every disc from the pair forces the
/// engine stored, by a plain loop over the pairs: the force `f_n·n + f_t·t`
/// of `a` on `b` with the normal of the positions `pos` the forces were
/// computed from, applied at the middle of the overlap.
fn resultants(state: &State, pos: &[Vec2], h: &Mat2) -> (Vec<Vec2>, Vec<f64>) {
    let n = state.discs.len();
    let (mut force, mut torque) = (vec![Vec2::ZERO; n], vec![0.0; n]);
    let c = &state.contacts;
    for k in c.active() {
        let (a, b) = (c.a()[k] as usize, c.b()[k] as usize);
        let l = c.branch(k, pos, h);
        let dist = l.norm();
        let nrm = l * (1.0 / dist);
        let f = nrm * c.normal_force[k] + nrm.perp() * c.ft[k];
        assert!(
            (c.force_on_b(k, pos, h) - f).norm() <= 1e-12 * f.norm(),
            "pair {k}: the list's force on b"
        );
        let overlap = state.discs.radius[a] + state.discs.radius[b] - dist;
        force[a] -= f;
        force[b] += f;
        torque[a] -= (state.discs.radius[a] - 0.5 * overlap) * c.ft[k];
        torque[b] -= (state.discs.radius[b] - 0.5 * overlap) * c.ft[k];
    }
    (force, torque)
}

/// A packing of three blocks, shaken so that tangential springs load and
/// some slide.
fn shaken() -> (State, dem_core::Lattice) {
    let (mut state, space) = compressed(5000, 21, 0.84, Friction::Coulomb(0.3));
    shake(&mut state, 0.01, 22);
    (state, space)
}

#[test]
fn resultants_of_a_three_block_packing_match_a_plain_pair_loop() {
    let (mut state, mut space) = shaken();
    assert!(state.discs.len() > 2 * BLOCK as usize, "three blocks");
    let mut stepper = Stepper::new(Execution::Parallel);
    for _ in 0..50 {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    let pos = state.discs.pos.clone();
    stepper.step(&mut state, &mut space, Request::NONE).unwrap();

    // The packing exercises what the block layout has to get right: pairs
    // reaching into a later block, also across the periodic boundary, with
    // tangential forces.
    let c = &state.contacts;
    let cross: Vec<usize> = c
        .active()
        .filter(|&k| c.a()[k] / BLOCK != c.b()[k] / BLOCK)
        .collect();
    assert!(cross.len() > 100, "{} cross-block contacts", cross.len());
    assert!(
        cross.iter().any(|&k| c.image()[k] != [0, 0]),
        "a cross-block contact through the boundary"
    );
    assert!(
        cross.iter().filter(|&&k| c.ft[k] != 0.0).count() > cross.len() / 2,
        "cross-block contacts carry tangential force"
    );
    for &k in &cross {
        // The engine's normal force is the linear law's.
        let (a, b) = (c.a()[k] as usize, c.b()[k] as usize);
        let (ra, rb) = (state.discs.radius[a], state.discs.radius[b]);
        let overlap = ra + rb - c.branch(k, &pos, &space.h).norm();
        let want = 2.0 * ra * rb / (ra + rb) * overlap;
        assert!((c.normal_force[k] - want).abs() <= 1e-12 * want);
    }

    let (force, torque) = resultants(&state, &pos, &space.h);
    let f_scale = c.active().map(|k| c.normal_force[k]).fold(0.0, f64::max);
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..state.discs.len() {
        // The engine sums in another (fixed) order: equal to rounding.
        let df = (state.discs.force[i] - force[i]).norm();
        let dt = (state.discs.torque[i] - torque[i]).abs();
        worst = (worst.0.max(df), worst.1.max(dt));
        assert!(
            df < 1e-12 * f_scale && dt < 1e-12 * f_scale,
            "disc {i} (block {}): engine {:?}, {} vs pair loop {:?}, {}",
            i / BLOCK as usize,
            state.discs.force[i],
            state.discs.torque[i],
            force[i],
            torque[i]
        );
    }
    // The comparison is sharp enough to see a single cross-block moment
    // taken with the lever arm r + δ/2 instead of r − δ/2 (a change δ·f_t).
    let sharpest = cross
        .iter()
        .map(|&k| {
            let (a, b) = (c.a()[k] as usize, c.b()[k] as usize);
            let (ra, rb) = (state.discs.radius[a], state.discs.radius[b]);
            (ra + rb - c.branch(k, &pos, &space.h).norm()) * c.ft[k].abs()
        })
        .fold(0.0, f64::max);
    assert!(
        sharpest > 1e6 * 1e-12 * f_scale,
        "{sharpest:e} vs {f_scale:e}"
    );
}

#[test]
fn the_measures_of_a_step_match_plain_sums_over_pairs_and_discs() {
    let (mut state, mut space) = shaken();
    let mut stepper = Stepper::new(Execution::Parallel);
    for _ in 0..50 {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    let (pos, vel, spin) = (
        state.discs.pos.clone(),
        state.discs.vel.clone(),
        state.discs.spin.clone(),
    );
    let m = stepper.step(&mut state, &mut space, Request::ALL).unwrap();
    let c = &state.contacts;
    let d = &state.discs;

    // Over the pairs in contact, at the positions the step started from.
    let (mut moment, mut fsum, mut elastic) = (Mat2::ZERO, 0.0, 0.0);
    for k in c.active() {
        let l = c.branch(k, &pos, &space.h);
        let nrm = l * (1.0 / l.norm());
        let f = nrm * c.normal_force[k] + nrm.perp() * c.ft[k];
        moment.xx += f.x * l.x;
        moment.xy += f.x * l.y;
        moment.yx += f.y * l.x;
        moment.yy += f.y * l.y;
        fsum += f.norm();
        let (ra, rb) = (d.radius[c.a()[k] as usize], d.radius[c.b()[k] as usize]);
        let k_n = 2.0 * ra * rb / (ra + rb); // E = 1, k_t = k_n
        elastic += 0.5 * (c.normal_force[k].powi(2) + c.ft[k].powi(2)) / k_n;
    }
    let n_contacts = c.n_active();
    assert!(n_contacts > 5000, "{n_contacts} contacts");
    assert_eq!(m.n_contacts, Some(n_contacts));
    assert_eq!(m.n_discs, d.len());
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    let got = m.moment.unwrap();
    let scale = moment.norm();
    assert!(
        (got - moment).norm() <= 1e-12 * scale,
        "moment {got:?} vs {moment:?}"
    );
    // The shaken packing's moment is not diagonal: every component is
    // checked.
    assert!(moment.xy.abs().min(moment.yx.abs()) > 1e-6 * scale);
    assert!(close(m.contact_force_sum.unwrap(), fsum), "{m:?} vs {fsum}");
    assert!(close(m.elastic.unwrap(), elastic), "{m:?} vs {elastic}");

    // Over the discs: the resultants before damping, and the kinetic energy
    // at the middle of the leapfrog step (the mean of the two velocities).
    let (force, _) = resultants(&state, &pos, &space.h);
    let resultant: f64 = force.iter().map(|f| f.norm()).sum();
    let kinetic: f64 = (0..d.len())
        .map(|i| {
            let v = (vel[i] + d.vel[i]) * 0.5;
            let w = 0.5 * (spin[i] + d.spin[i]);
            0.5 * d.mass[i] * v.norm2() + 0.5 * d.inertia[i] * w * w
        })
        .sum();
    assert!(close(m.resultant_sum.unwrap(), resultant), "{m:?}");
    assert!(close(m.kinetic.unwrap(), kinetic), "{m:?} vs {kinetic}");
    assert!(kinetic > 0.0 && resultant > 0.0);
    // The unbalanced-force ratio: mean resultant over mean contact force.
    let ratio = (resultant / d.len() as f64) / (fsum / n_contacts as f64);
    assert!(close(m.unbalanced().unwrap(), ratio), "{ratio}");
    assert!(ratio > 0.0 && ratio < 1.0, "{ratio}");

    // Only what was asked for is measured.
    let none = stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    assert_eq!(
        (none.moment, none.contact_force_sum, none.n_contacts),
        (None, None, None)
    );
    assert_eq!(
        (none.resultant_sum, none.kinetic, none.elastic),
        (None, None, None)
    );
    assert_eq!(none.unbalanced(), None);
}

#[test]
fn the_unbalanced_ratio_is_none_where_it_is_undefined() {
    let full: dem_core::Measures = dem_core::Measures {
        resultant_sum: Some(2.0),
        contact_force_sum: Some(8.0),
        n_contacts: Some(4),
        n_discs: 2,
        ..Default::default()
    };
    // (2/2)/(8/4) = 0.5.
    assert_eq!(full.unbalanced(), Some(0.5));
    for m in [
        dem_core::Measures {
            n_contacts: Some(0),
            contact_force_sum: Some(0.0),
            ..full
        },
        dem_core::Measures {
            contact_force_sum: Some(0.0),
            ..full
        },
        dem_core::Measures { n_discs: 0, ..full },
        dem_core::Measures {
            resultant_sum: None,
            ..full
        },
        dem_core::Measures {
            contact_force_sum: None,
            ..full
        },
        dem_core::Measures {
            n_contacts: None,
            ..full
        },
    ] {
        assert_eq!(m.unbalanced(), None, "{m:?}");
    }
}

/// The discs of `d` numbered backwards.
fn reversed(d: &Discs) -> Discs {
    let rev = |v: &[Vec2]| v.iter().rev().copied().collect::<Vec<_>>();
    let rev_f = |v: &[f64]| v.iter().rev().copied().collect::<Vec<_>>();
    Discs {
        pos: rev(&d.pos),
        vel: rev(&d.vel),
        angle: rev_f(&d.angle),
        spin: rev_f(&d.spin),
        radius: rev_f(&d.radius),
        mass: rev_f(&d.mass),
        inertia: rev_f(&d.inertia),
        force: rev(&d.force),
        torque: rev_f(&d.torque),
    }
}

#[test]
fn a_stepper_handed_another_list_of_as_many_pairs_steps_it_as_a_fresh_one_would() {
    let (shaken, space) = shaken();
    // The same packing twice, the second with its discs numbered backwards,
    // each with a list built by its first step: as many discs, pairs and
    // rebuilds, but other keys.
    let fresh = |discs: Discs| State::new(discs, shaken.params);
    let (mut state, mut other) = (fresh(shaken.discs.clone()), fresh(reversed(&shaken.discs)));
    let mut used = Stepper::new(Execution::Parallel);
    used.step(&mut state, &mut space.clone(), Request::NONE)
        .unwrap();
    let mut alone = other.clone();
    Stepper::new(Execution::Parallel)
        .step(&mut alone, &mut space.clone(), Request::NONE)
        .unwrap();
    // The stepper that made the first list's layout is handed the second.
    used.step(&mut other, &mut space.clone(), Request::NONE)
        .unwrap();
    let (c, d) = (&state.contacts, &other.contacts);
    assert_eq!((c.len(), c.rebuilds), (d.len(), d.rebuilds));
    assert_ne!(c.a(), d.a());
    assert_eq!(bytes(&other), bytes(&alone));
    // And handed the first state back, it steps it as a fresh stepper would.
    let mut again = state.clone();
    used.step(&mut state, &mut space.clone(), Request::NONE)
        .unwrap();
    Stepper::new(Execution::Parallel)
        .step(&mut again, &mut space.clone(), Request::NONE)
        .unwrap();
    assert_eq!(bytes(&state), bytes(&again));
}
