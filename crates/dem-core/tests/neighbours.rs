//! The grid broad phase against brute force, in open and periodic (sheared)
//! space.

use crate::common;

use dem_core::pack::random_loose;
use dem_core::{
    Discs, Execution, Lattice, Mat2, OpenSpace, Params, Request, State, StepError, Stepper, Vec2,
};

fn params(skin: f64) -> Params {
    Params {
        law: common::law(dem_core::Friction::Coulomb(0.5)),
        dt: 0.01,
        damping: 0.2,
        skin,
    }
}

/// Every (a, b, image) within r_a + r_b + skin, by brute force over images
/// in [-3, 3]².
fn brute_force(discs: &Discs, h: Option<Mat2>, skin: f64) -> Vec<(u32, u32, [i32; 2])> {
    let n = discs.len();
    let range = if h.is_some() { -3..=3 } else { 0..=0 };
    let h = h.unwrap_or(Mat2::IDENTITY);
    let mut out = Vec::new();
    for a in 0..n {
        for b in a..n {
            for cx in range.clone() {
                for cy in range.clone() {
                    let c = [cx, cy];
                    if a == b && !(cx > 0 || (cx == 0 && cy > 0)) {
                        continue;
                    }
                    let d = discs.pos[b] + h.apply_image(c) - discs.pos[a];
                    let r = discs.radius[a] + discs.radius[b] + skin;
                    if d.norm2() < r * r {
                        out.push((a as u32, b as u32, c));
                    }
                }
            }
        }
    }
    out.sort();
    out
}

fn tracked(state: &State) -> Vec<(u32, u32, [i32; 2])> {
    let c = &state.contacts;
    (0..c.len())
        .map(|k| (c.a()[k], c.b()[k], c.image()[k]))
        .collect()
}

#[test]
fn periodic_grid_finds_exactly_the_brute_force_pairs_under_shear() {
    let p = random_loose(250, 0.5, 1.0, 0.5, 11).unwrap();
    // In other units too: the number of bins is a ratio of lengths.
    for (shear, scale) in [
        (0.0, 1.0),
        (0.3, 1.0),
        (-0.45, 1.0),
        (0.7, 1.0),
        (0.3, 100.0),
        (0.3, 1e-3),
    ] {
        let centres: Vec<_> = p.centres.iter().map(|&x| x * scale).collect();
        let radii: Vec<_> = p.radii.iter().map(|&r| r * scale).collect();
        let skin = 0.3 * scale;
        let mut discs = Discs::at_rest(&centres, &radii, 1.0);
        // Shear the lattice and the discs with it, and move some discs out
        // of the cell (positions are never wrapped).
        let f = Mat2::new(1.0, shear, 0.0, 1.0);
        let h = f.mul_mat(&Mat2::diag(p.side * scale, p.side * scale));
        for (i, x) in discs.pos.iter_mut().enumerate() {
            *x = f.apply(*x);
            if i % 7 == 0 {
                *x += h.apply_image([1, -2]);
            }
        }
        // The step builds the list from the positions it starts from, then
        // moves the discs (the shear made some overlap).
        let mut state = State::new(discs.clone(), params(skin));
        let mut space = Lattice { h, l: Mat2::ZERO };
        Stepper::new(Execution::Serial)
            .step(&mut state, &mut space, Request::NONE)
            .unwrap();
        let want = brute_force(&discs, Some(h), skin);
        assert!(want.len() > 200, "{} pairs", want.len());
        assert_eq!(tracked(&state), want, "shear {shear}, scale {scale}");
        // Every tracked pair uses the nearest image of b.
        for (a, b, c) in want {
            let d = |c: [i32; 2]| {
                (discs.pos[b as usize] + h.apply_image(c) - discs.pos[a as usize]).norm()
            };
            for dx in -2..=2 {
                for dy in -2..=2 {
                    let other = [c[0] + dx, c[1] + dy];
                    assert!(
                        d(c) <= d(other) + 1e-12 * scale,
                        "pair {a} {b} image {c:?} not nearest"
                    );
                }
            }
        }
    }
}

#[test]
fn open_grid_finds_exactly_the_brute_force_pairs() {
    let p = random_loose(300, 0.5, 1.0, 0.5, 12).unwrap();
    let discs = Discs::at_rest(&p.centres, &p.radii, 1.0);
    let mut state = State::new(discs, params(0.25));
    Stepper::new(Execution::Serial)
        .step(&mut state, &mut OpenSpace, Request::NONE)
        .unwrap();
    assert_eq!(tracked(&state), brute_force(&state.discs, None, 0.25));
}

#[test]
fn pairs_stay_complete_while_the_lattice_deforms() {
    // Compress and shear a lattice; at every step every overlapping pair
    // must be tracked (the skin criterion never misses a contact).
    let p = random_loose(200, 0.5, 1.0, 0.55, 13).unwrap();
    let discs = Discs::at_rest(&p.centres, &p.radii, 1.0);
    let mut state = State::new(discs, params(0.1));
    let mut space = Lattice {
        h: Mat2::diag(p.side, p.side),
        l: Mat2::new(-2e-3, 1.5e-3, 1.5e-3, -1e-3),
    };
    let mut stepper = Stepper::new(Execution::Serial);
    for n in 0..2000 {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
        if n % 50 == 0 {
            let want: Vec<_> = brute_force(&state.discs, Some(space.h), 0.0);
            let have = tracked(&state);
            for w in &want {
                assert!(
                    have.binary_search(w).is_ok(),
                    "step {n}: overlapping pair {w:?} not tracked"
                );
            }
        }
    }
    assert!(
        state.contacts.rebuilds > 3,
        "the list was rebuilt along the way"
    );
}

/// A periodic space that breaks the contract of [`dem_core::Space::advance`]:
/// it reports no background flow but swells its lattice by `1 + jump`
/// every step, so the discs do not follow it.
struct Swelling {
    h: Mat2,
    jump: f64,
}

impl dem_core::Space for Swelling {
    fn lattice(&self) -> Option<Mat2> {
        Some(self.h)
    }
    fn velocity_gradient(&self) -> Mat2 {
        Mat2::ZERO
    }
    fn advance(&mut self, _dt: f64) {
        self.h = self.h * (1.0 + self.jump);
    }
}

#[test]
fn a_lattice_is_refused_below_the_reach_along_either_axis_and_accepted_at_it() {
    // Discs of radius 1 with a skin of 0.5: the reach 2·r_max + skin is 2.5,
    // exactly, and so is the height of a 2.5 × 100 cell. A disc's own image
    // is then at the reach, and is not tracked.
    let centres = [Vec2::new(1.0, 10.0), Vec2::new(1.2, 50.0)];
    for (h, accepted) in [
        (Mat2::diag(2.5, 100.0), true),
        (Mat2::diag(100.0, 2.5), true),
        (Mat2::diag(2.4999, 100.0), false),
        (Mat2::diag(100.0, 2.4999), false),
        (Mat2::diag(2.0, 2.0), false),
    ] {
        let pos: Vec<_> = if h.xx < h.yy {
            centres.to_vec()
        } else {
            centres.iter().map(|x| Vec2::new(x.y, x.x)).collect()
        };
        let mut state = State::new(Discs::at_rest(&pos, &[1.0, 1.0], 1.0), params(0.5));
        let mut space = Lattice { h, l: Mat2::ZERO };
        let r = Stepper::new(Execution::Serial).step(&mut state, &mut space, Request::NONE);
        match r {
            Ok(_) => {
                assert!(accepted, "{h:?} accepted");
                assert!(state.contacts.is_empty(), "{:?}", tracked(&state));
            }
            Err(e) => {
                assert!(!accepted, "{h:?}: {e}");
                assert!(matches!(e, StepError::LatticeTooSmall { .. }), "{e}");
            }
        }
    }
}

#[test]
fn a_disc_a_hair_below_the_cells_origin_is_binned_at_the_far_edge() {
    // Its reduced coordinates are −1e-20: wrapped, 1 − 1e-20 rounds to 1,
    // which must still fall in the last bin of each axis.
    let p = random_loose(200, 0.5, 1.0, 0.5, 16).unwrap();
    let mut centres = p.centres.clone();
    centres[0] = Vec2::new(-1e-20, -1e-20);
    let discs = Discs::at_rest(&centres, &p.radii, 1.0);
    let h = Mat2::diag(p.side, p.side);
    let mut state = State::new(discs.clone(), params(0.3));
    Stepper::new(Execution::Serial)
        .step(&mut state, &mut Lattice { h, l: Mat2::ZERO }, Request::NONE)
        .unwrap();
    let want = brute_force(&discs, Some(h), 0.3);
    assert!(want.iter().any(|k| k.0 == 0), "disc 0 has neighbours");
    assert_eq!(tracked(&state), want);
}

#[test]
fn a_new_skin_rebuilds_the_list_with_it() {
    // A loose packing at rest: only the skin can make its list stale.
    let p = random_loose(200, 0.5, 1.0, 0.5, 15).unwrap();
    let mut state = State::new(Discs::at_rest(&p.centres, &p.radii, 1.0), params(0.1));
    assert!(state.contacts.is_empty());
    assert_eq!(state.contacts.max_radius(), None, "no list built yet");
    let mut space = Lattice {
        h: Mat2::diag(p.side, p.side),
        l: Mat2::ZERO,
    };
    let mut stepper = Stepper::new(Execution::Serial);
    for _ in 0..3 {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    let c = &state.contacts;
    assert_eq!((c.rebuilds, c.skin()), (1, 0.1));
    assert_eq!(c.max_radius(), Some(state.discs.max_radius()));
    assert!(!c.is_empty());
    state.params.skin = 0.4;
    stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    assert_eq!((state.contacts.rebuilds, state.contacts.skin()), (2, 0.4));
    assert_eq!(
        tracked(&state),
        brute_force(&state.discs, Some(space.h), 0.4)
    );
    // As does a list made stale by hand.
    state.contacts.invalidate();
    stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    assert_eq!(state.contacts.rebuilds, 3);
}

#[test]
fn the_list_is_rebuilt_after_a_space_moves_otherwise_than_its_flow_says() {
    // A loose packing at rest: no contact force, no drift of any disc.
    let p = random_loose(200, 0.5, 1.0, 0.5, 14).unwrap();
    let at_rest = || State::new(Discs::at_rest(&p.centres, &p.radii, 1.0), params(0.3));
    let h = Mat2::diag(p.side, p.side);
    let steps = 20;
    // A lattice that follows its own flow (strain 3e-3 in all) keeps the
    // list built at the first step: the strain moves no pair by the skin.
    let mut state = at_rest();
    let mut space = Lattice {
        h,
        l: Mat2::new(1e-2, 5e-3, 0.0, -1e-2),
    };
    let mut stepper = Stepper::new(Execution::Serial);
    for _ in 0..steps {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
    }
    assert_eq!(state.contacts.rebuilds, 1);
    // One that swells by 1e-4 a step behind the discs' back (too little
    // for the strain criterion) is caught at the end of each step, and the
    // next step rebuilds: the list is exact again.
    let mut state = at_rest();
    let mut space = Swelling { h, jump: 1e-4 };
    let mut stepper = Stepper::new(Execution::Serial);
    for n in 1..=steps {
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
        assert_eq!(state.contacts.rebuilds, n, "step {n}");
    }
    let built_on = space.h * (1.0 / (1.0 + 1e-4));
    assert_eq!(
        tracked(&state),
        brute_force(&state.discs, Some(built_on), 0.3)
    );
}

#[test]
fn the_list_is_rebuilt_when_a_disc_may_have_moved_half_the_skin() {
    // One disc in free flight at 0.3 past another far away, in open space:
    // it moves dt·v = 3e-3 a step, and half the skin (0.05) is passed on the
    // 17th step after a rebuild (16.7 steps). No contact, so no force.
    let discs = Discs::at_rest(
        &[
            dem_core::Vec2::new(0.0, 0.0),
            dem_core::Vec2::new(0.0, 50.0),
        ],
        &[1.0, 1.0],
        1.0,
    );
    let mut state = State::new(discs, params(0.1));
    state.discs.vel[0] = dem_core::Vec2::new(0.3, 0.0);
    let mut stepper = Stepper::new(Execution::Serial);
    let mut built_at = Vec::new();
    for n in 0..200 {
        let before = state.contacts.rebuilds;
        stepper
            .step(&mut state, &mut OpenSpace, Request::NONE)
            .unwrap();
        if state.contacts.rebuilds > before {
            built_at.push(n);
        }
    }
    let gaps: Vec<usize> = built_at.windows(2).map(|w| w[1] - w[0]).collect();
    assert_eq!(built_at[0], 0);
    assert!(
        gaps.len() >= 10 && gaps.iter().all(|&g| g == 17),
        "{gaps:?}"
    );
    assert_eq!(state.discs.vel[0], dem_core::Vec2::new(0.3, 0.0));
}

#[test]
fn the_drift_bound_holds_for_a_disc_drifting_along_a_stretching_flow() {
    // A tiny disc moving at 0.3 along x in a lattice stretched along x at
    // γ = 2 (dt·γ = 0.02): its displacement u from the affine motion of its
    // position at the last rebuild grows as u ← (1 + γ·dt)·u + dt·v. While
    // the list stands, the skin criterion with the true u must hold:
    // 2·max|u| + |G − I|·(2·r_max + skin) ≤ skin, G the lattice map since
    // the rebuild. A bound that lets u grow by less than the flow does
    // (a factor 1 − dt·|L|) fails it by 5 % at the 12th step.
    let discs = Discs::at_rest(
        &[dem_core::Vec2::new(1.0, 1.0), dem_core::Vec2::new(6.0, 6.0)],
        &[1e-3, 1e-3],
        1.0,
    );
    let skin = 0.1;
    let mut state = State::new(discs, params(skin));
    state.discs.vel[0] = dem_core::Vec2::new(0.3, 0.0);
    let gamma = 2.0;
    let mut space = Lattice {
        h: Mat2::diag(10.0, 10.0),
        l: Mat2::diag(gamma, -gamma),
    };
    let reach = 2.0 * 1e-3 + skin;
    let mut stepper = Stepper::new(Execution::Serial);
    let (mut x_ref, mut h_ref) = (state.discs.pos.clone(), space.h);
    let mut worst: f64 = 0.0;
    for n in 0..100 {
        let (pos, h) = (state.discs.pos.clone(), space.h);
        let before = state.contacts.rebuilds;
        stepper.step(&mut state, &mut space, Request::NONE).unwrap();
        if state.contacts.rebuilds > before {
            (x_ref, h_ref) = (pos, h);
            continue;
        }
        // The list of the last rebuild was used at this step's start.
        let g = h.mul_mat(&h_ref.inverse().unwrap());
        let u = (0..2)
            .map(|i| (pos[i] - g.apply(x_ref[i])).norm())
            .fold(0.0, f64::max);
        let used = 2.0 * u + (g - Mat2::IDENTITY).norm() * reach;
        assert!(
            used <= skin * (1.0 + 1e-12),
            "step {n}: {used} of the skin {skin}"
        );
        worst = worst.max(used);
    }
    assert!(state.contacts.rebuilds > 5, "{}", state.contacts.rebuilds);
    // The criterion is used to the full, not far from it.
    assert!(worst > 0.9 * skin, "{worst}");
}
