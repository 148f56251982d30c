//! Mixed stress / strain-rate control of the cell.
//!
//! Each of the `K` independent components of the cell's strain rate (xx,
//! yy, xy in the plane; xx, yy, zz, yz, xz, xy in space) is either
//! prescribed ([`Control::StrainRate`]) or driven so that the matching
//! stress component follows a target ([`Control::Stress`]). Values of the
//! shear components are *tensor* components (`σxy`, `ε̇xy`), not Mandel
//! ones.
//!
//! The law, every step: with the stress error `e = τ − σ` of the controlled
//! components, the affine stiffness `K` of the contact network (Mandel form,
//! refreshed every `stiffness_interval` steps) and the prescribed rates
//! `D_R`, choose `D_S` so that the affine response closes a fraction `gain`
//! of the error in this step:
//! `K_SS·D_S·dt = gain·e_S − K_SR·D_R·dt`, then clamp every component to
//! `±max_rate`. Since affine stiffness bounds the real one from above, the
//! servo approaches a target from one side, without ringing.

use crate::dim::{Stiffness, Tensor};
use bincode::{Decode, Encode};
use nalgebra::SVector;
use plasticity::{Sym2, Sym3};

/// A stress target that may move in time.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, serde::Serialize, serde::Deserialize)]
pub enum Target {
    /// A fixed value.
    Fixed(f64),
    /// Linear from `from` (at step `start`) to `to` (at `start + steps`), then held.
    Ramp {
        /// Value at `start`.
        from: f64,
        /// Value from `start + steps` on.
        to: f64,
        /// First step of the ramp.
        start: u64,
        /// Length of the ramp in steps.
        steps: u64,
    },
    /// Hold the mean pressure `p`: the target of this normal component is
    /// `−N·p` less the other normal components as measured (in the plane
    /// `−2p − σ_other`). Only for normal components.
    Pressure(f64),
    /// From `from` to `to` along half a cosine period,
    /// `from + (to − from)·(1 − cos πs)/2` with `s = (step − start)/steps`,
    /// then held: the same end points as [`Target::Ramp`], but the target's
    /// rate starts and ends at zero instead of jumping, so the cell is not
    /// struck at either end.
    CosineRamp {
        /// Value at `start`.
        from: f64,
        /// Value from `start + steps` on.
        to: f64,
        /// First step of the ramp.
        start: u64,
        /// Length of the ramp in steps.
        steps: u64,
    },
    /// Hold the mean pressure `p` and the Lode parameter
    /// `b = (σ2 − σ3)/(σ1 − σ3)` (compression magnitudes) about the major
    /// stress `σ1`, the last normal component as measured (`σzz` in space):
    /// the first normal component is the intermediate stress
    /// `σ2 = σ3 + b(σ1 − σ3)`, the second the minor one
    /// `σ3 = (3p − (1 + b)σ1)/(2 − b)`. Only for those two, in space.
    Lode {
        /// Mean pressure.
        p: f64,
        /// Lode parameter in `[0, 1]`.
        b: f64,
    },
}

/// How far a ramp of `steps` steps from `start` has gone at `step`: 0 up to
/// `start`, 1 from `start + steps` on, linear in between.
fn ramp_progress(step: u64, start: u64, steps: u64) -> f64 {
    if step >= start.saturating_add(steps) {
        1.0
    } else if step <= start {
        0.0
    } else {
        (step - start) as f64 / steps as f64
    }
}

impl Target {
    /// The target at `step`, given the measured stress.
    pub fn value<S: Tensor<K>, const K: usize>(
        &self,
        step: u64,
        component: usize,
        sigma: &S,
    ) -> f64 {
        match *self {
            Target::Fixed(v) => v,
            Target::Ramp {
                from,
                to,
                start,
                steps,
            } => {
                let s = ramp_progress(step, start, steps);
                // The end point exactly, whatever the rounding in between.
                if s >= 1.0 { to } else { from + (to - from) * s }
            }
            Target::CosineRamp {
                from,
                to,
                start,
                steps,
            } => {
                let s = ramp_progress(step, start, steps);
                if s >= 1.0 {
                    to
                } else {
                    from + (to - from) * 0.5 * (1.0 - (std::f64::consts::PI * s).cos())
                }
            }
            Target::Pressure(p) => -(S::NORMALS as f64) * p - sigma.other_normals(component),
            Target::Lode { p, b } => {
                let major = -sigma.components()[S::NORMALS - 1];
                let minor = (3.0 * p - (1.0 + b) * major) / (2.0 - b);
                if component == 0 {
                    -(minor + b * (major - minor))
                } else {
                    -minor
                }
            }
        }
    }

    /// The value the target settles at (for tolerances and reports).
    pub fn final_value<S: Tensor<K>, const K: usize>(&self, component: usize, sigma: &S) -> f64 {
        match *self {
            Target::Ramp { to, .. } | Target::CosineRamp { to, .. } => to,
            t => t.value(u64::MAX, component, sigma),
        }
    }
}

/// How one strain-rate component is set.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, serde::Serialize, serde::Deserialize)]
pub enum Control {
    /// Prescribed strain rate (tensor component).
    StrainRate(f64),
    /// Driven to follow a stress target (tensor component).
    Stress(Target),
}

/// Servo gains, caps and tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Encode, Decode, serde::Serialize, serde::Deserialize)]
pub struct ServoConfig {
    /// Fraction of the stress error the affine response closes per step (0, 1].
    pub gain: f64,
    /// Largest strain-rate component a stress-controlled component may take.
    pub max_rate: f64,
    /// Steps between refreshes of the affine stiffness estimate.
    pub stiffness_interval: u64,
    /// Stiffness added to the estimate's diagonal so that a packing with no
    /// contacts is still driven (at the rate cap).
    pub stiffness_floor: f64,
    /// A stress-controlled component is on target when its error is at most
    /// `stress_tol` times the pressure.
    pub stress_tol: f64,
    /// Steps without a 0.1 % improvement of the largest relative error after
    /// which the servo reports [`ServoStatus::Stalled`].
    pub stall_steps: u64,
}

/// What the servo can say about its targets.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Encode, Decode, serde::Serialize, serde::Deserialize,
)]
pub enum ServoStatus {
    /// Not (yet) on target, error still decreasing.
    Converging,
    /// Every stress-controlled component within tolerance (also the status
    /// when nothing is stress controlled).
    Reached,
    /// No progress for `stall_steps` steps.
    Stalled,
}

/// The servo of `K` components (3 in the plane, 6 in space): controls,
/// configuration and its running estimates.
#[derive(Debug, Clone, PartialEq)]
pub struct Servo<const K: usize = 3> {
    /// Controls of the components (xx, yy, xy in the plane).
    pub controls: [Control; K],
    /// Gains, caps, tolerances.
    pub config: ServoConfig,
    stiffness: [[f64; K]; K],
    stiffness_at: Option<u64>,
    /// Last measured stress (tensor components).
    stress: [f64; K],
    /// Asymmetry of the last measured stress.
    asymmetry: f64,
    /// Largest error of a controlled component relative to the pressure.
    error: f64,
    best_error: f64,
    best_at: u64,
    status: ServoStatus,
    measured: bool,
}

dem_core::codec!([const K: usize] Servo<K> {
    controls: [Control; K],
    config: ServoConfig,
    stiffness: [[f64; K]; K],
    stiffness_at: Option<u64>,
    stress: [f64; K],
    asymmetry: f64,
    error: f64,
    best_error: f64,
    best_at: u64,
    status: ServoStatus,
    measured: bool,
});

impl Servo {
    /// Last measured stress, if the stress has been measured.
    pub fn stress(&self) -> Option<Sym2> {
        self.measured_stress()
    }
}

impl Servo<6> {
    /// Last measured stress, if the stress has been measured.
    pub fn stress(&self) -> Option<Sym3> {
        self.measured_stress()
    }
}

impl<const K: usize> Servo<K> {
    /// A servo with the given controls.
    pub fn new(controls: [Control; K], config: ServoConfig) -> Servo<K> {
        Servo {
            controls,
            config,
            stiffness: [[0.0; K]; K],
            stiffness_at: None,
            stress: [0.0; K],
            asymmetry: 0.0,
            error: f64::INFINITY,
            best_error: f64::INFINITY,
            best_at: 0,
            status: ServoStatus::Converging,
            measured: false,
        }
    }

    /// Replace the controls (a new stage); progress tracking restarts.
    pub fn set_controls(&mut self, controls: [Control; K]) {
        self.controls = controls;
        self.best_error = f64::INFINITY;
        self.error = f64::INFINITY;
        self.status = ServoStatus::Converging;
        self.stiffness_at = None;
    }

    /// True when some component is stress controlled (the stress must then
    /// be measured every step).
    pub fn needs_stress(&self) -> bool {
        self.controls
            .iter()
            .any(|c| matches!(c, Control::Stress(_)))
    }

    /// True when the stiffness estimate is due at `step`.
    pub fn stiffness_due(&self, step: u64) -> bool {
        match self.stiffness_at {
            None => true,
            Some(at) => step >= at + self.config.stiffness_interval.max(1),
        }
    }

    /// Store a fresh stiffness estimate made at `step`.
    pub fn set_stiffness(&mut self, k: &Stiffness<K>, step: u64) {
        for i in 0..K {
            for j in 0..K {
                self.stiffness[i][j] = k[(i, j)];
            }
        }
        self.stiffness_at = Some(step);
    }

    /// Last measured stress, if the stress has been measured.
    pub fn measured_stress<S: Tensor<K>>(&self) -> Option<S> {
        self.measured.then(|| S::from_components(self.stress))
    }

    /// Asymmetry of the last measured stress.
    pub fn asymmetry(&self) -> f64 {
        self.asymmetry
    }

    /// Status after the last update.
    pub fn status(&self) -> ServoStatus {
        self.status
    }

    /// Largest error of a controlled component relative to the pressure.
    pub fn error(&self) -> f64 {
        self.error
    }

    /// The strain rate of this step from the measured stress (or `None`
    /// where nothing is stress controlled), updating status.
    pub fn update<S: Tensor<K>>(&mut self, step: u64, sigma: Option<(S, f64)>, dt: f64) -> S {
        let rates = |c: &Control| match *c {
            Control::StrainRate(r) => r,
            Control::Stress(_) => 0.0,
        };
        let Some((sigma, asym)) = sigma else {
            self.status = ServoStatus::Reached;
            self.error = 0.0;
            return S::from_components(self.controls.map(|c| rates(&c)));
        };
        let comps = sigma.components();
        self.stress = comps;
        self.asymmetry = asym;
        self.measured = true;
        let mut err = [0.0; K];
        let mut prescribed = [0.0; K];
        let mut controlled = [false; K];
        let mut scale: f64 = sigma.pressure().abs();
        for (i, c) in self.controls.iter().enumerate() {
            match *c {
                Control::StrainRate(r) => prescribed[i] = r,
                Control::Stress(t) => {
                    controlled[i] = true;
                    err[i] = t.value(step, i, &sigma) - comps[i];
                    if i < S::NORMALS {
                        scale = scale.max(0.5 * t.final_value(i, &sigma).abs());
                    }
                }
            }
        }
        let scale = scale.max(f64::MIN_POSITIVE);
        let e = S::from_components(err).to_mandel();
        let d_r = S::from_components(prescribed).to_mandel();
        let mut k = Stiffness::<K>::from_fn(|i, j| self.stiffness[i][j]);
        for i in 0..K {
            k[(i, i)] += self.config.stiffness_floor;
        }
        // Reduced system on the controlled components: rows and columns of
        // the others replaced by identity with a zero right-hand side.
        let rhs_full = e * self.config.gain / dt - k * d_r;
        let mut a = Stiffness::<K>::identity();
        let mut rhs = SVector::<f64, K>::zeros();
        for i in 0..K {
            if controlled[i] {
                rhs[i] = rhs_full[i];
                for j in 0..K {
                    a[(i, j)] = if controlled[j] { k[(i, j)] } else { 0.0 };
                }
            }
        }
        let d_s = S::solve(a, &rhs).unwrap_or_else(SVector::zeros);
        let mut d = d_r;
        for i in 0..K {
            if controlled[i] {
                d[i] = d_s[i];
            }
        }
        let mut d = S::from_mandel(&d).components();
        let cap = self.config.max_rate;
        for (i, &is) in controlled.iter().enumerate() {
            if is {
                d[i] = d[i].clamp(-cap, cap);
            }
        }
        let d = S::from_components(d);
        // Status.
        let rel = err
            .iter()
            .zip(controlled)
            .filter(|(_, c)| *c)
            .map(|(v, _)| v.abs() / scale)
            .fold(0.0, f64::max);
        self.error = rel;
        if rel < self.best_error * (1.0 - 1e-3) {
            self.best_error = rel;
            self.best_at = step;
        }
        self.status = if rel <= self.config.stress_tol {
            ServoStatus::Reached
        } else if step > self.best_at + self.config.stall_steps {
            ServoStatus::Stalled
        } else {
            ServoStatus::Converging
        };
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    fn config() -> ServoConfig {
        ServoConfig {
            gain: 0.5,
            max_rate: 1.0,
            stiffness_interval: 10,
            stiffness_floor: 0.0,
            stress_tol: 1e-6,
            stall_steps: 1000,
        }
    }

    /// A linear elastic "material" with stiffness K: the servo must reach
    /// mixed targets in all three components.
    #[test]
    fn reaches_mixed_targets_on_a_linear_material() {
        let k = Matrix3::new(3.0, 1.0, 0.2, 1.0, 2.0, -0.1, 0.2, -0.1, 1.5);
        let mut servo = Servo::new(
            [
                Control::Stress(Target::Fixed(-0.5)),
                Control::StrainRate(-1e-3),
                Control::Stress(Target::Fixed(0.05)),
            ],
            config(),
        );
        servo.set_stiffness(&(k * 0.5), 0); // underestimate: still converges
        let mut eps = Vector3::zeros();
        let dt = 0.01;
        for step in 0..5000 {
            let sigma: Sym2 = Tensor::from_mandel(&(k * eps));
            let d = servo.update(step, Some((sigma, 0.0)), dt);
            eps += d.to_mandel() * dt;
            assert!((d.yy + 1e-3).abs() < 1e-15, "prescribed rate kept");
        }
        let sigma: Sym2 = Tensor::from_mandel(&(k * eps));
        assert!((sigma.xx + 0.5).abs() < 1e-6, "{sigma:?}");
        assert!((sigma.xy - 0.05).abs() < 1e-6, "{sigma:?}");
    }

    #[test]
    fn ramps_and_pressure_targets() {
        let r = Target::Ramp {
            from: 1.0,
            to: 3.0,
            start: 10,
            steps: 4,
        };
        let s = Sym2::ZERO;
        assert_eq!(r.value(0, 0, &s), 1.0);
        assert_eq!(r.value(12, 0, &s), 2.0);
        assert_eq!(r.value(99, 0, &s), 3.0);
        let c = Target::CosineRamp {
            from: 1.0,
            to: 3.0,
            start: 10,
            steps: 4,
        };
        assert_eq!(c.value(0, 0, &s), 1.0);
        assert_eq!(c.value(10, 0, &s), 1.0);
        // Half way the two shapes agree; a quarter in, the cosine lags.
        assert!((c.value(12, 0, &s) - 2.0).abs() < 1e-15);
        assert!((c.value(11, 0, &s) - (2.0 - 2f64.sqrt() / 2.0)).abs() < 1e-15);
        assert!(c.value(11, 0, &s) < r.value(11, 0, &s));
        assert_eq!(c.value(14, 0, &s), 3.0);
        assert_eq!(c.final_value(0, &s), 3.0);
        // A ramp of no length is a step.
        let step = Target::CosineRamp {
            from: 1.0,
            to: 3.0,
            start: 10,
            steps: 0,
        };
        assert_eq!(step.value(9, 0, &s), 1.0);
        assert_eq!(step.value(10, 0, &s), 3.0);
        let p = Target::Pressure(2.0);
        let sig = Sym2::new(-1.0, -3.5, 0.0);
        assert_eq!(p.value(0, 0, &sig), -0.5);
        assert_eq!(p.value(0, 1, &sig), -3.0);
    }

    #[test]
    fn rate_cap_holds_and_stall_is_reported() {
        let mut cfg = config();
        cfg.max_rate = 1e-4;
        cfg.stall_steps = 50;
        cfg.stiffness_floor = 1.0;
        let mut servo = Servo::new(
            [
                Control::Stress(Target::Fixed(-1.0)),
                Control::Stress(Target::Fixed(-1.0)),
                Control::StrainRate(0.0),
            ],
            cfg,
        );
        // A "material" that never responds: stress stays zero.
        let mut status = ServoStatus::Converging;
        for step in 0..200 {
            let d = servo.update(step, Some((Sym2::ZERO, 0.0)), 0.01);
            assert!(d.xx.abs() <= 1e-4 && d.yy.abs() <= 1e-4);
            status = servo.status();
        }
        assert_eq!(status, ServoStatus::Stalled);
    }
}
