//! The reference of every scene key: what it sets, its unit and the values
//! it accepts, in one table ([`KEYS`]).
//!
//! The table drives the range checks of a scene (see
//! [`Scene::from_toml`](crate::Scene::from_toml)), the commented listing of
//! `noncoax scene --print` and the page `docs/scene.md`; the defaults shown
//! beside each key are the scene structs' own (`Default`), never copied
//! here. A test walks the fields the scene structs accept
//! ([`field_paths`]) and fails for a field missing from the table, so a new
//! key is one more entry below.
//!
//! The `[fit]` keys are read by the fitting stage; they are listed here so
//! that a scene is checked and documented in one place, and a test of the
//! root package holds them to the fitting options' own fields.

use serde::de::{self, DeserializeOwned, IntoDeserializer, Visitor};
use std::fmt::Write as _;

/// One scene key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    /// Dotted name: `section.key`, or `key` at the top of the file.
    pub path: &'static str,
    /// What it sets, in one line.
    pub meaning: &'static str,
    /// Its unit: `""` for a pure number, a switch or a name; otherwise a
    /// unit of the scene (`ℓ` its length unit) or a scale (`k̄`, `p0`, `p`,
    /// `r̄`), of which the value is a multiple.
    pub unit: &'static str,
    /// The values it accepts, checked for every scene.
    pub range: Range,
    /// A condition involving other keys, checked by
    /// [`Scene::validate`](crate::Scene::validate) (`""` for none).
    pub also: &'static str,
}

/// The values a key accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// `true` or `false`.
    Switch,
    /// An integer at least this.
    AtLeast(u64),
    /// A finite number `> 0`.
    Positive,
    /// A finite number `≥ 0`.
    NonNegative,
    /// A number in the closed interval.
    Between(f64, f64),
    /// A number strictly inside the interval.
    Inside(f64, f64),
    /// A friction coefficient `≥ 0`, or `"no-sliding"` (sliding suppressed).
    Friction,
    /// A number in the closed interval, or `"integration"` (the value of
    /// `[integration]`).
    OrIntegration(f64, f64),
    /// One of these words.
    Word(&'static [&'static str]),
    /// Described here, checked by [`Scene::validate`](crate::Scene::validate).
    Rule(&'static str),
}

const fn key(path: &'static str, meaning: &'static str, unit: &'static str, range: Range) -> Key {
    Key {
        path,
        meaning,
        unit,
        range,
        also: "",
    }
}

impl Key {
    /// The same key with a condition on other keys.
    const fn and(self, also: &'static str) -> Key {
        Key { also, ..self }
    }

    /// Its section (`""` at the top of the file) and its name there.
    pub fn split(&self) -> (&'static str, &'static str) {
        self.path.rsplit_once('.').unwrap_or(("", self.path))
    }

    /// The accepted values in words, the other keys' condition included.
    pub fn accepts(&self) -> String {
        let r = self.range.describe();
        match (r.is_empty(), self.also.is_empty()) {
            (_, true) => r,
            (true, false) => self.also.to_owned(),
            (false, false) => format!("{r}, {}", self.also),
        }
    }
}

use Range::*;

/// Every scene key, section by section, in the order `noncoax scene --print`
/// lists them.
pub const KEYS: &[Key] = &[
    key(
        "name",
        "name of the scene; the default run folder is `runs/<name>`",
        "",
        Rule("letters, digits, '-' or '_'"),
    ),
    key("seed", "seed of the random packing", "", AtLeast(0)),
    key(
        "dimension",
        "2: discs in a doubly periodic cell; 3: spheres in a triply periodic one (written in a run's `scene.toml` only when 3)",
        "",
        Rule("2 or 3"),
    ),
    key(
        "seeds",
        "seeds of an ensemble: `noncoax study` runs the scene once per seed (`seed` replaced) into `RUN/seeds/<seed>/` and combines them (`--seeds` overrides); empty for one study of `seed`",
        "",
        Rule("distinct integers ≥ 0"),
    ),
    // [packing]
    key("packing.n", "number of discs", "discs", AtLeast(2))
        .and("and a scene this machine's memory holds (checked by `prepare`)"),
    key(
        "packing.r_min",
        "smallest disc radius (radii are uniform in `[r_min, r_max]`)",
        "ℓ",
        Positive,
    ),
    key("packing.r_max", "largest disc radius", "ℓ", Positive).and("at least `packing.r_min`"),
    key(
        "packing.density",
        "areal density `ρ` of the discs (mass `ρπr²`)",
        "mass/ℓ²",
        Positive,
    ),
    key(
        "packing.loose_fraction",
        "solid fraction of the initial random placement",
        "",
        Between(0.01, 0.6),
    ),
    key(
        "packing.source",
        "where the discs come from: `random` places `n` discs at random; `imported-packing` compacts and loads the packing `noncoax import` stored in the run folder in its place; `imported-state` relaxes that packing at its own stress with `friction.shearing` and stores it as the state `imported`, to be probed (`docs/import.md`)",
        "",
        Word(&["random", "imported-packing", "imported-state"]),
    ),
    // [contact]
    key(
        "contact.young",
        "contact modulus `E`: `k_n = E·2r1r2/(r1 + r2)`",
        "force/ℓ",
        Positive,
    ),
    key(
        "contact.stiffness_ratio",
        "tangential over normal contact stiffness `k_t/k_n`",
        "",
        NonNegative,
    ),
    // [friction]
    key(
        "friction.compaction",
        "friction coefficient `μ` during isotropic compaction (0 gives a dense state)",
        "",
        Friction,
    ),
    key(
        "friction.shearing",
        "`μ` during deviatoric loading, stored states and the total runs of probes",
        "",
        Friction,
    ),
    key(
        "friction.elastic",
        "`μ` of the elastic twins of probes (sliding suppressed, or a large value)",
        "",
        Friction,
    ),
    // [integration]
    key(
        "integration.damping",
        "Cundall local damping factor `λ`",
        "",
        Between(0.0, 0.99),
    ),
    key(
        "integration.dt_safety",
        "time step as a fraction of the critical step `sqrt(m_min/k_max)`",
        "",
        Between(1e-4, 0.5),
    ),
    key(
        "integration.skin",
        "Verlet skin of the neighbour list",
        "r̄",
        Between(1e-3, 2.0),
    ),
    // [servo]
    key(
        "servo.gain",
        "fraction of the stress error closed per step through the contact network's stiffness",
        "",
        Between(1e-6, 1.0),
    ),
    key(
        "servo.stiffness_interval",
        "steps between refreshes of the servo's stiffness estimate",
        "steps",
        AtLeast(1),
    ),
    key(
        "servo.max_inertial_compaction",
        "cap of a stress-controlled strain rate during compaction, as an inertial number `I = ε̇·d̄·sqrt(ρ/p0)`",
        "",
        Between(1e-9, 1.0),
    ),
    key(
        "servo.max_inertial",
        "the same cap during loading, stored states and probes",
        "",
        Between(1e-9, 1.0),
    ),
    key(
        "servo.stall_steps",
        "steps without progress after which the servo reports a stall",
        "steps",
        AtLeast(100),
    ),
    // [compaction]
    key(
        "compaction.pressure_kbar",
        "confining pressure `p0` of the isotropic compaction and the isobaric loading",
        "k̄",
        Between(1e-8, 0.1),
    ),
    key(
        "compaction.unbalanced_tol",
        "equilibrium: unbalanced-force ratio below this",
        "",
        Between(1e-12, 1.0),
    ),
    key(
        "compaction.stress_tol",
        "equilibrium: stress error below this",
        "p0",
        Between(1e-12, 0.5),
    ),
    key(
        "compaction.max_steps",
        "step cap of the compaction",
        "steps",
        AtLeast(1),
    ),
    key(
        "compaction.check_interval",
        "steps between equilibrium checks of the compaction and of the stored states",
        "steps",
        AtLeast(1),
    ),
    // [loading]
    key(
        "loading.inertial_number",
        "loading rate as the inertial number `I = ε̇·d̄·sqrt(ρ/p0)`",
        "",
        Between(1e-9, 1.0),
    )
    .and("below `servo.max_inertial`"),
    key(
        "loading.lode",
        "the Lode parameter `b = (σ2 − σ3)/(σ1 − σ3)` a 3D loading holds at constant mean stress (compression magnitudes; `0` is axisymmetric compression, the default 0.5 a true-triaxial path)",
        "",
        Between(0.0, 1.0),
    )
    .and("and only with `dimension = 3`"),
    key(
        "loading.stored_ratios",
        "stress ratios `η = q/p` at which states are stored",
        "",
        Rule("increasing, each in (0, 1)"),
    ),
    key(
        "loading.max_axial_strain",
        "stop loading at this axial strain `−ε_yy` (an error if a stored ratio is not reached; the end of a curve-only loading)",
        "",
        Between(1e-6, 0.5),
    ),
    key(
        "loading.record_interval",
        "steps between rows of the loading curve",
        "steps",
        AtLeast(1),
    ),
    key(
        "loading.unbalanced_tol",
        "stored states: unbalanced-force ratio below this",
        "",
        Between(1e-12, 1.0),
    ),
    key(
        "loading.stress_tol",
        "stored states: stress error below this",
        "p0",
        Between(1e-12, 0.5),
    ),
    key(
        "loading.max_steps",
        "stored states: step cap of the stage that brings the stress to the stored ratio",
        "steps",
        AtLeast(1),
    ),
    key(
        "loading.checkpoint_interval",
        "steps between rolling checkpoints of the loading (resume points)",
        "steps",
        AtLeast(1),
    ),
    key(
        "loading.curve_only",
        "stop after the loading curve: store and probe no state",
        "",
        Switch,
    ),
    key(
        "loading.continue_to_strain",
        "after the last stored state, go on loading to this axial strain, for the loading curve through its peak (0: stop at the last state)",
        "",
        Between(0.0, 1.0),
    ),
    key(
        "loading.continue_inertial_number",
        "rate of that continuation, as an inertial number",
        "",
        Between(1e-9, 1.0),
    )
    .and("below `servo.max_inertial`"),
    key(
        "loading.continue_dt_safety",
        "time step of that continuation as a fraction of the critical step `sqrt(m_min/k_max)`; the states are stored before it, so it changes the curve past them alone",
        "",
        OrIntegration(1e-4, crate::schema::PROBE_DT_SAFETY_MAX),
    ),
    key(
        "loading.fast_inertial_number",
        "a faster rate (inertial number) for the loading wherever the stress ratio is more than `loading.slow_window` below the next stored ratio; `loading.inertial_number` over that window (0: the whole loading at `loading.inertial_number`)",
        "",
        Between(0.0, 1.0),
    )
    .and("0, or above `loading.inertial_number` and below `servo.max_inertial`"),
    key(
        "loading.slow_window",
        "width in stress ratio of the slow loading before each stored ratio, where `loading.fast_inertial_number` is set",
        "",
        Between(1e-6, 1.0),
    ),
    // [probes]
    key(
        "probes.rings",
        "rings of directions, at elevations `φ = 0, 90°/rings, …`",
        "",
        AtLeast(1),
    ),
    key(
        "probes.per_ring",
        "directions per ring, at azimuths `θ = j·360°/per_ring`",
        "",
        AtLeast(1),
    ),
    key(
        "probes.pole",
        "add the pure out-of-plane direction `φ = 90°`",
        "",
        Switch,
    ),
    key(
        "probes.full_sphere",
        "probe the whole sphere: negative elevations and the lower pole too",
        "",
        Switch,
    ),
    key(
        "probes.size",
        "probe radius `Δσ` in the space of Mandel vectors",
        "p",
        Between(1e-8, 0.5),
    ),
    key(
        "probes.ramp_steps",
        "steps of the ramp of the stress target from the state's stress to the probe's",
        "steps",
        AtLeast(1),
    ),
    key(
        "probes.ramp_shape",
        "shape of that ramp: `linear` (constant rate) or `cosine` (half a cosine period: the rate starts and ends at zero)",
        "",
        Word(&["linear", "cosine"]),
    ),
    key(
        "probes.hold_steps",
        "steps the stress target is held after the ramp before the equilibrium test may end a probe run",
        "steps",
        AtLeast(0),
    ),
    key(
        "probes.dt_safety",
        "time step of the probe runs as a fraction of the critical step `sqrt(m_min/k_max)`; the stored states are the same whatever it is, so runs that differ in it can share them (`--states-from`)",
        "",
        OrIntegration(1e-4, crate::schema::PROBE_DT_SAFETY_MAX),
    ),
    key(
        "probes.damping",
        "Cundall local damping factor `λ` of the probe runs; like `probes.dt_safety` a setting of the probe stage alone",
        "",
        OrIntegration(0.0, 0.99),
    ),
    key(
        "probes.max_steps",
        "step cap of one probe run",
        "steps",
        AtLeast(2),
    )
    .and("above `probes.ramp_steps + probes.hold_steps`"),
    key(
        "probes.check_interval",
        "steps between equilibrium checks of a probe run",
        "steps",
        AtLeast(1),
    ),
    key(
        "probes.unbalanced_tol",
        "equilibrium of a probe run: unbalanced-force ratio below this",
        "",
        Between(1e-12, 1.0),
    )
    .and("below `probes.size`"),
    key(
        "probes.stress_tol",
        "equilibrium of a probe run: stress error below this",
        "p",
        Between(1e-12, 0.5),
    )
    .and("below `probes.size`"),
    key(
        "probes.elastic_twin",
        "give each probe its elastic response (sliding suppressed); without it there are no plastic strains and no fit",
        "",
        Switch,
    ),
    key(
        "probes.elastic",
        "how the elastic response is found: `dynamic` runs a twin of each probe with sliding suppressed, `static` applies the state's elastic compliance from one sparse solve of its contact network to the achieved `dσ`",
        "",
        Word(&["dynamic", "static"]),
    ),
    key(
        "probes.method",
        "how the total response of a probe is found: `dynamic` runs the packing through it, `static` solves the incremental problem of the state's contact network with sliding and opening contacts (no dynamics; needs `probes.elastic = \"static\"`)",
        "",
        Word(&["dynamic", "static"]),
    ),
    key(
        "probes.static_substeps",
        "sub-increments of a static probe: the branches of the contacts and the geometry are updated after each",
        "",
        AtLeast(1),
    ),
    key(
        "probes.static_unstable",
        "what a static probe that reports an instability gives: `flag` its static answer, flagged; `dynamic` a dynamic run instead",
        "",
        Word(&["flag", "dynamic"]),
    ),
    key(
        "probes.null_probe",
        "run a null probe (`dσ = 0`) per state to measure drift",
        "",
        Switch,
    ),
    key(
        "probes.homogeneity_directions",
        "directions probed also at twice the size (first-order homogeneity check)",
        "",
        AtLeast(0),
    ),
    key(
        "probes.states",
        "probe only these states (`iso` included); empty for every stored state",
        "",
        Rule("names of the scene's states"),
    ),
    key(
        "probes.directions",
        "probe only these direction indices; empty for all",
        "",
        Rule("indices of the direction set"),
    ),
    key(
        "probes.coaxial_spacing",
        "3D: spacing of the directions on the unit sphere of the coaxial stress increments `(d̂, ŝ, ŵ)` (90: the six axes `±d̂, ±ŝ, ±ŵ`; 30, the default: 46 directions)",
        "degrees",
        Between(1.0, 90.0),
    )
    .and("and only with `dimension = 3`"),
    key(
        "probes.shear_spacing",
        "3D: spacing of the directions leaning from the coaxial sphere towards each principal plane's shear `q̂ₖ`, with `dσ:q̂ₖ > 0` (90: the three poles `q̂ₖ` alone; 45, the default: 9 directions a plane)",
        "degrees",
        Between(1.0, 90.0),
    )
    .and("and only with `dimension = 3`"),
    // [report]
    key(
        "report.figures",
        "draw the figures (PNG and SVG)",
        "",
        Switch,
    ),
    key(
        "report.vtk",
        "write the VTK files of the stored states",
        "",
        Switch,
    ),
    // [rotation]
    key(
        "rotation.enabled",
        "run the rotation of the principal stress axes as a stage of `study` (`noncoax rotate` runs it whatever this says)",
        "",
        Switch,
    ),
    key(
        "rotation.states",
        "rotate only these stored states; empty for all",
        "",
        Rule("names of the scene's stored states"),
    ),
    key(
        "rotation.inertial_number",
        "rate as an inertial number `I`: the stress moves along its circle at `|dσ/dt| = k̄·ε̇(I)`",
        "",
        Between(1e-9, 1.0),
    )
    .and("below `servo.max_inertial`"),
    key(
        "rotation.final_angle_deg",
        "angle of the principal axes at the end of the rotation, counter-clockwise",
        "°",
        Between(1e-6, 360.0),
    ),
    key(
        "rotation.back",
        "turn back to 0° after the final angle",
        "",
        Switch,
    ),
    key(
        "rotation.step_deg",
        "largest angle of one linear ramp of the stress targets, and between recorded rows",
        "°",
        Between(1e-6, 45.0),
    ),
    key(
        "rotation.checkpoint_rows",
        "rows between checkpoints of the rotation (resume points)",
        "",
        AtLeast(1),
    ),
    key(
        "rotation.reprobe_deg",
        "angles of the outward path at which a copy of the rotating packing is relaxed at its stress, stored and probed again, beside the stored state itself (0°), in `RUN/rotation/at<angle>/`; empty for none",
        "°",
        Rule("row ends: multiples of the row step, up to `rotation.final_angle_deg`"),
    ),
    key(
        "rotation.reprobe_rings",
        "rings of the direction set of those probes (as `probes.rings`)",
        "",
        AtLeast(1),
    ),
    key(
        "rotation.reprobe_per_ring",
        "directions per ring of those probes (as `probes.per_ring`)",
        "",
        AtLeast(1),
    ),
    // [fit], read by the fitting stage
    key(
        "fit.bootstrap",
        "bootstrap resamples of the probes for the intervals (0: no intervals)",
        "",
        AtLeast(0),
    ),
    key(
        "fit.seed",
        "seed of the bootstrap's random generator",
        "",
        AtLeast(0),
    ),
    key(
        "fit.confidence",
        "confidence level of the intervals",
        "",
        Inside(0.0, 1.0),
    ),
    key(
        "fit.use_unconverged",
        "fit the probes whose runs did not reach equilibrium as well",
        "",
        Switch,
    ),
    key(
        "fit.max_iterations",
        "iteration cap of the hinge regression of the loading mechanism",
        "",
        AtLeast(1),
    ),
    key(
        "fit.k2_bins",
        "bins of the loading measure `<M̂1:dσ̂>` in (0, 1] for `K2` per bin (0: none)",
        "",
        AtLeast(0),
    ),
    key(
        "fit.cv_folds",
        "folds of the cross-validation over probe directions that scores every model out of sample (0: none)",
        "",
        Rule("0, or at least 2"),
    ),
];

/// The sections of the scene, in the order of [`KEYS`] (`""` first: the
/// keys at the top of the file).
pub fn sections() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for k in KEYS {
        let (s, _) = k.split();
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// The entry of a dotted key (`loading.stored_ratios[2]` finds
/// `loading.stored_ratios`).
pub fn find(path: &str) -> Option<&'static Key> {
    let base = path.split('[').next().unwrap_or(path);
    KEYS.iter().find(|k| k.path == base)
}

/// A bound of a range: whole numbers without a decimal point.
fn bound(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e6 {
        format!("{}", v as i64)
    } else {
        format_float(v)
    }
}

impl Range {
    /// The accepted values in words (empty when any value of the key's type
    /// is accepted).
    pub fn describe(&self) -> String {
        match *self {
            Switch => "`true` or `false`".into(),
            AtLeast(0) => "integer ≥ 0".into(),
            AtLeast(n) => format!("integer ≥ {n}"),
            Positive => "> 0".into(),
            NonNegative => "≥ 0".into(),
            Between(lo, hi) => format!("{} to {}", bound(lo), bound(hi)),
            Inside(lo, hi) => format!("strictly between {} and {}", bound(lo), bound(hi)),
            Friction => "≥ 0, or `\"no-sliding\"`".into(),
            OrIntegration(lo, hi) => format!(
                "{} to {}, or `\"integration\"` (the `[integration]` value)",
                bound(lo),
                bound(hi)
            ),
            Word(words) => words
                .iter()
                .map(|w| format!("`\"{w}\"`"))
                .collect::<Vec<_>>()
                .join(" or "),
            Rule(text) => text.into(),
        }
    }

    /// Check a value; the error says what is accepted. [`Range::Rule`]
    /// accepts everything here (the scene checks it with the keys it
    /// involves).
    pub fn check(&self, v: &toml::Value) -> Result<(), String> {
        let number = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        let ok = match *self {
            Switch => v.is_bool(),
            AtLeast(lo) => v.as_integer().is_some_and(|i| i >= 0 && i as u64 >= lo),
            Positive => number.is_some_and(|x| x.is_finite() && x > 0.0),
            NonNegative => number.is_some_and(|x| x.is_finite() && x >= 0.0),
            Between(lo, hi) => number.is_some_and(|x| x.is_finite() && x >= lo && x <= hi),
            Inside(lo, hi) => number.is_some_and(|x| x > lo && x < hi),
            Friction => {
                number.is_some_and(|x| x.is_finite() && x >= 0.0)
                    || v.as_str() == Some("no-sliding")
            }
            OrIntegration(lo, hi) => {
                number.is_some_and(|x| x.is_finite() && x >= lo && x <= hi)
                    || v.as_str() == Some("integration")
            }
            Word(words) => v.as_str().is_some_and(|s| words.contains(&s)),
            Rule(_) => true,
        };
        if ok {
            Ok(())
        } else {
            Err(match *self {
                Positive => "must be positive and finite".into(),
                NonNegative => "must be finite and non-negative".into(),
                Friction => "must be a coefficient ≥ 0 or \"no-sliding\"".into(),
                _ => format!("must be {}", self.describe().replace('`', "")),
            })
        }
    }
}

/// A float as TOML that reads back to the same value: the shortest form,
/// in exponent notation for small and large magnitudes (`1e-4`, `0.577`,
/// `2.0`).
pub fn format_float(v: f64) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.into();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        format!("{v:e}")
    } else {
        let s = format!("{v}");
        if s.contains('.') { s } else { format!("{s}.0") }
    }
}

/// A value as a user would write it in a scene file.
pub fn format_value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format_float(*f),
        toml::Value::Array(items) => format!(
            "[{}]",
            items
                .iter()
                .map(format_value)
                .collect::<Vec<_>>()
                .join(", ")
        ),
        toml::Value::Table(t) => format!(
            "{{ {} }}",
            t.iter()
                .map(|(k, v)| format!("{k} = {}", format_value(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        other => other.to_string(),
    }
}

/// The value at a dotted key of a scene as a table, if it is there.
pub fn lookup<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// A scene as TOML with every key of [`KEYS`] that `table` holds, each
/// after a comment with its meaning, unit and accepted values. `header`
/// lines come first, as comments.
pub fn documented(table: &toml::Table, header: &[String]) -> String {
    let mut out = String::new();
    for line in header {
        if line.is_empty() {
            out.push_str("#\n");
        } else {
            let _ = writeln!(out, "# {line}");
        }
    }
    for section in sections() {
        let keys: Vec<&Key> = KEYS
            .iter()
            .filter(|k| k.split().0 == section)
            .filter(|k| lookup(table, k.path).is_some())
            .collect();
        if keys.is_empty() {
            continue;
        }
        if !section.is_empty() {
            let _ = writeln!(out, "\n[{section}]");
        } else if !out.is_empty() {
            out.push('\n');
        }
        for k in keys {
            let v = lookup(table, k.path).expect("filtered");
            let mut note = k.meaning.replace('`', "");
            let unit = unit_words(k.unit);
            let accepts = k.accepts().replace('`', "");
            match (unit.is_empty(), accepts.is_empty()) {
                (true, true) => {}
                (true, false) => note.push_str(&format!(" [{accepts}]")),
                (false, true) => note.push_str(&format!(" [{unit}]")),
                (false, false) => note.push_str(&format!(" [{unit}; {accepts}]")),
            }
            let _ = writeln!(out, "# {note}");
            let _ = writeln!(out, "{} = {}", k.split().1, format_value(v));
        }
    }
    out
}

/// A unit as the listing and the reference write it: a scale `X` as
/// "multiples of X".
fn unit_words(unit: &str) -> String {
    match unit {
        "k̄" | "p0" | "p" | "r̄" => format!("multiples of {unit}"),
        other => other.to_owned(),
    }
}

/// The page `docs/scene.md`: every key of [`KEYS`] with its meaning, unit,
/// accepted values and the default from `defaults` (a scene with nothing
/// set, as a table), then what each scene of `scenes` (name and table)
/// sets differently.
pub fn reference(defaults: &toml::Table, scenes: &[(&str, toml::Table)]) -> String {
    let mut out = String::new();
    out.push_str(
        "# Scene reference\n\n\
         <!-- Generated by `noncoax scene --markdown` from the table of keys in\n\
         crates/scene/src/keys.rs; a test keeps this page equal to its output. -->\n\n\
         A scene is a TOML file: `name` and any of the keys below, grouped in\n\
         sections (`[packing]`, `[probes]`, …). A key left out takes its\n\
         default. `noncoax scene --print NAME` prints a scene with every key,\n\
         its value and a comment; `noncoax scene --list` lists the embedded\n\
         scenes. An unknown key, a value of the wrong type or out of range is\n\
         refused with the file, line and column.\n\n\
         Units: `ℓ` is the scene's length unit (any). Stresses are multiples of\n\
         the stiffness scale `k̄ = E·r̄` (`r̄` the mean radius), of the confining\n\
         pressure `p0` or of the state's pressure `p`; rates are inertial\n\
         numbers `I = ε̇·d̄·sqrt(ρ/p0)` with `d̄ = 2r̄`. So a scene does not depend\n\
         on the choice of units (`docs/conventions.md`).\n",
    );
    for section in sections() {
        let title = if section.is_empty() {
            "Top level".to_owned()
        } else {
            format!("`[{section}]`")
        };
        let _ = writeln!(out, "\n## {title}\n");
        if section == "fit" {
            out.push_str(
                "Options of the calibration, read by the fitting stage (`noncoax fit`).\n\n",
            );
        }
        out.push_str("| key | meaning | unit | accepted | default |\n|---|---|---|---|---|\n");
        for k in KEYS.iter().filter(|k| k.split().0 == section) {
            let default = lookup(defaults, k.path)
                .map(|v| format!("`{}`", format_value(v)))
                .unwrap_or_else(|| {
                    if k.path == "name" {
                        "(required)".into()
                    } else {
                        "(unset)".into()
                    }
                });
            let _ = writeln!(
                out,
                "| `{}` | {} | {} | {} | {} |",
                k.split().1,
                k.meaning,
                unit_words(k.unit),
                k.accepts(),
                default
            );
        }
    }
    out.push_str(
        "\n## The embedded scenes\n\n\
         What each embedded scene sets differently from the defaults\n\
         (`noncoax scene --print NAME` prints the whole scene):\n\n",
    );
    let names: Vec<&str> = scenes.iter().map(|(n, _)| *n).collect();
    let _ = writeln!(out, "| key | {} |", names.join(" | "));
    let _ = writeln!(out, "|---|{}", "---|".repeat(names.len()));
    for k in KEYS {
        if k.path == "name" {
            continue;
        }
        let values: Vec<Option<&toml::Value>> =
            scenes.iter().map(|(_, t)| lookup(t, k.path)).collect();
        let default = lookup(defaults, k.path);
        if values.iter().all(|v| *v == default) {
            continue;
        }
        let cells: Vec<String> = values
            .iter()
            .map(|v| match v {
                Some(v) if Some(*v) != default => format!("`{}`", format_value(v)),
                _ => "".into(),
            })
            .collect();
        let _ = writeln!(out, "| `{}` | {} |", k.path, cells.join(" | "));
    }
    out
}

/// The dotted path of every field `T` reads, structs walked into (an
/// `Option` of a struct too), lists, maps and enums taken as one value:
/// what a scene file may hold, as the parser sees it.
pub fn field_paths<T: DeserializeOwned>() -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    T::deserialize(Walker {
        path: String::new(),
        out: &mut out,
        quiet: false,
    })
    .map_err(|e: de::value::Error| e.to_string())?;
    Ok(out)
}

/// A deserializer that feeds each struct every field it names, with dummy
/// leaf values, and records the path of each leaf.
struct Walker<'a> {
    path: String,
    out: &'a mut Vec<String>,
    quiet: bool,
}

impl Walker<'_> {
    fn leaf(&mut self) {
        if !self.quiet && !self.path.is_empty() {
            self.out.push(self.path.clone());
        }
    }
    fn quiet(&mut self) -> Walker<'_> {
        Walker {
            path: String::new(),
            out: self.out,
            quiet: true,
        }
    }
}

type WalkError = de::value::Error;

macro_rules! leaf {
    ($($method:ident => $visit:ident($($value:expr)?)),* $(,)?) => {
        $(fn $method<V: Visitor<'de>>(mut self, visitor: V) -> Result<V::Value, WalkError> {
            self.leaf();
            visitor.$visit($($value)?)
        })*
    };
}

impl<'de> de::Deserializer<'de> for Walker<'_> {
    type Error = WalkError;

    leaf! {
        deserialize_any => visit_f64(0.0),
        deserialize_bool => visit_bool(false),
        deserialize_i8 => visit_i64(1),
        deserialize_i16 => visit_i64(1),
        deserialize_i32 => visit_i64(1),
        deserialize_i64 => visit_i64(1),
        deserialize_u8 => visit_u64(1),
        deserialize_u16 => visit_u64(1),
        deserialize_u32 => visit_u64(1),
        deserialize_u64 => visit_u64(1),
        deserialize_f32 => visit_f64(0.0),
        deserialize_f64 => visit_f64(0.0),
        deserialize_char => visit_char('a'),
        deserialize_str => visit_str(""),
        deserialize_string => visit_str(""),
        deserialize_bytes => visit_bytes(&[]),
        deserialize_byte_buf => visit_bytes(&[]),
        deserialize_unit => visit_unit(),
        deserialize_identifier => visit_str(""),
        deserialize_ignored_any => visit_unit(),
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, WalkError> {
        visitor.visit_some(self)
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        mut self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        self.leaf();
        visitor.visit_unit()
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_seq<V: Visitor<'de>>(mut self, visitor: V) -> Result<V::Value, WalkError> {
        self.leaf();
        visitor.visit_seq(Items {
            walker: self.quiet(),
            left: 0,
        })
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        mut self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        self.leaf();
        visitor.visit_seq(Items {
            walker: self.quiet(),
            left: len,
        })
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        self.deserialize_tuple(len, visitor)
    }

    fn deserialize_map<V: Visitor<'de>>(mut self, visitor: V) -> Result<V::Value, WalkError> {
        self.leaf();
        visitor.visit_map(Fields {
            walker: self.quiet(),
            fields: &[],
            next: 0,
        })
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        visitor.visit_map(Fields {
            walker: self,
            fields,
            next: 0,
        })
    }

    fn deserialize_enum<V: Visitor<'de>>(
        mut self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        self.leaf();
        visitor.visit_enum(FirstVariant {
            walker: self.quiet(),
            variant: variants.first().copied().unwrap_or(""),
        })
    }
}

struct Items<'a> {
    walker: Walker<'a>,
    left: usize,
}

impl<'de> de::SeqAccess<'de> for Items<'_> {
    type Error = WalkError;
    fn next_element_seed<T: de::DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, WalkError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(self.walker.quiet()).map(Some)
    }
}

struct Fields<'a> {
    walker: Walker<'a>,
    fields: &'static [&'static str],
    next: usize,
}

impl<'de> de::MapAccess<'de> for Fields<'_> {
    type Error = WalkError;
    fn next_key_seed<K: de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, WalkError> {
        let Some(field) = self.fields.get(self.next) else {
            return Ok(None);
        };
        let name: de::value::StrDeserializer<'_, WalkError> = field.into_deserializer();
        seed.deserialize(name).map(Some)
    }
    fn next_value_seed<V: de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, WalkError> {
        let field = self.fields[self.next];
        self.next += 1;
        let path = if self.walker.path.is_empty() {
            field.to_owned()
        } else {
            format!("{}.{field}", self.walker.path)
        };
        seed.deserialize(Walker {
            path,
            out: self.walker.out,
            quiet: self.walker.quiet,
        })
    }
}

struct FirstVariant<'a> {
    walker: Walker<'a>,
    variant: &'static str,
}

impl<'de, 'a> de::EnumAccess<'de> for FirstVariant<'a> {
    type Error = WalkError;
    type Variant = Walker<'a>;
    fn variant_seed<V: de::DeserializeSeed<'de>>(
        self,
        seed: V,
    ) -> Result<(V::Value, Walker<'a>), WalkError> {
        let name: de::value::StrDeserializer<'_, WalkError> = self.variant.into_deserializer();
        Ok((seed.deserialize(name)?, self.walker))
    }
}

impl<'de> de::VariantAccess<'de> for Walker<'_> {
    type Error = WalkError;
    fn unit_variant(self) -> Result<(), WalkError> {
        Ok(())
    }
    fn newtype_variant_seed<T: de::DeserializeSeed<'de>>(
        self,
        seed: T,
    ) -> Result<T::Value, WalkError> {
        seed.deserialize(self)
    }
    fn tuple_variant<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value, WalkError> {
        de::Deserializer::deserialize_tuple(self, len, visitor)
    }
    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        visitor.visit_map(Fields {
            walker: self,
            fields,
            next: 0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::{Scene, SceneError};

    #[test]
    fn every_field_of_the_scene_structs_is_in_the_table_and_every_entry_is_a_field() {
        let fields = field_paths::<Scene>().unwrap();
        // The walk reaches into the sections.
        assert!(fields.contains(&"probes.size".to_owned()), "{fields:?}");
        for f in &fields {
            if f == "fit" {
                // A free table, read by the fitting stage: its keys are the
                // `fit.` entries (held to the fitting options elsewhere).
                assert!(KEYS.iter().any(|k| k.path.starts_with("fit.")));
                continue;
            }
            assert!(
                KEYS.iter().any(|k| k.path == *f),
                "scene field `{f}` has no entry in keys::KEYS"
            );
        }
        for k in KEYS.iter().filter(|k| !k.path.starts_with("fit.")) {
            assert!(
                fields.iter().any(|f| f == k.path),
                "keys::KEYS has `{}`, which no scene struct reads",
                k.path
            );
        }
        let mut paths: Vec<&str> = KEYS.iter().map(|k| k.path).collect();
        paths.sort_unstable();
        paths.dedup();
        assert_eq!(paths.len(), KEYS.len(), "a key is listed twice");
    }

    #[test]
    fn every_entry_has_a_meaning_and_each_section_is_listed_in_one_piece() {
        for k in KEYS {
            assert!(
                !k.meaning.is_empty() && !k.meaning.ends_with('.'),
                "{}",
                k.path
            );
        }
        let order: Vec<&str> = KEYS.iter().map(|k| k.split().0).collect();
        let mut seen: Vec<&str> = Vec::new();
        for s in order {
            if seen.last() != Some(&s) {
                assert!(!seen.contains(&s), "section [{s}] is split in keys::KEYS");
                seen.push(s);
            }
        }
    }

    #[test]
    fn the_field_walk_sees_optional_sections_lists_and_enums() {
        #[derive(serde::Deserialize)]
        #[allow(dead_code)]
        struct Inner {
            a: f64,
            b: Option<u32>,
        }
        #[derive(serde::Deserialize)]
        #[allow(dead_code)]
        enum Word {
            First,
            Second,
        }
        #[derive(serde::Deserialize)]
        #[allow(dead_code)]
        struct Outer {
            inner: Option<Inner>,
            list: Vec<Inner>,
            word: Word,
            pair: [f64; 2],
        }
        let f = field_paths::<Outer>().unwrap();
        assert_eq!(f, ["inner.a", "inner.b", "list", "word", "pair"]);
    }

    /// A value just outside each key's range.
    fn outside(range: &Range) -> Option<String> {
        Some(match *range {
            AtLeast(0) | Switch | Rule(_) => return None,
            AtLeast(n) => format!("{}", n - 1),
            Positive => "0.0".into(),
            NonNegative => "-1e-300".into(),
            Between(lo, _) if lo > 0.0 => format_float(lo * 0.5),
            Between(_, hi) => format_float(hi * 1.01),
            Inside(_, hi) => format_float(hi),
            Friction => "-1e-308".into(),
            OrIntegration(_, hi) => format_float(hi * 1.01),
            Word(_) => "\"no-such-word\"".into(),
        })
    }

    #[test]
    fn a_value_outside_its_range_is_refused_at_its_line_and_column_as_written() {
        let mut tried = 0;
        for k in KEYS {
            let Some(v) = outside(&k.range) else { continue };
            let (section, name) = k.split();
            let text = if section.is_empty() {
                format!("{name} = {v}\nname = \"x\"\n")
            } else {
                format!("name = \"x\"\n\n[{section}]\n  {name} = {v}\n")
            };
            let line = if section.is_empty() { 1 } else { 4 };
            let column = if section.is_empty() { 1 } else { 3 } + name.len() + 3;
            match Scene::from_toml(&text, "t.toml") {
                Err(SceneError::Invalid {
                    field, at, reason, ..
                }) => {
                    assert_eq!(field, k.path, "{text}");
                    let at = at.unwrap_or_else(|| panic!("{}: no location", k.path));
                    assert_eq!((at.line, at.column), (line, column), "{}", k.path);
                    assert!(
                        reason.ends_with(&format!("got {v}")),
                        "{}: {reason}",
                        k.path
                    );
                }
                // A word read straight into an enum is refused by the parser,
                // with its line and the words it accepts.
                Err(SceneError::Parse {
                    at: Some(at),
                    message,
                    ..
                }) if matches!(k.range, Word(_)) => {
                    assert_eq!(at.line, line, "{}", k.path);
                    assert!(message.contains("no-such-word"), "{}: {message}", k.path);
                }
                other => panic!("{}: {v} gave {other:?}", k.path),
            }
            tried += 1;
        }
        assert!(tried > 30, "only {tried} keys tried");
    }

    #[test]
    fn the_listing_reads_back_to_the_same_scene() {
        for (name, _) in crate::schema::EMBEDDED {
            let scene = Scene::resolve(name).unwrap();
            let text = documented(&scene.to_listed_table(), &[format!("scene {name}")]);
            assert!(text.starts_with(&format!("# scene {name}\n")));
            let mut again = Scene::from_toml(&text, "listing").unwrap();
            // The Lode parameter is listed with its value where the scene
            // leaves it unset.
            again.loading.lode = scene.loading.lode;
            again.probes.coaxial_spacing = scene.probes.coaxial_spacing;
            again.probes.shear_spacing = scene.probes.shear_spacing;
            assert_eq!(again, scene, "{name}");
            // Every key of the table is printed after its comment (the
            // Lode parameter in 3D scenes only).
            for k in KEYS
                .iter()
                .filter(|k| !k.path.starts_with("fit."))
                .filter(|k| scene.is_3d() || !crate::schema::SPACE_ONLY.contains(&k.path))
            {
                let line = format!("\n{} = ", k.split().1);
                let at = text
                    .find(&line)
                    .unwrap_or_else(|| panic!("{} not printed", k.path));
                let comment = text[..at].rsplit('\n').next().unwrap();
                assert!(comment.starts_with("# "), "{}: {comment}", k.path);
            }
        }
    }

    #[test]
    fn floats_are_written_to_read_back_exactly() {
        for v in [
            1e-4, 2e-4, 0.577, 1.0, 0.15, 1e-308, 5e-3, 1e6, 123456.5, -0.0, 3.0e-12,
        ] {
            let text = format!("x = {}", format_float(v));
            let t: toml::Table = text.parse().unwrap();
            assert_eq!(t["x"].as_float(), Some(v), "{text}");
        }
        assert_eq!(format_float(1e-4), "1e-4");
        assert_eq!(format_float(2.0), "2.0");
    }
}
