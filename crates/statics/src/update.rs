//! The solves of an active set by low-rank updates of one factorisation.
//!
//! Between two solves of the active set only some contacts change branch,
//! and a contact's branch enters the discs' tangent `K_uu` through the rows
//! and columns of its two discs only. The tangent of a set of branches is
//! that of the set factorised plus one low-rank term per contact whose
//! branch differs: rank 1 for a contact that starts or stops sliding (only
//! its tangential force changes), 3 for one that opens (its block is
//! spanned by `n·ds`, `t·ds` and the slip). Woodbury's
//! identity solves the updated tangent with the kept factors:
//! `(K + U·Vᵀ)⁻¹·b = y − Z·(I + Vᵀ·Z)⁻¹·Vᵀ·y`, with `y = K⁻¹·b` and
//! `Z = K⁻¹·U`, a column of `Z` per rank, solved once and kept for as long
//! as the factorisation is. (The cell strain's columns and the stress rows
//! are read from the updated network itself, as for a fresh solve.)
//!
//! The answer is held to the residual a fresh solve is held to, against
//! the updated tangent; where it fails (the capacitance `I + Vᵀ·Z` near
//! singular), or the rank of the update would pass its limit (or the
//! ranks kept four times it), the caller factorises afresh.

use crate::network::{Branch, Network, Row, contribution};
use crate::solve::{Factored, dense_solve, residual};
use std::collections::HashMap;

/// A sparse vector over the discs' unknowns: `(index, value)`.
type Sparse = Vec<(usize, f64)>;

/// One rank of a contact's change, `U`'s column times `V`'s row.
struct Term {
    u: Sparse,
    v: Sparse,
}

/// One rank of an update as kept: `V`'s column and `Z = K⁻¹·U`.
struct Rank {
    v: Sparse,
    z: Vec<f64>,
}

/// A factorisation and the update terms solved against it so far.
pub(crate) struct Updated {
    base: Factored,
    /// The branch of every tracked pair in the factorised tangent.
    branches: Vec<Branch>,
    /// Unknowns of the discs.
    n: usize,
    /// Per link index, the branch its ranks are for and their range.
    terms: HashMap<usize, (Branch, std::ops::Range<usize>)>,
    ranks: Vec<Rank>,
    /// The largest rank of an update.
    max_rank: usize,
}

impl Updated {
    /// Factorise the tangent of `net`, whose contacts follow `branches`
    /// (with the spring `alpha`); `None` where the LU fails.
    pub(crate) fn new(
        net: &Network,
        branches: &[Branch],
        alpha: f64,
        max_rank: usize,
    ) -> Option<Updated> {
        Some(Updated {
            base: Factored::new(net.n_dof, &net.k_uu, alpha)?,
            branches: branches.to_vec(),
            n: net.n_dof,
            terms: HashMap::new(),
            ranks: Vec::new(),
            max_rank,
        })
    }

    /// Solve the tangent of `net` (the factorised network's geometry, its
    /// contacts on `branches`, friction `mu`, the spring `alpha`) for the
    /// columns `b`; `None` where the update cannot answer to the relative
    /// residual `tol`.
    pub(crate) fn solve(
        &mut self,
        net: &Network,
        branches: &[Branch],
        mu: f64,
        alpha: f64,
        b: &[Vec<f64>],
        tol: f64,
    ) -> Option<Vec<Vec<f64>>> {
        if net.n_dof != self.n {
            return None;
        }
        let changed: Vec<usize> = (0..net.links.len())
            .filter(|&i| branches[net.links[i].pair] != self.branches[net.links[i].pair])
            .collect();
        // The ranks still to solve for, and the rank of the update.
        let mut fresh: Vec<(usize, Branch, Vec<Term>)> = Vec::new();
        let mut rank = 0;
        for &i in &changed {
            let want = branches[net.links[i].pair];
            match self.terms.get(&i) {
                Some((b, span)) if *b == want => rank += span.len(),
                _ => {
                    let r = self.ranks_of(net, i, want, mu);
                    rank += r.len();
                    fresh.push((i, want, r));
                }
            }
        }
        // (Nor are more than four times that many kept: a column of `Z`
        // per rank, each of the discs' unknowns.)
        let new: usize = fresh.iter().map(|f| f.2.len()).sum();
        if rank > self.max_rank || self.ranks.len() + new > 4 * self.max_rank {
            return None;
        }
        let us: Vec<Vec<f64>> = fresh
            .iter()
            .flat_map(|(_, _, r)| r.iter())
            .map(|t| {
                let mut c = vec![0.0; self.n];
                for &(k, v) in &t.u {
                    c[k] += v;
                }
                c
            })
            .collect();
        let mut zs = self.base.solve(&us).into_iter();
        for (i, want, r) in fresh {
            let from = self.ranks.len();
            for t in r {
                let z = zs.next().expect("a column per rank");
                self.ranks.push(Rank { v: t.v, z });
            }
            self.terms.insert(i, (want, from..self.ranks.len()));
        }
        let active: Vec<usize> = changed
            .iter()
            .flat_map(|i| self.terms[i].1.clone())
            .collect();
        let mut x = self.base.solve(b);
        if !active.is_empty() {
            // The capacitance I + Vᵀ·Z, and x = y − Z·(I + Vᵀ·Z)⁻¹·Vᵀ·y.
            let r = active.len();
            let mut c = vec![0.0; r * r];
            for (a, &i) in active.iter().enumerate() {
                let v = &self.ranks[i].v;
                for (k, &j) in active.iter().enumerate() {
                    let z = &self.ranks[j].z;
                    c[a * r + k] = v.iter().map(|&(m, w)| w * z[m]).sum::<f64>();
                }
                c[a * r + a] += 1.0;
            }
            let mut q: Vec<Vec<f64>> = x
                .iter()
                .map(|xj| {
                    active
                        .iter()
                        .map(|&i| self.ranks[i].v.iter().map(|&(m, w)| w * xj[m]).sum())
                        .collect()
                })
                .collect();
            if !dense_solve(r, &c, &mut q) {
                return None;
            }
            for (xj, qj) in x.iter_mut().zip(&q) {
                for (&i, qa) in active.iter().zip(qj) {
                    for (xk, zk) in xj.iter_mut().zip(&self.ranks[i].z) {
                        *xk -= qa * zk;
                    }
                }
            }
        }
        (residual(self.n, &net.k_uu, alpha, b, &x) <= tol).then_some(x)
    }

    /// The ranks `(U, V)` of link `i`'s change from the factorised branch
    /// to `to`: the change `ΔK` of its block of the tangent (rows and
    /// columns: the unknowns of its two discs), written `G·Wᵀ` with `W` an
    /// orthonormal basis of its rows.
    fn ranks_of(&self, net: &Network, i: usize, to: Branch, mu: f64) -> Vec<Term> {
        let l = &net.links[i];
        let g = &net.geometry[i];
        let new = contribution(&net.law, g, to, mu, net.geo);
        let old = contribution(&net.law, g, self.branches[l.pair], mu, net.geo);
        let kept = |m: usize| l.cols[m] != usize::MAX;
        // The tangent's entries are the negatives of the rows.
        let rows: Vec<(usize, Row)> = (0..6)
            .filter(|&m| kept(m))
            .map(|m| {
                let mut d: Row = [0.0; 9];
                for k in (0..6).filter(|&k| kept(k)) {
                    d[k] = old.rows[m][k] - new.rows[m][k];
                }
                (l.cols[m], d)
            })
            .collect();
        // Gram–Schmidt over the rows (twice, for orthogonality to
        // round-off).
        let biggest = rows.iter().map(|(_, d)| norm(d)).fold(0.0, f64::max);
        let mut basis: Vec<Row> = Vec::new();
        for (_, d) in &rows {
            let mut w = *d;
            for _ in 0..2 {
                for e in &basis {
                    let p = dot(&w, e);
                    for k in 0..9 {
                        w[k] -= p * e[k];
                    }
                }
            }
            let size = norm(&w);
            if size > 1e-13 * biggest {
                basis.push(w.map(|v| v / size));
            }
        }
        basis
            .iter()
            .map(|w| Term {
                u: rows.iter().map(|(r, d)| (*r, dot(d, w))).collect(),
                v: (0..6)
                    .filter(|&k| w[k] != 0.0)
                    .map(|k| (l.cols[k], w[k]))
                    .collect(),
            })
            .collect()
    }
}

fn dot(a: &Row, b: &Row) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &Row) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builders::triangular;
    use crate::network::{Law, NetworkOptions};
    use crate::solve::{lu_solve, residual};
    use dem_cell::Assembly;

    /// The regular triangular lattice of 12 discs at spacing 1.98 (36
    /// contacts) of the tests' builders, with a modulus of 1,000, so that
    /// the rank threshold is tested on a stiffness other than 1 (the
    /// network's forces follow from the geometry).
    fn lattice() -> Assembly {
        let mut a = triangular(1.98, 1.98, 0.5);
        a.state.params.law.young = 1e3;
        a
    }

    /// The network of `a` on `branches`, and a right-hand side that loads
    /// every unknown.
    fn network(a: &Assembly, branches: &[Branch]) -> (Network, Vec<Vec<f64>>) {
        let law = Law::Branches { branches, mu: 0.3 };
        let net = Network::build_with(&a.state, &a.cell.h, NetworkOptions::default(), law).unwrap();
        let b = vec![(0..net.n_dof).map(|i| (i as f64).sin()).collect()];
        (net, b)
    }

    /// An update answers as a fresh factorisation of the updated network,
    /// for a contact on each branch in turn (its ranks made again for each
    /// branch it takes), and refuses past its rank limit, and past four
    /// times it kept.
    #[test]
    fn updates_answer_as_a_fresh_factorisation_within_their_limits() {
        let a = lattice();
        let pairs: Vec<usize> = a.state.contacts.active().collect();
        assert_eq!(pairs.len(), 36);
        let base = vec![Branch::Stick; a.state.contacts.len()];
        let (net, _) = network(&a, &base);
        let alpha = 1e-9;
        let max_rank = 8;
        let mut up = Updated::new(&net, &base, alpha, max_rank).unwrap();
        let check = |up: &mut Updated, branches: &[Branch]| {
            let (net, b) = network(&a, branches);
            let fresh = lu_solve(net.n_dof, &net.k_uu, alpha, &b, 1e-6).unwrap();
            let x = up.solve(&net, branches, 0.3, alpha, &b, 1e-6)?;
            let (r, r0) = (
                residual(net.n_dof, &net.k_uu, alpha, &b, &x),
                residual(net.n_dof, &net.k_uu, alpha, &b, &fresh),
            );
            assert!(r < 1e-10 && r0 < 1e-10, "residual {r} (fresh {r0})");
            Some(up.ranks.len())
        };
        // One contact sliding, then opening, then sliding the other way:
        // one rank, then the opening's own ranks, then one more.
        let mut b = base.clone();
        b[pairs[0]] = Branch::Slide { sign: 1.0 };
        assert_eq!(check(&mut up, &b), Some(1));
        // The same branches again: no new rank.
        assert_eq!(check(&mut up, &b), Some(1));
        b[pairs[0]] = Branch::Open;
        // An opening contact loses its whole block, which is spanned by
        // three rows over its unknowns (`n·ds`, `t·ds` and the slip): three
        // ranks, which replace the sliding one's as the link's (that one
        // stays kept).
        let opened = check(&mut up, &b).expect("an opening contact is three ranks") - 1;
        assert_eq!(opened, 3);
        b[pairs[0]] = Branch::Slide { sign: -1.0 };
        assert_eq!(check(&mut up, &b), Some(opened + 2));
        let mut kept = opened + 2;
        // Nine contacts sliding at once pass the rank limit of 8.
        let mut many = base.clone();
        for &k in &pairs[1..10] {
            many[k] = Branch::Slide { sign: 1.0 };
        }
        assert_eq!(check(&mut up, &many), None);
        assert_eq!(up.ranks.len(), kept, "none kept from a refusal");
        // As do eight new ones beside the first, whose rank is kept (spread
        // out, so that no disc has every contact sliding); seven pass.
        let mut many = base.clone();
        many[pairs[0]] = Branch::Slide { sign: -1.0 };
        for i in 1..=8 {
            many[pairs[4 * i]] = Branch::Slide { sign: 1.0 };
        }
        assert_eq!(check(&mut up, &many), None);
        many[pairs[32]] = Branch::Stick;
        assert_eq!(check(&mut up, &many), Some(kept + 7));
        kept += 7;
        // One contact at a time, each alone: a new rank for each not kept
        // already, until 4 × 8 = 32 ranks are.
        let cached: Vec<usize> = (1..=7).map(|i| pairs[4 * i]).collect();
        for &k in &pairs[1..] {
            let mut one = base.clone();
            one[k] = Branch::Slide { sign: 1.0 };
            match check(&mut up, &one) {
                Some(n) => {
                    if !cached.contains(&k) {
                        kept += 1;
                    }
                    assert_eq!(n, kept);
                }
                None => break,
            }
        }
        assert_eq!(kept, 4 * max_rank);
    }
}
