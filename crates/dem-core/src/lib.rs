//! # dem-core
//!
//! The discrete element engine of noncoax: discs, contact detection, the
//! linear frictional contact law and time integration (`docs/physics.md`).
//!
//! It knows nothing of periodic cells, stress, strain or servo control: the
//! geometry of space comes in through the [`Space`] trait (open space for
//! unit tests, a periodic deformable cell from `dem-cell`), and measurements
//! are computed only when a step is asked for them ([`Request`]).
//!
//! ```
//! use dem_core::{ContactLaw, Discs, Execution, Friction, OpenSpace, Params, Request, State, Stepper, Vec2};
//! // Two discs approaching head-on.
//! let mut discs = Discs::at_rest(&[Vec2::new(0.0, 0.0), Vec2::new(2.1, 0.0)], &[1.0, 1.0], 1.0);
//! discs.vel[0] = Vec2::new(0.01, 0.0);
//! discs.vel[1] = Vec2::new(-0.01, 0.0);
//! let law = ContactLaw { young: 1.0, stiffness_ratio: 1.0, friction: Friction::Coulomb(0.5) };
//! let params = Params { law, dt: 0.01, damping: 0.0, skin: 0.1 };
//! let mut state = State::new(discs, params);
//! let mut stepper = Stepper::new(Execution::Serial);
//! for _ in 0..2000 {
//!     stepper.step(&mut state, &mut OpenSpace, Request::NONE).unwrap();
//! }
//! // They bounced: now moving apart.
//! assert!(state.discs.vel[0].x < 0.0 && state.discs.vel[1].x > 0.0);
//! ```

pub mod checkpoint;
mod codec;
pub mod contacts;
pub mod dim;
pub mod discs;
pub mod geom;
pub mod geom3;
pub mod law;
pub mod pack;
pub mod space;
pub mod step;

pub use checkpoint::CheckpointError;
pub use contacts::{Contacts, Image, TrackedPair};
pub use dim::{Contact, Dim, Matrix, Three, Two, Vector};
pub use discs::{DiscSpec, Discs, ParticleSpec, Particles, Spheres};
pub use geom::{Mat2, Vec2};
pub use geom3::{Mat3, Vec3};
pub use law::{
    ContactLaw, DiscContact, Friction, PairFrame, PairMotion, Params, SphereContact, SphereMotion,
    critical_time_step,
};
pub use space::{Lattice, OpenSpace, Space};
pub use step::{Execution, Measures, Request, StageTimes, Stepper};

/// The whole dynamic state of a simulation: particles, tracked pairs with
/// their history, parameters, time and step counter, of discs in the plane
/// (`State`, `State<Two>`) or spheres in space (`State<Three>`). Saving and
/// loading it reproduces a run bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub struct State<D: Dim = Two> {
    /// The particles.
    pub discs: Particles<D>,
    /// Tracked pairs and contact history.
    pub contacts: Contacts<D>,
    /// Contact law and integration parameters.
    pub params: Params,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
}

codec!([D: Dim] State<D> {
    discs: Particles<D>,
    contacts: Contacts<D>,
    params: Params,
    time: f64,
    step: u64,
});

impl<D: Dim> State<D> {
    /// The critical time step `sqrt(m_min/k_max)` of these discs under this
    /// contact law, of which every stage's time step is a fraction.
    pub fn critical_time_step(&self) -> f64 {
        critical_time_step(
            &self.params.law,
            self.discs.min_mass(),
            self.discs.max_radius(),
        )
    }

    /// A state at time 0 with no pairs tracked yet.
    pub fn new(discs: Particles<D>, params: Params) -> State<D> {
        State {
            discs,
            contacts: Contacts::default(),
            params,
            time: 0.0,
            step: 0,
        }
    }
}

/// What can stop a step.
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    /// A value became NaN or infinite; the disc and quantity are named.
    #[error(
        "non-finite {quantity} of disc {disc} at step {step} (time step too large, coincident centres, or NaN input)"
    )]
    NonFinite {
        /// Index of the first disc found with a non-finite value.
        disc: usize,
        /// Which quantity.
        quantity: &'static str,
        /// Step at which it was caught.
        step: u64,
    },
    /// The periodic lattice is too thin for the neighbour search.
    #[error(
        "periodic lattice too small: its height {height:.6e} is below the reach {reach:.6e} of two of the largest discs plus the skin"
    )]
    LatticeTooSmall {
        /// Smallest perpendicular height of the lattice.
        height: f64,
        /// `2·r_max + skin`.
        reach: f64,
    },
    /// The lattice matrix is singular or not finite.
    #[error("the lattice is singular or not finite")]
    DegenerateLattice,
    /// The tracked pairs do not fit the discs (a corrupted or mismatched state).
    #[error("invalid contact list: {0}")]
    InvalidContacts(String),
    /// The space refused to go on (for example a cell that would shrink too
    /// far); the space's own error is kept for callers to inspect.
    #[error(transparent)]
    Space(Box<dyn std::error::Error + Send + Sync>),
}
