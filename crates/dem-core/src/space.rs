//! The geometry of the space discs live in, as seen by the engine.
//!
//! The engine knows two things about space: whether it repeats periodically
//! (a lattice of images spanned by the columns of `H`) and the homogeneous
//! background flow `v = L·x` that discs are carried by. Everything else — how
//! the lattice deforms, why `L` has the value it has — belongs to the
//! implementation (the periodic cell and its servo live elsewhere).

use crate::dim::{Dim, Matrix, Two};
use crate::geom::Mat2;
use crate::step::{Measures, Request};
use crate::{State, StepError};

/// Space as the stepper needs it. Called at fixed points of
/// [`crate::Stepper::step`]; see there for the order.
pub trait Space<D: Dim = Two> {
    /// The lattice `H` of periodic images (columns are the lattice vectors),
    /// or `None` for open space.
    fn lattice(&self) -> Option<D::Mat>;

    /// The velocity gradient `L` of the background flow during the coming
    /// integration (zero for open space).
    fn velocity_gradient(&self) -> D::Mat;

    /// Which measurements the space needs from the force stage of step
    /// `step` (for example the contact moment for stress control). The
    /// engine computes only what is asked for.
    fn request(&self, _step: u64) -> Request {
        Request::NONE
    }

    /// Called after the contact forces of a step are known and before the
    /// discs move: the place to choose the velocity gradient of this step
    /// (servo control). `measures` holds what [`Space::request`] asked for.
    fn control(&mut self, _state: &State<D>, _measures: &Measures<D>) -> Result<(), StepError> {
        Ok(())
    }

    /// Carry the space along the background flow over `dt`: the lattice must
    /// become `(I + dt·L)·H`, the same map that carries the discs. Called once
    /// per step, right after the discs have moved.
    fn advance(&mut self, dt: f64);
}

/// Open, unbounded space with no background flow: for unit tests of contacts
/// and integration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OpenSpace;

impl<D: Dim> Space<D> for OpenSpace {
    fn lattice(&self) -> Option<D::Mat> {
        None
    }
    fn velocity_gradient(&self) -> D::Mat {
        D::Mat::ZERO
    }
    fn advance(&mut self, _dt: f64) {}
}

/// A fixed periodic lattice with a constant (possibly zero) velocity
/// gradient, advanced exactly as the contract of [`Space::advance`] says. The
/// periodic cell with stress control builds on the same contract; this one is
/// for engine tests and benchmarks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice<M: Matrix = Mat2> {
    /// Lattice vectors as columns.
    pub h: M,
    /// Velocity gradient of the background flow.
    pub l: M,
}

impl<D: Dim> Space<D> for Lattice<D::Mat> {
    fn lattice(&self) -> Option<D::Mat> {
        Some(self.h)
    }
    fn velocity_gradient(&self) -> D::Mat {
        self.l
    }
    fn advance(&mut self, dt: f64) {
        self.h = self.h + self.l.mul_mat(&self.h) * dt;
    }
}
