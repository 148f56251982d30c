//! Running a stage to equilibrium.

use crate::{Assembly, CellDim, CellError, Control, ServoStatus};
use dem_core::{Friction, Measures, Request, Stepper};

/// One stage of a loading programme: friction, controls and when to stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage<const K: usize = 3> {
    /// Friction of every contact during the stage.
    pub friction: Friction,
    /// Controls of the components (xx, yy, xy in the plane).
    pub controls: [Control; K],
    /// Step cap.
    pub max_steps: u64,
    /// Steps between equilibrium checks.
    pub check_interval: u64,
    /// Equilibrium: unbalanced-force ratio below this (and the servo on target).
    pub unbalanced_tol: f64,
    /// Steps that must pass before equilibrium may be declared (a ramp must
    /// finish first, for example).
    pub min_steps: u64,
}

/// Why a stage stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum StopReason {
    /// Equilibrium reached.
    Equilibrium,
    /// The step cap was hit first.
    StepCap,
    /// The servo made no progress for its stall window.
    Stalled,
    /// The caller's check asked to stop.
    Caller,
}

/// How a stage ended. A stage that missed equilibrium says so here; it never
/// passes silently.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageOutcome {
    /// Steps taken in the stage.
    pub steps: u64,
    /// Why it stopped.
    pub reason: StopReason,
    /// True for [`StopReason::Equilibrium`].
    pub converged: bool,
    /// Unbalanced-force ratio at the last check.
    pub unbalanced: Option<f64>,
    /// Largest relative stress error of the servo at the end.
    pub stress_error: f64,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopReason::Equilibrium => "reached equilibrium",
            StopReason::StepCap => "reached its step cap",
            StopReason::Stalled => "stalled (the servo made no progress)",
            StopReason::Caller => "was stopped by its caller",
        })
    }
}

impl std::fmt::Display for StageOutcome {
    /// In words: `reached its step cap after 2000 steps (unbalanced-force
    /// ratio 3.1e-4, stress error 2.0e-5 of the pressure)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let unbalanced = self
            .unbalanced
            .map_or_else(|| "not measured".to_owned(), |u| format!("{u:.2e}"));
        write!(
            f,
            "{} after {} steps (unbalanced-force ratio {unbalanced}, stress error {:.2e} of the pressure)",
            self.reason, self.steps, self.stress_error
        )
    }
}

impl<D: CellDim<K>, const K: usize> Assembly<D, K> {
    /// Set the friction of every contact, old and new.
    pub fn set_friction(&mut self, friction: Friction) {
        self.state.params.law.friction = friction;
    }

    /// Run `stage` until equilibrium, the step cap or a stall. `on_check`
    /// sees the assembly and the measures at every check and may stop the
    /// stage by returning `false`.
    pub fn run_stage(
        &mut self,
        stepper: &mut Stepper<D>,
        stage: &Stage<K>,
        mut on_check: impl FnMut(&Assembly<D, K>, &Measures<D>) -> bool,
    ) -> Result<StageOutcome, CellError> {
        self.set_friction(stage.friction);
        self.servo.set_controls(stage.controls);
        let interval = stage.check_interval.max(1);
        let mut unbalanced = None;
        for n in 1..=stage.max_steps {
            let check = n % interval == 0 || n == stage.max_steps;
            let request = if check {
                Request {
                    balance: true,
                    ..Request::NONE
                }
            } else {
                Request::NONE
            };
            let m = self.step(stepper, request)?;
            if !check {
                continue;
            }
            unbalanced = m.unbalanced();
            let outcome = |reason| StageOutcome {
                steps: n,
                reason,
                converged: reason == StopReason::Equilibrium,
                unbalanced,
                stress_error: self.servo.error(),
            };
            if !on_check(self, &m) {
                return Ok(outcome(StopReason::Caller));
            }
            if n >= stage.min_steps && self.in_equilibrium(&m, stage.unbalanced_tol) == Some(true) {
                return Ok(outcome(StopReason::Equilibrium));
            }
            if self.servo.status() == ServoStatus::Stalled {
                return Ok(outcome(StopReason::Stalled));
            }
        }
        Ok(StageOutcome {
            steps: stage.max_steps,
            reason: StopReason::StepCap,
            converged: false,
            unbalanced,
            stress_error: self.servo.error(),
        })
    }
}
