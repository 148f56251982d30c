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
//! 4. **integrate** — each disc's resultant is summed over its pairs in a
//!    fixed order, damped, and the disc moved (leapfrog), carried by the
//!    background flow `L·x`; non-finite values are caught here;
//! 5. **advance** — the space is carried by the same map `(I + dt·L)`.
//!
//! Determinism: every sum runs in an order fixed by the data (pair keys and
//! fixed-size chunks), never by the thread schedule, so results are bitwise
//! identical for any number of threads.

use crate::contacts::{Contacts, GridScratch};
use crate::discs::Discs;
use crate::geom::{Mat2, Vec2};
use crate::law::{Friction, Params};
use crate::space::Space;
use crate::{State, StepError};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Pairs per chunk of the force stage.
const PAIR_CHUNK: usize = 4096;
/// Discs per chunk of the integration stage.
const DISC_CHUNK: usize = 2048;

/// Measurements a step can make on request (all off by default: the engine
/// computes only what the caller and the space ask for).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Request {
    /// The contact moment `Σ f ⊗ l` and the contact force sum (stress).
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
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measures {
    /// Contact moment `Σ_c f_c ⊗ l_c` (force of `a` on `b`, branch from `a`
    /// to `b`); the Love–Weber stress is `−M/A`.
    pub moment: Option<Mat2>,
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

impl Measures {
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
#[derive(Debug, Default)]
pub struct Stepper {
    exec: Execution,
    grid: GridScratch,
    /// Pairs of each disc, `pair << 1 | (disc is a)`, sorted by pair.
    adj: Vec<u32>,
    adj_start: Vec<u32>,
    /// Rebuild count of the contacts the adjacency was made for.
    adj_for: Option<(u64, usize)>,
    times: StageTimes,
}

#[derive(Debug, Clone, Copy, Default)]
struct PairSums {
    finite: f64,
    moment: Mat2,
    fsum: f64,
    count: usize,
    elastic: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct DiscSums {
    resultant: f64,
    kinetic: f64,
    max_drift2: f64,
    finite: f64,
}

impl Stepper {
    /// A stepper with the given execution.
    pub fn new(exec: Execution) -> Stepper {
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
    pub fn step<S: Space>(
        &mut self,
        state: &mut State,
        space: &mut S,
        request: Request,
    ) -> Result<Measures, StepError> {
        let t0 = Instant::now();
        let lattice = space.lattice();
        let h = lattice.unwrap_or(Mat2::IDENTITY);
        let r_max = state.discs.max_radius();
        if state.contacts.needs_rebuild(&h, r_max, state.params.skin) {
            state
                .contacts
                .rebuild(&state.discs, lattice, state.params.skin, &mut self.grid)?;
        }
        let key = (state.contacts.rebuilds, state.contacts.len());
        if self.adj_for != Some(key) {
            self.build_adjacency(&state.contacts, state.discs.len());
            self.adj_for = Some(key);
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
        if request.moment || request.balance {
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
        let g_end = match lattice {
            Some(_) => h_end.mul_mat(&inverse_or_identity(&state.contacts.ref_lattice)),
            None => Mat2::IDENTITY,
        };
        let disc_sums = self.integrate(state, &l, &g_end, request)?;
        if request.balance {
            measures.resultant_sum = Some(disc_sums.resultant);
        }
        if request.energy {
            measures.kinetic = Some(disc_sums.kinetic);
        }
        state.contacts.max_drift = disc_sums.max_drift2.sqrt();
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

    fn build_adjacency(&mut self, c: &Contacts, n: usize) {
        self.adj_start.clear();
        self.adj_start.resize(n + 1, 0);
        for k in 0..c.len() {
            self.adj_start[c.a[k] as usize + 1] += 1;
            self.adj_start[c.b[k] as usize + 1] += 1;
        }
        for i in 0..n {
            self.adj_start[i + 1] += self.adj_start[i];
        }
        self.adj.clear();
        self.adj.resize(2 * c.len(), 0);
        let mut fill = self.adj_start.clone();
        for k in 0..c.len() {
            let (a, b) = (c.a[k] as usize, c.b[k] as usize);
            self.adj[fill[a] as usize] = (k as u32) << 1 | 1;
            fill[a] += 1;
            self.adj[fill[b] as usize] = (k as u32) << 1;
            fill[b] += 1;
        }
    }

    fn forces(&self, state: &mut State, h: &Mat2, l: &Mat2, req: Request) -> PairSums {
        let State {
            discs,
            contacts,
            params,
            ..
        } = state;
        let ctx = PairCtx {
            discs,
            a: &contacts.a,
            b: &contacts.b,
            image: &contacts.image,
            h: *h,
            l: *l,
            params: *params,
        };
        let measure = req.moment || req.balance;
        let chunks = contacts
            .ft
            .chunks_mut(PAIR_CHUNK)
            .zip(contacts.force.chunks_mut(PAIR_CHUNK))
            .zip(contacts.half_overlap.chunks_mut(PAIR_CHUNK))
            .enumerate()
            .map(|(ci, ((ft, force), half))| PairChunk {
                k0: ci * PAIR_CHUNK,
                ft,
                force,
                half,
            });
        let run = |c: PairChunk<'_>| match (measure, req.energy) {
            (false, false) => ctx.chunk::<false, false>(c),
            (true, false) => ctx.chunk::<true, false>(c),
            (false, true) => ctx.chunk::<false, true>(c),
            (true, true) => ctx.chunk::<true, true>(c),
        };
        let sums: Vec<PairSums> = match self.exec {
            Execution::Serial => chunks.map(run).collect(),
            Execution::Parallel => chunks.par_bridge_ordered(run),
        };
        let mut total = PairSums::default();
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
        &self,
        state: &mut State,
        l: &Mat2,
        g_end: &Mat2,
        req: Request,
    ) -> Result<DiscSums, StepError> {
        let State {
            discs,
            contacts,
            params,
            ..
        } = state;
        let ctx = DiscCtx {
            adj: &self.adj,
            adj_start: &self.adj_start,
            pair_force: &contacts.force,
            pair_ft: &contacts.ft,
            pair_half: &contacts.half_overlap,
            ref_pos: &contacts.ref_pos,
            radius: &discs.radius,
            mass: &discs.mass,
            inertia: &discs.inertia,
            l: *l,
            g: *g_end,
            dt: params.dt,
            damping: params.damping,
        };
        let chunks: Vec<DiscChunk<'_>> = split_discs(
            &mut discs.pos,
            &mut discs.vel,
            &mut discs.angle,
            &mut discs.spin,
            &mut discs.force,
            &mut discs.torque,
        );
        let run = |c: DiscChunk<'_>| match (req.balance, req.energy) {
            (false, false) => ctx.chunk::<false, false>(c),
            (true, false) => ctx.chunk::<true, false>(c),
            (false, true) => ctx.chunk::<false, true>(c),
            (true, true) => ctx.chunk::<true, true>(c),
        };
        let sums: Vec<DiscSums> = match self.exec {
            Execution::Serial => chunks.into_iter().map(run).collect(),
            Execution::Parallel => chunks.into_par_iter().map(run).collect(),
        };
        let mut total = DiscSums::default();
        for s in &sums {
            total.resultant += s.resultant;
            total.kinetic += s.kinetic;
            total.max_drift2 = total.max_drift2.max(s.max_drift2);
            total.finite += s.finite;
        }
        if !total.finite.is_finite() || !total.max_drift2.is_finite() {
            return Err(first_non_finite(discs, state.step));
        }
        Ok(total)
    }
}

/// Parallel map over an enumerated iterator of disjoint chunks, collecting
/// in chunk order.
trait ParBridgeOrdered<T> {
    fn par_bridge_ordered<R: Send, F: Fn(T) -> R + Sync + Send>(self, f: F) -> Vec<R>;
}

impl<I, T> ParBridgeOrdered<T> for I
where
    I: Iterator<Item = T>,
    T: Send,
{
    fn par_bridge_ordered<R: Send, F: Fn(T) -> R + Sync + Send>(self, f: F) -> Vec<R> {
        let items: Vec<T> = self.collect();
        items.into_par_iter().map(f).collect()
    }
}

fn inverse_or_identity(m: &Mat2) -> Mat2 {
    m.inverse().unwrap_or(Mat2::IDENTITY)
}

/// Diagnose a non-finite contact force: a disc that entered the step with a
/// non-finite value, else the first pair whose force is not finite.
fn non_finite_input(state: &State) -> StepError {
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
    let k = (0..c.len()).find(|&k| !c.force[k].is_finite()).unwrap_or(0);
    StepError::NonFinite {
        disc: c.a.get(k).map_or(usize::MAX, |&a| a as usize),
        quantity: "contact force (coincident centres?)",
        step: state.step,
    }
}

fn first_non_finite(discs: &Discs, step: u64) -> StepError {
    for i in 0..discs.len() {
        let checks: [(&'static str, bool); 5] = [
            (
                "force",
                discs.force[i].is_finite() && discs.torque[i].is_finite(),
            ),
            ("position", discs.pos[i].is_finite()),
            ("velocity", discs.vel[i].is_finite()),
            ("spin", discs.spin[i].is_finite()),
            ("angle", discs.angle[i].is_finite()),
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

/// Per-pair outputs of one chunk of the force stage.
struct PairChunk<'a> {
    k0: usize,
    ft: &'a mut [f64],
    force: &'a mut [Vec2],
    half: &'a mut [f64],
}

/// Read-only inputs of the force stage.
struct PairCtx<'a> {
    discs: &'a Discs,
    a: &'a [u32],
    b: &'a [u32],
    image: &'a [[i32; 2]],
    h: Mat2,
    l: Mat2,
    params: Params,
}

impl PairCtx<'_> {
    /// Forces of pairs `k0 .. k0 + ft.len()`.
    #[inline(never)]
    fn chunk<const MEASURE: bool, const ENERGY: bool>(&self, c: PairChunk<'_>) -> PairSums {
        let PairChunk {
            k0,
            ft,
            force,
            half,
        } = c;
        let mut sums = PairSums::default();
        let d = self.discs;
        let (pos, vel, spin, rad) = (&d.pos[..], &d.vel[..], &d.spin[..], &d.radius[..]);
        let law = self.params.law;
        let dt = self.params.dt;
        let n = ft.len();
        let (ka, kb, kc) = (
            &self.a[k0..k0 + n],
            &self.b[k0..k0 + n],
            &self.image[k0..k0 + n],
        );
        for k in 0..n {
            let (ia, ib) = (ka[k] as usize, kb[k] as usize);
            let c = kc[k];
            let shift = if c == [0, 0] {
                Vec2::ZERO
            } else {
                self.h.apply_image(c)
            };
            let sep = pos[ib] + shift - pos[ia];
            let d2 = sep.norm2();
            let (ra, rb) = (rad[ia], rad[ib]);
            let rs = ra + rb;
            if d2 >= rs * rs {
                // Open: no force, history lost.
                ft[k] = 0.0;
                force[k] = Vec2::ZERO;
                half[k] = 0.0;
                continue;
            }
            let dist = d2.sqrt();
            let nrm = sep * (1.0 / dist);
            let tng = nrm.perp();
            let kn = law.young * 2.0 * ra * rb / rs;
            let overlap = rs - dist;
            let f_n = kn * overlap;
            let h = 0.5 * overlap;
            let kt = kn * law.stiffness_ratio;
            let f_t = match law.friction {
                Friction::Frictionless => 0.0,
                friction => {
                    let vrel = vel[ib] - vel[ia] + self.l.apply(sep);
                    // Lever arms to the contact point sum to `dist`, so a
                    // rigid rotation of the pair makes no slip.
                    let vt = vrel.dot(tng) - (spin[ia] * (ra - h) + spin[ib] * (rb - h));
                    let trial = ft[k] - kt * vt * dt;
                    match friction {
                        Friction::Coulomb(mu) => {
                            let cap = mu * f_n;
                            trial.clamp(-cap, cap)
                        }
                        _ => trial,
                    }
                }
            };
            let f = nrm * f_n + tng * f_t;
            ft[k] = f_t;
            force[k] = f;
            half[k] = h;
            sums.finite += f.x + f.y;
            if MEASURE {
                sums.moment += f.outer(sep);
                sums.fsum += f_n.hypot(f_t);
                sums.count += 1;
            }
            if ENERGY {
                sums.elastic +=
                    0.5 * f_n * f_n / kn + if kt > 0.0 { 0.5 * f_t * f_t / kt } else { 0.0 };
            }
        }
        sums
    }
}

/// Mutable per-disc arrays of one chunk.
struct DiscChunk<'a> {
    i0: usize,
    pos: &'a mut [Vec2],
    vel: &'a mut [Vec2],
    angle: &'a mut [f64],
    spin: &'a mut [f64],
    force: &'a mut [Vec2],
    torque: &'a mut [f64],
}

fn split_discs<'a>(
    mut pos: &'a mut [Vec2],
    mut vel: &'a mut [Vec2],
    mut angle: &'a mut [f64],
    mut spin: &'a mut [f64],
    mut force: &'a mut [Vec2],
    mut torque: &'a mut [f64],
) -> Vec<DiscChunk<'a>> {
    let mut out = Vec::with_capacity(pos.len() / DISC_CHUNK + 1);
    let mut i0 = 0;
    while !pos.is_empty() {
        let m = DISC_CHUNK.min(pos.len());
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
struct DiscCtx<'a> {
    adj: &'a [u32],
    adj_start: &'a [u32],
    pair_force: &'a [Vec2],
    pair_ft: &'a [f64],
    pair_half: &'a [f64],
    ref_pos: &'a [Vec2],
    radius: &'a [f64],
    mass: &'a [f64],
    inertia: &'a [f64],
    l: Mat2,
    g: Mat2,
    dt: f64,
    damping: f64,
}

#[inline(always)]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl DiscCtx<'_> {
    /// Cundall's local damping of one acceleration component (YADE's
    /// `cundallDamp2nd`): `a ← a·(1 − λ·sgn(a·(v + a·dt/2)))`.
    #[inline(always)]
    fn damp(&self, a: f64, v: f64) -> f64 {
        a * (1.0 - self.damping * sign(a * (v + 0.5 * self.dt * a)))
    }

    #[inline(never)]
    fn chunk<const BALANCE: bool, const ENERGY: bool>(&self, c: DiscChunk<'_>) -> DiscSums {
        let mut sums = DiscSums::default();
        let dt = self.dt;
        for j in 0..c.pos.len() {
            let i = c.i0 + j;
            // Sum the pair forces of disc i in pair order.
            let (s0, s1) = (self.adj_start[i] as usize, self.adj_start[i + 1] as usize);
            let r = self.radius[i];
            let mut f = Vec2::ZERO;
            let mut tq = 0.0;
            for &e in &self.adj[s0..s1] {
                let k = (e >> 1) as usize;
                let fk = self.pair_force[k];
                if e & 1 == 1 {
                    f -= fk;
                } else {
                    f += fk;
                }
                // Moment of the tangential force about the centre, lever
                // arm r − δ/2 (same sign for both discs of a pair).
                tq -= (r - self.pair_half[k]) * self.pair_ft[k];
            }
            c.force[j] = f;
            c.torque[j] = tq;
            if BALANCE {
                sums.resultant += f.norm();
            }
            let m = self.mass[i];
            let inertia = self.inertia[i];
            let v0 = c.vel[j];
            let w0 = c.spin[j];
            let acc = Vec2::new(self.damp(f.x / m, v0.x), self.damp(f.y / m, v0.y));
            let alpha = self.damp(tq / inertia, w0);
            let v1 = v0 + acc * dt;
            let w1 = w0 + alpha * dt;
            if ENERGY {
                let vm = (v0 + v1) * 0.5;
                let wm = 0.5 * (w0 + w1);
                sums.kinetic += 0.5 * m * vm.norm2() + 0.5 * inertia * wm * wm;
            }
            let x0 = c.pos[j];
            let x1 = x0 + (v1 + self.l.apply(x0)) * dt;
            c.vel[j] = v1;
            c.spin[j] = w1;
            c.pos[j] = x1;
            c.angle[j] += w1 * dt;
            let drift = x1 - self.g.apply(self.ref_pos[i]);
            sums.max_drift2 = sums.max_drift2.max(drift.norm2());
            sums.finite += x1.x + x1.y + v1.x + v1.y + w1 + f.x + f.y + tq;
        }
        sums
    }
}
