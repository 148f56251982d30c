//! # dem-cell
//!
//! The periodic deformable cell of noncoax (`docs/physics.md`): a cell `H` that deforms
//! with a homogeneous velocity gradient (shear included), the Love–Weber
//! stress, mixed stress / strain-rate servo control of every independent
//! component (three in the plane, six in space), the equilibrium
//! criterion, and the measurements of a state. One implementation over the
//! dimension ([`CellDim`]): `Assembly` holds discs, `Assembly<Three, 6>`
//! ([`SphereAssembly`]) spheres.
//!
//! It builds on `dem-core` (whose engine sees the cell only through the
//! `Space` trait) and `plasticity` (tensor types); it knows nothing of scenes,
//! probes or fitting.

pub mod cell;
pub mod dim;
pub mod measure;
pub mod servo;
pub mod stage;

pub use cell::{Cell, velocity_gradient};
pub use dim::{CellDim, FabricShape, Stiffness, Tensor};
pub use measure::{
    Mobilisation, Summary, affine_stiffness, love_weber, love_weber_in, mobilisation,
    network_discs, network_discs_with, summary,
};
pub use servo::{Control, Servo, ServoConfig, ServoStatus, Target};
pub use stage::{Stage, StageOutcome, StopReason};

use dem_core::{
    Dim, Matrix, Measures, Request, Space, State, StepError, Stepper, Three, Two, checkpoint,
};
use std::path::Path;

/// Checkpoint kind of an [`Assembly`] of discs (spheres: `noncoax/assembly3d`).
pub const CHECKPOINT_KIND: &str = <Two as CellDim<3>>::KIND;
/// Newest checkpoint format version written and read.
pub const CHECKPOINT_VERSION: u32 = 2;

/// Why a cell simulation stopped.
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// The engine stopped.
    #[error(transparent)]
    Step(#[from] StepError),
    /// The cell would become thinner than twice the largest disc.
    #[error(
        "the cell would shrink below twice the largest disc diameter (height {height:.6e} < {limit:.6e}): the stress target is out of reach for this packing"
    )]
    CellTooSmall {
        /// Smallest height of the cell after the step.
        height: f64,
        /// Twice the largest diameter.
        limit: f64,
    },
    /// Reading or writing a checkpoint failed.
    #[error(transparent)]
    Checkpoint(#[from] dem_core::CheckpointError),
}

/// The error the cell's space raises inside a step.
#[derive(Debug, thiserror::Error)]
#[error("cell height {height:.6e} below {limit:.6e}")]
struct CellTooSmall {
    height: f64,
    limit: f64,
}

/// Particles in a periodic cell with its servo: everything a run needs to
/// go on, saved and loaded as one checkpoint. Discs (`Assembly`) or spheres
/// ([`SphereAssembly`]); `K` is the number of independent stress
/// components.
#[derive(Debug, Clone, PartialEq)]
pub struct Assembly<D: CellDim<K> = Two, const K: usize = 3> {
    /// Engine state.
    pub state: State<D>,
    /// The cell.
    pub cell: Cell<D>,
    /// The servo.
    pub servo: Servo<K>,
    /// Reference cell for strain (`ε = sym(H·H_ref⁻¹) − I`).
    pub reference: D::Mat,
}

/// Spheres in a triply periodic cell.
pub type SphereAssembly = Assembly<Three, 6>;

dem_core::codec!([D: CellDim<K>, const K: usize] Assembly<D, K> {
    state: State<D>,
    cell: Cell<D>,
    servo: Servo<K>,
    reference: D::Mat,
});

/// The space the engine sees: the cell, moved by the servo.
struct CellSpace<'a, D: Dim, const K: usize> {
    cell: &'a mut Cell<D>,
    servo: &'a mut Servo<K>,
    min_height: f64,
}

impl<D: CellDim<K>, const K: usize> Space<D> for CellSpace<'_, D, K> {
    fn lattice(&self) -> Option<D::Mat> {
        Some(self.cell.h)
    }

    fn velocity_gradient(&self) -> D::Mat {
        self.cell.l
    }

    fn request(&self, _step: u64) -> Request {
        Request {
            moment: self.servo.needs_stress(),
            ..Request::NONE
        }
    }

    fn control(&mut self, state: &State<D>, measures: &Measures<D>) -> Result<(), StepError> {
        let sigma = match measures.moment {
            Some(m) if self.servo.needs_stress() => {
                Some(love_weber_in::<D, K>(&m, self.cell.volume()))
            }
            _ => None,
        };
        if sigma.is_some() && self.servo.stiffness_due(state.step) {
            let k = affine_stiffness(state, &self.cell.h);
            self.servo.set_stiffness(&k, state.step);
        }
        let d = self.servo.update(state.step, sigma, state.params.dt);
        self.cell.l = D::velocity_gradient(&d);
        let next = Cell::<D> {
            h: self.cell.advanced(state.params.dt),
            l: self.cell.l,
        };
        let height = next.smallest_height();
        if height < self.min_height {
            return Err(StepError::Space(Box::new(CellTooSmall {
                height,
                limit: self.min_height,
            })));
        }
        Ok(())
    }

    fn advance(&mut self, dt: f64) {
        self.cell.h = self.cell.advanced(dt);
    }
}

impl<D: CellDim<K>, const K: usize> Assembly<D, K> {
    /// An assembly of `state` in `cell` with `servo`; the strain reference is
    /// the cell as given.
    pub fn new(state: State<D>, cell: Cell<D>, servo: Servo<K>) -> Assembly<D, K> {
        Assembly {
            reference: cell.h,
            state,
            cell,
            servo,
        }
    }

    /// One step, measuring what `request` asks for (the servo adds the
    /// stress when it needs it).
    pub fn step(
        &mut self,
        stepper: &mut Stepper<D>,
        request: Request,
    ) -> Result<Measures<D>, CellError> {
        let r_max = self
            .state
            .contacts
            .max_radius()
            .unwrap_or_else(|| self.state.discs.max_radius());
        let min_height = 4.0 * r_max;
        let mut space = CellSpace {
            cell: &mut self.cell,
            servo: &mut self.servo,
            min_height,
        };
        stepper
            .step(&mut self.state, &mut space, request)
            .map_err(|e| match e {
                StepError::Space(inner) => match inner.downcast::<CellTooSmall>() {
                    Ok(t) => CellError::CellTooSmall {
                        height: t.height,
                        limit: t.limit,
                    },
                    Err(other) => CellError::Step(StepError::Space(other)),
                },
                e => CellError::Step(e),
            })
    }

    /// Strain of the cell from its reference.
    pub fn strain(&self) -> D::Sym {
        self.cell
            .strain_from(&self.reference)
            .expect("the reference cell is not singular")
    }

    /// Start measuring strain from the current cell.
    pub fn reset_reference(&mut self) {
        self.reference = self.cell.h;
    }

    /// The Love–Weber stress of the contact forces as last evaluated, with
    /// the current branch vectors, and its asymmetry. For a state at rest this
    /// is the stress the servo measures; during a step use the servo's own.
    pub fn stress(&self) -> (D::Sym, f64) {
        let c = &self.state.contacts;
        let mut m = D::Mat::ZERO;
        for k in c.active() {
            let l = c.branch(k, &self.state.discs.pos, &self.cell.h);
            let f = c.force_on_b(k, &self.state.discs.pos, &self.cell.h);
            m += D::Mat::outer(f, l);
        }
        love_weber_in::<D, K>(&m, self.cell.volume())
    }

    /// Porosity, coordination and fabric.
    pub fn summary(&self) -> Summary {
        summary(&self.state, &self.cell.h)
    }

    /// Mean radius `r̄` and the stiffness scale `k̄ = E·r̄` (`docs/conventions.md`).
    pub fn kbar(&self) -> f64 {
        self.state.params.law.young * self.state.discs.mean_radius()
    }

    /// True when the last step's measures show equilibrium: unbalanced-force
    /// ratio below `tol` and the servo on target. `None` when `measures`
    /// lacks the balance measurement.
    pub fn in_equilibrium(&self, measures: &Measures<D>, tol: f64) -> Option<bool> {
        let unbalanced = measures.unbalanced();
        measures.resultant_sum?;
        let balanced = unbalanced.is_some_and(|u| u < tol);
        Some(balanced && self.servo.status() == ServoStatus::Reached)
    }

    /// Save to `path` (atomically, versioned, checksummed).
    pub fn save(&self, path: &Path) -> Result<(), CellError> {
        checkpoint::save(path, D::KIND, CHECKPOINT_VERSION, self)?;
        Ok(())
    }

    /// Load from `path` (the dimension named by the caller's type; see
    /// [`Assembly::load`]). A file of the other dimension is refused by its
    /// kind (`noncoax/assembly` or `noncoax/assembly3d`).
    pub fn open(path: &Path) -> Result<Assembly<D, K>, CellError> {
        let (a, _) = checkpoint::load(path, D::KIND, CHECKPOINT_VERSION)?;
        Ok(a)
    }
}

impl Assembly {
    /// Load an assembly of discs from `path` (spheres:
    /// `SphereAssembly::open`).
    pub fn load(path: &Path) -> Result<Assembly, CellError> {
        Assembly::open(path)
    }
}
