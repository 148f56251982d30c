//! The linear frictional contact law of two discs and the integration
//! parameters.
//!
//! Sign conventions, written once:
//! - the contact normal `n` is the unit vector from the centre of disc `a` to
//!   the centre of (the image of) disc `b`; the tangent is `t = e_z × n`;
//! - the overlap `δ = r_a + r_b − |l|` is positive in contact (`l` the branch
//!   vector from `a` to `b`); a pair with `δ ≤ 0` carries nothing and loses its
//!   history;
//! - forces are stored as the force that `a` exerts on `b`: the normal part
//!   `f_n·n` with `f_n = k_n·δ ≥ 0` (repulsive, cohesionless) and the
//!   tangential part `f_t·t`; `a` receives the opposite.

use crate::geom::Vec2;
use crate::geom3::Vec3;
use bincode::{Decode, Encode};
use serde::{Deserialize, Serialize};

/// How a contact resists sliding during a stage.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, Serialize, Deserialize)]
pub enum Friction {
    /// No tangential force at all (`μ = 0`): the tangential spring is not integrated.
    Frictionless,
    /// Coulomb friction `|f_t| ≤ μ·f_n` with `μ > 0`.
    Coulomb(f64),
    /// Sliding suppressed (`μ = ∞`): the tangential spring is never capped.
    NoSliding,
}

impl Friction {
    /// From a friction coefficient: 0 is [`Friction::Frictionless`], `∞` is
    /// [`Friction::NoSliding`]. Negative or NaN values are refused.
    pub fn from_mu(mu: f64) -> Option<Friction> {
        if mu.is_nan() || mu < 0.0 {
            None
        } else if mu == 0.0 {
            Some(Friction::Frictionless)
        } else if mu.is_infinite() {
            Some(Friction::NoSliding)
        } else {
            Some(Friction::Coulomb(mu))
        }
    }

    /// The coefficient `μ` (0 or `∞` for the limits).
    pub fn mu(&self) -> f64 {
        match *self {
            Friction::Frictionless => 0.0,
            Friction::Coulomb(mu) => mu,
            Friction::NoSliding => f64::INFINITY,
        }
    }
}

/// The linear spring contact law (`docs/physics.md`): `k_n = k_t = E·2r_a r_b/(r_a + r_b)`.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Contact modulus `E` (force per length, per unit thickness).
    pub young: f64,
    /// Ratio `k_t/k_n` (1 in the study).
    pub stiffness_ratio: f64,
    /// Friction of the current stage; applies to every contact, new or old.
    pub friction: Friction,
}

impl ContactLaw {
    /// Normal stiffness of a pair, `E·2r_a r_b/(r_a + r_b)`.
    #[inline(always)]
    pub fn normal_stiffness(&self, ra: f64, rb: f64) -> f64 {
        self.young * 2.0 * ra * rb / (ra + rb)
    }

    /// The stiffest contact possible between discs of radius at most `r_max`:
    /// `E·r_max`.
    pub fn max_stiffness(&self, r_max: f64) -> f64 {
        self.young * r_max * self.stiffness_ratio.max(1.0)
    }

    /// The linearised kinematics of a pair in contact, for the solves and
    /// measures that linearise the law about a state (the static elastic
    /// network, the affine stiffness of the servo): discs of radii `ra` and
    /// `rb`, branch vector `branch` from `a` to (the image of) `b`. The
    /// normal is `l/|l|` with `|l| = √(l·l)`; the step kernel
    /// ([`ContactLaw::disc_disc`]) forms the same normal as `l·(√d²/d²)`, its
    /// faster equivalent, which may differ in the last bit.
    pub fn pair_frame(&self, ra: f64, rb: f64, branch: Vec2) -> PairFrame {
        let d2 = branch.norm2();
        let distance = d2.sqrt();
        let normal = branch * (1.0 / distance);
        let k_n = self.normal_stiffness(ra, rb);
        PairFrame {
            d2,
            distance,
            normal,
            tangent: normal.perp(),
            k_n,
            k_t: k_n * self.stiffness_ratio,
        }
    }

    /// The stiffnesses, the normal force and the lever arms of a pair of
    /// radii `ra`, `rb` whose centres are `dist < ra + rb` apart: the part
    /// of the law the disc and the sphere share. Computed, not stored per
    /// pair: the step kernel is bound by memory traffic more than by
    /// arithmetic.
    #[inline(always)]
    fn springs(&self, ra: f64, rb: f64, dist: f64) -> Springs {
        let k_n = self.normal_stiffness(ra, rb);
        let overlap = ra + rb - dist;
        let h = 0.5 * overlap;
        Springs {
            k_n,
            k_t: k_n * self.stiffness_ratio,
            f_n: k_n * overlap,
            arm_a: ra - h,
            arm_b: rb - h,
        }
    }

    /// The law of one disc–disc pair over one time step: discs of radii `ra`
    /// and `rb`, branch vector `branch` from the centre of `a` to (the image
    /// of) `b`, tangential force `ft` carried from the last step, time step
    /// `dt`. `None` for an open pair (`|l| ≥ r_a + r_b`: no force, the
    /// history is lost).
    ///
    /// In contact: `f_n = k_n·δ`; the contact point sits in the middle of
    /// the overlap, so the lever arms are `r − δ/2` (they sum to the centre
    /// distance, and a rigid rotation of the pair makes no slip); the
    /// tangential spring is loaded by the sliding velocity
    /// `v_t = (v_b − v_a)·t − (ω_a·(r_a − δ/2) + ω_b·(r_b − δ/2))` as
    /// `f_t ← f_t − k_t·v_t·dt`, then capped at `±μ·f_n` (Coulomb),
    /// left uncapped ([`Friction::NoSliding`]) or zero
    /// ([`Friction::Frictionless`], where `motion` is never called, so the
    /// caller reads no velocities).
    #[inline(always)]
    pub fn disc_disc(
        &self,
        ra: f64,
        rb: f64,
        branch: Vec2,
        ft: f64,
        dt: f64,
        motion: impl FnOnce() -> PairMotion,
    ) -> Option<DiscContact> {
        let d2 = branch.norm2();
        let rs = ra + rb;
        if d2 >= rs * rs {
            return None;
        }
        // sqrt(d2) and 1/d2 run side by side: 1/|l| = sqrt(d2)·(1/d2).
        let dist = d2.sqrt();
        let normal = branch * (dist * (1.0 / d2));
        let tangent = normal.perp();
        let Springs {
            k_n,
            k_t,
            f_n,
            arm_a,
            arm_b,
        } = self.springs(ra, rb, dist);
        let f_t = match self.friction {
            Friction::Frictionless => 0.0,
            friction => {
                let m = motion();
                let vt = m.vrel.dot(tangent) - (m.spin_a * arm_a + m.spin_b * arm_b);
                let trial = ft - k_t * vt * dt;
                match friction {
                    Friction::Coulomb(mu) => {
                        // Plain comparisons (not `max`/`min`, whose NaN
                        // handling lengthens the dependency chain); a NaN is
                        // caught by the step's chokepoint.
                        let cap = mu * f_n;
                        if trial > cap {
                            cap
                        } else if trial < -cap {
                            -cap
                        } else {
                            trial
                        }
                    }
                    _ => trial,
                }
            }
        };
        Some(DiscContact {
            normal,
            tangent,
            f_n,
            f_t,
            k_n,
            k_t,
            arm_a,
            arm_b,
        })
    }
}

impl ContactLaw {
    /// The law of one sphere–sphere pair over one time step: spheres of
    /// radii `ra` and `rb`, branch vector `branch` from the centre of `a`
    /// to (the image of) `b`, tangential spring force `ft` carried from the
    /// last step, time step `dt`. `None` for an open pair (no force, the
    /// history is lost). The same law as [`ContactLaw::disc_disc`], its
    /// tangential spring a vector of the contact's tangent plane.
    ///
    /// The carried spring is first brought into the tangent plane of the
    /// new normal: its normal component (what the normal's turn since the
    /// last step left) is removed and its length restored, which turns it
    /// with the normal to first order; then it turns about the normal by
    /// the contact's spin about it, `dt·(ω_a + ω_b)/2·n`. This is the
    /// scheme of YADE's `ScGeom` (LAMMPS's `gran/hooke/history` makes the
    /// first correction and not the second); without the second, two
    /// spheres spinning together about their line of centres would leave
    /// their spring behind. It is then loaded by the sliding velocity at the
    /// contact point, `v_c = v_b − v_a − (r'_a·ω_a + r'_b·ω_b) × n` with the
    /// lever arms `r' = r − δ/2`, in the tangent plane, as
    /// `f_t ← f_t − k_t·v_t·dt`, and capped at `|f_t| ≤ μ·f_n` along its
    /// own direction. A rigid motion of the pair loads nothing.
    #[inline(always)]
    pub fn sphere_sphere(
        &self,
        ra: f64,
        rb: f64,
        branch: Vec3,
        ft: Vec3,
        dt: f64,
        motion: impl FnOnce() -> SphereMotion,
    ) -> Option<SphereContact> {
        let d2 = branch.norm2();
        let rs = ra + rb;
        if d2 >= rs * rs {
            return None;
        }
        let dist = d2.sqrt();
        let normal = branch * (dist * (1.0 / d2));
        let Springs {
            k_n,
            k_t,
            f_n,
            arm_a,
            arm_b,
        } = self.springs(ra, rb, dist);
        let f_t = match self.friction {
            Friction::Frictionless => Vec3::ZERO,
            friction => {
                let m = motion();
                let turned = transport(ft, normal, (m.spin_a + m.spin_b).dot(normal) * 0.5 * dt);
                let vc = m.vrel - (m.spin_a * arm_a + m.spin_b * arm_b).cross(normal);
                let vt = vc - normal * vc.dot(normal);
                let trial = turned - vt * (k_t * dt);
                match friction {
                    Friction::Coulomb(mu) => {
                        let cap = mu * f_n;
                        let size = trial.norm();
                        if size > cap {
                            trial * (cap / size)
                        } else {
                            trial
                        }
                    }
                    _ => trial,
                }
            }
        };
        Some(SphereContact {
            normal,
            f_n,
            f_t,
            k_n,
            k_t,
            arm_a,
            arm_b,
        })
    }
}

/// The carried spring `ft` in the tangent plane of `n`, its length kept,
/// then turned about `n` by `angle` (radians).
#[inline(always)]
fn transport(ft: Vec3, n: Vec3, angle: f64) -> Vec3 {
    let size2 = ft.norm2();
    if size2 == 0.0 {
        return ft;
    }
    let inplane = ft - n * ft.dot(n);
    let left2 = inplane.norm2();
    if left2 == 0.0 {
        // The spring lay along the new normal: no tangential direction is
        // left to carry it in.
        return Vec3::ZERO;
    }
    let kept = inplane * (size2 / left2).sqrt();
    let (s, c) = small_sin_cos(angle);
    kept * c + n.cross(kept) * s
}

/// `(sin θ, cos θ)`: by their series to `θ⁵` where `|θ| < 1e-2` (a
/// contact's turn in one time step; relative error below `1e-13`), by the
/// library elsewhere.
#[inline(always)]
fn small_sin_cos(theta: f64) -> (f64, f64) {
    if theta.abs() < 1e-2 {
        let t2 = theta * theta;
        (
            theta * (1.0 - t2 / 6.0 * (1.0 - t2 / 20.0)),
            1.0 - t2 / 2.0 * (1.0 - t2 / 12.0),
        )
    } else {
        theta.sin_cos()
    }
}

/// The motion of a sphere pair that the tangential update reads: the
/// relative velocity of the centres (`b` minus `a`, the background flow
/// included) and the two spins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereMotion {
    /// `v_b − v_a (+ L·l)`.
    pub vrel: Vec3,
    /// Spin of `a`.
    pub spin_a: Vec3,
    /// Spin of `b`.
    pub spin_b: Vec3,
}

/// One pair in contact after [`ContactLaw::sphere_sphere`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereContact {
    /// Unit normal `n`, from `a` to `b`.
    pub normal: Vec3,
    /// Normal force `f_n = k_n·δ ≥ 0`.
    pub f_n: f64,
    /// Tangential force, in the tangent plane, transported, updated and
    /// capped.
    pub f_t: Vec3,
    /// Normal stiffness.
    pub k_n: f64,
    /// Tangential stiffness.
    pub k_t: f64,
    /// Lever arm of `a`, `r_a − δ/2`.
    pub arm_a: f64,
    /// Lever arm of `b`, `r_b − δ/2`.
    pub arm_b: f64,
}

impl SphereContact {
    /// The force of `a` on `b`, `f_n·n + f_t`.
    #[inline(always)]
    pub fn force(&self) -> Vec3 {
        self.normal * self.f_n + self.f_t
    }

    /// The torques on `a` and on `b`: the force `∓f` at the contact point,
    /// `r'_a·n` from `a` and `−r'_b·n` from `b`; the opposites of
    /// [`SphereContact::twists`].
    #[inline(always)]
    pub fn torques(&self) -> (Vec3, Vec3) {
        let (ta, tb) = self.twists();
        (-ta, -tb)
    }

    /// `r'_a·(n × f_t)` and `r'_b·(n × f_t)`: the torques on `a` and `b`
    /// with the sign the step subtracts them with.
    #[inline(always)]
    pub fn twists(&self) -> (Vec3, Vec3) {
        let t = self.normal.cross(self.f_t);
        (t * self.arm_a, t * self.arm_b)
    }
}

/// What [`ContactLaw::springs`] gives.
struct Springs {
    k_n: f64,
    k_t: f64,
    f_n: f64,
    arm_a: f64,
    arm_b: f64,
}

/// The linearised kinematics of a pair ([`ContactLaw::pair_frame`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairFrame {
    /// `|l|²`.
    pub d2: f64,
    /// `|l|`, the centre distance.
    pub distance: f64,
    /// Unit normal `n = l/|l|`, from `a` to `b`.
    pub normal: Vec2,
    /// Tangent `t = e_z × n`.
    pub tangent: Vec2,
    /// Normal stiffness.
    pub k_n: f64,
    /// Tangential stiffness `k_t = k_n·(k_t/k_n)`.
    pub k_t: f64,
}

/// The motion of a pair that the tangential update reads: the relative
/// velocity of the centres (`b` minus `a`, the background flow `L·l`
/// included) and the two spins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairMotion {
    /// `v_b − v_a (+ L·l)`.
    pub vrel: Vec2,
    /// Spin of `a`.
    pub spin_a: f64,
    /// Spin of `b`.
    pub spin_b: f64,
}

/// One pair in contact after [`ContactLaw::disc_disc`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscContact {
    /// Unit normal `n`, from `a` to `b`.
    pub normal: Vec2,
    /// Tangent `t = e_z × n`.
    pub tangent: Vec2,
    /// Normal force `f_n = k_n·δ ≥ 0`.
    pub f_n: f64,
    /// Tangential force, updated and capped.
    pub f_t: f64,
    /// Normal stiffness.
    pub k_n: f64,
    /// Tangential stiffness `k_t = k_n·(k_t/k_n)`.
    pub k_t: f64,
    /// Lever arm of `a`, `r_a − δ/2`.
    pub arm_a: f64,
    /// Lever arm of `b`, `r_b − δ/2`.
    pub arm_b: f64,
}

impl DiscContact {
    /// The force of `a` on `b`, `f_n·n + f_t·t`.
    #[inline(always)]
    pub fn force(&self) -> Vec2 {
        self.normal * self.f_n + self.tangent * self.f_t
    }
}

/// Parameters of the time integration and the neighbour search.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, Serialize, Deserialize)]
pub struct Params {
    /// The contact law.
    pub law: ContactLaw,
    /// Time step.
    pub dt: f64,
    /// Cundall local damping factor `λ` (0 = undamped; YADE's default 0.2).
    pub damping: f64,
    /// Verlet skin: pairs closer than `r_a + r_b + skin` are tracked; the list
    /// is rebuilt when a disc may have moved half of it.
    pub skin: f64,
}

/// The critical time step `sqrt(m_min/k_max)` (`docs/physics.md`) for discs of
/// smallest mass `m_min` and largest radius `r_max`.
pub fn critical_time_step(law: &ContactLaw, m_min: f64, r_max: f64) -> f64 {
    (m_min / law.max_stiffness(r_max)).sqrt()
}
