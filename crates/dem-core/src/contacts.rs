//! Tracked pairs (the Verlet list), their contact history, and the grid
//! broad phase that builds them.
//!
//! Every pair of discs closer than `r_a + r_b + skin` at the last rebuild is
//! tracked. A tracked pair is *in contact* when its discs overlap; only then
//! does it carry force and tangential history. Pairs are keyed by the ordered
//! triple `(a, b, image)` with `a < b` (`image` the lattice offset of `b`), and
//! kept sorted by key, so the order in which discs were found never matters.

use crate::StepError;
use crate::dim::{Dim, Matrix, Two, Vector};
use crate::discs::Particles;
use bincode::de::Decoder;
use bincode::enc::Encoder;
use bincode::error::{DecodeError, EncodeError};
use bincode::{Decode, Encode};
use std::sync::atomic::{AtomicU64, Ordering};

/// Integer lattice offset of the image of the second disc of a pair in the
/// plane: the branch vector is `x_b + H·image − x_a` (`D::Image` in any
/// dimension).
pub type Image = [i32; 2];

/// The tracked pairs with their history, sorted by key.
///
/// The keys change only when the list is rebuilt, decoded or set with
/// [`Contacts::set_pairs`]; each of these gives the list a new identity,
/// by which a [`Stepper`](crate::Stepper) knows whether the layout it made
/// for a list still fits the state it is handed.
#[derive(Debug, Clone, PartialEq)]
pub struct Contacts<D: Dim = Two> {
    /// First disc of each pair (the smaller index).
    pub(crate) a: Vec<u32>,
    /// Second disc of each pair.
    pub(crate) b: Vec<u32>,
    /// Lattice offset of the image of `b`.
    pub(crate) image: Vec<D::Image>,
    /// Tangential spring force (history): `f_t` along `t = e_z × n` in the
    /// plane, a vector of the tangent plane in space; zero for a pair not in
    /// contact.
    pub ft: Vec<D::Spring>,
    /// Normal force `f_n = k_n·δ` at the last force evaluation; positive
    /// exactly for the pairs in contact.
    pub normal_force: Vec<f64>,
    /// Lattice at the last rebuild (identity for open space).
    pub(crate) ref_lattice: D::Mat,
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

crate::codec!([D: crate::Dim] Contacts<D> {
    a: Vec<u32>,
    b: Vec<u32>,
    image: Vec<D::Image>,
    ft: Vec<D::Spring>,
    normal_force: Vec<f64>,
    ref_lattice: D::Mat,
    skin: f64,
    max_drift: f64,
    r_max: f64,
    stale: bool,
    rebuilds: u64,
    id: ListId,
});

/// A tracked pair and its history, as read with [`Contacts::pair`] and
/// given to [`Contacts::set_pairs`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedPair<D: Dim = Two> {
    /// First disc (the smaller index).
    pub a: u32,
    /// Second disc.
    pub b: u32,
    /// Lattice offset of the image of `b`.
    pub image: D::Image,
    /// Tangential spring force (`f_t` along `t = e_z × n` in the plane).
    pub ft: D::Spring,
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

/// Key of a pair, its sort order (the image's components in order).
#[inline]
fn key<I: Ord>(a: u32, b: u32, c: I) -> (u32, u32, I) {
    (a, b, c)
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
pub fn branch<D: Dim>(pos: &[D::Vec], lattice: &D::Mat, a: u32, b: u32, image: D::Image) -> D::Vec {
    let shift = if image == D::Image::default() {
        D::Vec::ZERO
    } else {
        D::shift(lattice, image)
    };
    pos[b as usize] + shift - pos[a as usize]
}

/// Reusable buffers of the broad phase.
#[derive(Debug, Clone)]
pub(crate) struct GridScratch<D: Dim> {
    bin_start: Vec<u32>,
    bin_items: Vec<u32>,
    disc_bin: Vec<[u32; 3]>,
    wrap: Vec<[i32; 3]>,
    new_keys: Vec<(u32, u32, D::Image)>,
}

impl<D: Dim> Default for GridScratch<D> {
    fn default() -> GridScratch<D> {
        GridScratch {
            bin_start: Vec::new(),
            bin_items: Vec::new(),
            disc_bin: Vec::new(),
            wrap: Vec::new(),
            new_keys: Vec::new(),
        }
    }
}

impl<D: Dim> Default for Contacts<D> {
    fn default() -> Contacts<D> {
        Contacts {
            a: Vec::new(),
            b: Vec::new(),
            image: Vec::new(),
            ft: Vec::new(),
            normal_force: Vec::new(),
            ref_lattice: D::Mat::default(),
            skin: 0.0,
            max_drift: 0.0,
            r_max: 0.0,
            stale: false,
            rebuilds: 0,
            id: ListId::default(),
        }
    }
}

impl<D: Dim> Contacts<D> {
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
    pub fn image(&self) -> &[D::Image] {
        &self.image
    }

    /// Pair `k` and its history.
    pub fn pair(&self, k: usize) -> TrackedPair<D> {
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
    pub fn set_pairs(&mut self, mut pairs: Vec<TrackedPair<D>>) {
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
    pub fn branch(&self, k: usize, pos: &[D::Vec], lattice: &D::Mat) -> D::Vec {
        branch::<D>(pos, lattice, self.a[k], self.b[k], self.image[k])
    }

    /// Force that `a` exerts on `b` in pair `k`, `f_n·n + f_t` (`f_t·t` in
    /// the plane), with the normal of the current positions (the magnitudes
    /// are those of the last force evaluation).
    pub fn force_on_b(&self, k: usize, pos: &[D::Vec], lattice: &D::Mat) -> D::Vec {
        let l = self.branch(k, pos, lattice);
        let n = l * (1.0 / l.norm2().sqrt());
        D::contact_force(n, self.normal_force[k], self.ft[k])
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
    pub(crate) fn needs_rebuild(&self, lattice: &D::Mat, skin: f64) -> bool {
        if self.stale || self.rebuilds == 0 || skin != self.skin {
            return true;
        }
        let g = lattice.mul_mat(&self.ref_lattice.inverse().unwrap_or(D::Mat::IDENTITY));
        let strain = (g - D::Mat::IDENTITY).norm();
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
        discs: &Particles<D>,
        lattice: Option<D::Mat>,
        skin: f64,
        scratch: &mut GridScratch<D>,
    ) -> Result<(), StepError> {
        let n = discs.len();
        let r_max = discs.max_radius();
        let reach = 2.0 * r_max + skin;
        scratch.new_keys.clear();
        scratch.wrap.clear();
        scratch.disc_bin.clear();

        // Frame of the grid: reduced coordinates s = F⁻¹(x − origin) in
        // [0, 1)^N. The grid has three axes; those the dimension lacks have
        // one bin and no neighbour across.
        let axes = D::N;
        let (frame, origin, periodic) = match lattice {
            Some(h) => (h, D::Vec::ZERO, true),
            None => {
                let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
                for &p in &discs.pos {
                    let x = D::components(p);
                    for a in 0..axes {
                        lo[a] = lo[a].min(x[a]);
                        hi[a] = hi[a].max(x[a]);
                    }
                }
                if n == 0 {
                    (lo, hi) = ([0.0; 3], [0.0; 3]);
                }
                // Pad so that every centre lies strictly inside.
                let pad = reach;
                let (mut size, mut start) = ([0.0; 3], [0.0; 3]);
                for a in 0..axes {
                    size[a] = hi[a] - lo[a] + 2.0 * pad;
                    start[a] = lo[a] - pad;
                }
                (
                    D::Mat::diag(D::from_components(size)),
                    D::from_components(start),
                    false,
                )
            }
        };
        let inv = frame.inverse().ok_or(StepError::DegenerateLattice)?;
        // Perpendicular heights of the frame along each reduced axis.
        let heights = frame.heights();
        if periodic && heights[..axes].iter().any(|&h| h < reach) {
            return Err(StepError::LatticeTooSmall {
                height: heights[..axes]
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min),
                reach,
            });
        }
        // Bins at least `reach` wide; limit their number to ~4 per disc.
        let cap = D::max_bins(n);
        let mut nb = [1usize; 3];
        for a in 0..axes {
            nb[a] = ((heights[a] / reach).floor()).clamp(1.0, cap) as usize;
        }
        let nbins = nb[0] * nb[1] * nb[2];
        let bin_index = |b: [usize; 3]| (b[2] * nb[1] + b[1]) * nb[0] + b[0];

        for &p in &discs.pos {
            let s = D::components(inv.apply(p - origin));
            let (mut w, mut bin) = ([0i32; 3], [0u32; 3]);
            for a in 0..axes {
                if periodic {
                    w[a] = s[a].floor() as i32;
                }
                let r = s[a] - w[a] as f64;
                bin[a] = ((r * nb[a] as f64) as usize).min(nb[a] - 1) as u32;
            }
            scratch.wrap.push(w);
            scratch.disc_bin.push(bin);
        }
        // Counting sort of discs into bins.
        let bin_of = |b: [u32; 3]| bin_index([b[0] as usize, b[1] as usize, b[2] as usize]);
        scratch.bin_start.clear();
        scratch.bin_start.resize(nbins + 1, 0);
        for &b in &scratch.disc_bin {
            scratch.bin_start[bin_of(b) + 1] += 1;
        }
        for k in 0..nbins {
            scratch.bin_start[k + 1] += scratch.bin_start[k];
        }
        scratch.bin_items.clear();
        scratch.bin_items.resize(n, 0);
        {
            let mut fill = scratch.bin_start.clone();
            for (i, &b) in scratch.disc_bin.iter().enumerate() {
                let k = bin_of(b);
                scratch.bin_items[fill[k] as usize] = i as u32;
                fill[k] += 1;
            }
        }
        let h = lattice.unwrap_or(D::Mat::IDENTITY);
        // The neighbouring bins: offsets −1, 0, +1 along each axis the
        // dimension has. With fewer than three bins along an axis they still
        // reach distinct (bin, image) pairs, so no pair is found twice.
        let span = |a: usize| if a < axes { -1i32..=1 } else { 0..=0 };
        for i in 0..n {
            let bi = scratch.disc_bin[i];
            let wi = scratch.wrap[i];
            let ri = discs.radius[i];
            for oz in span(2) {
                let (cz, wz) = neighbour_bin(bi[2] as i32 + oz, nb[2], periodic);
                let Some(cz) = cz else { continue };
                for oy in span(1) {
                    let (cy, wy) = neighbour_bin(bi[1] as i32 + oy, nb[1], periodic);
                    let Some(cy) = cy else { continue };
                    for ox in span(0) {
                        let (cx, wx) = neighbour_bin(bi[0] as i32 + ox, nb[0], periodic);
                        let Some(cx) = cx else { continue };
                        let k = bin_index([cx, cy, cz]);
                        for &j in &scratch.bin_items
                            [scratch.bin_start[k] as usize..scratch.bin_start[k + 1] as usize]
                        {
                            if !oriented(i as u32, j) {
                                continue;
                            }
                            let wj = scratch.wrap[j as usize];
                            let c = D::image([
                                wx + wi[0] - wj[0],
                                wy + wi[1] - wj[1],
                                wz + wi[2] - wj[2],
                            ]);
                            let d = branch::<D>(&discs.pos, &h, i as u32, j, c);
                            let r = ri + discs.radius[j as usize] + skin;
                            if d.norm2() < r * r {
                                scratch.new_keys.push((i as u32, j, c));
                            }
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
                ft.push(D::Spring::ZERO);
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
