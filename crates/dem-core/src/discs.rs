//! Discs in structure-of-arrays form.

use crate::geom::Vec2;
use bincode::{Decode, Encode};

/// All discs of a simulation, one array per quantity (index `i` is disc `i`).
///
/// Translation is in x and y, rotation about z. Velocities are *fluctuation*
/// velocities: the velocity of a disc relative to the affine background flow
/// `L·x` of the space it lives in (zero for an open box). Positions are never
/// wrapped into a periodic cell; contacts carry the image offset instead.
#[derive(Debug, Clone, PartialEq, Default, Encode, Decode)]
pub struct Discs {
    /// Centre positions.
    pub pos: Vec<Vec2>,
    /// Fluctuation velocities (at the half step, leapfrog).
    pub vel: Vec<Vec2>,
    /// Rotation angles (rad, counter-clockwise).
    pub angle: Vec<f64>,
    /// Angular velocities (rad per time, at the half step).
    pub spin: Vec<f64>,
    /// Radii.
    pub radius: Vec<f64>,
    /// Masses `ρπr²`.
    pub mass: Vec<f64>,
    /// Moments of inertia `m r²/2`.
    pub inertia: Vec<f64>,
    /// Resultant contact force of the last step.
    pub force: Vec<Vec2>,
    /// Resultant contact moment of the last step.
    pub torque: Vec<f64>,
}

/// A disc given to [`Discs::push`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscSpec {
    /// Centre.
    pub pos: Vec2,
    /// Radius (> 0).
    pub radius: f64,
    /// Fluctuation velocity.
    pub vel: Vec2,
    /// Angular velocity.
    pub spin: f64,
}

impl Discs {
    /// No discs.
    pub fn new() -> Discs {
        Discs::default()
    }

    /// Discs at rest with the given centres and radii, of areal density `density`.
    pub fn at_rest(centres: &[Vec2], radii: &[f64], density: f64) -> Discs {
        assert_eq!(centres.len(), radii.len(), "one radius per centre");
        let mut d = Discs::new();
        for (&pos, &radius) in centres.iter().zip(radii) {
            d.push(
                DiscSpec {
                    pos,
                    radius,
                    vel: Vec2::ZERO,
                    spin: 0.0,
                },
                density,
            );
        }
        d
    }

    /// Add a disc of areal density `density`: mass `ρπr²`, inertia `mr²/2`.
    pub fn push(&mut self, s: DiscSpec, density: f64) {
        let m = density * std::f64::consts::PI * s.radius * s.radius;
        self.pos.push(s.pos);
        self.vel.push(s.vel);
        self.angle.push(0.0);
        self.spin.push(s.spin);
        self.radius.push(s.radius);
        self.mass.push(m);
        self.inertia.push(0.5 * m * s.radius * s.radius);
        self.force.push(Vec2::ZERO);
        self.torque.push(0.0);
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

    /// Total area `Σ πr²`.
    pub fn solid_area(&self) -> f64 {
        self.radius
            .iter()
            .map(|r| std::f64::consts::PI * r * r)
            .sum()
    }

    /// Kinetic energy of the fluctuation motion, translational plus rotational.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                0.5 * self.mass[i] * self.vel[i].norm2()
                    + 0.5 * self.inertia[i] * self.spin[i] * self.spin[i]
            })
            .sum()
    }
}
