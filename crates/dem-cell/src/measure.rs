//! Measurements of an assembly in a periodic cell: Love–Weber stress, the
//! affine stiffness of the contact network, and the state summary
//! (porosity, coordination, fabric).

use crate::dim::{CellDim, Stiffness, Tensor};
use dem_core::{Mat2, Matrix, State, Two, Vector};
use plasticity::Sym2;

/// Love–Weber stress `σ = −(1/A) Σ_c f_c ⊗ l_c` from a contact moment
/// `M = Σ f ⊗ l` (force of `a` on `b`, branch from `a` to `b`): tension
/// positive, so pressed contacts give negative normal stress. Returns the
/// symmetric part and the asymmetry `|σ12 − σ21|/(2·|σ|)` (zero for a
/// packing in equilibrium; a diagnostic).
pub fn love_weber(moment: &Mat2, area: f64) -> (Sym2, f64) {
    love_weber_in::<Two, 3>(moment, area)
}

/// [`love_weber`] in any dimension: `σ = −M/V` of a contact moment `M` and
/// the cell's volume (area) `V`, and its asymmetry `|skew σ|/|sym σ|`.
pub fn love_weber_in<D: CellDim<K>, const K: usize>(moment: &D::Mat, volume: f64) -> (D::Sym, f64) {
    let s = *moment * (-1.0 / volume);
    let (sym, skew) = D::split(&s);
    let norm = sym.norm();
    let asym = if norm > 0.0 { skew / norm } else { 0.0 };
    (sym, asym)
}

/// The affine stiffness of the contact network as a symmetric `K×K` matrix
/// on Mandel vectors (3×3 in the plane, 6×6 in space): the stress change
/// `dσ = K·dε` if every contact followed a homogeneous strain increment
/// `dε`, `K = (1/V)·Σ_c |l|²·(k_n·N⊗N + k_t·Σ_t T⊗T)` with `N` the Mandel
/// vector of `n⊗n` and `T` those of `sym(t⊗n)` over the unit tangents `t`
/// of the contact plane; `k_t` counts only where the contact can resist
/// sliding. Sliding and rearrangement make the real response softer, so a
/// servo driven by it does not overshoot.
pub fn affine_stiffness<D: CellDim<K>, const K: usize>(
    state: &State<D>,
    h: &D::Mat,
) -> Stiffness<K> {
    let c = &state.contacts;
    let law = state.params.law;
    let frictional = law.friction.mu() > 0.0;
    let mut k = Stiffness::<K>::zeros();
    for i in c.active() {
        let (ra, rb) = (
            state.discs.radius[c.a()[i] as usize],
            state.discs.radius[c.b()[i] as usize],
        );
        let branch = c.branch(i, &state.discs.pos, h);
        let d2 = branch.norm2();
        let n = branch * (1.0 / d2.sqrt());
        let kn = law.normal_stiffness(ra, rb);
        let (nv, tangents) = D::contact_modes(n);
        k += nv * nv.transpose() * (kn * d2);
        if frictional {
            for tv in tangents {
                k += tv * tv.transpose() * (kn * law.stiffness_ratio * d2);
            }
        }
    }
    k / h.det()
}

/// A state's summary: what is measured at every state (`docs/physics.md`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Solid fraction complement `1 − Σπr²/A`.
    pub porosity: f64,
    /// Number of contacts.
    pub n_contacts: usize,
    /// Coordination number `2·N_c/N` over all discs.
    pub coordination: f64,
    /// Coordination number without rattlers (discs left with fewer than two
    /// contacts, removed repeatedly).
    pub coordination_no_rattlers: f64,
    /// Number of rattlers.
    pub rattlers: usize,
    /// Fabric tensor `Φ = (1/N_c) Σ n⊗n` (tensor components: xx, yy, xy
    /// in the plane; xx, yy, zz, yz, xz, xy in space).
    pub fabric: Vec<f64>,
    /// Anisotropy: Rothenburg–Bathurst's `a = 2(Φ1 − Φ2)` in the plane,
    /// `15/2·sqrt(3/2·dev Φ:dev Φ)` in space ([`crate::FabricShape`]).
    pub anisotropy: f64,
    /// Direction of the major principal fabric axis from x (rad), in the
    /// plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fabric_angle: Option<f64>,
    /// Principal values of the fabric, largest first, in space.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fabric_principal: Option<[f64; 3]>,
}

/// Porosity, coordination (with and without rattlers) and fabric of the
/// contacts of `state` in a cell `h`.
pub fn summary<D: CellDim<K>, const K: usize>(state: &State<D>, h: &D::Mat) -> Summary {
    let c = &state.contacts;
    let n = state.discs.len();
    let mut phi = [0.0f64; K];
    let active: Vec<usize> = c.active().collect();
    for &k in &active {
        let l = c.branch(k, &state.discs.pos, h);
        let nn = l * (1.0 / l.norm2().sqrt());
        for (p, d) in phi.iter_mut().zip(D::dyad(nn).components()) {
            *p += d;
        }
    }
    let nc = active.len();
    if nc > 0 {
        for v in &mut phi {
            *v /= nc as f64;
        }
    }
    let pairs: Vec<(usize, usize)> = active
        .iter()
        .map(|&k| (c.a()[k] as usize, c.b()[k] as usize))
        .collect();
    let rattler: Vec<bool> = network_discs(n, &pairs).iter().map(|k| !k).collect();
    let kept = rattler.iter().filter(|r| !**r).count();
    let kept_contacts = active
        .iter()
        .filter(|&&k| !rattler[c.a()[k] as usize] && !rattler[c.b()[k] as usize])
        .count();
    let shape = D::fabric_shape(&D::Sym::from_components(phi));
    Summary {
        porosity: 1.0 - state.discs.solid_measure() / h.det(),
        n_contacts: nc,
        coordination: if n > 0 {
            2.0 * nc as f64 / n as f64
        } else {
            0.0
        },
        coordination_no_rattlers: if kept > 0 {
            2.0 * kept_contacts as f64 / kept as f64
        } else {
            0.0
        },
        rattlers: n - kept,
        fabric: phi.to_vec(),
        anisotropy: if nc > 0 { shape.anisotropy } else { 0.0 },
        fabric_angle: shape.angle,
        fabric_principal: shape.principal,
    }
}

/// How close the contacts of a state are to sliding: the mobilised friction
/// `m = |f_t|/(μ·f_n)` of each contact in contact (1 at the Coulomb limit).
/// Fabric and coordination do not see it, but the plastic response of a
/// state does: a contact at the limit slides under the first increment that
/// pushes it on.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    serde::Serialize,
    serde::Deserialize,
    bincode::Encode,
    bincode::Decode,
)]
pub struct Mobilisation {
    /// Friction coefficient `μ` the ratios are taken against.
    pub mu: f64,
    /// Contacts counted (those carrying a normal force).
    pub contacts: usize,
    /// Fraction of them at the Coulomb limit (`m ≥ 1 − 1e-6`).
    pub sliding_fraction: f64,
    /// Fraction with `m ≥ 0.9`.
    pub near_limit_fraction: f64,
    /// Mean of `m`.
    pub mean: f64,
    /// Histogram of `m` in ten bins of width 0.1 on `[0, 1]` (the limit in
    /// the last bin), as fractions of the contacts.
    pub histogram: [f64; 10],
}

/// The mobilised friction of the contacts of `state` under its current
/// friction (`None` when the law has no finite positive `μ` or no contact
/// carries force).
pub fn mobilisation<D: dem_core::Dim>(state: &State<D>) -> Option<Mobilisation> {
    let mu = state.params.law.friction.mu();
    if !(mu > 0.0 && mu.is_finite()) {
        return None;
    }
    let c = &state.contacts;
    let mut counts = [0usize; 10];
    let (mut n, mut at_limit, mut near, mut sum) = (0usize, 0usize, 0usize, 0.0);
    for (&ft, &fnorm) in c.ft.iter().zip(&c.normal_force) {
        if fnorm <= 0.0 {
            continue;
        }
        let m = (ft.norm() / (mu * fnorm)).min(1.0);
        n += 1;
        sum += m;
        at_limit += usize::from(m >= 1.0 - 1e-6);
        near += usize::from(m >= 0.9);
        counts[((m * 10.0) as usize).min(9)] += 1;
    }
    if n == 0 {
        return None;
    }
    let frac = |k: usize| k as f64 / n as f64;
    Some(Mobilisation {
        mu,
        contacts: n,
        sliding_fraction: frac(at_limit),
        near_limit_fraction: frac(near),
        mean: sum / n as f64,
        histogram: counts.map(frac),
    })
}

/// Which of `n` discs belong to the load-bearing network of the contacts
/// `pairs` (`(a, b)`, a disc touching its own image counted twice): those
/// left with at least two contacts after removing, repeatedly, every disc
/// with fewer (the rattlers). The result is the graph's 2-core, whatever
/// the order of removal.
pub fn network_discs(n: usize, pairs: &[(usize, usize)]) -> Vec<bool> {
    network_discs_with(n, pairs, 2)
}

/// [`network_discs`] with the particles of fewer than `min` contacts
/// removed repeatedly (a sphere needs three sticking contacts to be held:
/// with two it turns about the line through them).
pub fn network_discs_with(n: usize, pairs: &[(usize, usize)], min: u32) -> Vec<bool> {
    let mut degree = vec![0u32; n];
    let mut adjacent: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(a, b) in pairs {
        degree[a] += 1;
        degree[b] += 1;
        adjacent[a].push(b);
        adjacent[b].push(a);
    }
    let mut kept = vec![true; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| degree[i] < min).collect();
    while let Some(i) = stack.pop() {
        if !kept[i] {
            continue;
        }
        kept[i] = false;
        for &j in &adjacent[i] {
            if kept[j] && j != i {
                degree[j] -= 1;
                if degree[j] < min {
                    stack.push(j);
                }
            }
        }
    }
    kept
}
