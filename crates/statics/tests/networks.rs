//! The static elastic tensor on networks whose stiffness is known by hand,
//! and its refusals.

use dem_core::{Friction, Vec2};
use statics::{NetworkOptions, StaticError, elastic_tensor, elastic_tensor_with};

use crate::builders::{L1, L2, SY, assembly, lattice, rel, two_disc_basis};

/// A square lattice of discs of radius 1 at spacing `L < 2`: two contacts
/// (x and y) per disc, an area `L²` per disc, branch length `L`. By hand,
/// without the terms of the carried forces, `D = diag(k_n, k_n, k_t)·L²/L²`.
#[test]
fn square_lattice_has_the_hand_stiffness() {
    let l = 1.98;
    let a = lattice(3, l, l, 0.7);
    let kn = a.state.params.law.normal_stiffness(1.0, 1.0);
    let kt = 0.7 * kn;
    let plain = elastic_tensor_with(
        &a.state,
        &a.cell.h,
        1.0,
        NetworkOptions {
            geometric: false,
            pinned: None,
        },
    )
    .unwrap();
    let d = plain.stiffness;
    let want = [[kn, 0.0, 0.0], [0.0, kn, 0.0], [0.0, 0.0, kt]];
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (d[i][j] - want[i][j]).abs() < 1e-12 * kn,
                "D[{i}][{j}] = {} against {}",
                d[i][j],
                want[i][j]
            );
        }
    }
    assert_eq!(plain.contacts, 18);
    assert_eq!(plain.rattlers, 0);
    assert!(plain.symmetry_defect < 1e-14);
    assert!(plain.second_order_work_positive);
    // The moduli of D: K = k_n/2, G_dev = k_n/2, G_xy = k_t/2 (per k̄ = 1).
    assert!(rel(plain.moduli.bulk, kn / 2.0) < 1e-12);
    assert!(rel(plain.moduli.shear_dev, kn / 2.0) < 1e-12);
    assert!(rel(plain.moduli.shear_xy, kt / 2.0) < 1e-12);
    // The carried forces leave the normal stiffness of this lattice as it
    // is (the turning of the branch and the growth of the area cancel; see
    // the next test) and lower the shear stiffness.
    let full = elastic_tensor(&a.state, &a.cell.h, 1.0).unwrap();
    let overlap = 2.0 - l;
    for (i, row) in want.iter().enumerate().take(2) {
        assert!(rel(full.stiffness[i][i], row[i]) < 1e-12);
    }
    // The shear stiffness by hand with the carried forces: under
    // `ε_xy = e` (no area change) the x contact's branch turns to
    // `(L, e·L)`, so its normal force `F = k_n·δ` gains a y part `F·e`
    // beside the tangential spring's `−k_t·e·L`; symmetrised,
    // `f ⊗ l` gives `F·e·L − k_t·e·L²/2` for each of the two contacts per
    // disc (the y contact alike), and `σ_xy = −(1/L²)·Σ`. The torques of
    // the tangential forces cancel on every disc, so nothing rotates, and
    // the pre-stress is isotropic, so the spin does not enter:
    // `D_33 = k_t − 2·k_n·δ/L`, 2.9 % below `k_t` here.
    let shear = kt - 2.0 * kn * overlap / l;
    assert!(
        rel(full.stiffness[2][2], shear) < 1e-12,
        "D[2][2] = {} against {shear} by hand",
        full.stiffness[2][2]
    );
    assert!(rel(shear, want[2][2]) > 1e-2);
}

/// The hand value with the carried forces: for the x contact under a strain
/// `e_xx`, `dσ_xx = −(1/A)·(dF_x·l_x + F_x·dl_x) − σ_xx·e_xx` with
/// `dF_x = −k_n·L·e`, `dl_x = L·e`, `F_x = k_n·δ`, `σ_xx = −k_n·δ·L/A`.
#[test]
fn square_lattice_normal_stiffness_with_carried_forces() {
    let l = 1.98;
    let a = lattice(3, l, l, 1.0);
    let kn = a.state.params.law.normal_stiffness(1.0, 1.0);
    let delta = 2.0 - l;
    let area = l * l;
    let full = elastic_tensor(&a.state, &a.cell.h, 1.0).unwrap();
    let sigma = -kn * delta * l / area;
    let want = (kn * l * l - kn * delta * l) / area - sigma;
    assert!(
        rel(full.stiffness[0][0], want) < 1e-12,
        "{} against {want}",
        full.stiffness[0][0]
    );
    // e_yy changes the area but not the x contact: −σ_xx.
    assert!(rel(full.stiffness[0][1], -sigma) < 1e-12);
}

/// A 3×3 block of the lattice with a rattler in one hole (touching nothing)
/// and another touching one disc: both are left out and change nothing.
#[test]
fn rattlers_are_left_out_and_change_nothing() {
    let s = 1.98;
    let big: Vec<Vec2> = (0..9)
        .map(|k| Vec2::new(0.3 + s * (k % 3) as f64, 0.3 + s * (k / 3) as f64))
        .collect();
    let radii = vec![1.0; 9];
    let bare = assembly(&big, &radii, 3.0 * s, 3.0 * s, 1.0, Friction::NoSliding);
    let d0 = elastic_tensor(&bare.state, &bare.cell.h, 1.0).unwrap();
    // A hole's centre is at distance s/√2 = 1.400 from its four discs.
    let hole = Vec2::new(0.3 + 0.5 * s, 0.3 + 0.5 * s);
    let mut centres = big.clone();
    centres.push(hole);
    centres.push(Vec2::new(0.3 + 1.5 * s + 0.25, 0.3 + 1.5 * s + 0.25));
    let mut r = radii.clone();
    r.push(0.3); // touches nothing
    r.push(0.3); // shifted towards one disc: touches it only
    let with = assembly(&centres, &r, 3.0 * s, 3.0 * s, 1.0, Friction::NoSliding);
    let c = &with.state.contacts;
    let touching: Vec<usize> = c
        .active()
        .filter(|&k| c.b()[k] as usize == 10 || c.a()[k] as usize == 10)
        .collect();
    assert_eq!(touching.len(), 1, "the second small disc has one contact");
    let d1 = elastic_tensor(&with.state, &with.cell.h, 1.0).unwrap();
    assert_eq!(d1.rattlers, 2);
    assert_eq!(d1.contacts, d0.contacts);
    for i in 0..3 {
        for j in 0..3 {
            assert!((d1.stiffness[i][j] - d0.stiffness[i][j]).abs() < 1e-9 * d0.stiffness[0][0]);
        }
    }
}

/// The held disc removes the rigid translation; which one is held does not
/// matter, and a rattler cannot be held.
#[test]
fn the_held_disc_does_not_matter() {
    let s = 1.97;
    let centres: Vec<Vec2> = (0..9)
        .map(|k| {
            Vec2::new(
                0.3 + s * (k % 3) as f64 + 0.004 * k as f64,
                0.3 + s * (k / 3) as f64,
            )
        })
        .collect();
    let radii: Vec<f64> = (0..9).map(|k| 1.0 + 0.005 * (k % 4) as f64).collect();
    let a = assembly(
        &centres,
        &radii,
        3.0 * s + 0.01,
        3.0 * s,
        1.0,
        Friction::NoSliding,
    );
    let with = |pinned| {
        elastic_tensor_with(
            &a.state,
            &a.cell.h,
            1.0,
            NetworkOptions {
                geometric: true,
                pinned: Some(pinned),
            },
        )
        .unwrap()
        .stiffness
    };
    let d0 = with(0);
    for p in 1..9 {
        let d = with(p);
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (d[i][j] - d0[i][j]).abs() < 1e-9 * d0[0][0],
                    "held {p}: D[{i}][{j}]"
                );
            }
        }
    }
    let refused = elastic_tensor_with(
        &a.state,
        &a.cell.h,
        1.0,
        NetworkOptions {
            geometric: true,
            pinned: Some(17),
        },
    );
    assert!(matches!(refused, Err(StaticError::Unstable(_))));
}

#[test]
fn a_state_without_contacts_is_refused() {
    let a = lattice(3, 2.5, 2.5, 1.0);
    let e = elastic_tensor(&a.state, &a.cell.h, 1.0).unwrap_err();
    assert_eq!(e, StaticError::NoNetwork { contacts: 0 });
    assert!(e.to_string().contains("no contact network"));
}

#[test]
fn a_law_without_tangential_stiffness_is_refused() {
    let a = lattice(3, 1.98, 1.98, 0.0);
    let e = elastic_tensor(&a.state, &a.cell.h, 1.0).unwrap_err();
    assert_eq!(e, StaticError::NoTangentialStiffness);
}

/// Contacts in x only (the rows are too far apart to touch): each chain can
/// slide past the next, a mechanism the solve reports instead of returning
/// a compliance of NaN or infinity.
#[test]
fn a_network_with_a_free_direction_is_refused() {
    let a = lattice(3, 1.98, 2.5, 1.0);
    let e = elastic_tensor(&a.state, &a.cell.h, 1.0).unwrap_err();
    assert!(
        matches!(
            e,
            StaticError::Singular { .. } | StaticError::Factorization(_)
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("mechanism") || e.to_string().contains("factorization"),
        "{e}"
    );
}

/// The branch lengths and the row spacing of [`two_disc_basis`].
/// A lattice with a two-disc basis, so that the affine motion leaves a
/// disc out of balance and the solve must relax it: per row, discs A
/// (radius 1) and B (radius 0.8) alternating, B touching the A before it
/// across `l1 = 1.75` and the A after it across `l2 = 1.70`, two bases per
/// row (the cell must be twice a diameter wide, `2·L_x` with
/// `L_x = l1 + l2`); three rows `s_y = 1.58` apart, each disc touching
/// those of its column above and below. Without the carried forces, by
/// hand:
///
/// - `e_xx`: the x contacts of a row are springs of one stiffness `k` in
///   series, so each B moves by `(l2 − l1)·e/2` beyond the affine motion
///   and every overlap changes by `L_x·e/2`: `D_xx = k·L_x/(2·s_y)`, where
///   the affine motion alone would give `k·(l1² + l2²)/(L_x·s_y)`;
/// - `e_yy`: the columns are affine: `D_yy = (k_AA + k_BB)·s_y/L_x`;
/// - the lattice is its own mirror in y, and `e_xx` and `e_yy` load
///   different contacts: `D_xy = D_x,shear = D_y,shear = 0`.
#[test]
fn a_two_disc_basis_relaxes_as_springs_in_series() {
    let (l1, l2, sy) = (L1, L2, SY);
    let (ra, rb) = (1.0, 0.8);
    let lx = l1 + l2;
    let a = two_disc_basis(0.0, 0.0);
    let law = a.state.params.law;
    let (k, kaa, kbb) = (
        law.normal_stiffness(ra, rb),
        law.normal_stiffness(ra, ra),
        law.normal_stiffness(rb, rb),
    );
    let d = elastic_tensor_with(
        &a.state,
        &a.cell.h,
        1.0,
        NetworkOptions {
            geometric: false,
            pinned: None,
        },
    )
    .unwrap();
    assert_eq!(d.contacts, 24, "two x and two y contacts per basis");
    assert_eq!(d.rattlers, 0);
    let s = d.stiffness;
    let dxx = k * lx / (2.0 * sy);
    let affine = k * (l1 * l1 + l2 * l2) / (lx * sy);
    assert!(rel(s[0][0], dxx) < 1e-10, "D_xx {} against {dxx}", s[0][0]);
    assert!(
        affine - dxx > 1e-4 * dxx,
        "the relaxation must matter: affine {affine}, relaxed {dxx}"
    );
    let dyy = (kaa + kbb) * sy / lx;
    assert!(rel(s[1][1], dyy) < 1e-10, "D_yy {} against {dyy}", s[1][1]);
    for (i, j) in [(0, 1), (1, 0), (0, 2), (2, 0), (1, 2), (2, 1)] {
        assert!(s[i][j].abs() < 1e-10 * dxx, "D[{i}][{j}] = {}", s[i][j]);
    }
}

/// What the tensor reports besides the stiffness, on a network whose
/// stiffness has every coupling (the two-disc basis with its rows and its B
/// discs shifted, so that no branch lies along an axis, and the carried
/// forces) and a stiffness
/// scale `k̄ ≠ 1`: the compliance is the inverse of the stiffness, the
/// moduli are the definitions of `docs/report.md` (`K = (D11 + D12 + D21 +
/// D22)/4`, `G_dev = (D11 − D12 − D21 + D22)/4`, `G_xy = D33/2`, per
/// `k̄`), and the symmetry defect is that of the compliance.
#[test]
fn the_compliance_and_moduli_follow_from_the_stiffness() {
    // A small shift of each row turns the vertical branches, one of the B
    // discs the horizontal ones.
    let a = two_disc_basis(0.05, 0.02);
    let kbar = 0.37;
    let t = elastic_tensor(&a.state, &a.cell.h, kbar).unwrap();
    let d = t.stiffness;
    assert!(
        d[0][1].abs() > 1e-3 * d[0][0] && d[0][2].abs() > 1e-6 * d[0][0],
        "a network with couplings: {d:?}"
    );
    let c = t.compliance.rows();
    for (i, row) in c.iter().enumerate() {
        for j in 0..3 {
            let p: f64 = row.iter().zip(&d).map(|(cik, dk)| cik * dk[j]).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((p - want).abs() < 1e-12, "(C·D)[{i}][{j}] = {p}");
        }
    }
    let m = t.moduli;
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(near(
        m.bulk,
        (d[0][0] + d[0][1] + d[1][0] + d[1][1]) / 4.0 / kbar
    ));
    assert!(near(
        m.shear_dev,
        (d[0][0] - d[0][1] - d[1][0] + d[1][1]) / 4.0 / kbar
    ));
    assert!(near(m.shear_xy, d[2][2] / 2.0 / kbar));
    assert!((t.kbar - kbar).abs() == 0.0);
    let asym: f64 = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| (c[i][j] - c[j][i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let norm: f64 = c.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    assert!(
        near(t.symmetry_defect, asym / norm),
        "{} against {}",
        t.symmetry_defect,
        asym / norm
    );
    assert!(
        t.symmetry_defect > 1e-6,
        "the carried forces make it asymmetric"
    );
}

/// A network whose condensed stiffness is not positive: the square lattice
/// with a tangential stiffness below the carried forces' shear term,
/// `k_t < 2·k_n·δ/L` (here `k_t = 0.005·k_n` against `0.0202·k_n`), has
/// `D_33 = k_t − 2·k_n·δ/L < 0` by hand, a shear under which the network
/// gives way. The solve refuses it with the condensed stiffness's error,
/// not with a compliance; the same lattice with a tangential stiffness
/// above that term is accepted.
#[test]
fn a_condensed_stiffness_that_is_not_positive_is_refused() {
    let l = 1.98;
    let soft = lattice(3, l, l, 0.005);
    let e = elastic_tensor(&soft.state, &soft.cell.h, 1.0).unwrap_err();
    assert!(matches!(e, StaticError::CondensedSingular { .. }), "{e:?}");
    assert!(e.to_string().contains("not positive"), "{e}");
    let firm = lattice(3, l, l, 0.05);
    let t = elastic_tensor(&firm.state, &firm.cell.h, 1.0).unwrap();
    let kn = firm.state.params.law.normal_stiffness(1.0, 1.0);
    let shear = 0.05 * kn - 2.0 * kn * (2.0 - l) / l;
    assert!(
        rel(t.stiffness[2][2], shear) < 1e-10,
        "{} against {shear}",
        t.stiffness[2][2]
    );
}
