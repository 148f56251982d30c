//! Scenes: every parameter of a study, read from TOML and validated.
//!
//! Units: lengths in any unit `ℓ`, the contact modulus `E` in force per
//! length (2D, per unit thickness), density in mass per area. Stresses are
//! set as multiples of `k̄ = E·r̄` and rates as inertial numbers, so a scene is
//! independent of the unit choice.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The embedded scenes, by name.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("quick", include_str!("../../../data/scenes/quick.toml")),
    ("default", include_str!("../../../data/scenes/default.toml")),
    ("paper", include_str!("../../../data/scenes/paper.toml")),
];

/// Why a scene could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("scene file {path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        error: std::io::Error,
    },
    /// The TOML is malformed or has an unknown key (the message names the
    /// line, column and key).
    #[error("scene {origin}: {message}")]
    Parse {
        /// File or embedded name.
        origin: String,
        /// The parser's message, with line and key.
        message: String,
    },
    /// A value is out of range.
    #[error("scene {origin}: invalid `{field}`: {reason}")]
    Invalid {
        /// File or embedded name.
        origin: String,
        /// Dotted name of the field.
        field: String,
        /// Why.
        reason: String,
    },
    /// No embedded scene of that name and no such file.
    #[error("no scene named `{0}`: give one of quick, default, paper or a path to a .toml file")]
    Unknown(String),
}

/// A whole study's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name of the scene (the default output folder is `runs/<name>`).
    pub name: String,
    /// Seed of the random packing.
    #[serde(default = "defaults::seed")]
    pub seed: u64,
    /// The discs.
    #[serde(default)]
    pub packing: Packing,
    /// The contact law.
    #[serde(default)]
    pub contact: Contact,
    /// Friction per stage.
    #[serde(default)]
    pub friction: Frictions,
    /// Time integration.
    #[serde(default)]
    pub integration: Integration,
    /// Servo control.
    #[serde(default)]
    pub servo: ServoScene,
    /// Isotropic compaction.
    #[serde(default)]
    pub compaction: Compaction,
    /// Isobaric deviatoric loading and stored states.
    #[serde(default)]
    pub loading: Loading,
    /// Stress probes.
    #[serde(default)]
    pub probes: Probes,
    /// The rotation of the principal stress axes from stored states.
    #[serde(default)]
    pub rotation: Rotation,
    /// What the report writes.
    #[serde(default)]
    pub report: ReportScene,
    /// Options of the calibration (bootstrap resamples, seed, confidence,
    /// …), read by the fitting stage, which checks them when the scene is
    /// loaded.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub fit: toml::Table,
}

/// The discs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Packing {
    /// Number of discs.
    pub n: usize,
    /// Smallest radius.
    pub r_min: f64,
    /// Largest radius (SPEC: `r_max/r_min = 2`).
    pub r_max: f64,
    /// Areal density `ρ`.
    pub density: f64,
    /// Solid fraction of the initial random placement (at most about 0.5).
    pub loose_fraction: f64,
}

/// The contact law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    /// Contact modulus `E`: `k_n = E·2r1r2/(r1+r2)`.
    pub young: f64,
    /// `k_t/k_n`.
    pub stiffness_ratio: f64,
}

/// A friction coefficient, or sliding suppressed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Mu {
    /// A coefficient `μ ≥ 0`.
    Value(f64),
    /// `"no-sliding"`: `μ = ∞`.
    Named(MuName),
}

/// Named friction values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MuName {
    /// Sliding suppressed.
    NoSliding,
}

impl Mu {
    /// The engine's friction.
    pub fn friction(&self) -> Option<dem_core::Friction> {
        match *self {
            Mu::Value(v) => dem_core::Friction::from_mu(v),
            Mu::Named(MuName::NoSliding) => Some(dem_core::Friction::NoSliding),
        }
    }
}

/// Friction of each stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Frictions {
    /// During isotropic compaction (0 for a dense state).
    pub compaction: Mu,
    /// During deviatoric loading and (total) probes.
    pub shearing: Mu,
    /// During elastic twins of probes (`"no-sliding"`, or a large value).
    pub elastic: Mu,
}

/// Time integration and neighbour search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Integration {
    /// Cundall local damping factor.
    pub damping: f64,
    /// Time step as a fraction of `sqrt(m_min/k_max)`.
    pub dt_safety: f64,
    /// Verlet skin as a fraction of the mean radius.
    pub skin: f64,
}

/// Servo control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoScene {
    /// Fraction of the stress error closed per step by the affine response.
    pub gain: f64,
    /// Steps between refreshes of the stiffness estimate.
    pub stiffness_interval: u64,
    /// Cap of a stress-controlled strain rate, as an inertial number
    /// `I = ε̇·d̄·sqrt(ρ/p0)`, during compaction.
    pub max_inertial_compaction: f64,
    /// The same cap during loading, stored states and probes.
    pub max_inertial: f64,
    /// Steps without progress after which the servo reports a stall.
    pub stall_steps: u64,
}

/// Isotropic compaction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Compaction {
    /// Confining pressure `p0/k̄`.
    pub pressure_kbar: f64,
    /// Equilibrium tolerance on the unbalanced-force ratio.
    pub unbalanced_tol: f64,
    /// Stress tolerance relative to the pressure.
    pub stress_tol: f64,
    /// Step cap.
    pub max_steps: u64,
    /// Steps between equilibrium checks.
    pub check_interval: u64,
}

/// Isobaric deviatoric loading and stored states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Loading {
    /// Loading rate as the inertial number `I = ε̇·d̄·sqrt(ρ/p0)`.
    pub inertial_number: f64,
    /// Stress ratios `η = q/p` at which states are stored.
    pub stored_ratios: Vec<f64>,
    /// Stop loading at this axial strain if the last ratio is not reached.
    pub max_axial_strain: f64,
    /// Steps between rows of the loading curve.
    pub record_interval: u64,
    /// Stored states: unbalanced-force tolerance.
    pub unbalanced_tol: f64,
    /// Stored states: stress tolerance relative to the pressure.
    pub stress_tol: f64,
    /// Stored states: step cap of the stage that brings the stress exactly
    /// to the stored ratio.
    pub max_steps: u64,
    /// Steps between rolling checkpoints of the loading (resume points).
    pub checkpoint_interval: u64,
    /// Stop after the loading curve: store and probe no state.
    pub curve_only: bool,
}

/// Stress probes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Probes {
    /// Rings of directions at elevations `0, 90/rings, …` degrees.
    pub rings: usize,
    /// Directions per ring.
    pub per_ring: usize,
    /// Add the pure out-of-plane pole (`φ = 90°`).
    pub pole: bool,
    /// Probe the whole sphere (negative elevations and the lower pole too).
    pub full_sphere: bool,
    /// Probe radius `Δσ/p`.
    pub size: f64,
    /// Steps of the linear ramp of the stress target.
    pub ramp_steps: u64,
    /// Step cap of one probe.
    pub max_steps: u64,
    /// Steps between equilibrium checks.
    pub check_interval: u64,
    /// Equilibrium: unbalanced-force tolerance.
    pub unbalanced_tol: f64,
    /// Equilibrium: stress tolerance relative to the pressure.
    pub stress_tol: f64,
    /// Give each probe its elastic response (without it plastic strains are
    /// unknown and the study does not fit).
    pub elastic_twin: bool,
    /// How the elastic response is found: `"dynamic"` runs a twin of each
    /// probe with sliding suppressed; `"static"` applies the state's elastic
    /// compliance, from one sparse solve of its contact network, to the
    /// probe's achieved stress increment.
    pub elastic: ElasticMethod,
    /// Run a null probe (dσ = 0) per state to measure drift.
    pub null_probe: bool,
    /// Directions probed also at twice the size (first-order homogeneity).
    pub homogeneity_directions: usize,
    /// Probe only these states (names, `iso` included); empty for all stored
    /// states.
    pub states: Vec<String>,
    /// Probe only these direction indices; empty for all.
    pub directions: Vec<usize>,
}

/// The fastest loading rate (inertial number) whose stored states give K1,
/// K2 and M̂1 within 3 % of those of a ten times slower loading, measured
/// at 4,000 discs over three packings (`data/tradeoff/loading-rate.toml`).
pub const QUASI_STATIC_LOADING: f64 = 1e-5;

/// How the elastic response of a probe is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ElasticMethod {
    /// A twin run of each probe with sliding suppressed.
    #[default]
    Dynamic,
    /// The state's static elastic compliance applied to the achieved `dσ`.
    Static,
}

/// The rotation of the principal stress axes at constant `p` and `q`, from
/// stored states, under full stress control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Rotation {
    /// Run the rotation as a stage of `study` (`noncoax rotate` runs it
    /// whatever this says).
    pub enabled: bool,
    /// Rotate only these stored states; empty for all.
    pub states: Vec<String>,
    /// Rate as an inertial number `I`: the stress moves along its circle at
    /// `|dσ/dt| = k̄·ε̇(I)`, with `ε̇(I)` the strain rate of `I` at `p0`.
    pub inertial_number: f64,
    /// Angle of the principal axes at the end of the rotation (degrees,
    /// counter-clockwise).
    pub final_angle_deg: f64,
    /// Turn back to 0° after the final angle.
    pub back: bool,
    /// Largest angle of one linear ramp of the stress targets, and between
    /// recorded rows (degrees).
    pub step_deg: f64,
    /// Rows between checkpoints (resume points).
    pub checkpoint_rows: usize,
}

/// What the report writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportScene {
    /// Draw the figures (PNG and SVG).
    pub figures: bool,
    /// Write the VTK files of the stored states.
    pub vtk: bool,
}

impl Default for ReportScene {
    fn default() -> Self {
        ReportScene {
            figures: true,
            vtk: true,
        }
    }
}

mod defaults {
    pub fn seed() -> u64 {
        1
    }
}

impl Default for Packing {
    fn default() -> Self {
        Packing {
            n: 1000,
            r_min: 0.5,
            r_max: 1.0,
            density: 1.0,
            loose_fraction: 0.4,
        }
    }
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            young: 1.0,
            stiffness_ratio: 1.0,
        }
    }
}

impl Default for Frictions {
    fn default() -> Self {
        Frictions {
            compaction: Mu::Value(0.0),
            shearing: Mu::Value(0.577),
            elastic: Mu::Named(MuName::NoSliding),
        }
    }
}

impl Default for Integration {
    fn default() -> Self {
        Integration {
            damping: 0.2,
            dt_safety: 0.15,
            skin: 0.1,
        }
    }
}

impl Default for ServoScene {
    fn default() -> Self {
        ServoScene {
            gain: 0.3,
            stiffness_interval: 20,
            max_inertial_compaction: 1e-2,
            max_inertial: 1e-3,
            stall_steps: 200_000,
        }
    }
}

impl Default for Compaction {
    fn default() -> Self {
        Compaction {
            pressure_kbar: 5e-3,
            unbalanced_tol: 1e-4,
            stress_tol: 1e-4,
            max_steps: 2_000_000,
            check_interval: 100,
        }
    }
}

impl Default for Loading {
    fn default() -> Self {
        Loading {
            inertial_number: 1e-4,
            stored_ratios: vec![0.15, 0.30, 0.40],
            max_axial_strain: 0.2,
            record_interval: 500,
            unbalanced_tol: 1e-4,
            stress_tol: 1e-4,
            max_steps: 1_000_000,
            checkpoint_interval: 200_000,
            curve_only: false,
        }
    }
}

impl Default for Rotation {
    fn default() -> Self {
        Rotation {
            enabled: false,
            states: Vec::new(),
            inertial_number: 1e-5,
            final_angle_deg: 90.0,
            back: false,
            step_deg: 1.0,
            checkpoint_rows: 10,
        }
    }
}

impl Default for Probes {
    fn default() -> Self {
        Probes {
            rings: 6,
            per_ring: 25,
            pole: true,
            full_sphere: false,
            size: 1e-2,
            ramp_steps: 2000,
            max_steps: 100_000,
            check_interval: 100,
            unbalanced_tol: 1e-4,
            stress_tol: 2e-4,
            elastic_twin: true,
            elastic: ElasticMethod::Dynamic,
            null_probe: true,
            homogeneity_directions: 4,
            states: Vec::new(),
            directions: Vec::new(),
        }
    }
}

impl Scene {
    /// Parse and validate a scene from TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Parse {
            origin: origin.to_owned(),
            message: e.to_string(),
        })?;
        scene.validate(origin)?;
        Ok(scene)
    }

    /// An embedded scene by name, or a TOML file by path.
    pub fn resolve(name_or_path: &str) -> Result<Scene, SceneError> {
        if let Some((_, text)) = EMBEDDED.iter().find(|(n, _)| *n == name_or_path) {
            return Scene::from_toml(text, &format!("`{name_or_path}` (embedded)"));
        }
        let path = Path::new(name_or_path);
        if path.exists() || name_or_path.ends_with(".toml") {
            let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
                path: name_or_path.to_owned(),
                error: source,
            })?;
            return Scene::from_toml(&text, name_or_path);
        }
        Err(SceneError::Unknown(name_or_path.to_owned()))
    }

    /// The text of an embedded scene.
    pub fn embedded_text(name: &str) -> Option<&'static str> {
        EMBEDDED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
    }

    /// The scene as TOML with every default filled in.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a scene always serialises")
    }

    /// Mean radius of the radius distribution (uniform in `[r_min, r_max]`).
    pub fn mean_radius(&self) -> f64 {
        0.5 * (self.packing.r_min + self.packing.r_max)
    }

    /// The study probes stored states (the scene does not ask for the
    /// loading curve only).
    pub fn has_probes(&self) -> bool {
        !self.loading.curve_only
    }

    /// The study fits its probes: it probes, with elastic twins (without
    /// them plastic strains are unknown).
    pub fn has_fits(&self) -> bool {
        self.has_probes() && self.probes.elastic_twin
    }

    /// The probes run elastic twins (dynamic elastic responses).
    pub fn runs_twins(&self) -> bool {
        self.probes.elastic_twin && self.probes.elastic == ElasticMethod::Dynamic
    }

    /// The fastest loading, as an inertial number, whose stored states are
    /// in the quasi-static limit at this disc count: [`QUASI_STATIC_LOADING`]
    /// measured at 4,000 discs, scaled by `√(4000/n)` so that the strain
    /// loaded during one stress-wave crossing of the cell (whose width grows
    /// as `√n`) stays the same.
    pub fn quasi_static_loading(&self) -> f64 {
        QUASI_STATIC_LOADING * (4000.0 / self.packing.n.max(1) as f64).sqrt().min(1.0)
    }

    /// A warning when the loading is faster than [`Scene::quasi_static_loading`]:
    /// its stored states are not in the quasi-static limit, and their plastic
    /// compliances come out low.
    pub fn loading_rate_warning(&self) -> Option<String> {
        let limit = self.quasi_static_loading();
        (self.has_probes() && self.loading.inertial_number > 1.01 * limit).then(|| {
            format!(
                "loading.inertial_number = {} is faster than the quasi-static limit {limit:.1e} for {} discs: the stored states' plastic compliances come out low (by a quarter to a third at 1e-4 and 4,000 discs; docs/tradeoff.md, \"Loading rate\")",
                self.loading.inertial_number, self.packing.n
            )
        })
    }

    /// The stiffness scale `k̄ = E·r̄`.
    pub fn kbar(&self) -> f64 {
        self.contact.young * self.mean_radius()
    }

    /// The confining pressure `p0`.
    pub fn p0(&self) -> f64 {
        self.compaction.pressure_kbar * self.kbar()
    }

    /// Strain rate of an inertial number `I` at the confining pressure:
    /// `ε̇ = I/(d̄·sqrt(ρ/p0))`.
    pub fn strain_rate(&self, inertial: f64) -> f64 {
        inertial / (2.0 * self.mean_radius() * (self.packing.density / self.p0()).sqrt())
    }

    /// Check every value; the error names the first bad field.
    pub fn validate(&self, origin: &str) -> Result<(), SceneError> {
        let bad = |field: &str, reason: String| SceneError::Invalid {
            origin: origin.to_owned(),
            field: field.to_owned(),
            reason,
        };
        let finite_pos = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("must be positive and finite, got {v}")))
            }
        };
        let fraction = |field: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(bad(field, format!("must be in [{lo}, {hi}], got {v}")))
            }
        };
        let at_least = |field: &str, v: u64, lo: u64| {
            if v >= lo {
                Ok(())
            } else {
                Err(bad(field, format!("must be at least {lo}, got {v}")))
            }
        };
        if self.name.trim().is_empty()
            || self
                .name
                .chars()
                .any(|c| !(c.is_ascii_alphanumeric() || c == '-' || c == '_'))
        {
            return Err(bad(
                "name",
                format!("must be letters, digits, '-' or '_', got {:?}", self.name),
            ));
        }
        let p = &self.packing;
        if p.n < 2 {
            return Err(bad(
                "packing.n",
                format!("need at least 2 discs, got {}", p.n),
            ));
        }
        finite_pos("packing.r_min", p.r_min)?;
        finite_pos("packing.r_max", p.r_max)?;
        if p.r_max < p.r_min {
            return Err(bad(
                "packing.r_max",
                format!("must be at least r_min = {}, got {}", p.r_min, p.r_max),
            ));
        }
        finite_pos("packing.density", p.density)?;
        fraction("packing.loose_fraction", p.loose_fraction, 0.01, 0.6)?;
        finite_pos("contact.young", self.contact.young)?;
        if !(self.contact.stiffness_ratio.is_finite() && self.contact.stiffness_ratio >= 0.0) {
            return Err(bad(
                "contact.stiffness_ratio",
                format!(
                    "must be finite and non-negative, got {}",
                    self.contact.stiffness_ratio
                ),
            ));
        }
        for (field, mu) in [
            ("friction.compaction", self.friction.compaction),
            ("friction.shearing", self.friction.shearing),
            ("friction.elastic", self.friction.elastic),
        ] {
            if mu.friction().is_none() {
                return Err(bad(
                    field,
                    format!("must be a coefficient ≥ 0 or \"no-sliding\", got {mu:?}"),
                ));
            }
        }
        let i = &self.integration;
        fraction("integration.damping", i.damping, 0.0, 0.99)?;
        fraction("integration.dt_safety", i.dt_safety, 1e-4, 0.5)?;
        fraction("integration.skin", i.skin, 1e-3, 2.0)?;
        let s = &self.servo;
        fraction("servo.gain", s.gain, 1e-6, 1.0)?;
        at_least("servo.stiffness_interval", s.stiffness_interval, 1)?;
        fraction(
            "servo.max_inertial_compaction",
            s.max_inertial_compaction,
            1e-9,
            1.0,
        )?;
        fraction("servo.max_inertial", s.max_inertial, 1e-9, 1.0)?;
        at_least("servo.stall_steps", s.stall_steps, 100)?;
        let c = &self.compaction;
        fraction("compaction.pressure_kbar", c.pressure_kbar, 1e-8, 0.1)?;
        fraction("compaction.unbalanced_tol", c.unbalanced_tol, 1e-12, 1.0)?;
        fraction("compaction.stress_tol", c.stress_tol, 1e-12, 0.5)?;
        at_least("compaction.max_steps", c.max_steps, 1)?;
        at_least("compaction.check_interval", c.check_interval, 1)?;
        let l = &self.loading;
        fraction("loading.inertial_number", l.inertial_number, 1e-9, 1.0)?;
        if l.inertial_number >= s.max_inertial {
            return Err(bad(
                "loading.inertial_number",
                format!(
                    "must be below servo.max_inertial = {} so that the servo can hold p",
                    s.max_inertial
                ),
            ));
        }
        let mut last = 0.0;
        for (k, &eta) in l.stored_ratios.iter().enumerate() {
            if !(eta.is_finite() && eta > last && eta < 1.0) {
                return Err(bad(
                    &format!("loading.stored_ratios[{k}]"),
                    format!(
                        "ratios must increase, each in (0, 1) (η = sin φ_mob), got {eta} after {last}"
                    ),
                ));
            }
            last = eta;
        }
        fraction("loading.max_axial_strain", l.max_axial_strain, 1e-6, 0.5)?;
        at_least("loading.record_interval", l.record_interval, 1)?;
        fraction("loading.unbalanced_tol", l.unbalanced_tol, 1e-12, 1.0)?;
        fraction("loading.stress_tol", l.stress_tol, 1e-12, 0.5)?;
        at_least("loading.max_steps", l.max_steps, 1)?;
        at_least("loading.checkpoint_interval", l.checkpoint_interval, 1)?;
        let pr = &self.probes;
        at_least("probes.rings", pr.rings as u64, 1)?;
        at_least("probes.per_ring", pr.per_ring as u64, 1)?;
        fraction("probes.size", pr.size, 1e-8, 0.5)?;
        at_least("probes.ramp_steps", pr.ramp_steps, 1)?;
        if pr.max_steps <= pr.ramp_steps {
            return Err(bad(
                "probes.max_steps",
                format!("must exceed probes.ramp_steps = {}", pr.ramp_steps),
            ));
        }
        at_least("probes.check_interval", pr.check_interval, 1)?;
        fraction("probes.unbalanced_tol", pr.unbalanced_tol, 1e-12, 1.0)?;
        fraction("probes.stress_tol", pr.stress_tol, 1e-12, 0.5)?;
        if pr.unbalanced_tol >= pr.size {
            return Err(bad(
                "probes.unbalanced_tol",
                format!(
                    "must be well below probes.size = {}: a probe changes contact forces by about that fraction, so a larger residual would pass before the packing responds",
                    pr.size
                ),
            ));
        }
        if pr.stress_tol >= pr.size {
            return Err(bad(
                "probes.stress_tol",
                format!(
                    "must be well below probes.size = {} (the probe would be lost in the tolerance)",
                    pr.size
                ),
            ));
        }
        let mut names = self.state_names();
        names.push(crate::programme::ISOTROPIC.to_owned());
        for st in &pr.states {
            if !names.contains(st) {
                return Err(bad(
                    "probes.states",
                    format!("no stored state named {st:?}; the scene stores {names:?}"),
                ));
            }
        }
        let nd = crate::directions::count(pr);
        for &d in &pr.directions {
            if d >= nd {
                return Err(bad(
                    "probes.directions",
                    format!(
                        "direction {d} does not exist: the set has {nd} (0 to {})",
                        nd - 1
                    ),
                ));
            }
        }
        let r = &self.rotation;
        fraction("rotation.inertial_number", r.inertial_number, 1e-9, 1.0)?;
        if r.inertial_number >= s.max_inertial {
            return Err(bad(
                "rotation.inertial_number",
                format!(
                    "must be below servo.max_inertial = {} so that the servo can follow the targets",
                    s.max_inertial
                ),
            ));
        }
        fraction("rotation.final_angle_deg", r.final_angle_deg, 1e-6, 360.0)?;
        fraction("rotation.step_deg", r.step_deg, 1e-6, 45.0)?;
        at_least("rotation.checkpoint_rows", r.checkpoint_rows as u64, 1)?;
        let stored = self.state_names();
        for st in &r.states {
            if !stored.contains(st) {
                return Err(bad(
                    "rotation.states",
                    format!(
                        "no stored state named {st:?} (the isotropic state has no axes to rotate); the scene stores {stored:?}"
                    ),
                ));
            }
        }
        if r.enabled && l.curve_only {
            return Err(bad(
                "rotation.enabled",
                "the scene stores no state (loading.curve_only = true): there is nothing to rotate"
                    .into(),
            ));
        }
        Ok(())
    }

    /// Names of the stored states: `eta015` for η = 0.15, and so on.
    pub fn state_names(&self) -> Vec<String> {
        self.loading
            .stored_ratios
            .iter()
            .map(|&eta| state_name(eta))
            .collect()
    }
}

/// The name of the state stored at ratio `eta`: `eta` and the ratio in
/// hundredths, `eta015` for 0.15 (thousandths where needed, `eta0125`).
pub fn state_name(eta: f64) -> String {
    let h = (eta * 100.0).round();
    if (eta * 100.0 - h).abs() < 1e-9 {
        format!("eta{:03}", h as u64)
    } else {
        format!("eta{:04}", (eta * 1000.0).round() as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_embedded_scene_is_valid_and_round_trips() {
        for (name, _) in EMBEDDED {
            let scene = Scene::resolve(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(scene.name, *name);
            let again = Scene::from_toml(&scene.to_toml(), "round trip").unwrap();
            assert_eq!(again.to_toml(), scene.to_toml(), "{name}");
        }
    }

    #[test]
    fn the_paper_scene_ramps_slower_than_a_wave_crosses_its_cell() {
        let paper = Scene::resolve("paper").unwrap();
        let default = Scene::resolve("default").unwrap();
        // The cell width grows as √N; the ramp must grow with it.
        let width_ratio = (paper.packing.n as f64 / default.packing.n as f64).sqrt();
        assert!(
            paper.probes.ramp_steps as f64 >= width_ratio * default.probes.ramp_steps as f64 * 0.8
        );
        assert!(paper.probes.max_steps > paper.probes.ramp_steps);
    }
}
