//! Networks built from a few discs, shared by the tests of the static
//! elastic tensor (`networks.rs`), of the incremental response
//! (`increment.rs`) and of the low-rank updates (the unit tests of
//! `src/update.rs`): a rectangular periodic cell after one force
//! evaluation, square and triangular lattices, and the two-disc basis.

use dem_cell::{Assembly, Cell, Control, Servo, ServoConfig};
use dem_core::{ContactLaw, Discs, Execution, Friction, Params, Request, State, Stepper, Vec2};

fn config() -> ServoConfig {
    ServoConfig {
        gain: 0.3,
        max_rate: 1e-3,
        stiffness_interval: 20,
        stiffness_floor: 1e-4,
        stress_tol: 1e-3,
        stall_steps: 50_000,
    }
}

/// Discs at `centres` in a rectangular cell, after one force evaluation
/// (so that the contact list and the normal forces are those of the
/// geometry; the discs start at rest, so every tangential force is zero;
/// the step then moves the discs whose forces do not balance, none in a
/// lattice), with the friction `friction` in the law (the incremental
/// solve takes its `μ` from its options; the law's friction is only the
/// stage's).
pub fn assembly(
    centres: &[Vec2],
    radii: &[f64],
    lx: f64,
    ly: f64,
    stiffness_ratio: f64,
    friction: Friction,
) -> Assembly {
    let discs = Discs::at_rest(centres, radii, 1.0);
    let law = ContactLaw {
        young: 1.0,
        stiffness_ratio,
        friction,
    };
    let state = State::new(
        discs,
        Params {
            law,
            dt: 1e-3,
            damping: 0.2,
            skin: 0.1,
        },
    );
    let mut a = Assembly::new(
        state,
        Cell::rectangle(lx, ly),
        Servo::new([Control::StrainRate(0.0); 3], config()),
    );
    a.step(&mut Stepper::new(Execution::Serial), Request::ALL)
        .unwrap();
    a
}

/// An `m × m` square block of discs of radius 1 at spacings `sx`, `sy`
/// (a lattice, as the cell is periodic), sliding suppressed.
pub fn lattice(m: usize, sx: f64, sy: f64, stiffness_ratio: f64) -> Assembly {
    let centres: Vec<Vec2> = (0..m * m)
        .map(|k| Vec2::new(0.3 + sx * (k % m) as f64, 0.3 + sy * (k / m) as f64))
        .collect();
    assembly(
        &centres,
        &vec![1.0; m * m],
        m as f64 * sx,
        m as f64 * sy,
        stiffness_ratio,
        Friction::NoSliding,
    )
}

/// The contact distance of a B after its A in the two-disc basis.
pub const L1: f64 = 1.75;
/// The contact distance of a B before the next A.
pub const L2: f64 = 1.70;
/// The spacing of the rows.
pub const SY: f64 = 1.58;

/// Three rows of two bases of discs A (radius 1) and B (radius 0.8), B at
/// `L1` after its A and `L2` before the next, rows `SY` apart, `k_t/k_n =
/// 0.8`, sliding suppressed; row `j` shifted by `j·row_shift` in x and
/// every B by `b_lift` in y (so that no branch lies along an axis and the
/// discs need fluctuations to balance).
pub fn two_disc_basis(row_shift: f64, b_lift: f64) -> Assembly {
    let lx = L1 + L2;
    let mut centres = Vec::new();
    let mut radii = Vec::new();
    for j in 0..3 {
        let y = 0.3 + SY * j as f64;
        for b in 0..2 {
            let x = 0.3 + lx * b as f64 + row_shift * j as f64;
            centres.push(Vec2::new(x, y));
            radii.push(1.0);
            centres.push(Vec2::new(x + L1, y + b_lift));
            radii.push(0.8);
        }
    }
    assembly(
        &centres,
        &radii,
        2.0 * lx,
        3.0 * SY,
        0.8,
        Friction::NoSliding,
    )
}

/// A triangular (centred rectangular) lattice of discs of radius 1: rows
/// of 3 discs at spacing `a`, 4 rows `b = √(l_d² − a²/4)` apart, the odd
/// rows shifted by `a/2`, so that each disc touches its two neighbours in
/// the row across `a` (family 0, `φ = 0`) and four in the rows above and
/// below across `l_d` (family 1 at `φ = +φ_d`, family 2 at `φ = π − φ_d`).
/// 12 discs, 12 contacts of each family. `a = l_d` is the regular
/// triangular lattice, with an area per disc `A = (√3/2)·L²`.
pub fn triangular(a: f64, ld: f64, stiffness_ratio: f64) -> Assembly {
    let b = (ld * ld - 0.25 * a * a).sqrt();
    let mut centres = Vec::new();
    for j in 0..4 {
        for i in 0..3 {
            let shift = if j % 2 == 1 { 0.5 * a } else { 0.0 };
            centres.push(Vec2::new(0.3 + a * i as f64 + shift, 0.3 + b * j as f64));
        }
    }
    assembly(
        &centres,
        &[1.0; 12],
        3.0 * a,
        4.0 * b,
        stiffness_ratio,
        Friction::Coulomb(0.3),
    )
}

/// `|a − b|/|b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}
