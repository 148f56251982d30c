//! The elastic tensor of a state of spheres by a static solve: the
//! network's stiffness with sliding suppressed, condensed on the cell
//! strain to the 6×6 Mandel stiffness `D = (K_εε − K_εu·K_uu⁻¹·K_uε)/V`.
//!
//! The unknowns are each sphere's fluctuating displacement `u` and rotation
//! `θ` (six per sphere) and the cell strain `ε` (six Mandel components).
//! A contact between `a` and `b` with unit normal `n` (from `a` to `b`),
//! branch vector `l` and lever arms `r' = r − δ/2` slips at its contact
//! point by
//!
//! `ds = u_b − u_a + ε·l − (r'_a·θ_a + r'_b·θ_b) × n`,
//!
//! and its springs give the force on `b` `df = −K_c·ds`, `K_c = k_n·n⊗n +
//! k_t·(I − n⊗n)`. Without the terms of the forces already carried (the
//! plane's `NetworkOptions::geometric`, which this solve does not have) the
//! network is the potential `W = ½ Σ dsᵀ·K_c·ds`: its tangent is symmetric,
//! Hill's criterion is the positive definiteness of `K_uu` (the sparse
//! Cholesky factorization checks it), and the Love–Weber stress increment
//! is `∂W/∂ε / V`. The affine part `K_εε/V` is the servo's affine
//! stiffness (`dem_cell::affine_stiffness`); the fluctuations lower it.
//!
//! In space a sphere held by two sticking contacts still turns, with the
//! matching translation, about the line through its two contact points, so
//! the network keeps the spheres with at least three contacts (removed
//! repeatedly); one sphere's translation is held to remove the rigid
//! translation of the packing.

use crate::StaticError;
use crate::solve::{cholesky_solve, dense_inverse};
use dem_core::{Mat3, State, Three, Vec3};
use plasticity::SQRT_2;
use serde::{Deserialize, Serialize};

/// Contacts a sphere needs to be part of the network.
pub const MIN_CONTACTS: u32 = 3;

/// The static elastic tensor of a state of spheres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SphereElastic {
    /// Mandel stiffness `D` (`dσ = D·dε`), rows, components `xx, yy, zz,
    /// yz, xz, xy`.
    pub stiffness: [[f64; 6]; 6],
    /// Mandel compliance `C = D⁻¹`.
    pub compliance: [[f64; 6]; 6],
    /// Largest relative residual `‖K_uu·x − b‖/‖b‖` of the six solves.
    pub residual: f64,
    /// Unknowns of the solve.
    pub unknowns: usize,
    /// Contacts of the network.
    pub contacts: usize,
    /// Spheres left out (fewer than [`MIN_CONTACTS`] contacts, removed
    /// repeatedly).
    pub rattlers: usize,
}

/// `[n]×`, the matrix of `θ ↦ n × θ`.
fn cross_matrix(n: Vec3) -> [[f64; 3]; 3] {
    [[0.0, -n.z, n.y], [n.z, 0.0, -n.x], [-n.y, n.x, 0.0]]
}

/// The columns `E_m·l` of the affine slip of a branch vector `l` under the
/// six Mandel strains.
fn affine_columns(l: Vec3) -> [[f64; 3]; 6] {
    let r = 1.0 / SQRT_2;
    [
        [l.x, 0.0, 0.0],
        [0.0, l.y, 0.0],
        [0.0, 0.0, l.z],
        [0.0, r * l.z, r * l.y],
        [r * l.z, 0.0, r * l.x],
        [r * l.y, r * l.x, 0.0],
    ]
}

/// The static elastic tensor of `state` in the cell `h`.
pub fn sphere_elastic_tensor(state: &State<Three>, h: &Mat3) -> Result<SphereElastic, StaticError> {
    let law = state.params.law;
    if law.stiffness_ratio <= 0.0 {
        return Err(StaticError::NoTangentialStiffness);
    }
    let d = &state.discs;
    let n = d.len();
    let c = &state.contacts;
    struct Pair {
        a: usize,
        b: usize,
        l: Vec3,
        overlap: f64,
    }
    let mut pairs: Vec<Pair> = Vec::new();
    for k in c.active() {
        let l = c.branch(k, &d.pos, h);
        let (a, b) = (c.a()[k] as usize, c.b()[k] as usize);
        let overlap = d.radius[a] + d.radius[b] - l.norm();
        if overlap > 0.0 {
            pairs.push(Pair { a, b, l, overlap });
        }
    }
    let n_active = pairs.len();
    let ends: Vec<(usize, usize)> = pairs.iter().map(|p| (p.a, p.b)).collect();
    let kept = dem_cell::network_discs_with(n, &ends, MIN_CONTACTS);
    pairs.retain(|p| kept[p.a] && kept[p.b]);
    let Some(pinned) = kept.iter().position(|&k| k) else {
        return Err(StaticError::NoNetwork { contacts: n_active });
    };
    // Unknowns: u (3) and θ (3) of each kept sphere, the held sphere's
    // translation left out.
    let mut dof = vec![[usize::MAX; 6]; n];
    let mut n_dof = 0;
    for i in (0..n).filter(|&i| kept[i]) {
        for (j, slot) in dof[i].iter_mut().enumerate() {
            if i != pinned || j >= 3 {
                *slot = n_dof;
                n_dof += 1;
            }
        }
    }
    let mut k_uu: Vec<(usize, usize, f64)> = Vec::with_capacity(pairs.len() * 144);
    let mut k_ue = vec![[0.0f64; 6]; n_dof];
    let mut k_ee = [[0.0f64; 6]; 6];
    for p in &pairs {
        let (ra, rb) = (d.radius[p.a], d.radius[p.b]);
        let dist = p.l.norm();
        let nrm = p.l * (1.0 / dist);
        let kn = law.normal_stiffness(ra, rb);
        let kt = kn * law.stiffness_ratio;
        let (arm_a, arm_b) = (ra - 0.5 * p.overlap, rb - 0.5 * p.overlap);
        let nv = [nrm.x, nrm.y, nrm.z];
        let kc: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let delta = if i == j { 1.0 } else { 0.0 };
                kn * nv[i] * nv[j] + kt * (delta - nv[i] * nv[j])
            })
        });
        // B: ds over [u_a, θ_a, u_b, θ_b], 3 × 12.
        let nx = cross_matrix(nrm);
        let mut bm = [[0.0f64; 12]; 3];
        for i in 0..3 {
            bm[i][i] = -1.0;
            bm[i][6 + i] = 1.0;
            for j in 0..3 {
                bm[i][3 + j] = arm_a * nx[i][j];
                bm[i][9 + j] = arm_b * nx[i][j];
            }
        }
        let lc = affine_columns(p.l);
        // K_c·B (3 × 12) and K_c·L (3 × 6).
        let kb: [[f64; 12]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|q| (0..3).map(|j| kc[i][j] * bm[j][q]).sum())
        });
        let kl: [[f64; 6]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|m| (0..3).map(|j| kc[i][j] * lc[m][j]).sum())
        });
        let cols: [usize; 12] =
            std::array::from_fn(|q| if q < 6 { dof[p.a][q] } else { dof[p.b][q - 6] });
        for (q, &r) in cols.iter().enumerate() {
            if r == usize::MAX {
                continue;
            }
            for (s, &col) in cols.iter().enumerate() {
                if col == usize::MAX {
                    continue;
                }
                let v: f64 = (0..3).map(|i| bm[i][q] * kb[i][s]).sum();
                if v != 0.0 {
                    k_uu.push((r, col, v));
                }
            }
            for m in 0..6 {
                k_ue[r][m] += (0..3).map(|i| bm[i][q] * kl[i][m]).sum::<f64>();
            }
        }
        for m in 0..6 {
            for e in 0..6 {
                k_ee[m][e] += (0..3).map(|i| lc[m][i] * kl[i][e]).sum::<f64>();
            }
        }
    }
    let rhs: Vec<[f64; 6]> = k_ue.iter().map(|r| r.map(|v| -v)).collect();
    let (x, residual) = cholesky_solve(n_dof, &k_uu, &rhs).ok_or_else(|| {
        StaticError::Unstable("the network's stiffness is not positive definite".to_owned())
    })?;
    if residual.is_nan() || residual > 1e-8 {
        return Err(StaticError::Singular { residual });
    }
    let volume = h.det();
    let stiffness: [[f64; 6]; 6] = std::array::from_fn(|m| {
        std::array::from_fn(|e| {
            (k_ee[m][e] + (0..n_dof).map(|i| k_ue[i][m] * x[i][e]).sum::<f64>()) / volume
        })
    });
    let compliance = dense_inverse(&stiffness);
    if compliance.iter().flatten().any(|v| !v.is_finite()) {
        return Err(StaticError::CondensedSingular { det: f64::NAN });
    }
    Ok(SphereElastic {
        stiffness,
        compliance,
        residual,
        unknowns: n_dof,
        contacts: pairs.len(),
        rattlers: kept.iter().filter(|&&k| !k).count(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_core::{ContactLaw, Execution, Friction, Params, Request, Spheres, Stepper};

    /// Equal spheres (radius 1) on a face-centred cubic lattice of
    /// neighbour distance 1.98 in a cell of `m³` conventional cells: twelve
    /// contacts per sphere, after one step that finds them. (A simple
    /// cubic lattice would not do: its contact network is bipartite, so
    /// neighbours turning in opposite senses, like gears, slip nowhere and
    /// the network has floppy modes.)
    fn fcc(m: usize) -> (State<Three>, Mat3) {
        let a = 1.98 * SQRT_2;
        let basis = [
            [0.0, 0.0, 0.0],
            [0.0, 0.5, 0.5],
            [0.5, 0.0, 0.5],
            [0.5, 0.5, 0.0],
        ];
        let mut centres = Vec::new();
        for i in 0..m {
            for j in 0..m {
                for k in 0..m {
                    for b in basis {
                        centres.push(Vec3::new(
                            (i as f64 + b[0]) * a,
                            (j as f64 + b[1]) * a,
                            (k as f64 + b[2]) * a,
                        ));
                    }
                }
            }
        }
        let radii = vec![1.0; centres.len()];
        let mut state = State::<Three>::new(
            Spheres::at_rest(&centres, &radii, 1.0),
            Params {
                law: ContactLaw {
                    young: 2.0,
                    stiffness_ratio: 0.7,
                    friction: Friction::Coulomb(0.5),
                },
                dt: 1e-3,
                damping: 0.0,
                skin: 0.01,
            },
        );
        let side = m as f64 * a;
        let mut space = dem_core::Lattice {
            h: Mat3::diag(side, side, side),
            l: Mat3::ZERO,
        };
        Stepper::new(Execution::Serial)
            .step(&mut state, &mut space, Request::NONE)
            .unwrap();
        (state, space.h)
    }

    #[test]
    fn a_cubic_lattice_deforms_affinely_so_its_stiffness_is_the_affine_one() {
        // Every sphere is a centre of symmetry of its neighbours, whose
        // normals have an isotropic second moment: an affine strain leaves
        // each in force and moment equilibrium, so no fluctuation relaxes
        // the affine stiffness.
        let (s, h) = fcc(3);
        let n = 4 * 27;
        let e = sphere_elastic_tensor(&s, &h).unwrap();
        assert_eq!((e.contacts, e.rattlers), (6 * n, 0));
        assert_eq!(e.unknowns, 6 * n - 3);
        let aff = dem_cell::affine_stiffness::<Three, 6>(&s, &h);
        let scale = aff.norm();
        for i in 0..6 {
            for j in 0..6 {
                assert!(
                    (e.stiffness[i][j] - aff[(i, j)]).abs() < 1e-10 * scale,
                    "{i}{j}: {} against {}",
                    e.stiffness[i][j],
                    aff[(i, j)]
                );
            }
        }
    }

    #[test]
    fn a_state_without_contacts_has_no_network() {
        let (mut s, h) = fcc(2);
        s.contacts = Default::default();
        assert!(matches!(
            sphere_elastic_tensor(&s, &h),
            Err(StaticError::NoNetwork { .. })
        ));
    }
}
