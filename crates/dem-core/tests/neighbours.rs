//! The grid broad phase against brute force, in open and periodic (sheared)
//! space.

mod common;

use dem_core::pack::random_loose;
use dem_core::{Discs, Execution, Lattice, Mat2, OpenSpace, Params, Request, State, Stepper};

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
    (0..c.len()).map(|k| (c.a[k], c.b[k], c.image[k])).collect()
}

#[test]
fn periodic_grid_finds_exactly_the_brute_force_pairs_under_shear() {
    let p = random_loose(250, 0.5, 1.0, 0.5, 11).unwrap();
    for shear in [0.0, 0.3, -0.45, 0.7] {
        let mut discs = Discs::at_rest(&p.centres, &p.radii, 1.0);
        // Shear the lattice and the discs with it, and move some discs out
        // of the cell (positions are never wrapped).
        let f = Mat2::new(1.0, shear, 0.0, 1.0);
        let h = f.mul_mat(&Mat2::diag(p.side, p.side));
        for (i, x) in discs.pos.iter_mut().enumerate() {
            *x = f.apply(*x);
            if i % 7 == 0 {
                *x += h.apply_image([1, -2]);
            }
        }
        let mut state = State::new(discs, params(0.3));
        let mut space = Lattice { h, l: Mat2::ZERO };
        Stepper::new(Execution::Serial)
            .step(&mut state, &mut space, Request::NONE)
            .unwrap();
        let want = brute_force(&state.discs, Some(h), 0.3);
        assert_eq!(tracked(&state), want, "shear {shear}");
        // Every tracked pair uses the nearest image of b.
        for (a, b, c) in want {
            let d = |c: [i32; 2]| {
                (state.discs.pos[b as usize] + h.apply_image(c) - state.discs.pos[a as usize])
                    .norm()
            };
            for dx in -2..=2 {
                for dy in -2..=2 {
                    let other = [c[0] + dx, c[1] + dy];
                    assert!(
                        d(c) <= d(other) + 1e-12,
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
