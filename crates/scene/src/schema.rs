//! Scenes: every parameter of a study, read from TOML and validated.
//!
//! Units: lengths in any unit `ℓ`, the contact modulus `E` in force per
//! length (2D, per unit thickness), density in mass per area. Stresses are
//! set as multiples of `k̄ = E·r̄` and rates as inertial numbers, so a scene is
//! independent of the unit choice.

use crate::keys;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The embedded scenes, by name.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("quick", include_str!("../../../data/scenes/quick.toml")),
    ("default", include_str!("../../../data/scenes/default.toml")),
    ("paper", include_str!("../../../data/scenes/paper.toml")),
    ("quick3d", include_str!("../../../data/scenes/quick3d.toml")),
    (
        "default3d",
        include_str!("../../../data/scenes/default3d.toml"),
    ),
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
    /// The TOML is malformed, a key is unknown or a value has the wrong
    /// type.
    #[error("scene {origin}{}: {message}", at_text(.at))]
    Parse {
        /// File or embedded name.
        origin: String,
        /// Where in the file.
        at: Option<Location>,
        /// The parser's message.
        message: String,
    },
    /// A value is out of range.
    #[error("scene {origin}{}: invalid `{field}`: {reason}", at_text(.at))]
    Invalid {
        /// File or embedded name.
        origin: String,
        /// Where in the file the value (or the key it is checked against)
        /// is written; none for a default or a scene made in code.
        at: Option<Location>,
        /// Dotted name of the field.
        field: String,
        /// Why, with the value as written.
        reason: String,
    },
    /// No embedded scene of that name and no such file.
    #[error("no scene named `{0}`: give one of {names} or a path to a .toml file", names = embedded_names())]
    Unknown(String),
    /// The scene needs more memory than this machine has.
    #[error("{0}")]
    TooLarge(String),
}

fn embedded_names() -> String {
    EMBEDDED
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

/// A place in a scene file, counted from 1 (the column in characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line.
    pub line: usize,
    /// Column.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` of `text`.
    pub fn of(text: &str, offset: usize) -> Location {
        let before = &text[..offset.min(text.len())];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Location {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

fn at_text(at: &Option<Location>) -> String {
    at.map(|l| format!(" ({l})")).unwrap_or_default()
}

/// The text of a scene file with the places of its values, to point an
/// error at what the user wrote.
struct Source<'a> {
    text: &'a str,
    doc: Option<toml::Spanned<toml::de::DeTable<'a>>>,
}

impl<'a> Source<'a> {
    fn new(text: &'a str) -> Source<'a> {
        Source {
            text,
            doc: toml::de::DeTable::parse(text).ok(),
        }
    }

    /// The byte range of the value at a dotted key (`a.b`, `a.b[2]`), if
    /// the file writes it.
    fn span(&self, path: &str) -> Option<std::ops::Range<usize>> {
        let mut table = self.doc.as_ref()?.get_ref();
        let mut value = None;
        for part in path.split('.') {
            let (name, index) = match part.split_once('[') {
                Some((n, i)) => (n, i.trim_end_matches(']').parse::<usize>().ok()),
                None => (part, None),
            };
            if let Some(v) = value {
                table = toml::de::DeValue::as_table(toml::Spanned::get_ref(v))?;
            }
            let mut v: &toml::Spanned<toml::de::DeValue<'a>> = table.get(name)?;
            if let Some(i) = index {
                v = v.get_ref().get(i)?;
            }
            value = Some(v);
        }
        value.map(toml::Spanned::span)
    }

    fn location(&self, path: &str) -> Option<Location> {
        self.span(path).map(|s| Location::of(self.text, s.start))
    }

    /// Where the key itself (not its value) of a dotted path is written.
    fn key_location(&self, path: &str) -> Option<Location> {
        let (parent, name) = path.rsplit_once('.').unwrap_or(("", path));
        let mut table = self.doc.as_ref()?.get_ref();
        for part in parent.split('.').filter(|p| !p.is_empty()) {
            table = table.get(part)?.get_ref().as_table()?;
        }
        let (key, _) = table.iter().find(|(k, _)| k.get_ref().as_ref() == name)?;
        Some(Location::of(self.text, key.span().start))
    }

    /// The value at a dotted key as the file writes it.
    fn written(&self, path: &str) -> Option<&'a str> {
        let s = self.span(path)?;
        self.text.get(s)
    }
}

/// A bad value found by [`Scene::check`]: its key, why, and the key it is
/// checked against (where the error points when the value itself was not
/// written).
struct Bad {
    field: String,
    reason: String,
    against: Option<&'static str>,
    /// The key itself is at fault (unknown), not its value.
    key: bool,
}

impl Bad {
    /// The error, pointing at the value in the file, or else at the key it
    /// is checked against.
    fn error(self, origin: &str, source: &Source<'_>) -> SceneError {
        let at = if self.key {
            source.key_location(&self.field)
        } else {
            source
                .location(&self.field)
                .or_else(|| self.against.and_then(|k| source.location(k)))
        };
        SceneError::Invalid {
            origin: origin.to_owned(),
            at,
            field: self.field,
            reason: self.reason,
        }
    }
}

fn bad(field: &str, reason: String) -> Bad {
    Bad {
        field: field.to_owned(),
        reason,
        against: None,
        key: false,
    }
}

fn bad_against(field: &str, against: &'static str, reason: String) -> Bad {
    Bad {
        field: field.to_owned(),
        reason,
        against: Some(against),
        key: false,
    }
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
    /// 2: discs in a doubly periodic cell; 3: spheres in a triply periodic
    /// one. Written only for a 3D scene.
    #[serde(
        default = "defaults::dimension",
        skip_serializing_if = "defaults::is_plane"
    )]
    pub dimension: u8,
    /// Seeds of an ensemble: `noncoax study` runs one study per seed (the
    /// scene with `seed` replaced) and combines them; empty for one study
    /// of `seed`.
    #[serde(default)]
    pub seeds: Vec<u64>,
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
    /// Largest radius (the default radii span a factor of two).
    pub r_max: f64,
    /// Areal density `ρ`.
    pub density: f64,
    /// Solid fraction of the initial random placement (at most about 0.5).
    pub loose_fraction: f64,
    /// Where the discs come from: a random placement, or the packing that
    /// `noncoax import` stored in the run folder (`RUN/import.bin`).
    pub source: PackingSource,
}

/// Where the discs of a run come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PackingSource {
    /// A random loose placement of the scene's `n` discs, compacted.
    #[default]
    Random,
    /// The imported packing in place of the random one: compacted, loaded
    /// and stored as the random one would be.
    ImportedPacking,
    /// The imported packing as a state: relaxed at its own stress with the
    /// shearing friction and stored as the state
    /// [`IMPORTED`](IMPORTED), with no compaction and no
    /// loading.
    ImportedState,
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

impl std::fmt::Display for Mu {
    /// As a scene file writes it: `0.577`, `"no-sliding"`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Mu::Value(v) => f.write_str(&crate::keys::format_float(v)),
            Mu::Named(MuName::NoSliding) => f.write_str("\"no-sliding\""),
        }
    }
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

/// A number of the probe stage that may follow the scene's
/// `[integration]` value: a value, or `"integration"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Inherited {
    /// A value of its own.
    Value(f64),
    /// `"integration"`: the value of `[integration]`.
    Named(InheritedName),
}

/// The one named value of [`Inherited`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InheritedName {
    /// The `[integration]` value.
    Integration,
}

impl Inherited {
    /// Follow `[integration]`.
    pub const INTEGRATION: Inherited = Inherited::Named(InheritedName::Integration);

    /// Its own value, `None` where it follows `[integration]`.
    pub fn own(&self) -> Option<f64> {
        match *self {
            Inherited::Value(v) => Some(v),
            Inherited::Named(_) => None,
        }
    }

    /// The value in force, given the `[integration]` one.
    pub fn or(&self, integration: f64) -> f64 {
        self.own().unwrap_or(integration)
    }
}

impl std::fmt::Display for Inherited {
    /// As a scene file writes it: `0.25`, `"integration"`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Inherited::Value(v) => f.write_str(&crate::keys::format_float(v)),
            Inherited::Named(_) => f.write_str("\"integration\""),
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
    /// After the last stored state, go on loading to this axial strain, for
    /// the loading curve through its peak (0: stop at the last state).
    pub continue_to_strain: f64,
    /// The rate of that continuation, as an inertial number: the curve
    /// alone is far less sensitive to the rate than the states' moduli.
    pub continue_inertial_number: f64,
    /// The time step of that continuation as a fraction of the critical
    /// step, or `"integration"` (that of the loading). The states are
    /// stored before it, so it changes the curve past them alone.
    pub continue_dt_safety: Inherited,
    /// A faster rate (inertial number) for the loading far from the stored
    /// ratios: it applies wherever `η` is more than `slow_window` below the
    /// next stored ratio, and `inertial_number` over that window (0: the
    /// whole loading at `inertial_number`).
    pub fast_inertial_number: f64,
    /// Width in `η` of the slow loading before each stored ratio, where
    /// `fast_inertial_number` is set.
    pub slow_window: f64,
    /// The Lode parameter `b = (σ2 − σ3)/(σ1 − σ3)` held by a 3D loading
    /// (compression magnitudes; 0 is axisymmetric compression); only for
    /// `dimension = 3`, where it is [`DEFAULT_LODE`] unless set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lode: Option<f64>,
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
    /// Steps of the ramp of the stress target.
    pub ramp_steps: u64,
    /// Shape of that ramp.
    pub ramp_shape: RampShape,
    /// Steps the target is held after the ramp before the equilibrium test
    /// may end a probe.
    pub hold_steps: u64,
    /// Time step of the probe runs as a fraction of the critical step (0.5
    /// by default), or `"integration"` (that of the preparation).
    pub dt_safety: Inherited,
    /// Cundall damping of the probe runs (0.4 by default), or
    /// `"integration"` (that of the preparation).
    pub damping: Inherited,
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
    /// How the total response of a probe is found: `"dynamic"` runs the
    /// packing through the probe; `"static"` solves the incremental
    /// problem of the state's contact network with sliding and opening
    /// contacts (no dynamics), in `static_substeps` sub-increments.
    pub method: ProbeMethod,
    /// Sub-increments of a static probe.
    pub static_substeps: usize,
    /// What a static probe that reports an instability (an active set that
    /// does not settle, a mechanism, non-positive second-order work) gives:
    /// `"flag"` keeps its static answer, flagged; `"dynamic"` runs it
    /// dynamically instead.
    pub static_unstable: StaticFallback,
    /// Run a null probe (dσ = 0) per state to measure drift.
    pub null_probe: bool,
    /// Directions probed also at twice the size (first-order homogeneity).
    pub homogeneity_directions: usize,
    /// Probe only these states (names, `iso` included); empty for all stored
    /// states.
    pub states: Vec<String>,
    /// Probe only these direction indices; empty for all.
    pub directions: Vec<usize>,
    /// Spacing in degrees of the directions on the coaxial sphere of a 3D
    /// state (`plasticity::SpaceDesign`); only for `dimension = 3`, where
    /// it is [`DEFAULT_COAXIAL_SPACING`] unless set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coaxial_spacing: Option<f64>,
    /// Spacing in degrees of the directions leaning towards each principal
    /// plane's shear of a 3D state; only for `dimension = 3`, where it is
    /// [`DEFAULT_SHEAR_SPACING`] unless set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shear_spacing: Option<f64>,
}

/// The fastest loading rate (inertial number) whose stored states give K1,
/// K2 and M̂1 within 3 % of those of a ten times slower loading, measured
/// at 4,000 discs over three packings (`data/tradeoff/loading-rate.toml`).
pub const QUASI_STATIC_LOADING: f64 = 1e-5;

/// The largest `probes.dt_safety` accepted. Measured on the `default`
/// state at η = 0.40 (three directions, `docs/tradeoff.md`, "The probes'
/// time step and damping"): at 0.5 and 0.6 every probe settles and its
/// strain is within 1.4 % of that at 0.15; at 0.7 two of the three never
/// settle (the unbalanced-force ratio stays at 5e-4 for 100,000 steps), at
/// 0.8 they drift off by 26 to 64 times their strain and at 1.2 the cell
/// collapses. 0.5 keeps a margin of 1.4 to the first failure on that
/// packing (radii uniform in [0.5, 1]), where all 1,800 probe runs at 0.5
/// of `data/tradeoff/probe-numerics.toml` settled, and the `quick` and
/// `default` scenes probe at it. It is not a bound for every packing: on a
/// monodisperse one, whose every contact is as stiff and light as the
/// critical step assumes, no probe settles at 0.5 (`tests/extremes.rs`),
/// so the defaults of the keys stay the preparation's.
pub const PROBE_DT_SAFETY_MAX: f64 = 0.5;

/// The narrowest window of slow loading before each stored ratio, in
/// stress ratio, after a loading ten times faster than the limit
/// (`loading.fast_inertial_number`), whose states answer as those of a
/// loading slow throughout: K1, K2 and M̂1 within the paired scatter of two
/// slow loadings, at 4,000 discs over three packings
/// (`data/tradeoff/loading-path.toml`).
pub const QUASI_STATIC_WINDOW: f64 = 0.1;

/// How a probe's stress target moves from the state's stress to the
/// probe's, over `probes.ramp_steps`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RampShape {
    /// At a constant rate.
    #[default]
    Linear,
    /// Along half a cosine period: the rate rises from zero and falls back
    /// to it, so neither end of the ramp strikes the cell.
    Cosine,
}

/// How the total response of a probe is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ProbeMethod {
    /// A dynamic run of the packing through the probe.
    #[default]
    Dynamic,
    /// The incremental solve of the state's contact network (crate
    /// `elastic`, `stress_increment`).
    Static,
}

/// What a static probe that reports an instability gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StaticFallback {
    /// Its static answer, flagged in its result.
    #[default]
    Flag,
    /// A dynamic run of the probe instead.
    Dynamic,
}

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
    /// Angles of the outward path (degrees, row ends) at which a copy of
    /// the rotating assembly is relaxed at its stress and stored, to be
    /// probed again with the stored state itself (0°) in
    /// `RUN/rotation/at<angle>/`: whether the material the rule describes
    /// changes as the axes turn. Empty: none.
    pub reprobe_deg: Vec<f64>,
    /// Rings of the direction set of those probes (as `probes.rings`).
    pub reprobe_rings: usize,
    /// Directions per ring of those probes (as `probes.per_ring`).
    pub reprobe_per_ring: usize,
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
    pub fn dimension() -> u8 {
        2
    }
    pub fn is_plane(d: &u8) -> bool {
        *d == 2
    }
}

/// The Lode parameter `b` of the 3D loading where a 3D scene does not set
/// it: a true-triaxial path, so that the principal frame of the stored
/// states is unique.
pub const DEFAULT_LODE: f64 = 0.5;

/// The keys a scene takes only with `dimension = 3` (a 2D scene that sets
/// one is refused), each written to a run's `scene.toml` only in 3D.
pub const SPACE_ONLY: [&str; 3] = [
    "loading.lode",
    "probes.coaxial_spacing",
    "probes.shear_spacing",
];

/// The spacing in degrees of a 3D state's directions on its coaxial sphere
/// where a 3D scene does not set `probes.coaxial_spacing`.
pub const DEFAULT_COAXIAL_SPACING: f64 = 30.0;

/// The spacing in degrees of a 3D state's directions towards each
/// principal plane's shear where a 3D scene does not set
/// `probes.shear_spacing`.
pub const DEFAULT_SHEAR_SPACING: f64 = 45.0;

impl Default for Packing {
    fn default() -> Self {
        Packing {
            n: 1000,
            r_min: 0.5,
            r_max: 1.0,
            density: 1.0,
            loose_fraction: 0.4,
            source: PackingSource::Random,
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
            inertial_number: QUASI_STATIC_LOADING,
            stored_ratios: vec![0.15, 0.30, 0.40],
            max_axial_strain: 0.2,
            record_interval: 500,
            unbalanced_tol: 1e-4,
            stress_tol: 1e-4,
            max_steps: 1_000_000,
            checkpoint_interval: 200_000,
            curve_only: false,
            continue_to_strain: 0.0,
            continue_inertial_number: 3e-4,
            continue_dt_safety: Inherited::INTEGRATION,
            fast_inertial_number: 0.0,
            slow_window: QUASI_STATIC_WINDOW,
            lode: None,
        }
    }
}

impl Rotation {
    /// The angle between rows (degrees): the largest angle of at most
    /// `step_deg` that divides `final_angle_deg` evenly.
    pub fn row_step_deg(&self) -> f64 {
        let n = (self.final_angle_deg / self.step_deg - 1e-9)
            .ceil()
            .max(1.0);
        self.final_angle_deg / n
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
            reprobe_deg: Vec::new(),
            reprobe_rings: 3,
            reprobe_per_ring: 8,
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
            // The recommended probe numerics, those of every embedded scene
            // (docs/tradeoff.md, "The probes' time step and damping").
            ramp_steps: 1500,
            ramp_shape: RampShape::Linear,
            hold_steps: 0,
            dt_safety: Inherited::Value(0.5),
            damping: Inherited::Value(0.4),
            max_steps: 100_000,
            check_interval: 100,
            unbalanced_tol: 1e-4,
            stress_tol: 2e-4,
            elastic_twin: true,
            elastic: ElasticMethod::Dynamic,
            method: ProbeMethod::Dynamic,
            static_substeps: 4,
            static_unstable: StaticFallback::Flag,
            null_probe: true,
            homogeneity_directions: 4,
            states: Vec::new(),
            directions: Vec::new(),
            coaxial_spacing: None,
            shear_spacing: None,
        }
    }
}

/// Name of the compacted (isotropic) state.
pub const ISOTROPIC: &str = "iso";

/// Name of the state an imported packing is relaxed into
/// (`packing.source = "imported-state"`).
pub const IMPORTED: &str = "imported";

impl Scene {
    /// Parse and validate a scene from TOML text; `origin` names it in
    /// errors, which give the line and column of the value at fault.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Parse {
            origin: origin.to_owned(),
            at: e.span().map(|s| Location::of(text, s.start)),
            message: e.message().trim().to_owned(),
        })?;
        let source = Source::new(text);
        scene
            .check(Some(&source))
            .map_err(|b| b.error(origin, &source))?;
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

    /// The scene as a TOML table, every default filled in (the `[fit]`
    /// table as written).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("a scene always serialises")
    }

    /// [`Scene::to_table`] with the keys a run's `scene.toml` writes only
    /// for a 3D scene filled in too: the dimension always, the Lode
    /// parameter in 3D (the table `noncoax scene --print` lists).
    pub fn to_listed_table(&self) -> toml::Table {
        let mut table = self.to_table();
        table.insert(
            "dimension".into(),
            toml::Value::Integer(self.dimension.into()),
        );
        if self.is_3d() {
            if let Some(toml::Value::Table(l)) = table.get_mut("loading") {
                l.insert("lode".into(), toml::Value::Float(self.lode()));
            }
            if let Some(toml::Value::Table(p)) = table.get_mut("probes") {
                let d = self.space_design();
                p.insert(
                    "coaxial_spacing".into(),
                    toml::Value::Float(d.coaxial_spacing_deg),
                );
                p.insert(
                    "shear_spacing".into(),
                    toml::Value::Float(d.shear_spacing_deg),
                );
            }
        }
        table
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
    /// measured at 4,000 discs, scaled for larger cells by `√(4000/n)` so
    /// that the strain loaded during one stress-wave crossing of the cell
    /// (whose width grows as `√n`) stays the same. Smaller cells are not let
    /// faster: at 400 discs 3e-5 leaves K1 4 to 13 % below 1e-5 on five
    /// packings, so the limit is `1e-5·min(1, √(4000/n))`.
    pub fn quasi_static_loading(&self) -> f64 {
        QUASI_STATIC_LOADING * (4000.0 / self.packing.n.max(1) as f64).sqrt().min(1.0)
    }

    /// A warning when the loading is faster than [`Scene::quasi_static_loading`]:
    /// its stored states are not in the quasi-static limit, and their plastic
    /// compliances come out low.
    pub fn loading_rate_warning(&self) -> Option<String> {
        let limit = self.quasi_static_loading();
        let l = &self.loading;
        if !self.has_probes() || self.is_3d() {
            None
        } else if l.inertial_number > 1.01 * limit {
            Some(format!(
                "loading.inertial_number = {} is faster than the quasi-static limit {limit:.1e} for {} discs: the stored states' plastic compliances come out low (by about a fifth at 1e-4 and 4,000 discs; docs/tradeoff.md, \"Loading rate\")",
                l.inertial_number, self.packing.n
            ))
        } else if l.fast_inertial_number > 1.01 * limit
            && l.slow_window < (1.0 - 1e-9) * QUASI_STATIC_WINDOW
        {
            Some(format!(
                "loading.slow_window = {} after the fast loading at loading.fast_inertial_number = {} is narrower than the {QUASI_STATIC_WINDOW} measured to give the states of a slow loading: they keep a memory of the fast one (a window of 0.05 moved K1 and K2 at η = 0.4 by up to 4 and 7 % at 4,000 discs; docs/tradeoff.md, \"Loading path\")",
                keys::format_float(l.slow_window),
                keys::format_float(l.fast_inertial_number)
            ))
        } else {
            None
        }
    }

    /// The stiffness scale `k̄ = E·r̄`.
    pub fn kbar(&self) -> f64 {
        self.contact.young * self.mean_radius()
    }

    /// The confining pressure `p0`: `compaction.pressure_kbar·k̄` in the
    /// plane (a force per length), `compaction.pressure_kbar·k̄/d̄` in space
    /// (a force per area: the stiffness number `κ = k̄/(p0·d̄)` is the
    /// inverse of the key).
    pub fn p0(&self) -> f64 {
        if self.dimension == 3 {
            self.compaction.pressure_kbar * self.kbar() / (2.0 * self.mean_radius())
        } else {
            self.compaction.pressure_kbar * self.kbar()
        }
    }

    /// True for spheres in a triply periodic cell.
    pub fn is_3d(&self) -> bool {
        self.dimension == 3
    }

    /// The Lode parameter of a 3D loading.
    pub fn lode(&self) -> f64 {
        self.loading.lode.unwrap_or(DEFAULT_LODE)
    }

    /// The probe directions of a 3D state: the scene's spacings, or the
    /// defaults.
    pub fn space_design(&self) -> plasticity::SpaceDesign {
        plasticity::SpaceDesign {
            coaxial_spacing_deg: self
                .probes
                .coaxial_spacing
                .unwrap_or(DEFAULT_COAXIAL_SPACING),
            shear_spacing_deg: self.probes.shear_spacing.unwrap_or(DEFAULT_SHEAR_SPACING),
        }
    }

    /// Strain rate of an inertial number `I` at the confining pressure:
    /// `ε̇ = I/(d̄·sqrt(ρ/p0))`.
    pub fn strain_rate(&self, inertial: f64) -> f64 {
        inertial / (2.0 * self.mean_radius() * (self.packing.density / self.p0()).sqrt())
    }

    /// Check every value (a scene made or changed in code); the error
    /// names the first bad field.
    pub fn validate(&self, origin: &str) -> Result<(), SceneError> {
        self.check(None).map_err(|b| SceneError::Invalid {
            origin: origin.to_owned(),
            at: None,
            field: b.field,
            reason: b.reason,
        })
    }

    /// Check every value: first each key against its range in
    /// [`KEYS`](crate::keys::KEYS), then the conditions that involve
    /// several keys. `source` is the file the scene was read from, to
    /// quote values as written.
    fn check(&self, source: Option<&Source<'_>>) -> Result<(), Bad> {
        let shown = |path: &str, v: &toml::Value| match source {
            Some(src) => src
                .written(path)
                .map(str::to_owned)
                .unwrap_or_else(|| format!("{} (the default)", keys::format_value(v))),
            None => keys::format_value(v),
        };
        let table = self.to_table();
        for k in keys::KEYS.iter().filter(|k| !k.path.starts_with("fit.")) {
            if let Some(v) = keys::lookup(&table, k.path) {
                k.range
                    .check(v)
                    .map_err(|why| bad(k.path, format!("{why}, got {}", shown(k.path, v))))?;
            }
        }
        // The [fit] table holds only what the file writes: its keys must be
        // known, and their values in range.
        for (name, v) in &self.fit {
            let path = format!("fit.{name}");
            let Some(k) = keys::find(&path) else {
                let known: Vec<&str> = keys::KEYS
                    .iter()
                    .filter_map(|k| k.path.strip_prefix("fit."))
                    .collect();
                return Err(Bad {
                    key: true,
                    ..bad(
                        &path,
                        format!("unknown key `{name}`; [fit] has {}", known.join(", ")),
                    )
                });
            };
            k.range
                .check(v)
                .map_err(|why| bad(&path, format!("{why}, got {}", shown(&path, v))))?;
        }
        if self.name.trim().is_empty()
            || self
                .name
                .chars()
                .any(|c| !(c.is_ascii_alphanumeric() || c == '-' || c == '_'))
        {
            return Err(bad(
                "name",
                format!(
                    "must be letters, digits, '-' or '_', got {}",
                    shown("name", &toml::Value::String(self.name.clone()))
                ),
            ));
        }
        for (k, seed) in self.seeds.iter().enumerate() {
            if self.seeds[..k].contains(seed) {
                return Err(bad(
                    &format!("seeds[{k}]"),
                    format!("must differ from the other seeds, got {seed} again"),
                ));
            }
        }
        let p = &self.packing;
        if p.r_max < p.r_min {
            return Err(bad_against(
                "packing.r_max",
                "packing.r_min",
                format!(
                    "must be at least packing.r_min = {}, got {}",
                    keys::format_float(p.r_min),
                    shown("packing.r_max", &toml::Value::Float(p.r_max))
                ),
            ));
        }
        let (l, s) = (&self.loading, &self.servo);
        // Every loading rate in use must leave the servo room to hold p.
        for (field, rate) in [
            ("loading.inertial_number", l.inertial_number),
            (
                "loading.continue_inertial_number",
                l.continue_inertial_number,
            ),
            ("loading.fast_inertial_number", l.fast_inertial_number),
        ] {
            let off = field == "loading.fast_inertial_number" && rate == 0.0;
            if !off && rate >= s.max_inertial {
                return Err(bad_against(
                    field,
                    "servo.max_inertial",
                    format!(
                        "must be below servo.max_inertial = {} so that the servo can hold p, got {}",
                        keys::format_float(s.max_inertial),
                        shown(field, &toml::Value::Float(rate))
                    ),
                ));
            }
        }
        if l.fast_inertial_number > 0.0 && l.fast_inertial_number <= l.inertial_number {
            return Err(bad_against(
                "loading.fast_inertial_number",
                "loading.inertial_number",
                format!(
                    "must be 0 (off) or above loading.inertial_number = {}, got {}",
                    keys::format_float(l.inertial_number),
                    shown(
                        "loading.fast_inertial_number",
                        &toml::Value::Float(l.fast_inertial_number)
                    )
                ),
            ));
        }
        if self.dimension != 2 && self.dimension != 3 {
            return Err(bad(
                "dimension",
                format!("must be 2 or 3, got {}", self.dimension),
            ));
        }
        if self.dimension == 3 && self.rotation.enabled {
            return Err(bad(
                "rotation.enabled",
                "the rotation of the principal axes is of discs only (dimension = 2) in this version".to_owned(),
            ));
        }
        if self.dimension == 3 {
            let pr = &self.probes;
            if pr.method == ProbeMethod::Static {
                return Err(bad(
                    "probes.method",
                    "a 3D state is probed dynamically: the static solve is of discs only (dimension = 2) in this version".to_owned(),
                ));
            }
            if pr.elastic == ElasticMethod::Static && pr.elastic_twin {
                return Err(bad(
                    "probes.elastic",
                    "a 3D state's elastic response comes from its dynamic twins: the static solve is of discs only (dimension = 2) in this version".to_owned(),
                ));
            }
        }
        if self.dimension == 3 && self.packing.source != PackingSource::Random {
            return Err(bad(
                "packing.source",
                "a 3D scene starts from a random packing: imports are of discs".to_owned(),
            ));
        }
        if self.dimension == 2 && l.lode.is_some() {
            return Err(bad(
                "loading.lode",
                "applies only to a 3D loading (dimension = 3)".to_owned(),
            ));
        }
        for (field, v) in [
            ("probes.coaxial_spacing", self.probes.coaxial_spacing),
            ("probes.shear_spacing", self.probes.shear_spacing),
        ] {
            if self.dimension == 2 && v.is_some() {
                return Err(bad(
                    field,
                    "applies only to the probes of a 3D state (dimension = 3); the plane's are `probes.rings` and `probes.per_ring`".to_owned(),
                ));
            }
        }
        // η = q/p is below 1 in the plane (η = sin φ_mob) and below 3 in
        // space (q = sqrt(3/2·s:s)).
        let (limit, meaning) = if self.is_3d() {
            (3.0, "q = sqrt(3/2·s:s), η < 3")
        } else {
            (1.0, "η = sin φ_mob")
        };
        let mut last = 0.0;
        for (k, &eta) in l.stored_ratios.iter().enumerate() {
            if !(eta.is_finite() && eta > last && eta < limit) {
                let field = format!("loading.stored_ratios[{k}]");
                return Err(bad(
                    &field,
                    format!(
                        "ratios must increase, each in (0, {limit}) ({meaning}), got {} after {}",
                        shown(&field, &toml::Value::Float(eta)),
                        keys::format_float(last)
                    ),
                ));
            }
            last = eta;
        }
        let pr = &self.probes;
        if pr.max_steps <= pr.ramp_steps + pr.hold_steps {
            return Err(bad_against(
                "probes.max_steps",
                "probes.ramp_steps",
                format!(
                    "must exceed probes.ramp_steps + probes.hold_steps = {}, got {}",
                    pr.ramp_steps + pr.hold_steps,
                    shown(
                        "probes.max_steps",
                        &toml::Value::Integer(pr.max_steps as i64)
                    )
                ),
            ));
        }
        if pr.method == ProbeMethod::Static
            && pr.elastic_twin
            && pr.elastic == ElasticMethod::Dynamic
        {
            return Err(bad(
                "probes.method",
                "static probes take their elastic part from the static solve: set probes.elastic = \"static\" (a dynamic elastic twin beside a static probe measures the two methods' difference, not the elastic strain)".into(),
            ));
        }
        if pr.unbalanced_tol >= pr.size {
            return Err(bad_against(
                "probes.unbalanced_tol",
                "probes.size",
                format!(
                    "must be well below probes.size = {}: a probe changes contact forces by about that fraction, so a larger residual would pass before the packing responds; got {}",
                    keys::format_float(pr.size),
                    shown(
                        "probes.unbalanced_tol",
                        &toml::Value::Float(pr.unbalanced_tol)
                    )
                ),
            ));
        }
        if pr.stress_tol >= pr.size {
            return Err(bad_against(
                "probes.stress_tol",
                "probes.size",
                format!(
                    "must be well below probes.size = {} (the probe would be lost in the tolerance), got {}",
                    keys::format_float(pr.size),
                    shown("probes.stress_tol", &toml::Value::Float(pr.stress_tol))
                ),
            ));
        }
        let mut names = self.state_names();
        names.push(ISOTROPIC.to_owned());
        for st in &pr.states {
            if !names.contains(st) {
                return Err(bad(
                    "probes.states",
                    format!(
                        "no stored state named \"{st}\"; the scene stores {}",
                        names
                            .iter()
                            .map(|n| format!("\"{n}\""))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        }
        let nd = crate::directions::size(self);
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
        if r.inertial_number >= s.max_inertial {
            return Err(bad(
                "rotation.inertial_number",
                format!(
                    "must be below servo.max_inertial = {} so that the servo can follow the targets",
                    s.max_inertial
                ),
            ));
        }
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
        for &a in &r.reprobe_deg {
            let d = r.row_step_deg();
            let k = a / d;
            if !(a > 0.0 && a <= r.final_angle_deg * (1.0 + 1e-12) && (k - k.round()).abs() < 1e-6)
            {
                return Err(bad(
                    "rotation.reprobe_deg",
                    format!(
                        "{a}° is not an angle of the outward path: the rows end at multiples of {d}° from {d}° to rotation.final_angle_deg = {}°",
                        r.final_angle_deg
                    ),
                ));
            }
        }
        if !r.reprobe_deg.is_empty() && !pr.elastic_twin {
            return Err(bad(
                "rotation.reprobe_deg",
                "the rotated states are probed to be fitted, which needs the elastic part (probes.elastic_twin = true)".into(),
            ));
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

    /// Names of the stored states: `eta015` for η = 0.15, and so on; the
    /// one state [`IMPORTED`](IMPORTED) of an imported
    /// state (`packing.source = "imported-state"`).
    pub fn state_names(&self) -> Vec<String> {
        if self.packing.source == PackingSource::ImportedState {
            return vec![IMPORTED.to_owned()];
        }
        self.loading
            .stored_ratios
            .iter()
            .map(|&eta| state_name(eta))
            .collect()
    }

    /// The run folder a study of the scene writes by default:
    /// `runs/<name>`, or `runs/<name>-ensemble` for an ensemble.
    pub fn default_run_folder(&self, ensemble: bool) -> std::path::PathBuf {
        let name = if ensemble {
            format!("{}-ensemble", self.name)
        } else {
            self.name.clone()
        };
        std::path::Path::new("runs").join(name)
    }

    /// The states a stage names (`probes.states`, `rotation.states`), or,
    /// where it names none, every state the scene stores
    /// ([`Scene::state_names`]).
    pub fn named_or_all(&self, names: &[String]) -> Vec<String> {
        if names.is_empty() {
            self.state_names()
        } else {
            names.to_vec()
        }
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
    fn the_embedded_ramps_last_as_long_as_measured_enough() {
        // The ramp's error follows its duration, steps times the time step,
        // not the cell's size: 1,500 steps at 0.5 (750 critical steps) are
        // within 1.5 % in K1 and K2 of the reference at 4,000 and 16,000
        // discs, 4,200 at 0.15 (630) within 1.5 % at 50,000; 1,200 at 0.15
        // (180) leave K1 6 % high at η = 0.4 (docs/tradeoff.md).
        for (name, _) in EMBEDDED {
            let scene = Scene::resolve(name).unwrap();
            let p = &scene.probes;
            let duration = p.ramp_steps as f64 * p.dt_safety.or(scene.integration.dt_safety);
            assert!(duration >= 600.0 - 1e-9, "{name}: {duration}");
            assert!(p.max_steps > p.ramp_steps + p.hold_steps, "{name}");
        }
    }
}
