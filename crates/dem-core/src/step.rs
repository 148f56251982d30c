//! The time step, in one function with named stages.
//!
//! Order of [`Stepper::step`], fixed:
//! 1. **neighbours** — rebuild the tracked pairs if some disc may have moved
//!    half the skin since the last rebuild (or the lattice deformed enough);
//! 2. **forces** — contact forces of every tracked pair from the positions
//!    and velocities at the start of the step (in parallel over fixed chunks
//!    of pairs), plus whatever measurements were requested;
//! 3. **control** — [`Space::control`] sees the forces and may set the
//!    velocity gradient of this step (servo);
//! 4. **integrate** — each disc's resultant is completed, damped, and the
//!    disc moved (leapfrog), carried by the background flow `L·x`;
//!    non-finite values are caught here;
//! 5. **advance** — the space is carried by the same map `(I + dt·L)`.
//!
//! Determinism: every sum runs in an order fixed by the data (pair keys and
//! fixed-size blocks of discs), never by the thread schedule, so results are
//! bitwise identical for any number of threads.

// The force kernel indexes disc arrays without bounds checks; every index
// is validated once per pair list (`Layout::build`). Nothing else is unsafe.
#![allow(unsafe_code)]

use crate::contacts::{Contacts, GridScratch};
use crate::dim::{Dim, Matrix, Two, Vector};
use crate::discs::Particles;
use crate::law::Params;
use crate::space::Space;
use crate::{State, StepError};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Measurements a step can make on request (all off by default: the engine
/// computes only what the caller and the space ask for).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Request {
    /// The contact moment `Σ f ⊗ l` (stress).
    pub moment: bool,
    /// The resultant force sum and contact force sum (unbalanced-force ratio).
    pub balance: bool,
    /// Kinetic and elastic energies.
    pub energy: bool,
}

impl Request {
    /// Nothing.
    pub const NONE: Request = Request {
        moment: false,
        balance: false,
        energy: false,
    };
    /// Everything.
    pub const ALL: Request = Request {
        moment: true,
        balance: true,
        energy: true,
    };
    /// Both requests together.
    pub fn union(self, o: Request) -> Request {
        Request {
            moment: self.moment || o.moment,
            balance: self.balance || o.balance,
            energy: self.energy || o.energy,
        }
    }
}

/// What a step measured, for the configuration at the start of the step.
/// Fields not requested are `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measures<D: Dim = Two> {
    /// Contact moment `Σ_c f_c ⊗ l_c` (force of `a` on `b`, branch from `a`
    /// to `b`); the Love–Weber stress is `−M/A` (`−M/V` in space).
    pub moment: Option<D::Mat>,
    /// `Σ_c |f_c|` over pairs in contact.
    pub contact_force_sum: Option<f64>,
    /// Number of pairs in contact.
    pub n_contacts: Option<usize>,
    /// `Σ_i |F_i|`, the resultant contact forces on discs (before damping).
    pub resultant_sum: Option<f64>,
    /// Kinetic energy of the fluctuation motion at the start of the step.
    pub kinetic: Option<f64>,
    /// Elastic energy stored in the contact springs.
    pub elastic: Option<f64>,
    /// Number of discs.
    pub n_discs: usize,
}

impl<D: Dim> Default for Measures<D> {
    fn default() -> Measures<D> {
        Measures {
            moment: None,
            contact_force_sum: None,
            n_contacts: None,
            resultant_sum: None,
            kinetic: None,
            elastic: None,
            n_discs: 0,
        }
    }
}

impl<D: Dim> Measures<D> {
    /// Unbalanced-force ratio: mean resultant force on discs over mean
    /// contact force, where both were measured. A packing with no contact
    /// gives `None` (the ratio is undefined), not NaN.
    pub fn unbalanced(&self) -> Option<f64> {
        let (r, f, nc) = (
            self.resultant_sum?,
            self.contact_force_sum?,
            self.n_contacts?,
        );
        if nc == 0 || f <= 0.0 || self.n_discs == 0 {
            return None;
        }
        Some((r / self.n_discs as f64) / (f / nc as f64))
    }
}

/// Wall time spent in each stage since the stepper was made.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Neighbour decision and rebuilds.
    pub neighbours: Duration,
    /// Contact forces (and requested measurements).
    pub forces: Duration,
    /// The space's control hook.
    pub control: Duration,
    /// Summation, damping, integration, chokepoint checks.
    pub integrate: Duration,
    /// Number of steps timed.
    pub steps: u64,
}

/// Whether the stages run on the rayon pool or on the calling thread. Both
/// give bitwise identical results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Execution {
    /// On the calling thread (best for many small independent runs).
    #[default]
    Serial,
    /// On the current rayon pool.
    Parallel,
}

/// Runs steps on a [`State`]. Owns only scratch buffers, so a state can be
/// saved, loaded and handed to any stepper.
#[derive(Debug)]
pub struct Stepper<D: Dim = Two> {
    exec: Execution,
    grid: GridScratch<D>,
    layout: Layout,
    /// The identity of the pair list and the number of discs the layout
    /// was made for.
    layout_for: Option<(u64, usize)>,
    /// Forces and moments of cross-block pairs on their `b` disc, by cross
    /// slot.
    cross: Vec<(D::Vec, D::Spin)>,
    times: StageTimes,
}

impl<D: Dim> Default for Stepper<D> {
    fn default() -> Stepper<D> {
        Stepper {
            exec: Execution::default(),
            grid: GridScratch::default(),
            layout: Layout::default(),
            layout_for: None,
            cross: Vec::new(),
            times: StageTimes::default(),
        }
    }
}

/// Discs are split into fixed blocks of [`BLOCK`] consecutive indices. A
/// pair whose discs are in one block is *internal* and its force is added to
/// both discs while it is computed; a pair reaching into a later block is
/// *cross*: its force on `a` is added at once, its force on `b` is kept in a
/// cross slot and added when that block is integrated. Every disc thus
/// receives its contributions in an order fixed by the pair keys and the
/// block size, whatever the number of threads.
const BLOCK: usize = 2048;

#[derive(Debug, Default, Clone)]
struct Layout {
    /// Pairs whose `a` is in block `B`: `pair_start[B]..pair_start[B + 1]`.
    pair_start: Vec<usize>,
    /// Pairs whose `a` is disc `i`: `disc_start[i]..disc_start[i + 1]`.
    disc_start: Vec<u32>,
    /// First cross slot of the pairs of block `B`.
    slot_start: Vec<usize>,
    /// Cross slots reaching into block `B`, `(slot, b)`, by slot:
    /// `cross_in[cross_in_start[B]..cross_in_start[B + 1]]`.
    cross_in: Vec<(u32, u32)>,
    cross_in_start: Vec<usize>,
    n_slots: usize,
}

impl Layout {
    /// Checks that the history arrays are as long as the keys: unlike the
    /// keys, they are public, so they may have changed since the layout
    /// was built.
    fn check_lengths<D: Dim>(c: &Contacts<D>) -> Result<(), StepError> {
        let lens = [c.b.len(), c.image.len(), c.ft.len(), c.normal_force.len()];
        if lens.iter().any(|&l| l != c.len()) {
            return Err(StepError::InvalidContacts(format!(
                "pair arrays of unequal length: {} keys, {lens:?}",
                c.len()
            )));
        }
        Ok(())
    }

    /// The layout of `c` for `n` discs. Checks that every pair names two
    /// discs that exist, in key order; the force stage relies on it.
    fn build<D: Dim>(c: &Contacts<D>, n: usize) -> Result<Layout, StepError> {
        Layout::check_lengths(c)?;
        for k in 0..c.len() {
            let (a, b) = (c.a[k] as usize, c.b[k] as usize);
            if a >= b || b >= n || (k > 0 && c.a[k - 1] > c.a[k]) {
                return Err(StepError::InvalidContacts(format!(
                    "pair {k} ({a}, {b}) is out of range or out of order for {n} discs"
                )));
            }
        }
        let nblocks = n.div_ceil(BLOCK).max(1);
        let mut pair_start = vec![0; nblocks + 1];
        let mut slot_start = vec![0; nblocks + 1];
        let mut per_block_in = vec![0usize; nblocks + 1];
        let mut slot = 0;
        let mut k = 0;
        for blk in 0..nblocks {
            pair_start[blk] = k;
            slot_start[blk] = slot;
            let end = ((blk + 1) * BLOCK) as u32;
            while k < c.len() && c.a[k] < end {
                if c.b[k] >= end {
                    per_block_in[c.b[k] as usize / BLOCK + 1] += 1;
                    slot += 1;
                }
                k += 1;
            }
        }
        pair_start[nblocks] = k;
        slot_start[nblocks] = slot;
        for blk in 0..nblocks {
            per_block_in[blk + 1] += per_block_in[blk];
        }
        let mut cross_in = vec![(0, 0); slot];
        let mut fill = per_block_in.clone();
        let mut s = 0;
        for k in 0..c.len() {
            let (a, b) = (c.a[k] as usize, c.b[k] as usize);
            if a / BLOCK != b / BLOCK {
                let blk = b / BLOCK;
                cross_in[fill[blk]] = (s as u32, b as u32);
                fill[blk] += 1;
                s += 1;
            }
        }
        let mut disc_start = vec![0u32; n + 1];
        for &a in &c.a {
            disc_start[a as usize + 1] += 1;
        }
        for i in 0..n {
            disc_start[i + 1] += disc_start[i];
        }
        Ok(Layout {
            pair_start,
            disc_start,
            slot_start,
            cross_in,
            cross_in_start: per_block_in,
            n_slots: slot,
        })
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct PairSums<M> {
    finite: f64,
    moment: M,
    fsum: f64,
    count: usize,
    elastic: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct DiscSums {
    resultant: f64,
    kinetic: f64,
    max_speed2: f64,
    finite: f64,
}

impl<D: Dim> Stepper<D> {
    /// A stepper with the given execution.
    pub fn new(exec: Execution) -> Stepper<D> {
        Stepper {
            exec,
            ..Stepper::default()
        }
    }

    /// Stage timers so far.
    pub fn times(&self) -> StageTimes {
        self.times
    }

    /// Advance `state` by one time step in `space`, measuring what `request`
    /// (together with the space's own request) asks for.
    pub fn step<S: Space<D>>(
        &mut self,
        state: &mut State<D>,
        space: &mut S,
        request: Request,
    ) -> Result<Measures<D>, StepError> {
        let t0 = Instant::now();
        let lattice = space.lattice();
        let h = lattice.unwrap_or(D::Mat::IDENTITY);
        if state.contacts.needs_rebuild(&h, state.params.skin) {
            state
                .contacts
                .rebuild(&state.discs, lattice, state.params.skin, &mut self.grid)?;
        }
        let key = (state.contacts.id.get(), state.discs.len());
        if self.layout_for == Some(key) {
            Layout::check_lengths(&state.contacts)?;
        } else {
            self.layout = Layout::build(&state.contacts, state.discs.len())?;
            self.cross.clear();
            self.cross
                .resize(self.layout.n_slots, (D::Vec::ZERO, D::Spin::ZERO));
            self.layout_for = Some(key);
        }
        let t1 = Instant::now();

        let request = request.union(space.request(state.step));
        let l = space.velocity_gradient();
        let pair_sums = self.forces(state, &h, &l, request);
        if !pair_sums.finite.is_finite() {
            return Err(non_finite_input(state));
        }
        let t2 = Instant::now();

        let mut measures = Measures {
            n_discs: state.discs.len(),
            ..Measures::default()
        };
        if request.balance {
            measures.contact_force_sum = Some(pair_sums.fsum);
            measures.n_contacts = Some(pair_sums.count);
        }
        if request.moment {
            measures.moment = Some(pair_sums.moment);
        }
        if request.energy {
            measures.elastic = Some(pair_sums.elastic);
        }
        space.control(state, &measures)?;
        let l = space.velocity_gradient();
        let t3 = Instant::now();

        let dt = state.params.dt;
        let h_end = h + l.mul_mat(&h) * dt;
        let disc_sums = self.integrate(state, &l, request)?;
        if request.balance {
            measures.resultant_sum = Some(disc_sums.resultant);
        }
        if request.energy {
            measures.kinetic = Some(disc_sums.kinetic);
        }
        // The fluctuation displacement u of a disc since the rebuild moves as
        // u ← (I + dt·L)·u + dt·v, so its largest length is bounded by
        // (1 + dt·|L|)·bound + dt·max|v| — no stored reference positions to
        // read every step.
        let c = &mut state.contacts;
        c.max_drift = (1.0 + dt * l.norm()) * c.max_drift + dt * disc_sums.max_speed2.sqrt();
        space.advance(dt);
        if let Some(h_now) = space.lattice() {
            // The space must move by the same map as the discs; if it did not,
            // the skin bound does not hold, so rebuild.
            if (h_now - h_end).norm() > 1e-12 * h_end.norm() {
                state.contacts.stale = true;
            }
        }
        state.time += dt;
        state.step += 1;
        let t4 = Instant::now();
        self.times.neighbours += t1 - t0;
        self.times.forces += t2 - t1;
        self.times.control += t3 - t2;
        self.times.integrate += t4 - t3;
        self.times.steps += 1;
        Ok(measures)
    }

    fn forces(
        &mut self,
        state: &mut State<D>,
        h: &D::Mat,
        l: &D::Mat,
        req: Request,
    ) -> PairSums<D::Mat> {
        let State {
            discs,
            contacts,
            params,
            ..
        } = state;
        let lay = &self.layout;
        let nblocks = lay.pair_start.len() - 1;
        // Split the per-block outputs into disjoint slices.
        let mut tasks = Vec::with_capacity(nblocks);
        {
            let (mut force, mut torque) = (&mut discs.force[..], &mut discs.torque[..]);
            let (mut ft, mut fnorm) = (&mut contacts.ft[..], &mut contacts.normal_force[..]);
            let mut cross = &mut self.cross[..];
            let n = force.len();
            for blk in 0..nblocks {
                let nd = (BLOCK * (blk + 1)).min(n) - (BLOCK * blk).min(n);
                let np = lay.pair_start[blk + 1] - lay.pair_start[blk];
                let ns = lay.slot_start[blk + 1] - lay.slot_start[blk];
                let (f, fr) = force.split_at_mut(nd);
                let (t, tr) = torque.split_at_mut(nd);
                let (a, ar) = ft.split_at_mut(np);
                let (b, br) = fnorm.split_at_mut(np);
                let (c, cr) = cross.split_at_mut(ns);
                tasks.push(BlockForces {
                    blk,
                    force: f,
                    torque: t,
                    ft: a,
                    fnorm: b,
                    cross: c,
                });
                (force, torque, ft, fnorm, cross) = (fr, tr, ar, br, cr);
            }
        }
        let ctx = PairCtx {
            discs_pos: &discs.pos,
            discs_vel: &discs.vel,
            discs_spin: &discs.spin,
            discs_radius: &discs.radius,
            b: &contacts.b,
            image: &contacts.image,
            pair_start: &lay.pair_start,
            disc_start: &lay.disc_start,
            h: *h,
            l: *l,
            params: *params,
        };
        let run = |t: BlockForces<'_, D>| match (req.moment, req.balance, req.energy) {
            (false, false, false) => ctx.block::<false, false, false>(t),
            (true, false, false) => ctx.block::<true, false, false>(t),
            (false, true, false) => ctx.block::<false, true, false>(t),
            (true, true, false) => ctx.block::<true, true, false>(t),
            (false, false, true) => ctx.block::<false, false, true>(t),
            (true, false, true) => ctx.block::<true, false, true>(t),
            (false, true, true) => ctx.block::<false, true, true>(t),
            (true, true, true) => ctx.block::<true, true, true>(t),
        };
        let sums: Vec<PairSums<D::Mat>> = match self.exec {
            Execution::Serial => tasks.into_iter().map(run).collect(),
            Execution::Parallel => tasks.into_par_iter().map(run).collect(),
        };
        let mut total = PairSums {
            moment: D::Mat::ZERO,
            ..PairSums::default()
        };
        for s in sums {
            total.finite += s.finite;
            total.moment += s.moment;
            total.fsum += s.fsum;
            total.count += s.count;
            total.elastic += s.elastic;
        }
        total
    }

    fn integrate(
        &mut self,
        state: &mut State<D>,
        l: &D::Mat,
        req: Request,
    ) -> Result<DiscSums, StepError> {
        let State { discs, params, .. } = state;
        let Stepper {
            exec,
            layout,
            cross,
            ..
        } = self;
        let ctx = DiscCtx {
            cross,
            cross_in: &layout.cross_in,
            cross_in_start: &layout.cross_in_start,
            mass: &discs.mass,
            inertia: &discs.inertia,
            l: *l,
            dt: params.dt,
            damping: params.damping,
        };
        let chunks: Vec<DiscChunk<'_, D>> = split_discs(
            &mut discs.pos,
            &mut discs.vel,
            &mut discs.angle,
            &mut discs.spin,
            &mut discs.force,
            &mut discs.torque,
        );
        let run = |c: DiscChunk<'_, D>| match (req.balance, req.energy) {
            (false, false) => ctx.chunk::<false, false>(c),
            (true, false) => ctx.chunk::<true, false>(c),
            (false, true) => ctx.chunk::<false, true>(c),
            (true, true) => ctx.chunk::<true, true>(c),
        };
        let sums: Vec<DiscSums> = match *exec {
            Execution::Serial => chunks.into_iter().map(run).collect(),
            Execution::Parallel => chunks.into_par_iter().map(run).collect(),
        };
        let mut total = DiscSums::default();
        for s in &sums {
            total.resultant += s.resultant;
            total.kinetic += s.kinetic;
            total.max_speed2 = total.max_speed2.max(s.max_speed2);
            total.finite += s.finite;
        }
        if !total.finite.is_finite() {
            return Err(first_non_finite(discs, state.step));
        }
        Ok(total)
    }
}

/// Diagnose a non-finite contact force: a disc that entered the step with a
/// non-finite value, else the first pair in contact whose discs coincide.
fn non_finite_input<D: Dim>(state: &State<D>) -> StepError {
    let d = &state.discs;
    for i in 0..d.len() {
        let checks: [(&'static str, bool); 4] = [
            ("position", d.pos[i].is_finite()),
            ("velocity", d.vel[i].is_finite()),
            ("spin", d.spin[i].is_finite()),
            ("radius", d.radius[i].is_finite() && d.radius[i] > 0.0),
        ];
        for (what, ok) in checks {
            if !ok {
                return StepError::NonFinite {
                    disc: i,
                    quantity: what,
                    step: state.step,
                };
            }
        }
    }
    let c = &state.contacts;
    let k = (0..c.len())
        .find(|&k| !c.normal_force[k].is_finite() || !c.ft[k].is_finite())
        .unwrap_or(0);
    StepError::NonFinite {
        disc: c.a.get(k).map_or(usize::MAX, |&a| a as usize),
        quantity: "contact force (coincident centres?)",
        step: state.step,
    }
}

fn first_non_finite<D: Dim>(discs: &Particles<D>, step: u64) -> StepError {
    for i in 0..discs.len() {
        let checks: [(&'static str, bool); 5] = [
            (
                "force",
                discs.force[i].is_finite() && discs.torque[i].is_finite(),
            ),
            ("position", discs.pos[i].is_finite()),
            ("velocity", discs.vel[i].is_finite()),
            ("spin", discs.spin[i].is_finite()),
            ("angle", D::angle_is_finite(discs.angle[i])),
        ];
        for (what, ok) in checks {
            if !ok {
                return StepError::NonFinite {
                    disc: i,
                    quantity: what,
                    step,
                };
            }
        }
    }
    StepError::NonFinite {
        disc: usize::MAX,
        quantity: "drift",
        step,
    }
}

/// Outputs of the force stage for one block of discs.
struct BlockForces<'a, D: Dim> {
    blk: usize,
    force: &'a mut [D::Vec],
    torque: &'a mut [D::Spin],
    ft: &'a mut [D::Spring],
    fnorm: &'a mut [f64],
    cross: &'a mut [(D::Vec, D::Spin)],
}

/// Read-only inputs of the force stage.
struct PairCtx<'a, D: Dim> {
    discs_pos: &'a [D::Vec],
    discs_vel: &'a [D::Vec],
    discs_spin: &'a [D::Spin],
    discs_radius: &'a [f64],
    b: &'a [u32],
    image: &'a [D::Image],
    pair_start: &'a [usize],
    disc_start: &'a [u32],
    h: D::Mat,
    l: D::Mat,
    params: Params,
}

impl<D: Dim> PairCtx<'_, D> {
    /// Forces of the pairs whose first disc is in block `t.blk`.
    #[inline(never)]
    fn block<const MOMENT: bool, const BALANCE: bool, const ENERGY: bool>(
        &self,
        t: BlockForces<'_, D>,
    ) -> PairSums<D::Mat> {
        let BlockForces {
            blk,
            force,
            torque,
            ft,
            fnorm,
            cross,
        } = t;
        force.fill(D::Vec::ZERO);
        torque.fill(D::Spin::ZERO);
        let nb = force.len();
        let torque = &mut torque[..nb];
        let mut sums = PairSums {
            moment: D::Mat::ZERO,
            ..PairSums::default()
        };
        let (pos, vel, spin, rad) = (
            self.discs_pos,
            self.discs_vel,
            self.discs_spin,
            self.discs_radius,
        );
        let n_discs = pos.len();
        assert!(vel.len() == n_discs && spin.len() == n_discs && rad.len() == n_discs);
        let law = self.params.law;
        let dt = self.params.dt;
        let base = blk * BLOCK;
        let end = base + nb;
        let k0 = self.pair_start[blk];
        let n = ft.len();
        let (kb, kc) = (&self.b[k0..k0 + n], &self.image[k0..k0 + n]);
        let (fnorm, kb, kc) = (&mut fnorm[..n], &kb[..n], &kc[..n]);
        let affine = self.l != D::Mat::ZERO;
        let home = D::Image::default();
        let mut slot = 0;
        for ia in base..end {
            let (p0, p1) = (
                self.disc_start[ia] as usize - k0,
                self.disc_start[ia + 1] as usize - k0,
            );
            if p0 == p1 {
                continue;
            }
            // Disc a's resultant is kept in registers over its pairs; its
            // earlier contributions (as the `b` of pairs with smaller keys)
            // are already in `force`, so the sum runs in pair order.
            // SAFETY: `Layout::build` checked `a ≤ b < n_discs` for every
            // pair; `ia` lies in this block, so `ia − base` indexes the block,
            // and so does `ib − base` when `ib < end` (an internal pair).
            let (xa, va, wa, ra) = unsafe {
                (
                    *pos.get_unchecked(ia),
                    *vel.get_unchecked(ia),
                    *spin.get_unchecked(ia),
                    *rad.get_unchecked(ia),
                )
            };
            let (mut own_f, mut own_t) = unsafe {
                (
                    *force.get_unchecked(ia - base),
                    *torque.get_unchecked(ia - base),
                )
            };
            for k in p0..p1 {
                let ib = kb[k] as usize;
                // SAFETY: as above.
                let (xb, rb) = unsafe { (*pos.get_unchecked(ib), *rad.get_unchecked(ib)) };
                let internal = ib < end;
                let c = kc[k];
                let shift = if c == home {
                    D::Vec::ZERO
                } else {
                    D::shift(&self.h, c)
                };
                let sep = xb + shift - xa;
                let motion = || {
                    // SAFETY: as above.
                    let (vb, wb) = unsafe { (*vel.get_unchecked(ib), *spin.get_unchecked(ib)) };
                    let mut vrel = vb - va;
                    if affine {
                        vrel += self.l.apply(sep);
                    }
                    D::motion(vrel, wa, wb)
                };
                let Some(c) = D::contact(&law, ra, rb, sep, ft[k], dt, motion) else {
                    // Open: no force, history lost.
                    ft[k] = D::Spring::ZERO;
                    fnorm[k] = 0.0;
                    if !internal {
                        cross[slot] = (D::Vec::ZERO, D::Spin::ZERO);
                        slot += 1;
                    }
                    continue;
                };
                let (f_n, f_t) = (c.f_n, c.spring);
                let f = c.force;
                ft[k] = f_t;
                fnorm[k] = f_n;
                own_f -= f;
                own_t -= c.twist_a;
                if internal {
                    // SAFETY: internal pairs have `base ≤ ib < end`.
                    unsafe {
                        *force.get_unchecked_mut(ib - base) += f;
                        *torque.get_unchecked_mut(ib - base) -= c.twist_b;
                    }
                } else {
                    cross[slot] = (f, -c.twist_b);
                    slot += 1;
                }
                sums.finite += f.sum();
                if MOMENT {
                    sums.moment += D::Mat::outer(f, sep);
                }
                if BALANCE {
                    // Plain square root: `hypot`'s overflow guard is slow and
                    // contact forces are far from overflow.
                    sums.fsum += (f_n * f_n + f_t.norm2()).sqrt();
                    sums.count += 1;
                }
                if ENERGY {
                    let (kn, kt) = (c.k_n, c.k_t);
                    sums.elastic +=
                        0.5 * f_n * f_n / kn + if kt > 0.0 { f_t.kinetic(1.0) / kt } else { 0.0 };
                }
            }
            // SAFETY: as above.
            unsafe {
                *force.get_unchecked_mut(ia - base) = own_f;
                *torque.get_unchecked_mut(ia - base) = own_t;
            }
        }
        debug_assert_eq!(slot, cross.len());
        sums
    }
}

/// Mutable per-disc arrays of one block.
struct DiscChunk<'a, D: Dim> {
    i0: usize,
    pos: &'a mut [D::Vec],
    vel: &'a mut [D::Vec],
    angle: &'a mut [D::Angle],
    spin: &'a mut [D::Spin],
    force: &'a mut [D::Vec],
    torque: &'a mut [D::Spin],
}

fn split_discs<'a, D: Dim>(
    mut pos: &'a mut [D::Vec],
    mut vel: &'a mut [D::Vec],
    mut angle: &'a mut [D::Angle],
    mut spin: &'a mut [D::Spin],
    mut force: &'a mut [D::Vec],
    mut torque: &'a mut [D::Spin],
) -> Vec<DiscChunk<'a, D>> {
    let mut out = Vec::with_capacity(pos.len() / BLOCK + 1);
    let mut i0 = 0;
    while !pos.is_empty() {
        let m = BLOCK.min(pos.len());
        let (p, pr) = pos.split_at_mut(m);
        let (v, vr) = vel.split_at_mut(m);
        let (a, ar) = angle.split_at_mut(m);
        let (s, sr) = spin.split_at_mut(m);
        let (f, fr) = force.split_at_mut(m);
        let (t, tr) = torque.split_at_mut(m);
        out.push(DiscChunk {
            i0,
            pos: p,
            vel: v,
            angle: a,
            spin: s,
            force: f,
            torque: t,
        });
        (pos, vel, angle, spin, force, torque) = (pr, vr, ar, sr, fr, tr);
        i0 += m;
    }
    out
}

/// Read-only inputs of the integration stage.
struct DiscCtx<'a, D: Dim> {
    cross: &'a [(D::Vec, D::Spin)],
    cross_in: &'a [(u32, u32)],
    cross_in_start: &'a [usize],
    mass: &'a [f64],
    inertia: &'a [f64],
    l: D::Mat,
    dt: f64,
    damping: f64,
}

/// `sgn(x)` ∈ {−1, 0, 1}, without branches.
#[inline(always)]
fn sign(x: f64) -> f64 {
    f64::from(i8::from(x > 0.0) - i8::from(x < 0.0))
}

impl<D: Dim> DiscCtx<'_, D> {
    /// Cundall's local damping of one acceleration component (YADE's
    /// `cundallDamp2nd`): `a ← a·(1 − λ·sgn(a·(v + a·dt/2)))`.
    #[inline(always)]
    fn damp(&self, a: f64, v: f64) -> f64 {
        a * (1.0 - self.damping * sign(a * (v + 0.5 * self.dt * a)))
    }

    #[inline(never)]
    fn chunk<const BALANCE: bool, const ENERGY: bool>(&self, c: DiscChunk<'_, D>) -> DiscSums {
        let i0 = c.i0;
        let m = c.pos.len();
        // Complete the resultants of the force stage with the forces of
        // cross-block pairs on the discs of this block, by slot.
        let blk = i0 / BLOCK;
        for &(slot, b) in &self.cross_in[self.cross_in_start[blk]..self.cross_in_start[blk + 1]] {
            let (f, tq) = self.cross[slot as usize];
            let j = b as usize - i0;
            c.force[j] += f;
            c.torque[j] += tq;
        }
        let mut sums = DiscSums::default();
        let dt = self.dt;
        let it = c
            .pos
            .iter_mut()
            .zip(c.vel.iter_mut())
            .zip(c.spin.iter_mut())
            .zip(c.angle.iter_mut())
            .zip(c.force.iter().zip(c.torque.iter()))
            .zip(self.mass[i0..i0 + m].iter().zip(&self.inertia[i0..i0 + m]));
        for (((((x, v), w), angle), (&f, &tq)), (&mass, &inertia)) in it {
            if BALANCE {
                sums.resultant += f.norm2().sqrt();
            }
            let v0 = *v;
            let w0 = *w;
            let acc = f.map2(v0, |f, v| self.damp(f / mass, v));
            let alpha = tq.map2(w0, |t, w| self.damp(t / inertia, w));
            let v1 = v0 + acc * dt;
            let w1 = w0 + alpha * dt;
            if ENERGY {
                let vm = (v0 + v1) * 0.5;
                let wm = (w0 + w1) * 0.5;
                sums.kinetic += vm.kinetic(mass) + wm.kinetic(inertia);
            }
            let x0 = *x;
            let x1 = x0 + (v1 + self.l.apply(x0)) * dt;
            *v = v1;
            *w = w1;
            *x = x1;
            D::turn(angle, w1, dt);
            let speed = v1.norm2();
            // A plain comparison (not `f64::max`, whose NaN handling makes a
            // long dependency chain); a NaN speed is caught by `finite`.
            if speed > sums.max_speed2 {
                sums.max_speed2 = speed;
            }
            // Chokepoint: a non-finite force, velocity or position of this
            // disc makes its new position or spin non-finite.
            sums.finite += x1.sum() + w1.sum();
        }
        sums
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pack::random_loose;
    use crate::{ContactLaw, Discs, Friction, Lattice, Mat2};

    /// A loose periodic packing whose wide skin tracks many pairs, after
    /// the step that built its list.
    fn tracked() -> (State, Lattice) {
        let p = random_loose(300, 0.5, 1.0, 0.4, 3).unwrap();
        let discs = Discs::at_rest(&p.centres, &p.radii, 1.0);
        let params = Params {
            law: ContactLaw {
                young: 1.0,
                stiffness_ratio: 1.0,
                friction: Friction::Coulomb(0.5),
            },
            dt: 0.01,
            damping: 0.1,
            skin: 0.5,
        };
        let mut state = State::new(discs, params);
        let mut space = Lattice {
            h: Mat2::diag(p.side, p.side),
            l: Mat2::ZERO,
        };
        Stepper::new(Execution::Serial)
            .step(&mut state, &mut space, Request::NONE)
            .unwrap();
        (state, space)
    }

    #[test]
    fn a_stepper_refuses_a_pair_list_that_does_not_fit_the_discs() {
        // Such a list can only come from a file: its keys are not public.
        let (state, space) = tracked();
        let n = state.discs.len() as u32;
        let c = &state.contacts;
        let k = c.len() / 2;
        assert!(
            c.len() > 100 && c.a[k - 1] > 0,
            "a key out of order can still have a < b"
        );
        type Corrupt = fn(&mut Contacts, usize, u32);
        let cases: [(&str, Corrupt); 5] = [
            ("a = b", |c, k, _| c.b[k] = c.a[k]),
            ("a > b", |c, k, _| std::mem::swap(&mut c.a[k], &mut c.b[k])),
            ("b out of range", |c, k, n| c.b[k] = n),
            ("out of key order", |c, k, _| c.a[k] = c.a[k - 1] - 1),
            ("unequal lengths", |c, _, _| c.ft.push(0.0)),
        ];
        for (what, corrupt) in cases {
            let mut bad = state.clone();
            corrupt(&mut bad.contacts, k, n);
            // A fresh stepper builds its layout from the list and checks it.
            let err = Stepper::new(Execution::Serial)
                .step(&mut bad, &mut space.clone(), Request::NONE)
                .expect_err(what);
            assert!(
                matches!(err, StepError::InvalidContacts(_)),
                "{what}: {err}"
            );
        }
        // The list itself passes, and a history array made longer after the
        // layout was built is refused all the same.
        let (mut ok, mut space) = (state.clone(), space);
        let mut stepper = Stepper::new(Execution::Serial);
        stepper.step(&mut ok, &mut space, Request::NONE).unwrap();
        ok.contacts.normal_force.push(0.0);
        let err = stepper
            .step(&mut ok, &mut space, Request::NONE)
            .expect_err("longer history");
        assert!(matches!(err, StepError::InvalidContacts(_)), "{err}");
    }

    #[test]
    fn a_list_is_new_when_built_decoded_or_set_and_the_same_when_cloned() {
        let (state, _) = tracked();
        let c = &state.contacts;
        let config = bincode::config::standard();
        let bytes = bincode::encode_to_vec(c, config).unwrap();
        let (decoded, _): (Contacts, usize) = bincode::decode_from_slice(&bytes, config).unwrap();
        assert_eq!(&decoded, c, "the identity is not part of the value");
        assert_ne!(decoded.id.get(), c.id.get());
        assert_eq!(c.clone().id.get(), c.id.get());
        let mut set = c.clone();
        set.set_pairs((0..c.len()).map(|k| c.pair(k)).collect());
        assert_ne!(set.id.get(), c.id.get());
        assert_eq!((set.a(), set.b(), set.image()), (c.a(), c.b(), c.image()));
        assert!(set.stale, "a list set by hand is rebuilt before it is used");
    }
}
