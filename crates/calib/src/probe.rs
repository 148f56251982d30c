//! Probe results as the calibration reads them.

use plasticity::{Components, StressBasis, Sym2};
use serde::{Deserialize, Serialize};

use crate::FitError;

/// One stress probe: the achieved stress increment, the total strain
/// increment and the strain increment of its elastic twin (`docs/physics.md`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProbeSample {
    /// The achieved (measured, not target) stress increment `dσ`.
    pub dsigma: Sym2,
    /// The total strain increment `dε` (real friction).
    pub deps: Sym2,
    /// The strain increment `dε_e` of the elastic twin (sliding suppressed).
    pub deps_e: Sym2,
    /// True when both runs of the probe reached equilibrium.
    pub converged: bool,
}

impl ProbeSample {
    /// A sample from its parts.
    pub fn new(dsigma: Sym2, deps: Sym2, deps_e: Sym2, converged: bool) -> ProbeSample {
        ProbeSample {
            dsigma,
            deps,
            deps_e,
            converged,
        }
    }

    /// The plastic strain increment `dε_p = dε − dε_e`.
    pub fn deps_p(&self) -> Sym2 {
        self.deps - self.deps_e
    }

    /// The first non-finite field, if any.
    pub fn non_finite_field(&self) -> Option<&'static str> {
        [
            ("dsigma", self.dsigma),
            ("deps", self.deps),
            ("deps_e", self.deps_e),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(name, _)| name)
    }

    /// True for a null probe (`dσ = 0` exactly), which measures drift rather
    /// than a response.
    pub fn is_null(&self) -> bool {
        self.dsigma == Sym2::ZERO
    }
}

/// The probes of one stored state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeSet {
    /// The state's name (as in `states.json`).
    pub state: String,
    /// The stress at the state, which fixes the frame `(d̂, ŝ, q̂)`.
    pub sigma: Sym2,
    /// The probes, in the order of the probe table.
    pub samples: Vec<ProbeSample>,
}

impl ProbeSet {
    /// A probe set from its parts.
    pub fn new(state: impl Into<String>, sigma: Sym2, samples: Vec<ProbeSample>) -> ProbeSet {
        ProbeSet {
            state: state.into(),
            sigma,
            samples,
        }
    }

    /// The number of probes whose runs converged.
    pub fn n_converged(&self) -> usize {
        self.samples.iter().filter(|s| s.converged).count()
    }

    /// The probes a fit uses, checked: the converged ones (all of them with
    /// `use_unconverged`), without null probes. A used probe with a
    /// non-finite value is an error naming it; an excluded probe is not
    /// looked at (an unconverged run may legitimately hold garbage).
    pub fn selection(&self, use_unconverged: bool) -> Result<Selection, FitError> {
        let basis = StressBasis::of(&self.sigma)?;
        let mut sel = Selection {
            basis,
            indices: Vec::new(),
            dsigma: Vec::new(),
            deps_p: Vec::new(),
            strain_scale: 0.0,
        };
        for (index, s) in self.samples.iter().enumerate() {
            if !(s.converged || use_unconverged) {
                continue;
            }
            if let Some(field) = s.non_finite_field() {
                return Err(FitError::NonFinite { index, field });
            }
            if s.is_null() {
                continue;
            }
            sel.strain_scale = sel.strain_scale.max(s.deps.norm()).max(s.deps_e.norm());
            sel.indices.push(index);
            sel.dsigma.push(basis.components(&s.dsigma));
            sel.deps_p.push(basis.components(&s.deps_p()));
        }
        Ok(sel)
    }
}

/// The probes a fit uses, in the frame `(d̂, ŝ, q̂)` of the state.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// The frame of the state's stress.
    pub basis: StressBasis,
    /// Indices of the used probes in [`ProbeSet::samples`].
    pub indices: Vec<usize>,
    /// Their stress increments, frame components.
    pub dsigma: Vec<Components>,
    /// Their plastic strain increments, frame components.
    pub deps_p: Vec<Components>,
    /// The largest norm of a total or elastic strain increment among them:
    /// the scale against which a plastic strain counts as negligible
    /// ([`crate::NEGLIGIBLE_STRAIN`]).
    pub strain_scale: f64,
}

impl Selection {
    /// The number of used probes.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// True when no probe is used.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// The selection restricted to (and repeated as) the positions `picks`
    /// into this selection (a bootstrap resample).
    pub fn resample(&self, picks: &[usize]) -> Selection {
        Selection {
            basis: self.basis,
            indices: picks.iter().map(|&k| self.indices[k]).collect(),
            dsigma: picks.iter().map(|&k| self.dsigma[k]).collect(),
            deps_p: picks.iter().map(|&k| self.deps_p[k]).collect(),
            strain_scale: self.strain_scale,
        }
    }
}
