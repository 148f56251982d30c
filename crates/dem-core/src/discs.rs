//! Particles (discs or spheres) in structure-of-arrays form.

use crate::dim::{Dim, Three, Two, Vector};

/// All particles of a simulation, one array per quantity (index `i` is
/// particle `i`): discs in the plane ([`Discs`]), spheres in space
/// ([`Spheres`]).
///
/// Discs translate in x and y and turn about z; spheres translate and spin
/// in space. Velocities are *fluctuation* velocities: the velocity of a
/// particle relative to the affine background flow `L·x` of the space it
/// lives in (zero for an open box). Positions are never wrapped into a
/// periodic cell; contacts carry the image offset instead.
#[derive(Debug, Clone, PartialEq)]
pub struct Particles<D: Dim = Two> {
    /// Centre positions.
    pub pos: Vec<D::Vec>,
    /// Fluctuation velocities (at the half step, leapfrog).
    pub vel: Vec<D::Vec>,
    /// Rotation angles of discs (rad, counter-clockwise); nothing for spheres.
    pub angle: Vec<D::Angle>,
    /// Angular velocities (rad per time, at the half step).
    pub spin: Vec<D::Spin>,
    /// Radii.
    pub radius: Vec<f64>,
    /// Masses: `ρπr²` for a disc, `ρ·4/3·πr³` for a sphere.
    pub mass: Vec<f64>,
    /// Moments of inertia: `m r²/2` for a disc, `2/5·m r²` for a sphere.
    pub inertia: Vec<f64>,
    /// Resultant contact force of the last step.
    pub force: Vec<D::Vec>,
    /// Resultant contact moment of the last step.
    pub torque: Vec<D::Spin>,
}

crate::codec!([D: crate::Dim] Particles<D> {
    pos: Vec<D::Vec>,
    vel: Vec<D::Vec>,
    angle: Vec<D::Angle>,
    spin: Vec<D::Spin>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    inertia: Vec<f64>,
    force: Vec<D::Vec>,
    torque: Vec<D::Spin>,
});

/// Discs in the plane.
pub type Discs = Particles<Two>;
/// Spheres in space.
pub type Spheres = Particles<Three>;

/// A particle given to [`Particles::push`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleSpec<D: Dim = Two> {
    /// Centre.
    pub pos: D::Vec,
    /// Radius (> 0).
    pub radius: f64,
    /// Fluctuation velocity.
    pub vel: D::Vec,
    /// Angular velocity.
    pub spin: D::Spin,
}

/// A disc given to [`Particles::push`].
pub type DiscSpec = ParticleSpec<Two>;

impl<D: Dim> Particles<D> {
    /// No particles.
    pub fn new() -> Particles<D> {
        Particles {
            pos: Vec::new(),
            vel: Vec::new(),
            angle: Vec::new(),
            spin: Vec::new(),
            radius: Vec::new(),
            mass: Vec::new(),
            inertia: Vec::new(),
            force: Vec::new(),
            torque: Vec::new(),
        }
    }

    /// Particles at rest with the given centres and radii, of density
    /// `density` (areal for discs).
    pub fn at_rest(centres: &[D::Vec], radii: &[f64], density: f64) -> Particles<D> {
        assert_eq!(centres.len(), radii.len(), "one radius per centre");
        let mut d = Particles::new();
        for (&pos, &radius) in centres.iter().zip(radii) {
            d.push(
                ParticleSpec {
                    pos,
                    radius,
                    vel: D::Vec::ZERO,
                    spin: D::Spin::ZERO,
                },
                density,
            );
        }
        d
    }

    /// Add a particle of density `density`, with the mass and inertia of
    /// its dimension.
    pub fn push(&mut self, s: ParticleSpec<D>, density: f64) {
        let m = D::mass(density, s.radius);
        self.pos.push(s.pos);
        self.vel.push(s.vel);
        self.angle.push(D::Angle::default());
        self.spin.push(s.spin);
        self.radius.push(s.radius);
        self.mass.push(m);
        self.inertia.push(D::inertia(m, s.radius));
        self.force.push(D::Vec::ZERO);
        self.torque.push(D::Spin::ZERO);
    }

    /// Number of discs.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no discs.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Largest radius (0 for no discs).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius (∞ for no discs).
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Mean radius `r̄`.
    pub fn mean_radius(&self) -> f64 {
        self.radius.iter().sum::<f64>() / self.len().max(1) as f64
    }

    /// Smallest mass.
    pub fn min_mass(&self) -> f64 {
        self.mass.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Total solid area `Σ πr²` of discs, or volume `Σ 4/3·πr³` of spheres.
    pub fn solid_measure(&self) -> f64 {
        self.radius.iter().map(|&r| D::measure(r)).sum()
    }

    /// Kinetic energy of the fluctuation motion, translational plus rotational.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| self.vel[i].kinetic(self.mass[i]) + self.spin[i].kinetic(self.inertia[i]))
            .sum()
    }
}

impl<D: Dim> Default for Particles<D> {
    fn default() -> Particles<D> {
        Particles::new()
    }
}

impl Discs {
    /// Total area `Σ πr²`.
    pub fn solid_area(&self) -> f64 {
        self.solid_measure()
    }
}
