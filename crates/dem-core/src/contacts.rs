//! Tracked pairs (the Verlet list), their contact history, and the grid
//! broad phase that builds them.
//!
//! Every pair of discs closer than `r_a + r_b + skin` at the last rebuild is
//! tracked. A tracked pair is *in contact* when its discs overlap; only then
//! does it carry force and tangential history. Pairs are keyed by the ordered
//! triple `(a, b, image)` with `a < b` (`image` the lattice offset of `b`), and
//! kept sorted by key, so the order in which discs were found never matters.

use crate::StepError;
use crate::discs::Discs;
use crate::geom::{Mat2, Vec2};
use bincode::de::Decoder;
use bincode::enc::Encoder;
use bincode::error::{DecodeError, EncodeError};
use bincode::{Decode, Encode};
use std::sync::atomic::{AtomicU64, Ordering};

/// Integer lattice offset of the image of the second disc of a pair: the
/// branch vector is `x_b + H·image − x_a`.
pub type Image = [i32; 2];

/// The tracked pairs with their history, sorted by key.
///
/// The keys change only when the list is rebuilt, decoded or set with
/// [`Contacts::set_pairs`]; each of these gives the list a new identity,
/// by which a [`Stepper`](crate::Stepper) knows whether the layout it made
/// for a list still fits the state it is handed.
#[derive(Debug, Clone, PartialEq, Default, Encode, Decode)]
pub struct Contacts {
    /// First disc of each pair (the smaller index).
    pub(crate) a: Vec<u32>,
    /// Second disc of each pair.
    pub(crate) b: Vec<u32>,
    /// Lattice offset of the image of `b`.
    pub(crate) image: Vec<Image>,
    /// Tangential spring force `f_t` along `t = e_z × n` (history); zero for
    /// a pair not in contact.
    pub ft: Vec<f64>,
    /// Normal force `f_n = k_n·δ` at the last force evaluation; positive
    /// exactly for the pairs in contact.
    pub normal_force: Vec<f64>,
    /// Lattice at the last rebuild (identity for open space).
    pub(crate) ref_lattice: Mat2,
    /// The skin the list was built with.
    pub(crate) skin: f64,
    /// Largest fluctuation displacement of a disc since the last rebuild.
    pub(crate) max_drift: f64,
    /// Largest radius at the last rebuild.
    pub(crate) r_max: f64,
    /// Set when the next step must rebuild regardless of drift.
    pub(crate) stale: bool,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    /// Identity of the keys.
    pub(crate) id: ListId,
}

/// A tracked pair and its history, as read with [`Contacts::pair`] and
/// given to [`Contacts::set_pairs`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedPair {
    /// First disc (the smaller index).
    pub a: u32,
    /// Second disc.
    pub b: u32,
    /// Lattice offset of the image of `b`.
    pub image: Image,
    /// Tangential spring force `f_t` along `t = e_z × n`.
    pub ft: f64,
    /// Normal force `f_n` at the last force evaluation.
    pub normal_force: f64,
}

/// Identity of a list's keys: a number drawn afresh whenever the keys are
/// built, decoded or set, and kept by a clone (whose keys are the same). It
/// is not part of the list's value: it is not encoded, and any two compare
/// equal, so that two lists with the same pairs and history are equal.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ListId(u64);

impl ListId {
    fn fresh() -> ListId {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        ListId(NEXT.fetch_add(1, Ordering::Relaxed))
    }

    /// The number, to tell two lists apart.
    pub(crate) fn get(self) -> u64 {
        self.0
    }
}

impl Default for ListId {
    fn default() -> ListId {
        ListId::fresh()
    }
}

impl PartialEq for ListId {
    fn eq(&self, _: &ListId) -> bool {
        true
    }
}

impl Encode for ListId {
    fn encode<E: Encoder>(&self, _: &mut E) -> Result<(), EncodeError> {
        Ok(())
    }
}

impl<Context> Decode<Context> for ListId {
    fn decode<D: Decoder<Context = Context>>(_: &mut D) -> Result<ListId, DecodeError> {
        Ok(ListId::fresh())
    }
}
bincode::impl_borrow_decode!(ListId);

/// Key of a pair, its sort order.
#[inline]
fn key(a: u32, b: u32, c: Image) -> (u32, u32, i32, i32) {
    (a, b, c[0], c[1])
}

/// Whether a found pair `(i, j, c)` is in its key orientation `i < j`; the
/// mirror orientation is found separately. A disc is never paired with its
/// own image: every lattice vector is at least as long as the lattice's
/// smallest height, which the rebuild requires to exceed `2·r_max + skin`
/// ([`StepError::LatticeTooSmall`]).
#[inline]
fn oriented(i: u32, j: u32) -> bool {
    i < j
}

/// The branch vector from `a` to the image `image` of `b`.
#[inline(always)]
pub fn branch(pos: &[Vec2], lattice: &Mat2, a: u32, b: u32, image: Image) -> Vec2 {
    let shift = if image == [0, 0] {
        Vec2::ZERO
    } else {
        lattice.apply_image(image)
    };
    pos[b as usize] + shift - pos[a as usize]
}

/// Reusable buffers of the broad phase.
#[derive(Debug, Default, Clone)]
pub(crate) struct GridScratch {
    bin_start: Vec<u32>,
    bin_items: Vec<u32>,
    disc_bin: Vec<(u32, u32)>,
    wrap: Vec<Image>,
    new_keys: Vec<(u32, u32, Image)>,
}

impl Contacts {
    /// Number of tracked pairs.
    pub fn len(&self) -> usize {
        self.a.len()
    }

    /// True when no pair is tracked.
    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }

    /// First disc of each pair (the smaller index).
    pub fn a(&self) -> &[u32] {
        &self.a
    }

    /// Second disc of each pair.
    pub fn b(&self) -> &[u32] {
        &self.b
    }

    /// Lattice offset of the image of `b`, for each pair.
    pub fn image(&self) -> &[Image] {
        &self.image
    }

    /// Pair `k` and its history.
    pub fn pair(&self, k: usize) -> TrackedPair {
        TrackedPair {
            a: self.a[k],
            b: self.b[k],
            image: self.image[k],
            ft: self.ft[k],
            normal_force: self.normal_force[k],
        }
    }

    /// Replace the pairs by `pairs` (sorted here by key), for a caller
    /// that transforms a state by hand (a mirror image, a relabelling).
    /// The list is rebuilt at the next step, which keeps the history of the
    /// pairs given that are still within reach and checks nothing else of
    /// them; a list that is never stepped is used as given.
    pub fn set_pairs(&mut self, mut pairs: Vec<TrackedPair>) {
        pairs.sort_by_key(|p| key(p.a, p.b, p.image));
        self.a = pairs.iter().map(|p| p.a).collect();
        self.b = pairs.iter().map(|p| p.b).collect();
        self.image = pairs.iter().map(|p| p.image).collect();
        self.ft = pairs.iter().map(|p| p.ft).collect();
        self.normal_force = pairs.iter().map(|p| p.normal_force).collect();
        self.stale = true;
        self.id = ListId::fresh();
    }

    /// Indices of the pairs in contact (carrying force).
    pub fn active(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(|&k| self.normal_force[k] > 0.0)
    }

    /// Number of pairs in contact.
    pub fn n_active(&self) -> usize {
        self.active().count()
    }

    /// Branch vector of pair `k` from the current positions.
    pub fn branch(&self, k: usize, pos: &[Vec2], lattice: &Mat2) -> Vec2 {
        branch(pos, lattice, self.a[k], self.b[k], self.image[k])
    }

    /// Force that `a` exerts on `b` in pair `k`, `f_n·n + f_t·t`, with the
    /// normal of the current positions (the magnitudes are those of the last
    /// force evaluation).
    pub fn force_on_b(&self, k: usize, pos: &[Vec2], lattice: &Mat2) -> Vec2 {
        let l = self.branch(k, pos, lattice);
        let n = l * (1.0 / l.norm());
        n * self.normal_force[k] + n.perp() * self.ft[k]
    }

    /// The Verlet skin in use.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// True when the list must be rebuilt before the next force evaluation:
    /// some pair not tracked may have come within reach. `max_drift` bounds
    /// the fluctuation displacement of every disc since the last rebuild and
    /// `g = H·H_ref⁻¹` the lattice deformation since then (identity for open
    /// space). A pair at distance `d0 > r_a + r_b + skin` at the rebuild is now
    /// at least `d0·(1 − |g − I|) − 2·max_drift` apart.
    pub(crate) fn needs_rebuild(&self, lattice: &Mat2, skin: f64) -> bool {
        if self.stale || self.rebuilds == 0 || skin != self.skin {
            return true;
        }
        let g = lattice.mul_mat(&self.ref_lattice.inverse().unwrap_or(Mat2::IDENTITY));
        let strain = (g - Mat2::IDENTITY).norm();
        2.0 * self.max_drift + strain * (2.0 * self.r_max + self.skin) > self.skin
    }

    /// Largest disc radius when the list was last built (`None` before the
    /// first build).
    pub fn max_radius(&self) -> Option<f64> {
        (self.rebuilds > 0).then_some(self.r_max)
    }

    /// Force a rebuild at the next step: after the caller moved discs,
    /// changed radii or changed the lattice by hand.
    pub fn invalidate(&mut self) {
        self.stale = true;
    }

    /// Rebuild the list of tracked pairs with a grid broad phase, keeping the
    /// history of pairs that stay tracked.
    pub(crate) fn rebuild(
        &mut self,
        discs: &Discs,
        lattice: Option<Mat2>,
        skin: f64,
        scratch: &mut GridScratch,
    ) -> Result<(), StepError> {
        let n = discs.len();
        let r_max = discs.max_radius();
        let reach = 2.0 * r_max + skin;
        scratch.new_keys.clear();
        scratch.wrap.clear();
        scratch.disc_bin.clear();

        // Frame of the grid: reduced coordinates s = F⁻¹(x − origin) in [0, 1)².
        let (frame, origin, periodic) = match lattice {
            Some(h) => (h, Vec2::ZERO, true),
            None => {
                let (mut lo, mut hi) = (
                    Vec2::new(f64::INFINITY, f64::INFINITY),
                    Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
                );
                for p in &discs.pos {
                    lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
                    hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
                }
                if n == 0 {
                    lo = Vec2::ZERO;
                    hi = Vec2::ZERO;
                }
                // Pad so that every centre lies strictly inside.
                let pad = reach;
                (
                    Mat2::diag(hi.x - lo.x + 2.0 * pad, hi.y - lo.y + 2.0 * pad),
                    lo - Vec2::new(pad, pad),
                    false,
                )
            }
        };
        let inv = frame.inverse().ok_or(StepError::DegenerateLattice)?;
        let area = frame.det().abs();
        // Perpendicular heights of the frame along each reduced axis.
        let heights = [area / frame.column(1).norm(), area / frame.column(0).norm()];
        if periodic && (heights[0] < reach || heights[1] < reach) {
            return Err(StepError::LatticeTooSmall {
                height: heights[0].min(heights[1]),
                reach,
            });
        }
        // Bins at least `reach` wide; limit their number to ~4 per disc.
        let cap = ((4 * n.max(1)) as f64).sqrt().ceil().max(1.0);
        let nb = [
            ((heights[0] / reach).floor()).clamp(1.0, cap) as usize,
            ((heights[1] / reach).floor()).clamp(1.0, cap) as usize,
        ];
        let nbins = nb[0] * nb[1];

        for p in &discs.pos {
            let s = inv.apply(*p - origin);
            let w = if periodic {
                [s.x.floor() as i32, s.y.floor() as i32]
            } else {
                [0, 0]
            };
            let (sx, sy) = (s.x - w[0] as f64, s.y - w[1] as f64);
            let bx = ((sx * nb[0] as f64) as usize).min(nb[0] - 1);
            let by = ((sy * nb[1] as f64) as usize).min(nb[1] - 1);
            scratch.wrap.push(w);
            scratch.disc_bin.push((bx as u32, by as u32));
        }
        // Counting sort of discs into bins.
        scratch.bin_start.clear();
        scratch.bin_start.resize(nbins + 1, 0);
        for &(bx, by) in &scratch.disc_bin {
            scratch.bin_start[by as usize * nb[0] + bx as usize + 1] += 1;
        }
        for k in 0..nbins {
            scratch.bin_start[k + 1] += scratch.bin_start[k];
        }
        scratch.bin_items.clear();
        scratch.bin_items.resize(n, 0);
        {
            let mut fill = scratch.bin_start.clone();
            for (i, &(bx, by)) in scratch.disc_bin.iter().enumerate() {
                let k = by as usize * nb[0] + bx as usize;
                scratch.bin_items[fill[k] as usize] = i as u32;
                fill[k] += 1;
            }
        }
        let h = lattice.unwrap_or(Mat2::IDENTITY);
        for i in 0..n {
            let (bx, by) = scratch.disc_bin[i];
            let wi = scratch.wrap[i];
            let ri = discs.radius[i];
            for oy in -1i32..=1 {
                let (cy, wy) = neighbour_bin(by as i32 + oy, nb[1], periodic);
                let Some(cy) = cy else { continue };
                for ox in -1i32..=1 {
                    let (cx, wx) = neighbour_bin(bx as i32 + ox, nb[0], periodic);
                    let Some(cx) = cx else { continue };
                    // With fewer than three bins along an axis, the offsets
                    // −1, 0, +1 still reach distinct (bin, image) pairs, so
                    // no pair is found twice.
                    let k = cy * nb[0] + cx;
                    for &j in &scratch.bin_items
                        [scratch.bin_start[k] as usize..scratch.bin_start[k + 1] as usize]
                    {
                        let wj = scratch.wrap[j as usize];
                        let c = [wx + wi[0] - wj[0], wy + wi[1] - wj[1]];
                        if !oriented(i as u32, j) {
                            continue;
                        }
                        let d = branch(&discs.pos, &h, i as u32, j, c);
                        let r = ri + discs.radius[j as usize] + skin;
                        if d.norm2() < r * r {
                            scratch.new_keys.push((i as u32, j, c));
                        }
                    }
                }
            }
        }
        scratch
            .new_keys
            .sort_unstable_by_key(|&(a, b, c)| key(a, b, c));

        // Merge: carry over the history of pairs that stay tracked.
        let old_len = self.len();
        let mut ft = Vec::with_capacity(scratch.new_keys.len());
        let mut normal_force = Vec::with_capacity(scratch.new_keys.len());
        let mut o = 0;
        for &(a, b, c) in &scratch.new_keys {
            let kn = key(a, b, c);
            while o < old_len && key(self.a[o], self.b[o], self.image[o]) < kn {
                o += 1;
            }
            if o < old_len && key(self.a[o], self.b[o], self.image[o]) == kn {
                ft.push(self.ft[o]);
                normal_force.push(self.normal_force[o]);
            } else {
                ft.push(0.0);
                normal_force.push(0.0);
            }
        }
        // A pair in contact is always within reach, so none is lost.
        self.a = scratch.new_keys.iter().map(|k| k.0).collect();
        self.b = scratch.new_keys.iter().map(|k| k.1).collect();
        self.image = scratch.new_keys.iter().map(|k| k.2).collect();
        self.ft = ft;
        self.normal_force = normal_force;
        self.max_drift = 0.0;
        self.r_max = r_max;
        self.stale = false;
        self.ref_lattice = h;
        self.skin = skin;
        self.rebuilds += 1;
        self.id = ListId::fresh();
        Ok(())
    }
}

/// The bin index and image offset of a neighbouring bin coordinate `c` in a
/// grid of `n` bins; `None` outside an open grid.
#[inline]
fn neighbour_bin(c: i32, n: usize, periodic: bool) -> (Option<usize>, i32) {
    let n = n as i32;
    if c < 0 {
        if periodic {
            (Some((c + n) as usize), -1)
        } else {
            (None, 0)
        }
    } else if c >= n {
        if periodic {
            (Some((c - n) as usize), 1)
        } else {
            (None, 0)
        }
    } else {
        (Some(c as usize), 0)
    }
}
