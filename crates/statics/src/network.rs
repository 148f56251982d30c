//! The tangent stiffness of a contact network in a periodic cell, with
//! sliding suppressed: which discs carry load, how their unknowns are
//! numbered, and the contributions of each contact.

use crate::StaticError;
use dem_core::{ContactLaw, Mat2, State, Vec2};
use plasticity::SQRT_2;

/// Choices of the linearisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetworkOptions {
    /// Keep the terms of the forces already carried (the turning of a loaded
    /// contact, the change of its lever arms, of the branch vectors and of
    /// the cell area in the stress). Without them the tangent is that of
    /// unloaded springs; with them it is the limit of the dynamic twin.
    pub geometric: bool,
    /// The disc whose fluctuation is held fixed (it removes the rigid
    /// translation of the packing); `None` for the first disc of the
    /// network. A rattler here is refused.
    pub pinned: Option<usize>,
}

impl Default for NetworkOptions {
    fn default() -> Self {
        NetworkOptions {
            geometric: true,
            pinned: None,
        }
    }
}

/// The branch of one contact's law over an increment (sign conventions of
/// `dem_core::law`: `f_n ≥ 0` repulsive, `f_t` along `t = e_z × n`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Branch {
    /// The tangential spring holds: `df_t = −k_t·(slip)`.
    Stick,
    /// The contact slides with `f_t = sign·μ·f_n`: `df_t = sign·μ·df_n`,
    /// whatever the slip.
    Slide {
        /// The sign of `f_t` (±1).
        sign: f64,
    },
    /// The contact opens over the increment: its force falls to zero, a
    /// constant load on the discs and the stress, and it has no stiffness.
    Open,
}

/// The law of the contacts of a network: sliding suppressed everywhere
/// (the elastic tangent), or one branch per tracked pair of the state.
#[derive(Debug, Clone, Copy)]
pub enum Law<'a> {
    /// Every contact sticks.
    Elastic,
    /// `branches[k]` for the tracked pair `k` (`State::contacts`), with the
    /// friction coefficient `mu` of the sliding ones.
    Branches {
        /// One branch per tracked pair.
        branches: &'a [Branch],
        /// Friction coefficient of the sliding contacts.
        mu: f64,
    },
}

/// One contact of a network, as the checks of an incremental solve read
/// it: which pair it is, its unknowns and the rows that give its normal
/// separation and its slip from them.
#[derive(Debug, Clone)]
pub struct Link {
    /// Index of the tracked pair in `State::contacts`.
    pub pair: usize,
    /// Unknowns of `[u_a, u_a, θ_a, u_b, u_b, θ_b]` (`usize::MAX` where
    /// held).
    pub cols: [usize; 6],
    /// `n·ds` (separation, positive opening) over the local unknowns and
    /// the three Mandel strains.
    pub normal: [f64; 9],
    /// The slip `t·ds − l_a·dθ_a − l_b·dθ_b` over the same.
    pub slip: [f64; 9],
    /// Normal force at the state.
    pub f_n: f64,
    /// Tangential force at the state.
    pub f_t: f64,
    /// Normal stiffness.
    pub k_n: f64,
    /// Tangential stiffness.
    pub k_t: f64,
}

impl Link {
    /// `row·x` over the network's unknowns `u` and the Mandel strain `e`.
    pub fn apply(&self, row: &[f64; 9], u: &[f64], e: &[f64; 3]) -> f64 {
        let mut s = 0.0;
        for (m, &c) in self.cols.iter().enumerate() {
            if c != usize::MAX {
                s += row[m] * u[c];
            }
        }
        s + row[6] * e[0] + row[7] * e[1] + row[8] * e[2]
    }
}

/// The linearised network of a state: unknowns `u` (the discs'
/// fluctuating displacements `u_x, u_y` and rotations `θ`, rattlers left
/// out, one disc's translation held) and the cell strain `e` (Mandel).
///
/// Equilibrium of the discs is `K_uu·u + K_ue·e = 0`; the stress increment
/// is `dσ = S_u·u + S_e·e` (Mandel components).
#[derive(Debug, Clone)]
pub struct Network {
    /// Discs of the state.
    pub n_discs: usize,
    /// Discs left out as rattlers (fewer than two contacts, removed
    /// repeatedly).
    pub rattlers: usize,
    /// Contacts of the network (both discs kept).
    pub contacts: usize,
    /// The disc whose translation is held.
    pub pinned: usize,
    /// Number of unknowns `u`.
    pub n_dof: usize,
    /// `K_uu` as triplets `(row, col, value)`; duplicates add up.
    pub k_uu: Vec<(usize, usize, f64)>,
    /// `K_ue`, one row of three per unknown.
    pub k_ue: Vec<[f64; 3]>,
    /// `S_u`, three rows over the unknowns.
    pub s_u: [Vec<f64>; 3],
    /// `S_e`.
    pub s_e: [[f64; 3]; 3],
    /// The stress of the state (Love–Weber over the network's contacts),
    /// Mandel components.
    pub sigma: [f64; 3],
    /// Constant generalised forces on the unknowns (the forces of opening
    /// contacts released): equilibrium is `K_uu·u + K_ue·e = c_u`.
    pub c_u: Vec<f64>,
    /// Constant stress increment (of the opening contacts): `dσ = S_u·u +
    /// S_e·e + s_0`.
    pub s_0: [f64; 3],
    /// The unknowns of each disc of the state (`usize::MAX` for a rattler
    /// or the held translation).
    pub dof: Vec<[usize; 3]>,
    /// The contacts, in the order of the tracked pairs.
    pub links: Vec<Link>,
    /// The geometry of each link, for its contribution on another branch.
    pub(crate) geometry: Vec<Geometry>,
    /// 1 with the terms of the carried forces, 0 without.
    pub(crate) geo: f64,
    /// The contact law.
    pub(crate) law: ContactLaw,
}

/// One contact of the network, at the state's geometry.
struct Pair {
    /// Index of the tracked pair.
    k: usize,
    a: usize,
    b: usize,
    /// Its branch vector, overlap, history and radii.
    g: Geometry,
}

/// A row over the local variables of a contact: `u_a, u_a, θ_a, u_b, u_b,
/// θ_b` then the three Mandel components of the cell strain.
pub(crate) type Row = [f64; 9];

fn axpy(y: &mut Row, a: f64, x: &Row) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

fn scaled(a: f64, x: &Row) -> Row {
    x.map(|v| a * v)
}

impl Network {
    /// Linearise the network of `state` in the cell `h`, sliding
    /// suppressed.
    pub fn build(state: &State, h: &Mat2, opts: NetworkOptions) -> Result<Network, StaticError> {
        Network::build_with(state, h, opts, Law::Elastic)
    }

    /// Linearise the network of `state` in the cell `h` with the law of
    /// each contact given by `contact_law`.
    pub fn build_with(
        state: &State,
        h: &Mat2,
        opts: NetworkOptions,
        contact_law: Law<'_>,
    ) -> Result<Network, StaticError> {
        let law = state.params.law;
        if law.stiffness_ratio <= 0.0 {
            return Err(StaticError::NoTangentialStiffness);
        }
        let discs = &state.discs;
        let n = discs.len();
        let c = &state.contacts;
        let mut pairs: Vec<Pair> = Vec::new();
        for k in c.active() {
            let l = c.branch(k, &discs.pos, h);
            let (a, b) = (c.a()[k] as usize, c.b()[k] as usize);
            let overlap = discs.radius[a] + discs.radius[b] - l.norm();
            if overlap > 0.0 {
                pairs.push(Pair {
                    k,
                    a,
                    b,
                    g: Geometry {
                        l,
                        overlap,
                        ft: c.ft[k],
                        ra: discs.radius[a],
                        rb: discs.radius[b],
                    },
                });
            }
        }
        let n_active = pairs.len();
        let ends: Vec<(usize, usize)> = pairs.iter().map(|p| (p.a, p.b)).collect();
        let kept = dem_cell::network_discs(n, &ends);
        let pairs: Vec<Pair> = pairs
            .into_iter()
            .filter(|p| kept[p.a] && kept[p.b])
            .collect();
        let Some(first) = kept.iter().position(|&k| k) else {
            return Err(StaticError::NoNetwork { contacts: n_active });
        };
        let pinned = match opts.pinned {
            None => first,
            Some(i) if i < n && kept[i] => i,
            Some(i) => {
                return Err(StaticError::Unstable(format!(
                    "disc {i} cannot be held: it is not part of the network"
                )));
            }
        };
        // Unknowns: u_x, u_y, θ of each kept disc, the held disc's
        // translation left out.
        let mut dof = vec![[usize::MAX; 3]; n];
        let mut n_dof = 0;
        for i in (0..n).filter(|&i| kept[i]) {
            for (j, d) in dof[i].iter_mut().enumerate() {
                if i != pinned || j == 2 {
                    *d = n_dof;
                    n_dof += 1;
                }
            }
        }
        let area = h.det();
        let geo = if opts.geometric { 1.0 } else { 0.0 };
        let mut net = Network {
            n_discs: n,
            rattlers: kept.iter().filter(|&&k| !k).count(),
            contacts: pairs.len(),
            pinned,
            n_dof,
            k_uu: Vec::with_capacity(pairs.len() * 36),
            k_ue: vec![[0.0; 3]; n_dof],
            s_u: [vec![0.0; n_dof], vec![0.0; n_dof], vec![0.0; n_dof]],
            s_e: [[0.0; 3]; 3],
            sigma: [0.0; 3],
            c_u: vec![0.0; n_dof],
            s_0: [0.0; 3],
            dof: Vec::new(),
            links: Vec::with_capacity(pairs.len()),
            geometry: Vec::with_capacity(pairs.len()),
            geo,
            law,
        };
        let mut moment = [0.0; 3];
        for p in pairs {
            let (branch, mu) = match contact_law {
                Law::Elastic => (Branch::Stick, f64::INFINITY),
                Law::Branches { branches, mu } => (branches[p.k], mu),
            };
            let cols = [
                dof[p.a][0],
                dof[p.a][1],
                dof[p.a][2],
                dof[p.b][0],
                dof[p.b][1],
                dof[p.b][2],
            ];
            let part = contribution(&law, &p.g, branch, mu, geo);
            let constant = branch == Branch::Open;
            for (m_row, row) in part.rows.iter().enumerate() {
                let r = cols[m_row];
                if r == usize::MAX {
                    continue;
                }
                if constant {
                    net.c_u[r] += part.released[m_row];
                }
                for (m, &col) in cols.iter().enumerate() {
                    if col != usize::MAX && row[m] != 0.0 {
                        net.k_uu.push((r, col, -row[m]));
                    }
                }
                for e in 0..3 {
                    net.k_ue[r][e] -= row[6 + e];
                }
            }
            for (m, row) in part.stress.iter().enumerate() {
                for (k, &col) in cols.iter().enumerate() {
                    if col != usize::MAX {
                        net.s_u[m][col] -= row[k] / area;
                    }
                }
                for e in 0..3 {
                    net.s_e[m][e] -= row[6 + e] / area;
                }
            }
            if constant {
                let d_f = part.released_force;
                net.s_0[0] -= d_f.x * p.g.l.x / area;
                net.s_0[1] -= d_f.y * p.g.l.y / area;
                net.s_0[2] -= SQRT_2 * 0.5 * (d_f.x * p.g.l.y + d_f.y * p.g.l.x) / area;
            }
            let force = part.force;
            net.links.push(Link {
                pair: p.k,
                cols,
                normal: part.normal,
                slip: part.slip,
                f_n: part.f_n,
                f_t: p.g.ft,
                k_n: part.k_n,
                k_t: part.k_t,
            });
            net.geometry.push(p.g);
            moment[0] += force.x * p.g.l.x;
            moment[1] += force.y * p.g.l.y;
            moment[2] += SQRT_2 * 0.5 * (force.x * p.g.l.y + force.y * p.g.l.x);
        }
        net.sigma = moment.map(|m| -m / area);
        net.dof = dof;
        // The area grows with tr ε: dσ gains −σ·(e_xx + e_yy).
        for m in 0..3 {
            for e in 0..2 {
                net.s_e[m][e] -= geo * net.sigma[m];
            }
        }
        Ok(net)
    }
}

/// The geometry of one contact of a network, from which its contribution
/// for any branch follows ([`contribution`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Geometry {
    /// Branch vector from `a` to (the image of) `b`.
    l: Vec2,
    /// Overlap.
    overlap: f64,
    /// Tangential force (history).
    ft: f64,
    /// Radii of `a` and `b`.
    ra: f64,
    rb: f64,
}

/// What one contact adds to a network for one branch of its law, over its
/// local unknowns `[u_a, u_a, θ_a, u_b, u_b, θ_b]` and the three Mandel
/// strains.
pub(crate) struct Contribution {
    /// The generalised forces on `[a: x, y, θ; b: x, y, θ]`: the rows of
    /// the tangent are their negatives.
    pub(crate) rows: [Row; 6],
    /// The Mandel stress rows times the area, negated: the stress gains
    /// `−stress/A`.
    pub(crate) stress: [Row; 3],
    /// The constant generalised forces of an opening contact.
    pub(crate) released: [f64; 6],
    /// The force an opening contact releases (`ΔF = −F`).
    pub(crate) released_force: Vec2,
    /// The contact's force at the state.
    force: Vec2,
    /// `n·ds` over the local variables.
    normal: Row,
    /// The slip over the local variables.
    slip: Row,
    f_n: f64,
    k_n: f64,
    k_t: f64,
}

/// The contribution of the contact `g` on `branch` (friction `mu` when it
/// slides; `geo` 1 to keep the terms of the carried forces, 0 without).
pub(crate) fn contribution(
    law: &ContactLaw,
    g: &Geometry,
    branch: Branch,
    mu: f64,
    geo: f64,
) -> Contribution {
    let (ra, rb) = (g.ra, g.rb);
    let frame = law.pair_frame(ra, rb, g.l);
    let (kn, kt, nrm, tng) = (frame.k_n, frame.k_t, frame.normal, frame.tangent);
    let d = frame.distance;
    let f_n = kn * g.overlap;
    let f_t = g.ft;
    let (la, lb) = (ra - 0.5 * g.overlap, rb - 0.5 * g.overlap);
    let force = nrm * f_n + tng * f_t;
    // An opening contact has neither stiffness nor carried-force
    // terms: its whole force is released as a constant load.
    let open = branch == Branch::Open;
    let geo = if open { 0.0 } else { geo };
    let (kn0, kt0) = (kn, kt);
    let (kn, kt) = if open { (0.0, 0.0) } else { (kn, kt) };
    // ds = u_b − u_a + E·l, E from the Mandel strain e.
    let ds_x: Row = [-1.0, 0.0, 0.0, 1.0, 0.0, 0.0, g.l.x, 0.0, g.l.y / SQRT_2];
    let ds_y: Row = [0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, g.l.y, g.l.x / SQRT_2];
    let mut a_n = scaled(nrm.x, &ds_x);
    axpy(&mut a_n, nrm.y, &ds_y);
    let mut a_t = scaled(tng.x, &ds_x);
    axpy(&mut a_t, tng.y, &ds_y);
    // Tangential spring: df_t = −k_t·(t·ds − l_a·dθ_a − l_b·dθ_b);
    // sliding, df_t = sign·μ·df_n with df_n = −k_n·n·ds.
    let mut slip = a_t;
    slip[2] -= la;
    slip[5] -= lb;
    let df_t = match branch {
        Branch::Slide { sign } => scaled(-sign * mu * kn, &a_n),
        _ => scaled(-kt, &slip),
    };
    // dF = n·(−k_n·n·ds − f_t·t·ds/d) + t·(f_n·t·ds/d + df_t).
    let mut dfn_comp = scaled(-kn, &a_n);
    axpy(&mut dfn_comp, -geo * f_t / d, &a_t);
    let mut dft_comp = df_t;
    axpy(&mut dft_comp, geo * f_n / d, &a_t);
    let mut df_x = scaled(nrm.x, &dfn_comp);
    axpy(&mut df_x, tng.x, &dft_comp);
    let mut df_y = scaled(nrm.y, &dfn_comp);
    axpy(&mut df_y, tng.y, &dft_comp);
    // Torques −(r − δ/2)·f_t on both discs; the arm grows by n·ds/2.
    let mut dt_a = scaled(-la, &df_t);
    axpy(&mut dt_a, -geo * 0.5 * f_t, &a_n);
    let mut dt_b = scaled(-lb, &df_t);
    axpy(&mut dt_b, -geo * 0.5 * f_t, &a_n);
    // Generalised forces on [a: x, y, θ; b: x, y, θ]; the tangent is
    // their negative derivative.
    let rows = [
        scaled(-1.0, &df_x),
        scaled(-1.0, &df_y),
        dt_a,
        df_x,
        df_y,
        dt_b,
    ];
    // The constant part of the force increment of an opening
    // contact: it releases its whole force (`ΔF = −F`, `Δf_t =
    // −f_t`). `b` gains `ΔF`, `a` loses it, both gain the torques
    // `−l·Δf_t`; the stress gains `−ΔF ⊗ l/A`. (A sliding contact
    // that starts inside its cone is not carried the rest of the way
    // to it here: that is exact on a lattice, but on a disordered
    // packing it lets the active set settle on branches with two to
    // three times the dynamic probes' plastic strain; see
    // `increment`.)
    let (d_f, d_ft) = match branch {
        Branch::Open => (-force, -f_t),
        _ => (Vec2::ZERO, 0.0),
    };
    let released = [-d_f.x, -d_f.y, -la * d_ft, d_f.x, d_f.y, -lb * d_ft];
    // Stress: T = dF ⊗ l + F ⊗ ds, Mandel of its symmetric part.
    let mut txx = scaled(g.l.x, &df_x);
    axpy(&mut txx, geo * force.x, &ds_x);
    let mut tyy = scaled(g.l.y, &df_y);
    axpy(&mut tyy, geo * force.y, &ds_y);
    let mut txy = scaled(g.l.y, &df_x);
    axpy(&mut txy, geo * force.x, &ds_y);
    axpy(&mut txy, g.l.x, &df_y);
    axpy(&mut txy, geo * force.y, &ds_x);
    Contribution {
        rows,
        stress: [txx, tyy, scaled(SQRT_2 * 0.5, &txy)],
        released,
        released_force: d_f,
        force,
        normal: a_n,
        slip,
        f_n,
        k_n: kn0,
        k_t: kt0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_core::{Friction, PairMotion};

    /// The Mandel components of the symmetric part of `f ⊗ l`.
    fn sym_outer(f: Vec2, l: Vec2) -> [f64; 3] {
        let m = f.outer(l);
        plasticity::Sym2::new(m.xx, m.yy, 0.5 * (m.xy + m.yx))
            .mandel()
            .0
    }

    /// The generalised forces `[a: x, y, θ; b: x, y, θ]` and the Mandel
    /// components of `f ⊗ l` (symmetric part) of one contact after the
    /// engine's own law (`ContactLaw::disc_disc`, one step of `dt = 1`)
    /// moves it by `s·v`, `v` over the local unknowns and the Mandel strain.
    fn engine(
        law: &ContactLaw,
        g: &Geometry,
        history: f64,
        v: &Row,
        s: f64,
    ) -> ([f64; 6], [f64; 3]) {
        let e = [v[6] * s, v[7] * s, v[8] * s];
        let el = Vec2::new(
            e[0] * g.l.x + e[2] / SQRT_2 * g.l.y,
            e[2] / SQRT_2 * g.l.x + e[1] * g.l.y,
        );
        let ds = Vec2::new(v[3] - v[0], v[4] - v[1]) * s + el;
        let sep = g.l + ds;
        let motion = PairMotion {
            vrel: ds,
            spin_a: v[2] * s,
            spin_b: v[5] * s,
        };
        let c = law
            .disc_disc(g.ra, g.rb, sep, history, 1.0, || motion)
            .expect("in contact");
        let f = c.force();
        (
            [-f.x, -f.y, -c.arm_a * c.f_t, f.x, f.y, -c.arm_b * c.f_t],
            sym_outer(f, sep),
        )
    }

    /// An opening contact releases its force as a constant stress
    /// increment, the contact's own term of the Love–Weber stress taken
    /// away: `s_0 = sym(f ⊗ l)/A` for the force `f` of `a` on `b`, here on
    /// a contact at 60° of the triangular lattice, whose shear component is
    /// not zero.
    #[test]
    fn an_opening_contact_releases_its_own_share_of_the_stress() {
        let a = crate::builders::triangular(1.98, 1.98, 0.5);
        let c = &a.state.contacts;
        let pos = &a.state.discs.pos;
        let oblique = |k: usize| {
            let l = c.branch(k, pos, &a.cell.h);
            (l.x * l.y).abs()
        };
        let k = c
            .active()
            .max_by(|&i, &j| oblique(i).total_cmp(&oblique(j)))
            .unwrap();
        let mut branches = vec![Branch::Stick; c.len()];
        branches[k] = Branch::Open;
        let law = Law::Branches {
            branches: &branches,
            mu: 0.3,
        };
        let net = Network::build_with(&a.state, &a.cell.h, NetworkOptions::default(), law).unwrap();
        let l = c.branch(k, pos, &a.cell.h);
        let n = l * (1.0 / l.norm());
        let f = n * c.normal_force[k] + n.perp() * c.ft[k];
        let area = a.cell.h.det();
        let want = sym_outer(f, l).map(|v| v / area);
        assert!(want[2].abs() > 0.1 * want[0].abs(), "{want:?}");
        // And as constant generalised forces: `a` no longer receives `−f`,
        // `b` no longer `f`; no other unknown is loaded.
        let (da, db) = (net.dof[c.a()[k] as usize], net.dof[c.b()[k] as usize]);
        let mut loads = vec![0.0; net.n_dof];
        for (dof, sign) in [(da, 1.0), (db, -1.0)] {
            for (axis, v) in [(0, f.x), (1, f.y)] {
                if dof[axis] != usize::MAX {
                    loads[dof[axis]] = sign * v;
                }
            }
        }
        assert!(da[0] != usize::MAX || db[0] != usize::MAX);
        for (i, (got, want)) in net.c_u.iter().zip(&loads).enumerate() {
            assert!(
                (got - want).abs() < 1e-12 * f.norm(),
                "unknown {i}: {got} against {want}"
            );
        }
        for m in 0..3 {
            assert!(
                (net.s_0[m] - want[m]).abs() < 1e-12 * want[0].abs(),
                "{:?} against {want:?}",
                net.s_0
            );
        }
    }

    /// A contact carrying a tangential force as well as its normal one, of
    /// unequal discs, at an oblique branch, with the terms of the carried
    /// forces: every entry of its tangent and of its stress rows is the
    /// derivative of the engine's law, by central differences. The terms
    /// of `f_t` (its share of the turning force, of the normal force's and
    /// the torques' derivatives and of the stress) are of the order of
    /// `f_t/(k_n·d)` of the springs', 1e-3 here, against a difference
    /// error of 1e-9: the check sees each of them. Sticking with sliding
    /// suppressed, and sliding either way: the engine's Coulomb cap, from
    /// a history 0.1 % beyond it, holds `f_t = ±μ·f_n` on both sides of the
    /// difference, at a stiffness `k_n = 750`.
    #[test]
    fn the_tangent_of_a_contact_carrying_a_tangential_force_is_the_engines_derivative() {
        let stick = ContactLaw {
            young: 1e3,
            stiffness_ratio: 0.7,
            friction: Friction::NoSliding,
        };
        let mu = 0.5;
        let slide = ContactLaw {
            friction: Friction::Coulomb(mu),
            ..stick
        };
        let (ra, rb) = (1.0, 0.6);
        let overlap = 4e-3;
        let (s, c) = 0.5f64.sin_cos();
        let l = Vec2::new(c, s) * (ra + rb - overlap);
        let kn = stick.normal_stiffness(ra, rb);
        let f_n = kn * overlap;
        let cases = [
            (stick, Branch::Stick, 0.4 * f_n, 0.4 * f_n),
            (stick, Branch::Stick, -0.7 * f_n, -0.7 * f_n),
            (
                slide,
                Branch::Slide { sign: 1.0 },
                mu * f_n,
                1.001 * mu * f_n,
            ),
            (
                slide,
                Branch::Slide { sign: -1.0 },
                -mu * f_n,
                -1.001 * mu * f_n,
            ),
        ];
        for (law, branch, ft, history) in cases {
            let g = Geometry {
                l,
                overlap,
                ft,
                ra,
                rb,
            };
            let k = contribution(&law, &g, branch, mu, 1.0);
            // At the state the engine's force is the contribution's.
            let (g0, _) = engine(&law, &g, history, &[0.0; 9], 0.0);
            assert!(
                (g0[3] - k.force.x).abs() < 1e-14 * f_n && (g0[4] - k.force.y).abs() < 1e-14 * f_n
            );
            let h = 1e-6;
            for j in 0..9 {
                let mut v = [0.0; 9];
                v[j] = 1.0;
                let (gp, tp) = engine(&law, &g, history, &v, h);
                let (gm, tm) = engine(&law, &g, history, &v, -h);
                for i in 0..6 {
                    let fd = (gp[i] - gm[i]) / (2.0 * h);
                    assert!(
                        (k.rows[i][j] - fd).abs() < 1e-8 * kn,
                        "{branch:?}, f_t = {ft}: row {i}, unknown {j}: {} against {fd}",
                        k.rows[i][j]
                    );
                }
                for m in 0..3 {
                    let fd = (tp[m] - tm[m]) / (2.0 * h);
                    assert!(
                        (k.stress[m][j] - fd).abs() < 1e-8 * kn,
                        "{branch:?}, f_t = {ft}: stress {m}, unknown {j}: {} against {fd}",
                        k.stress[m][j]
                    );
                }
            }
        }
    }
}
