//! The incremental response to a stress increment (`statics::stress_increment`)
//! on networks whose response is known by hand: contacts that slide, a
//! lattice that loses its last shear stiffness, a branch that changes part
//! way through the increment, a contact that opens, and the linearity (and
//! positive homogeneity) of the response.
//!
//! Most networks here are Bravais lattices (one disc per primitive cell, a
//! few copies of it in the periodic cell): every disc then has the same
//! surroundings, so under a homogeneous cell strain `E` the forces on every
//! disc balance with no fluctuating displacement, and the only unknowns
//! besides `E` are one rotation `θ` common to all discs. That makes the
//! incremental response a small system solved by hand. The notation, for a
//! family of contacts of branch `l = L·n` (`n = (cos φ, sin φ)`,
//! `t = e_z × n = (−sin φ, cos φ)`), with `A` the area per disc:
//!
//! - normal strain `ε_n = n·E·n`, turning of the branch `ω = t·E·n`;
//! - `df_n = −k_n·L·ε_n`; the slip is `L·ω − (l_a + l_b)·θ = L·(ω − θ)`
//!   (the lever arms `r − δ/2` add up to the centre distance), so a
//!   sticking contact has `df_t = −k_t·L·(ω − θ)` and a sliding one
//!   `df_t = sign(f_t)·μ·df_n`;
//! - each disc is `a` of one contact of every family and `b` of another,
//!   so its torque balance is `Σ_families df_t = 0` (lever arms equal);
//! - without the terms of the carried forces the stress increment is
//!   `dσ = −(L/A)·Σ_families [df_n·n⊗n + df_t·sym(t⊗n)]`.
//!
//! Conventions of the engine: stress positive in tension (a state under
//! pressure `p` has `σ = −p·I`), `f_n = k_n·δ ≥ 0`, `f_t` along `t`
//! (invariant under swapping `a` and `b`: both `n` and `t` flip), strains
//! `[xx, yy, xy]` with the tensor shear. With `E = 1` and discs of radius
//! 1 the normal stiffness is `k_n = E·2·1·1/(1 + 1) = 1`.

use dem_cell::Assembly;
use dem_core::{Friction, Vec2};
use plasticity::Sym2;
use statics::{
    BranchCounts, IncrementOptions, IncrementResponse, Outcome, elastic_tensor, stress_increment,
};

use crate::builders::{assembly, lattice, rel, triangular, two_disc_basis};

/// The family of contact `k` of [`triangular`] (or of [`lattice`], where
/// family 0 is `x` and the others are `y`): 0 along `x`, 1 for a branch
/// with `l_x·l_y > 0`, 2 otherwise.
fn family(a: &Assembly, k: usize) -> usize {
    let l = a.state.contacts.branch(k, &a.state.discs.pos, &a.cell.h);
    if l.y.abs() < 1e-9 * l.norm() {
        0
    } else if l.x * l.y > 0.0 {
        1
    } else {
        2
    }
}

/// Set the tangential force of every contact of family `f` to
/// `ratio[f]·f_n` (`f_n` its own normal force); returns the number of
/// contacts of each family.
fn preload(a: &mut Assembly, ratio: [f64; 3]) -> [usize; 3] {
    let mut n = [0; 3];
    let active: Vec<usize> = a.state.contacts.active().collect();
    for k in active {
        let f = family(a, k);
        n[f] += 1;
        let c = &mut a.state.contacts;
        c.ft[k] = ratio[f] * c.normal_force[k];
    }
    n
}

/// Set the stored normal force of every contact to `k_n·δ` of the
/// current positions.
fn forces_from_geometry(a: &mut Assembly) {
    let (discs, law) = (&a.state.discs, a.state.params.law);
    let c = &mut a.state.contacts;
    let active: Vec<usize> = c.active().collect();
    for k in active {
        let (i, j) = (c.a()[k] as usize, c.b()[k] as usize);
        let (ri, rj) = (discs.radius[i], discs.radius[j]);
        let overlap = ri + rj - c.branch(k, &discs.pos, &a.cell.h).norm();
        assert!(overlap > 0.0);
        c.normal_force[k] = law.normal_stiffness(ri, rj) * overlap;
    }
}

fn opts(mu: f64, substeps: usize, geometric: bool) -> IncrementOptions {
    IncrementOptions {
        mu,
        substeps,
        geometric,
        ..IncrementOptions::default()
    }
}

fn run(a: &Assembly, dsigma: [f64; 3], o: IncrementOptions) -> IncrementResponse {
    stress_increment(&a.state, &a.cell.h, dsigma, &o).unwrap()
}

fn norm(v: &[f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// `|a − b|/|b|` of two strain (or stress) triples.
fn rel3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    norm(&d) / norm(b).max(1e-300)
}

fn counts(stick: usize, slide: usize, open: usize) -> BranchCounts {
    BranchCounts { stick, slide, open }
}

// The regular triangular lattice of tests 1, 3 and 5: `L = 1.98`,
// `δ = 0.02`, `f_n = k_n·δ = 0.02`.
const TRI_L: f64 = 1.98;

/// The shear compliances of the regular triangular lattice without the
/// terms of the carried forces, by hand (module doc; `K = k_n·L²/A`,
/// `ρ = k_t/k_n`), for a pure shear `E = [[0, e], [e, 0]]`. Per family
/// (`φ = 0, 60°, 120°`): `ε_n = 0, (√3/2)·e, −(√3/2)·e`, `ω = e, −e/2,
/// −e/2`; `n⊗n` has `xy = 0, √3/4, −√3/4` and `sym(t⊗n)` has `xy = 1/2,
/// −1/4, −1/4`.
///
/// - Every contact sticking: the torque balance `Σ ρ·(ω − θ) = 0` gives
///   `θ = 0` (`Σ ω = 0`), and `σ_xy/K = (√3/4)·(ε_1 − ε_2) +
///   ρ·(e/2 + e/8 + e/8) = (3/4)·(1 + ρ)·e`.
/// - Family 0 sliding, `df_t = sign·μ·df_n = 0` (no normal strain): the
///   torque balance of the others, `ω_1 + ω_2 − 2θ = 0`, gives
///   `θ = −e/2`, whence their `df_t = −k_t·L·(−e/2 + e/2) = 0` too; only
///   the normal springs of the diagonals are left: `σ_xy/K = (3/4)·e`.
///
/// `σ_xx` and `σ_yy` depend on `e_xx`, `e_yy` only in both cases (with an
/// invertible block), so a pure shear stress gives a pure shear strain.
/// Returns `(C_stick, C_slide)` with `e_xy = C·σ_xy`.
fn triangular_shear_compliances(rho: f64) -> (f64, f64) {
    let kn = 1.0;
    let area = 0.75_f64.sqrt() * TRI_L * TRI_L;
    let k = kn * TRI_L * TRI_L / area;
    (4.0 / (3.0 * k * (1.0 + rho)), 4.0 / (3.0 * k))
}

/// Test 1: one family of contacts at its Coulomb limit, pushed further
/// along it by a shear stress increment.
///
/// The regular triangular lattice (`k_t = k_n`, `μ = 0.3`) with the
/// horizontal contacts at `f_t = −μ·f_n` and the diagonal ones at
/// `+μ·f_n/2` (the torques `−(r − δ/2)·Σ f_t` on every disc balance, and
/// every disc's forces balance as it is a Bravais lattice): the stress
/// has `σ_xy = −(L/A)·Σ f_t·sym(t⊗n)_xy = (L/A)·(3/4)·μ·f_n > 0`. A
/// further `dσ_xy = s > 0` gives a trial `df_t = −k_t·L·(ω − θ) =
/// −(3/2)·k_t·L·e < 0` to the horizontal contacts (pushing them past
/// `−μ·f_n`): they slide, and the shear compliance is `C_slide =
/// 4/(3K)`, twice the sticking `4/(3K·2)`. The diagonal contacts keep
/// `f_t = μ·f_n/2`, inside their cone.
#[test]
fn contacts_at_their_limit_slide_with_the_hand_compliance() {
    let rho = 1.0;
    let mu = 0.3;
    let mut a = triangular(TRI_L, TRI_L, rho);
    let n = preload(&mut a, [-mu, 0.5 * mu, 0.5 * mu]);
    assert_eq!(n, [12, 12, 12], "12 contacts in each family");
    let (c_stick, c_slide) = triangular_shear_compliances(rho);
    let s = 1e-5;
    // One sub-increment: one linear solve of the model without the
    // carried forces, which is the hand model exactly (with several, the
    // sub-increments after the first aim at the Love–Weber stress of the
    // path, which has those terms; the next test has them by hand).
    let r = run(&a, [0.0, 0.0, s], opts(mu, 1, false));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.at_limit, 12, "the horizontal contacts start at the limit");
    assert_eq!(r.branches, counts(24, 12, 0), "{r:?}");
    assert_eq!(r.substeps, 1);
    assert!(
        rel(r.deps[2], c_slide * s) < 1e-9,
        "e_xy {} against {} by hand (sliding), {} if they stuck",
        r.deps[2],
        c_slide * s,
        c_stick * s
    );
    assert!(rel(c_slide, c_stick) > 0.5);
    assert!(r.deps[0].abs() < 1e-9 * r.deps[2].abs(), "{:?}", r.deps);
    assert!(r.deps[1].abs() < 1e-9 * r.deps[2].abs(), "{:?}", r.deps);
    // Positive second-order work: dσ:dε = s·2·e_xy > 0.
    assert!(r.second_order_work.is_some_and(|w| w > 0.0));

    // Just inside the limit (`|f_t| = μ·f_n·(1 − 1e-7)`): the first guess
    // is the stick branch, which the trial force exceeds at once; the
    // active set must turn the horizontal contacts to sliding. One
    // sub-increment, taken wholly on the sliding branch: `C_slide·s`, the
    // gap of 1e-7·μ·f_n (the first 2e-5 of the increment's sticking
    // `df_t`) left out of the strain (it is a 1e-5 correction).
    let mut b = triangular(TRI_L, TRI_L, rho);
    let inside = 1.0 - 1e-7;
    preload(&mut b, [-mu * inside, 0.5 * mu * inside, 0.5 * mu * inside]);
    let r = run(&b, [0.0, 0.0, s], opts(mu, 1, false));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.at_limit, 0);
    assert!(r.passes >= 2, "a branch changed: at least two solves");
    assert_eq!(r.branches, counts(24, 12, 0), "{r:?}");
    assert!(rel(r.deps[2], c_slide * s) < 1e-5, "{:?}", r.deps);
}

/// Test 1 with the terms of the carried forces, by hand. Per family, with
/// `F = f_n·n + f_t·t` and `E·n = ε_n·n + ω·t`, the increment of
/// `F⊗l` (symmetrised) is `L·[(df_n + f_n·ε_n − f_t·ω)·n⊗n + (df_t +
/// 2·f_n·ω + f_t·ε_n)·sym(t⊗n) + f_t·ω·t⊗t]`: the normal force turning
/// with the branch (`f_n·ω·t`), the tangential one with it (`−f_t·ω·n`),
/// and the branch stretching (`F⊗E·l`). Under a pure shear `e`, the
/// horizontal family sliding (`df_t = 0`, `θ = −e/2` as without those
/// terms, since the torque balance gains only `Σ f_t·ε_n = 0`) and the
/// `xy` parts above: `Σ_xy = (3/4)·(f_n − k_n·L)·e + f_n·e + f_n·e/2`,
/// so `σ_xy = (3/4)·(L²/A)·(k_n − 3·f_n/L)·e`; sticking, the `k_t` terms
/// add `(3/4)·(L²/A)·k_t`. These are 3 % (`3δ/L`) below the values
/// without the carried forces.
///
/// Neglected: the `f_t` terms also give `σ_xx = −σ_yy ∝ (3/8)·f_t·e`,
/// so a pure shear stress comes with normal strains of relative order
/// `μ·δ/L`, which return to `σ_xy` through the sliding coupling
/// `df_t = sign·μ·df_n`: a relative correction of order `μ²·δ/L`, 1e-4
/// for `μ = 0.1` (measured: 2.6e-5 here, 1.1e-4 at `μ = 0.2`, 4.2e-4 at
/// `μ = 0.4`, as `μ²`). The tolerance is 2e-4, against a 3 % effect.
#[test]
fn carried_forces_soften_the_sliding_lattice_as_by_hand() {
    let rho = 1.0;
    let mu = 0.1;
    let mut a = triangular(TRI_L, TRI_L, rho);
    preload(&mut a, [-mu, 0.5 * mu, 0.5 * mu]);
    let (kn, l) = (1.0, TRI_L);
    let f_n = kn * (2.0 - l);
    let area = 0.75_f64.sqrt() * l * l;
    let d_slide = 0.75 * l * l / area * (kn - 3.0 * f_n / l);
    let s = 1e-5;
    let r = run(&a, [0.0, 0.0, s], opts(mu, 4, true));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.branches, counts(24, 12, 0), "{r:?}");
    assert!(
        rel(r.deps[2], s / d_slide) < 2e-4,
        "e_xy {} against {} by hand",
        r.deps[2],
        s / d_slide
    );
    let (_, c_plain) = triangular_shear_compliances(rho);
    assert!(rel(c_plain * s, s / d_slide) > 2e-2);
    // With every term, the Love–Weber stress of the final configuration
    // is the target to second order in the strain (1e-5; measured 7e-6).
    assert!(
        rel3(&r.dsigma, &[0.0, 0.0, s]) < 5e-5,
        "achieved {:?}",
        r.dsigma
    );

    // Unloading from the limit: the horizontal contacts stick, with the
    // sticking stiffness `(3/4)·(L²/A)·(k_n + k_t − 3·f_n/L)`. Sticking,
    // no `μ·df_n` coupling returns the normal strains to the shear: the
    // neglected terms are of order `(μ·δ/L)²`, and the relinearisation's
    // of the strain, 1e-5.
    let d_stick = 0.75 * l * l / area * (kn + rho * kn - 3.0 * f_n / l);
    let r = run(&a, [0.0, 0.0, -s], opts(mu, 4, true));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.branches, counts(36, 0, 0), "{r:?}");
    assert!(
        rel(r.deps[2], -s / d_stick) < 1e-4,
        "e_xy {} against {} by hand",
        r.deps[2],
        -s / d_stick
    );
}

/// Test 2: the square lattice under isotropic pressure, `k_t = k_n/2`,
/// `μ = 0.001`, in pure shear.
///
/// Sticking, by hand (`networks.rs`): `D_33 = k_t − 2·k_n·δ/L` with the
/// carried forces, `k_t` without. Every contact's tangential force grows
/// as `|f_t| = k_t·L·e_xy` (the x contacts negative, the y ones
/// positive, `θ = 0`), to the limit `μ·f_n` at `e* = μ·f_n/(k_t·L)`,
/// both families at once. Beyond it both slide, with `df_t = sign·μ·df_n
/// = 0` under a shear (no normal strain): nothing resists the shear but
/// the carried forces. Without them the lattice is a mechanism, the
/// condensed shear stiffness exactly zero (every disc rolls on its
/// neighbours): `Outcome::Singular`. With them the shear stiffness of
/// the sliding lattice is `D_33 = −2·k_n·δ/L < 0`: the sliding solution
/// of a further `dσ_xy > 0` has `de_xy < 0`, which unloads the contacts
/// (they would stick), while the sticking solution overloads them: past
/// the peak there is no static solution under stress control, and the
/// active set comes back to the branches it started from
/// (`Outcome::Cycling`; `Unstable` would be as right, the sliding branch
/// having negative second-order work).
#[test]
fn square_lattice_shears_elastically_then_has_no_static_answer() {
    let l = 1.98;
    let rho = 0.5;
    let mu = 0.001;
    let a = lattice(3, l, l, rho);
    let kn = a.state.params.law.normal_stiffness(1.0, 1.0);
    let kt = rho * kn;
    let f_n = kn * (2.0 - l);
    let e_star = mu * f_n / (kt * l);

    // Below the peak, with the carried forces.
    let d33 = kt - 2.0 * kn * (2.0 - l) / l;
    let s_star = d33 * e_star;
    let s = 0.5 * s_star;
    let r = run(&a, [0.0, 0.0, s], opts(mu, 4, true));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.branches, counts(18, 0, 0), "{r:?}");
    assert_eq!(r.at_limit, 0);
    // Strains of 1e-5: relinearising moves the answer by that order.
    assert!(
        rel(r.deps[2], s / d33) < 1e-4,
        "e_xy {} against {} by hand",
        r.deps[2],
        s / d33
    );
    assert!(rel(s / d33, s / kt) > 3e-2, "the carried forces matter");
    assert!(r.deps[0].abs() < 1e-4 * r.deps[2].abs());
    assert!(r.deps[1].abs() < 1e-4 * r.deps[2].abs());

    // Past the peak: 2.5·s* in four sub-increments of 0.625·s*. The first
    // sticks (to 0.625 of the limit); the second crosses it.
    let r = run(&a, [0.0, 0.0, 2.5 * s_star], opts(mu, 4, true));
    assert!(
        matches!(r.outcome, Outcome::Cycling | Outcome::Unstable),
        "past the peak of a softening lattice: {r:?}"
    );
    assert_eq!(r.failed_substep, Some(1), "{r:?}");

    // Without the carried forces: the sliding lattice is a mechanism,
    // found in the sub-increment that crosses the limit; the solve stops
    // there, with the strain of the first, sticking, sub-increment:
    // `0.625·s*/k_t`, `s* = k_t·e* = μ·f_n/L` (the stress ratio
    // `σ_xy/p = μ`, `p = f_n/L`).
    let s_star = kt * e_star;
    assert!(rel(s_star, mu * f_n / l) < 1e-12);
    let r = run(&a, [0.0, 0.0, 2.5 * s_star], opts(mu, 4, false));
    assert_eq!(r.outcome, Outcome::Singular, "{r:?}");
    assert_eq!(r.failed_substep, Some(1), "{r:?}");
    assert_eq!(r.substeps, 1);
    assert!(
        rel(r.deps[2], 0.625 * s_star / kt) < 1e-4,
        "e_xy {} against {} by hand",
        r.deps[2],
        0.625 * s_star / kt
    );
}

/// Test 3: the limit reached at a known fraction `λ` of the increment.
///
/// The regular triangular lattice, `k_t = k_n`, `μ = 0.1`, the horizontal
/// contacts at `f_t = −β·μ·f_n` (`β = 0.99`) and the diagonal ones at
/// `+β·μ·f_n/2`. The compliances in pure shear, with the carried forces
/// (`carried_forces_soften_the_sliding_lattice_as_by_hand`): `C_stick = 1/D_stick`, `C_slide = 1/D_slide`,
/// `D = (3/4)·(L²/A)·(k_n [+ k_t] − 3·f_n/L)`. Sticking, a shear stress
/// `σ` turns the horizontal branches by `ω = e = C_stick·σ` with `θ = 0`
/// (the torque balance gains only `Σ f_t·ε_n = 0`), so their
/// `df_t = −k_t·L·e`: they reach `−μ·f_n` at
/// `σ* = (1 − β)·μ·f_n/(k_t·L·C_stick)`; the increment is `s = σ*/λ`,
/// `λ = 0.372`. By hand `e_xy = C_stick·λ·s + C_slide·(1 − λ)·s`.
///
/// With `N` sub-increments, the one in which the limit is crossed cannot
/// follow both branches: taken wholly on the sliding branch (the stick
/// branch fails the check there, the slide branch passes it), its strain
/// is too large by at most one sub-increment's difference,
/// `(s/N)·(C_slide − C_stick)`, and never too small. So `e_xy` lies in
/// `[exact, exact + (s/N)·(C_slide − C_stick)]`, to the neglected terms
/// of `carried_forces_soften_the_sliding_lattice_as_by_hand` (`~μ²·δ/L`,
/// 3e-5) and the relinearisation's, of the order of the strain (4e-5):
/// 2e-4 of `e_xy`. At `N = 100` the band is 0.6 % wide; either branch
/// alone is more than 10 % off.
#[test]
fn the_branch_changes_part_way_through_the_increment() {
    let rho = 1.0;
    let mu = 0.1;
    let beta = 0.99;
    let lambda = 0.372;
    let mut a = triangular(TRI_L, TRI_L, rho);
    preload(&mut a, [-beta * mu, 0.5 * beta * mu, 0.5 * beta * mu]);
    let (kn, l) = (1.0, TRI_L);
    let (kt, f_n) = (rho * kn, kn * (2.0 - l));
    let area = 0.75_f64.sqrt() * l * l;
    let c_stick = 1.0 / (0.75 * l * l / area * (kn + kt - 3.0 * f_n / l));
    let c_slide = 1.0 / (0.75 * l * l / area * (kn - 3.0 * f_n / l));
    let sigma_star = (1.0 - beta) * mu * f_n / (kt * l * c_stick);
    let s = sigma_star / lambda;
    let exact = s * (lambda * c_stick + (1.0 - lambda) * c_slide);
    assert!(rel(exact, c_stick * s) > 0.3 && rel(exact, c_slide * s) > 0.1);
    let tol = 2e-4 * exact;
    for n in [1usize, 20, 100] {
        let r = run(&a, [0.0, 0.0, s], opts(mu, n, true));
        assert_eq!(r.outcome, Outcome::Converged, "{n} sub-increments: {r:?}");
        assert_eq!(r.branches, counts(24, 12, 0), "{r:?}");
        let band = s / n as f64 * (c_slide - c_stick);
        let over = r.deps[2] - exact;
        assert!(
            over > -tol && over < band + tol,
            "{n} sub-increments: e_xy {} against {exact} by hand, within {band} above",
            r.deps[2]
        );
        // The normal strains of the neglected couplings, `~μ·δ/L` of it.
        assert!(r.deps[0].abs() < 1e-2 * r.deps[2].abs(), "{:?}", r.deps);
        assert!(r.deps[1].abs() < 1e-2 * r.deps[2].abs(), "{:?}", r.deps);
        // The stress reached. The crossing sub-increment's sliding branch
        // has `df_t = 0` for the horizontal contacts, and at its end their
        // force is set to the limit: the way to it that the sub-increment
        // still had (at most one sub-increment's sticking
        // `k_t·L·C_stick·s/N`) enters the forces outside the solve, and
        // with it `(L/2A)·gap` of `σ_xy`: the stress reached exceeds the
        // target by at most that, besides second-order terms of order
        // `e·s` (measured: up to 2·e·s in `σ_xx`).
        let bound = l / (2.0 * area) * kt * l * c_stick * s / n as f64;
        let second = 5.0 * r.deps[2].abs() * s;
        let over = r.dsigma[2] - s;
        assert!(
            over > -second && over < bound + second,
            "{n} sub-increments: σ_xy reached {} for {s}, within {bound} above",
            r.dsigma[2]
        );
        assert!(
            r.dsigma[0].abs() < second && r.dsigma[1].abs() < second,
            "{n} sub-increments: σ reached {:?} for [0, 0, {s}]",
            r.dsigma
        );
    }

    // Without the carried forces and in one sub-increment (one solve of
    // that model, [`triangular_shear_compliances`]), the whole increment
    // slides: `C_slide·s` exactly.
    let (_, c_plain) = triangular_shear_compliances(rho);
    let r = run(&a, [0.0, 0.0, s], opts(mu, 1, false));
    assert_eq!(r.branches, counts(24, 12, 0), "{r:?}");
    assert!(rel(r.deps[2], c_plain * s) < 1e-9, "{:?}", r.deps);
}

/// Test 4: a lightly loaded contact opens under a tensile increment.
///
/// A triangular lattice stretched in x: spacing in the rows `a = 2 − δ_1`,
/// `δ_1 = 1e-5` (the horizontal contacts carry `f_n1 = k_n·δ_1`, light),
/// diagonals `l_d = 1.98`; `c = a/(2·l_d)`, `s = b/l_d` the cosine and
/// sine of the diagonals, `A = a·b`, `K_d = k_n·l_d²/A`, `K_1 = k_n·a²/A`,
/// `ρ = k_t/k_n = 0.5` (with `ρ = 1` the diagonals alone have no
/// Poisson effect and `e_yy` would be zero), without the carried forces. Under normal strains only,
/// `ω_1 = 0`, `ω_2 = −ω_3 = c·s·(e_yy − e_xx)`, `θ = 0`, and by hand
/// (module doc) the diagonals give
/// `σ_xx/K_d = 2c⁴·e_xx + 2c²s²·e_yy + 2ρc²s²·(e_xx − e_yy)`,
/// `σ_yy/K_d = 2c²s²·e_xx + 2s⁴·e_yy − 2ρc²s²·(e_xx − e_yy)`, nothing in
/// `σ_xy`; the horizontal contacts add `K_1·e_xx` to `σ_xx` while closed.
/// Their force `f_n1 − k_n·a·e_xx` vanishes at `e_xx = δ_1/a`, at a stress
/// `σ_o`; past it they open: released, their compressive share
/// `−f_n1·a/A` of `σ_xx` goes, and the diagonals alone carry the rest,
/// `D_d·e = [σ − f_n1·a/A, 0]` (this is also the piecewise-linear path:
/// sticking to `σ_o`, then `D_d`).
#[test]
fn a_lightly_loaded_contact_opens_under_tension() {
    let rho = 0.5;
    let d1 = 1e-5;
    let (a_sp, ld) = (2.0 - d1, 1.98);
    let a = triangular(a_sp, ld, rho);
    let kn = 1.0;
    let b = (ld * ld - 0.25 * a_sp * a_sp).sqrt();
    let area = a_sp * b;
    let (c, s) = (0.5 * a_sp / ld, b / ld);
    let (c2, s2) = (c * c, s * s);
    let kd = kn * ld * ld / area;
    let k1 = kn * a_sp * a_sp / area;
    let dd = [
        [
            kd * (2.0 * c2 * c2 + 2.0 * rho * c2 * s2),
            kd * (2.0 * c2 * s2 - 2.0 * rho * c2 * s2),
        ],
        [
            kd * (2.0 * c2 * s2 - 2.0 * rho * c2 * s2),
            kd * (2.0 * s2 * s2 + 2.0 * rho * c2 * s2),
        ],
    ];
    let solve2 = |m: [[f64; 2]; 2], r: [f64; 2]| {
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        [
            (r[0] * m[1][1] - m[0][1] * r[1]) / det,
            (m[0][0] * r[1] - m[1][0] * r[0]) / det,
        ]
    };
    let mut closed = dd;
    closed[0][0] += k1;
    let f_n1 = kn * d1;
    // The stress at which the horizontal contacts open.
    let per_unit = solve2(closed, [1.0, 0.0]);
    let sigma_open = d1 / a_sp / per_unit[0];
    let target = 3.0 * sigma_open;
    let want = solve2(dd, [target - f_n1 * a_sp / area, 0.0]);
    // With the carried forces (`f_t = 0` here): per diagonal the
    // increment of `F⊗l` gains `f_n·ε_n·n⊗n + 2·f_n·ω·sym(t⊗n)` (the
    // branch stretching and the normal force turning, module doc and the
    // tests of `networks.rs`), so `k_n·l_d → k_n·l_d − f_n` and
    // `k_t·l_d → k_t·l_d − 2·f_n` in the springs' rows (`θ` stays 0), and
    // the area grows with `tr ε`: `−σ_d·tr ε`, `σ_d = −(l_d/A)·f_nd·
    // [2c², 2s²]` the diagonals' stress. (The solve takes the area term
    // of the whole stress, the opening contacts' `f_n1·a/A` with it: a
    // difference of `σ_1·tr ε`, 1e-5 of the increment here, of the order
    // of the second-order terms as the opening strain is `δ_1/a`.)
    let f_nd = kn * (2.0 - ld);
    let kn_g = ld / area * (kn * ld - f_nd);
    let kt_g = ld / area * (rho * kn * ld - 2.0 * f_nd);
    let sig_d = [-ld / area * f_nd * 2.0 * c2, -ld / area * f_nd * 2.0 * s2];
    let dd_geo = [
        [
            kn_g * 2.0 * c2 * c2 + kt_g * 2.0 * c2 * s2 - sig_d[0],
            kn_g * 2.0 * c2 * s2 - kt_g * 2.0 * c2 * s2 - sig_d[0],
        ],
        [
            kn_g * 2.0 * c2 * s2 - kt_g * 2.0 * c2 * s2 - sig_d[1],
            kn_g * 2.0 * s2 * s2 + kt_g * 2.0 * c2 * s2 - sig_d[1],
        ],
    ];
    let want_geo = solve2(dd_geo, [target - f_n1 * a_sp / area, 0.0]);
    let stuck = solve2(closed, [target, 0.0]);
    assert!(want[0] > d1 / a_sp, "open at the end");

    // One sub-increment: the stick branch fails (the horizontal normal
    // forces go negative), the open branch holds; the strain is that of
    // the linear model exactly.
    let r = run(&a, [target, 0.0, 0.0], opts(0.5, 1, false));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.branches, counts(24, 0, 12), "{r:?}");
    assert!(
        rel(r.deps[0], want[0]) < 1e-9 && rel(r.deps[1], want[1]) < 1e-9,
        "deps {:?} against {want:?} by hand ({stuck:?} if they held)",
        r.deps
    );
    assert!(r.deps[2].abs() < 1e-9 * r.deps[0].abs());
    assert!(rel(want[0], stuck[0]) > 0.1, "the opening matters");
    // The opened contacts carry nothing at the end, so the achieved
    // stress (Love–Weber of the final configuration) has their share
    // `f_n1·a/A` (30 % of the target) of tension; it is the target but for
    // the terms of the carried forces, which this solve leaves out (~1 %).
    assert!(f_n1 * a_sp / area > 0.2 * target);
    assert!(rel(r.dsigma[0], target) < 2e-2, "{:?}", r.dsigma);

    // With the carried forces, one sub-increment: the hand value with
    // them, to 1e-4 (the area term above).
    let r = run(&a, [target, 0.0, 0.0], opts(0.5, 1, true));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.branches, counts(24, 0, 12), "{r:?}");
    assert!(
        rel(r.deps[0], want_geo[0]) < 1e-4 && rel(r.deps[1], want_geo[1]) < 1e-4,
        "deps {:?} against {want_geo:?} by hand",
        r.deps
    );
    assert!(
        rel(want_geo[1], want[1]) > 1e-2,
        "the carried forces matter"
    );

    // Four sub-increments of 0.75·σ_o, with the carried forces: the
    // second opens them; the last ones no longer count them (they are out
    // of the network). The strain is the hand value to the
    // relinearisation's terms, of the order of the strain (5e-5; measured
    // 2e-5 and 3e-5), and the carried forces of the closed horizontal
    // contacts, `f_n1·e`.
    let r = run(&a, [target, 0.0, 0.0], opts(0.5, 4, true));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.branches, counts(24, 0, 0), "{r:?}");
    let want = want_geo;
    assert!(
        rel(r.deps[0], want[0]) < 2e-4 && rel(r.deps[1], want[1]) < 2e-4,
        "deps {:?} against {want:?}",
        r.deps
    );
}

/// Test 5: where no branch changes the response is linear: it is the
/// static elastic compliance, and doubling or negating the increment
/// doubles or negates the strain. The two-disc basis of `networks.rs`
/// with its rows and B discs shifted (every coupling of the compliance),
/// with the carried forces.
#[test]
fn the_response_is_linear_where_no_branch_changes() {
    let mut a = two_disc_basis(0.05, 0.02);
    // The engine's step integrates the discs after the force evaluation,
    // so the stored normal forces of this (unbalanced) state lag its
    // positions (by up to 3e-8 here, 2e-10 in the stress, 1e-3 of the
    // increment). Set them to the geometry's, so that the achieved stress
    // is the target to second order whichever of the two the solve reads.
    forces_from_geometry(&mut a);
    let t = elastic_tensor(&a.state, &a.cell.h, 1.0).unwrap();
    let ds = [2.0e-7, -1.1e-7, 1.3e-7];
    let elastic = t.compliance.apply(&Sym2::from_array(ds));
    let want = [elastic.xx, elastic.yy, elastic.xy];
    let o = opts(f64::INFINITY, 4, true);
    let r1 = run(&a, ds, o);
    assert_eq!(r1.outcome, Outcome::Converged, "{r1:?}");
    assert_eq!(r1.branches.slide + r1.branches.open, 0);
    // Strains of ~4e-7: the relinearisation moves the answer by that
    // order, relatively.
    assert!(
        rel3(&r1.deps, &want) < 1e-6,
        "deps {:?} against C·dσ {want:?}",
        r1.deps
    );
    assert!(rel3(&r1.dsigma, &ds) < 1e-6, "achieved {:?}", r1.dsigma);
    let r2 = run(&a, ds.map(|v| 2.0 * v), o);
    let rn = run(&a, ds.map(|v| -v), o);
    assert!(rel3(&r2.deps, &r1.deps.map(|v| 2.0 * v)) < 1e-6);
    assert!(rel3(&rn.deps, &r1.deps.map(|v| -v)) < 1e-6);
    // One sub-increment is one linear solve: homogeneous to round-off,
    // which is that of reading the strain back from the cell,
    // `H'·H⁻¹ − I`: ~1e-16 of the cell's entries on a strain of 4e-7,
    // some 1e-9 relatively (measured 3e-10 and 9e-10; it falls as the
    // increment grows, 4e-14 at ten thousand times it).
    let o1 = opts(f64::INFINITY, 1, true);
    let q1 = run(&a, ds, o1);
    let q2 = run(&a, ds.map(|v| 2.0 * v), o1);
    let qn = run(&a, ds.map(|v| -v), o1);
    assert!(rel3(&q2.deps, &q1.deps.map(|v| 2.0 * v)) < 1e-8);
    assert!(rel3(&qn.deps, &q1.deps.map(|v| -v)) < 1e-8);
    assert!(rel3(&q1.deps, &want) < 1e-6);
    // A finite friction that no contact reaches (every `f_t` is zero in
    // this state): the same branches, the same answer.
    let f = run(&a, ds, opts(0.5, 4, true));
    assert_eq!(f.outcome, Outcome::Converged);
    assert_eq!(f.branches, r1.branches);
    assert!(rel3(&f.deps, &r1.deps) < 1e-12);
}

/// Test 5, where the branches change: from a state at the Coulomb limit
/// (test 1's lattice), the response is positively homogeneous of degree
/// one (each branch is a cone in stress space) but not linear: `+s`
/// slides with `C_slide`, `−s` unloads the contacts, which stick, with
/// `C_stick`. With one sub-increment, the doubling is exact to round-off.
#[test]
fn the_response_is_homogeneous_but_not_linear_at_the_limit() {
    let rho = 1.0;
    let mu = 0.3;
    let mut a = triangular(TRI_L, TRI_L, rho);
    preload(&mut a, [-mu, 0.5 * mu, 0.5 * mu]);
    let (c_stick, c_slide) = triangular_shear_compliances(rho);
    let s = 1e-5;
    let ds = [0.2 * s, -0.1 * s, s];
    let o = opts(mu, 1, false);
    let r1 = run(&a, ds, o);
    let r2 = run(&a, ds.map(|v| 2.0 * v), o);
    assert_eq!(r1.outcome, Outcome::Converged);
    assert_eq!(r1.branches, counts(24, 12, 0), "{r1:?}");
    assert_eq!(r2.branches, r1.branches);
    // Round-off of reading the strain (1e-5) back from the cell: ~1e-11.
    assert!(
        rel3(&r2.deps, &r1.deps.map(|v| 2.0 * v)) < 1e-9,
        "{:?} against twice {:?}",
        r2.deps,
        r1.deps
    );
    // Pure shear both ways: the hand compliances.
    let up = run(&a, [0.0, 0.0, s], o);
    let down = run(&a, [0.0, 0.0, -s], o);
    assert_eq!(up.branches, counts(24, 12, 0), "{up:?}");
    assert_eq!(down.branches, counts(36, 0, 0), "{down:?}");
    assert!(rel(up.deps[2], c_slide * s) < 1e-9, "{:?}", up.deps);
    assert!(rel(down.deps[2], -c_stick * s) < 1e-9, "{:?}", down.deps);
}

/// Test 4 with a tangential force on the opening contacts: released with
/// them, as a torque on the discs and a shear stress.
///
/// The stretched triangular lattice of the last test with the horizontal
/// contacts at `f_t = τ_1 = 0.4·f_n1` and the diagonals at
/// `τ_d = −a·τ_1/(2·l_d)` each (the torque on every disc,
/// `−(a/2)·2·τ_1 − (l_d/2)·2·2·τ_d`, vanishes). Opening releases the
/// torque `+(a/2)·τ_1` of each horizontal contact on both of its discs,
/// `a·τ_1` per disc, which the diagonals take up: `Σ_d df_t = a·τ_1/l_d`,
/// so with `df_t = −k_n·l_d·g`, `g_2 + g_3 = −2γ`, `γ = a·τ_1/(2·k_n·l_d²)`:
/// `θ = (c² − s²)·e_xy + γ/ρ`, `g_2 = ρ·c·s·(e_yy − e_xx) − γ`,
/// `g_3 = −ρ·c·s·(e_yy − e_xx) − γ`. The normal rows are those of the
/// last test (`γ` cancels in `g_2 − g_3`); the shear row gains the
/// released shear share `+τ_1·a/(2A)`:
/// `σ_xy = K_d·[4c²s²·e_xy − (c² − s²)·γ] + τ_1·a/(2A) = 0`, and as
/// `τ_1·a/(2A) = K_d·γ`, `e_xy = −γ·(1 − c² + s²)/(4c²s²) = −γ/(2c²)`.
/// (A release with the torque's sign wrong would give `−γ/(2s²)`, three
/// times smaller; one without the shear share `(c² − s²)·γ/(4c²s²)`.)
#[test]
fn an_opening_contact_releases_its_tangential_force() {
    let rho = 0.5;
    let d1 = 1e-5;
    let (a_sp, ld) = (2.0 - d1, 1.98);
    let mut a = triangular(a_sp, ld, rho);
    let kn = 1.0;
    let (f_n1, f_nd) = (kn * d1, kn * (2.0 - ld));
    let tau1 = 0.4 * f_n1;
    let tau_d = -a_sp * tau1 / (2.0 * ld);
    preload(&mut a, [0.4, tau_d / f_nd, tau_d / f_nd]);
    let b = (ld * ld - 0.25 * a_sp * a_sp).sqrt();
    let area = a_sp * b;
    let (c, s) = (0.5 * a_sp / ld, b / ld);
    let (c2, s2) = (c * c, s * s);
    let kd = kn * ld * ld / area;
    let m = [
        [
            kd * (2.0 * c2 * c2 + 2.0 * rho * c2 * s2),
            kd * (2.0 * c2 * s2 - 2.0 * rho * c2 * s2),
        ],
        [
            kd * (2.0 * c2 * s2 - 2.0 * rho * c2 * s2),
            kd * (2.0 * s2 * s2 + 2.0 * rho * c2 * s2),
        ],
    ];
    let target = 1e-5;
    let r0 = target - f_n1 * a_sp / area;
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let want_xx = r0 * m[1][1] / det;
    let want_yy = -m[1][0] * r0 / det;
    let gamma = a_sp * tau1 / (2.0 * kn * ld * ld);
    let want_xy = -gamma / (2.0 * c2);
    assert!(want_xx > d1 / a_sp, "open at the end");
    let r = run(&a, [target, 0.0, 0.0], opts(0.5, 1, false));
    assert_eq!(r.outcome, Outcome::Converged, "{r:?}");
    assert_eq!(r.branches, counts(24, 0, 12), "{r:?}");
    assert!(
        rel(r.deps[0], want_xx) < 1e-9 && rel(r.deps[1], want_yy) < 1e-9,
        "deps {:?} against [{want_xx}, {want_yy}] by hand",
        r.deps
    );
    assert!(
        rel(r.deps[2], want_xy) < 1e-9,
        "e_xy {} against {want_xy} by hand (wrong torque sign: {})",
        r.deps[2],
        -gamma / (2.0 * s2)
    );
}

/// The low-rank updates of one factorisation (`IncrementOptions::updates`)
/// answer each solve of the active set as a fresh factorisation does: on a
/// disordered network (a jittered triangular lattice of unequal discs,
/// every third contact preloaded to its Coulomb limit and the others part
/// of the way), a probe under which contacts start and stop sliding and
/// open gives the same branches, passes and strain with updates of any
/// rank limit (1 factorises afresh whenever more than one contact changes)
/// as with none, to round-off.
#[test]
fn low_rank_updates_answer_as_fresh_factorisations() {
    let (m, spacing) = (8, 1.96);
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let b = spacing * 3f64.sqrt() / 2.0;
    let mut centres = Vec::new();
    let mut radii = Vec::new();
    for j in 0..m {
        for i in 0..m {
            let shift = if j % 2 == 1 { 0.5 * spacing } else { 0.0 };
            centres.push(Vec2::new(
                spacing * i as f64 + shift + 0.04 * (uniform() - 0.5),
                b * j as f64 + 0.04 * (uniform() - 0.5),
            ));
            radii.push(1.0 + 0.01 * (uniform() - 0.5));
        }
    }
    let mu = 0.3;
    let mut a = assembly(
        &centres,
        &radii,
        spacing * m as f64,
        b * m as f64,
        0.7,
        Friction::Coulomb(mu),
    );
    forces_from_geometry(&mut a);
    let active: Vec<usize> = a.state.contacts.active().collect();
    assert!(active.len() > 150, "{} contacts", active.len());
    for (i, &k) in active.iter().enumerate() {
        let c = &mut a.state.contacts;
        let sign = if uniform() < 0.5 { -1.0 } else { 1.0 };
        let share = if i % 3 == 0 { 1.0 } else { 0.9 * uniform() };
        c.ft[k] = sign * share * mu * c.normal_force[k];
    }
    // A shear with some tension, a tenth of the mean normal stress.
    let p = -statics::Network::build(&a.state, &a.cell.h, Default::default())
        .unwrap()
        .sigma[..2]
        .iter()
        .sum::<f64>()
        / 2.0;
    let ds = [0.2 * p, -0.02 * p, 0.1 * p];
    let fresh = run(
        &a,
        ds,
        IncrementOptions {
            updates: 0,
            ..opts(mu, 4, true)
        },
    );
    let changed = fresh.branches.slide + fresh.branches.open;
    assert!(
        fresh.passes > 8 && changed > 20 && fresh.branches.open > 0,
        "the probe changes branches: {fresh:?}"
    );
    assert_eq!(fresh.factorisations, fresh.passes);
    let mut factorisations = Vec::new();
    for updates in [1, 8, 1024] {
        let r = run(
            &a,
            ds,
            IncrementOptions {
                updates,
                ..opts(mu, 4, true)
            },
        );
        assert_eq!(
            (r.outcome, r.passes, r.branches),
            (fresh.outcome, fresh.passes, fresh.branches),
            "updates of rank {updates}"
        );
        assert!(
            rel3(&r.deps, &fresh.deps) < 1e-10,
            "updates of rank {updates}: {:?} against {:?}",
            r.deps,
            fresh.deps
        );
        assert!(r.factorisations < fresh.passes, "{r:?}");
        factorisations.push(r.factorisations);
    }
    // The larger the rank limit, the fewer factorisations: without one,
    // one per sub-increment.
    assert!(
        factorisations[0] > factorisations[1] && factorisations[1] > factorisations[2],
        "{factorisations:?}"
    );
    assert_eq!(factorisations[2], fresh.substeps);
}
