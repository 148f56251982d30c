//! The report's section on the rotation of the principal stress axes: the
//! DEM path of each rotated state (`RUN/rotation/<state>.csv`) against what
//! each model predicts for the same stress path.
//!
//! Every model is the state's elastic compliance (the constant compliance
//! fitted to its elastic twins, stated in the frame of its stress so that
//! it turns with the stress) plus a flow rule in the frame of the current
//! stress, integrated with [`plasticity::path::integrate`] along the
//! *measured* stresses of the rows:
//!
//! - the calibrated rule with the parameters of the state;
//! - the calibrated rule with parameters interpolated in η between the
//!   calibrated states ([`plasticity::path::EtaTable`]; on this path η is
//!   held, so it differs from the first only by the servo's η error and the
//!   chords' midpoints);
//! - coaxial plasticity and Tsutsumi–Hashiguchi with their parameters of
//!   `baselines.json`.
//!
//! The error of a model at an angle is `|ε_model − ε_DEM|/|ε_DEM|` (tensor
//! norms) of the accumulated strain from the stored state. The
//! non-coaxiality angle of a row is the counter-clockwise angle from the
//! principal axes of the stress (at the middle of the row's step) to those
//! of the row's strain increment.

use super::data::{RunData, StateData};
use super::plot::{Figure, GREY, INK, Item, Legend, Panel, palette};
use super::tables::{Pair, Table, full, num};
use anyhow::{Context, Result};
use baselines::DoubleShearing;
use baselines::Model;
use loading::rotation::RotationRow;
use plasticity::path::{EtaTable, MaterialAt, PathPoint, integrate, step_non_coaxiality};
use plasticity::{
    Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule, StrainIncrement, StressBasis,
    Sym2,
};
use probe::elastic::StateElastic;
use run_folder::read_json;
use std::fmt::Write as _;

/// The angles of the error table (degrees).
pub const TABLE_ANGLES: [f64; 4] = [5.0, 15.0, 45.0, 90.0];

/// A rule holds along the path while its error in accumulated strain stays
/// at or below this.
pub const HOLDS_WITHIN: f64 = 0.2;

/// The models compared on the path, in the order of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathModel {
    /// The calibrated rule with the parameters of the state.
    State,
    /// The calibrated rule interpolated in η between states.
    Interpolated,
    /// Coaxial plasticity.
    Coaxial,
    /// Tsutsumi–Hashiguchi.
    Hashiguchi,
    /// Double shearing: its kinematic relation along the path, the
    /// volumetric part of each step's plastic strain from the measured
    /// deviatoric part (`dε_p,d = A·dε_p,s`), which it takes as given.
    DoubleShearing,
}

impl PathModel {
    /// All, in table order.
    pub const ALL: [PathModel; 5] = [
        PathModel::State,
        PathModel::Interpolated,
        PathModel::Coaxial,
        PathModel::Hashiguchi,
        PathModel::DoubleShearing,
    ];

    /// Its name in tables and legends.
    pub fn name(self) -> &'static str {
        match self {
            PathModel::State => "non-coaxial (state)",
            PathModel::Interpolated => "non-coaxial (η-interpolated)",
            PathModel::Coaxial => "coaxial",
            PathModel::Hashiguchi => "Tsutsumi–Hashiguchi",
            PathModel::DoubleShearing => "double shearing",
        }
    }
}

/// A model's prediction along a state's path.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// The model.
    pub model: PathModel,
    /// One point per row.
    pub points: Vec<PathPoint>,
}

/// A rotated state: its rows and the predictions.
#[derive(Debug, Clone, PartialEq)]
pub struct RotatedState {
    /// The state.
    pub name: String,
    /// Its η.
    pub eta: f64,
    /// The DEM rows.
    pub rows: Vec<RotationRow>,
    /// The models' predictions (those that could be built).
    pub predictions: Vec<Prediction>,
    /// The state's elastic compliance, in the frame of its stress.
    pub elastic: ElasticCompliance,
    /// Its stiffness scale `k̄`.
    pub kbar: f64,
}

/// Where a state's elastic compliance comes from: its static elastic tensor
/// (`probes.elastic = "static"`, from `RUN/elastic.json`), or else the
/// constant compliance fitted to its elastic twins.
fn elastic_source(d: &RunData) -> &'static str {
    if static_elastic(d) {
        "the state's static elastic tensor"
    } else {
        "fitted to its elastic twins"
    }
}

fn static_elastic(d: &RunData) -> bool {
    d.scene.probes.elastic == scene::ElasticMethod::Static
}

/// The state's elastic compliance, stated in the frame of its stress: its
/// static tensor where the run's elastic part is static (`tensors`), else
/// the constant compliance of its elastic twins (used probes).
fn elastic_of(s: &StateData, tensors: Option<&[StateElastic]>) -> Result<ElasticCompliance> {
    if let Some(t) = tensors {
        let c = probe::elastic::compliance_of(t, s.name())?;
        return Ok(ElasticCompliance::in_stress_frame_of(c, &s.set.sigma)?);
    }
    let (ds, de): (Vec<Sym2>, Vec<Sym2>) = s
        .used
        .iter()
        .map(|&i| (s.set.samples[i].dsigma, s.set.samples[i].deps_e))
        .unzip();
    let fit = calib::fit_linear(&ds, &de)
        .with_context(|| format!("elastic compliance of state {}", s.name()))?;
    Ok(ElasticCompliance::in_stress_frame_of(
        &fit.compliance,
        &s.set.sigma,
    )?)
}

/// A baseline's rule from its row of `baselines.json`.
fn baseline_rule(s: &StateData, model: Model) -> Option<NonCoaxialRule> {
    let b = s.baselines.iter().find(|b| b.model == model)?;
    let kbar = s.record.kbar;
    let (n1, m1) = (b.n1?, b.m1?);
    NonCoaxialRule::new(
        b.k1_kbar? / kbar,
        b.k2_kbar?.max(0.0) / kbar,
        Components::new(n1[0], n1[1], 0.0),
        Components::new(m1[0], m1[1], m1[2]),
    )
    .ok()
}

/// The rotated states of the run with their predictions, or an empty list
/// where no probed state has a rotation table.
pub fn load(d: &RunData) -> Result<Vec<RotatedState>> {
    let tensors: Option<Vec<StateElastic>> = if static_elastic(d) && d.run.elastic_json().exists() {
        Some(read_json(&d.run.elastic_json())?)
    } else {
        None
    };
    let tensors = tensors.as_deref();
    let mut table = Vec::new();
    for s in &d.probed {
        if let (Some(rule), Ok(e)) = (s.rule, elastic_of(s, tensors)) {
            table.push((s.record.eta, ElastoPlastic::new(e, rule)?));
        }
    }
    let interpolated = (!table.is_empty())
        .then(|| EtaTable::new(table))
        .transpose()?;
    let mut out = Vec::new();
    for s in &d.probed {
        let path = d.run.rotation_csv(s.name());
        if !path.exists() {
            continue;
        }
        let rows: Vec<RotationRow> = run_folder::read_csv(&path)?;
        if rows.len() < 2 {
            continue;
        }
        let elastic = elastic_of(s, tensors)?;
        let stresses: Vec<Sym2> = rows.iter().map(RotationRow::sigma).collect();
        let mut predictions = Vec::new();
        for model in PathModel::ALL {
            let rule = |r: NonCoaxialRule| -> Box<dyn MaterialAt> {
                Box::new(ElastoPlastic::new(elastic, r).expect("checked elastic"))
            };
            let material: Option<Box<dyn MaterialAt>> = match model {
                PathModel::State => s.rule.map(rule),
                PathModel::Interpolated => interpolated
                    .clone()
                    .map(|t| -> Box<dyn MaterialAt> { Box::new(t) }),
                PathModel::Coaxial => baseline_rule(s, Model::Coaxial).map(rule),
                PathModel::Hashiguchi => baseline_rule(s, Model::Hashiguchi).map(rule),
                // Not a flow rule: its path is built from the DEM's own.
                PathModel::DoubleShearing => {
                    if let Some(ds) = s.double_shearing {
                        predictions.push(Prediction {
                            model,
                            points: double_shearing_path(&rows, &elastic, &ds),
                        });
                    }
                    None
                }
            };
            if let Some(m) = material {
                let points = integrate(m.as_ref(), &stresses).with_context(|| {
                    format!("{} along the rotation of {}", model.name(), s.name())
                })?;
                predictions.push(Prediction { model, points });
            }
        }
        out.push(RotatedState {
            name: s.name().to_owned(),
            eta: s.record.eta,
            rows,
            predictions,
            elastic,
            kbar: s.record.kbar,
        });
    }
    Ok(out)
}

/// The index of the first row at angle `theta` (degrees) on the way out,
/// if the path reaches it.
fn row_at(rows: &[RotationRow], theta: f64) -> Option<usize> {
    let mut best = None;
    for (i, r) in rows.iter().enumerate() {
        if i > 0 && r.theta_deg < rows[i - 1].theta_deg {
            break;
        }
        if (r.theta_deg - theta).abs() < 1e-9 {
            best = Some(i);
            break;
        }
    }
    best
}

/// `|ε_model − ε_DEM|/|ε_DEM|` at row `i` (`None` where the DEM strain is
/// zero).
pub fn strain_error(s: &RotatedState, p: &Prediction, i: usize) -> Option<f64> {
    let dem = s.rows[i].eps();
    let n = dem.norm();
    (n > 0.0).then(|| (p.points[i].eps() - dem).norm() / n)
}

/// The largest angle on the way out up to which the model's error stays
/// within [`HOLDS_WITHIN`] at every row, and whether it holds to the end
/// of the outward path.
pub fn holds_up_to(s: &RotatedState, p: &Prediction) -> (f64, bool) {
    let mut last = 0.0;
    for i in 1..s.rows.len() {
        if s.rows[i].theta_deg < s.rows[i - 1].theta_deg {
            return (last, true);
        }
        match strain_error(s, p, i) {
            Some(e) if e > HOLDS_WITHIN => return (last, false),
            _ => last = s.rows[i].theta_deg,
        }
    }
    (last, true)
}

/// The DEM plastic strain accumulated to each row: the sum of the rows'
/// [`dem_plastic_increment`]s.
fn dem_plastic(s: &RotatedState) -> Vec<Sym2> {
    let mut acc = Sym2::ZERO;
    let mut out = vec![acc];
    for i in 1..s.rows.len() {
        acc += dem_plastic_increment(s, i);
        out.push(acc);
    }
    out
}

/// `|ε_p,model − ε_p,DEM|/|ε_p,DEM|` at row `i`, the DEM plastic strain
/// estimated with the state's elastic compliance (`None` where it is zero).
pub fn plastic_error(dem_plastic: &[Sym2], p: &Prediction, i: usize) -> Option<f64> {
    let n = dem_plastic[i].norm();
    (n > 0.0).then(|| (p.points[i].eps_plastic - dem_plastic[i]).norm() / n)
}

/// The tables of the section: the errors in accumulated strain at each of
/// [`TABLE_ANGLES`] (`–` where the path does not reach it) with how far
/// each model holds, and the errors of the plastic part alone with those in
/// the angle of the plastic strain rate.
pub struct ErrorTables {
    /// Total strain: Markdown and the CSV of both tables.
    pub total: Pair,
    /// Plastic strain and the angle of its rate, Markdown.
    pub plastic: Table,
}

/// The [`ErrorTables`] of the rotated states (`metrics` in the same order):
/// a row per state and model.
pub fn errors(states: &[RotatedState], metrics: &[StateMetrics]) -> ErrorTables {
    let mut headers = vec!["state", "η", "model"];
    let labels: Vec<String> = TABLE_ANGLES
        .iter()
        .map(|a| format!("error at {a}°"))
        .collect();
    headers.extend(labels.iter().map(String::as_str));
    let mut plastic_headers = headers.clone();
    let psi_labels: Vec<String> = TABLE_ANGLES
        .iter()
        .map(|a| format!("Δψ(dε_p) at {a}°"))
        .collect();
    plastic_headers.extend(psi_labels.iter().map(String::as_str));
    let mut plastic = Table::new(&plastic_headers);
    headers.push("holds (≤ 20 %) up to");
    let mut md = Table::new(&headers);
    let mut csv_headers = vec!["state", "eta", "model"];
    let cols = |prefix: &str| -> Vec<String> {
        TABLE_ANGLES
            .iter()
            .map(|a| format!("{prefix}_{a}deg"))
            .collect()
    };
    let (total_cols, plastic_cols, psi_cols) = (
        cols("error"),
        cols("plastic_error"),
        cols("psi_plastic_error"),
    );
    for c in [&total_cols, &plastic_cols, &psi_cols] {
        csv_headers.extend(c.iter().map(String::as_str));
    }
    csv_headers.extend(["holds_up_to_deg", "holds_whole_path"]);
    let mut csv = Table::new(&csv_headers);
    let pct = |e: &Option<f64>| e.map_or("–".into(), |e| format!("{:.1} %", 100.0 * e));
    let deg = |e: &Option<f64>| e.map_or("–".into(), |e| format!("{e:+.1}°"));
    let full = |e: &Option<f64>| full(*e);
    for (s, m) in states.iter().zip(metrics) {
        for (p, mm) in s.predictions.iter().zip(&m.models) {
            let (up_to, whole) = holds_up_to(s, p);
            let head = vec![s.name.clone(), num(s.eta), p.model.name().to_owned()];
            let mut row = head.clone();
            row.extend(mm.total.iter().map(pct));
            row.push(if whole {
                format!("{up_to:.0}° (whole path)")
            } else {
                format!("{up_to:.0}°")
            });
            md.push(row);
            let mut row = head;
            row.extend(mm.plastic.iter().map(pct));
            row.extend(mm.psi_error_deg.iter().map(deg));
            plastic.push(row);
            let mut c = vec![
                s.name.clone(),
                format!("{}", s.eta),
                p.model.name().to_owned(),
            ];
            c.extend(mm.total.iter().map(full));
            c.extend(mm.plastic.iter().map(full));
            c.extend(mm.psi_error_deg.iter().map(full));
            c.extend([format!("{up_to}"), format!("{whole}")]);
            csv.push(c);
        }
    }
    ErrorTables {
        total: Pair {
            name: "rotation",
            md,
            csv,
        },
        plastic,
    }
}

/// Counter-clockwise non-coaxiality angles (degrees) of the rows' strain
/// increments `deps(i)` against the stresses, at `θ` of the row; rows whose
/// increment has no deviator are left out.
fn angles(s: &RotatedState, deps: impl Fn(usize) -> Sym2) -> Vec<(f64, f64)> {
    (1..s.rows.len())
        .filter_map(|i| {
            let (a, b) = (s.rows[i - 1].sigma(), s.rows[i].sigma());
            let psi = step_non_coaxiality(&deps(i), &a, &b)?;
            Some((
                0.5 * (s.rows[i - 1].theta_deg + s.rows[i].theta_deg),
                -psi.to_degrees(),
            ))
        })
        .collect()
}

/// The DEM strain increment of row `i`.
fn dem_increment(s: &RotatedState, i: usize) -> Sym2 {
    s.rows[i].eps() - s.rows[i - 1].eps()
}

/// The DEM plastic strain increment of row `i`, estimated with the state's
/// elastic compliance in the frame of the step's midpoint stress.
fn dem_plastic_increment(s: &RotatedState, i: usize) -> Sym2 {
    dem_split(&s.rows, &s.elastic, i).plastic
}

/// The DEM strain increment of row `i` split into an elastic part, the
/// compliance `elastic` in the frame of the step's midpoint stress applied
/// to the step's stress increment, and the rest, the plastic part.
fn dem_split(rows: &[RotationRow], elastic: &ElasticCompliance, i: usize) -> StrainIncrement {
    let (a, b) = (rows[i - 1].sigma(), rows[i].sigma());
    let e = match StressBasis::of(&plasticity::path::midpoint(&a, &b)) {
        Ok(basis) => elastic.at(&basis).apply(&(b - a)),
        Err(_) => Sym2::ZERO,
    };
    StrainIncrement {
        elastic: e,
        plastic: rows[i].eps() - rows[i - 1].eps() - e,
    }
}

/// Double shearing along the DEM path: each step's elastic part as the
/// rules have it, and its plastic part with the deviatoric components of
/// the DEM's (`dε_p,s`, `dε_p,q` in the frame of the step's midpoint
/// stress) and the volumetric component its relation gives, `A·dε_p,s`.
/// Only that relation is a prediction here.
fn double_shearing_path(
    rows: &[RotationRow],
    elastic: &ElasticCompliance,
    ds: &DoubleShearing,
) -> Vec<PathPoint> {
    let mut out = vec![PathPoint {
        sigma: rows[0].sigma(),
        deps: StrainIncrement {
            elastic: Sym2::ZERO,
            plastic: Sym2::ZERO,
        },
        zone: None,
        eps_elastic: Sym2::ZERO,
        eps_plastic: Sym2::ZERO,
    }];
    for i in 1..rows.len() {
        let dem = dem_split(rows, elastic, i);
        let mid = plasticity::path::midpoint(&rows[i - 1].sigma(), &rows[i].sigma());
        let plastic = StressBasis::of(&mid).map_or(Sym2::ZERO, |b| ds.predict_in(&b, &dem.plastic));
        let prev = out.last().expect("the first point is in");
        let deps = StrainIncrement {
            elastic: dem.elastic,
            plastic,
        };
        out.push(PathPoint {
            sigma: rows[i].sigma(),
            deps,
            zone: None,
            eps_elastic: prev.eps_elastic + deps.elastic,
            eps_plastic: prev.eps_plastic + deps.plastic,
        });
    }
    out
}

/// The figure of one rotated state: strain paths, volumetric strain and the
/// non-coaxiality angles of the total and plastic strain increments
/// against θ, DEM and every model.
pub fn figure(s: &RotatedState) -> Figure {
    let k = 1e3;
    let dem_colour = INK;
    let dev = |e: Sym2| (k * 0.5 * (e.xx - e.yy), k * e.xy);
    let mut paths = Panel::new(
        "deviatoric strain path",
        "(ε_xx − ε_yy)/2 × 10³",
        "ε_xy × 10³",
    )
    .with(Item::line(s.rows.iter().map(|r| dev(r.eps())).collect(), dem_colour, 3).labelled("DEM"));
    let mut vol = Panel::new(
        "volumetric strain",
        "θ (°)",
        "ε_v = ε_xx + ε_yy × 10³ (dilation > 0)",
    )
    .with(
        Item::line(
            s.rows
                .iter()
                .map(|r| (r.theta_deg, k * r.eps().trace()))
                .collect(),
            dem_colour,
            3,
        )
        .labelled("DEM"),
    );
    let row_theta = |i: usize| s.rows[i].theta_deg;
    let mut psi = Panel::new(
        "non-coaxiality of dε",
        "θ (°)",
        "ψ(dε) (°, strain ahead of stress > 0)",
    )
    .with(Item::line(angles(s, |i| dem_increment(s, i)), dem_colour, 3).labelled("DEM"));
    let mut psi_p = Panel::new(
        "non-coaxiality of dε_p",
        "θ (°)",
        "ψ(dε_p) (°, strain ahead of stress > 0)",
    )
    .with(
        Item::line(angles(s, |i| dem_plastic_increment(s, i)), dem_colour, 3)
            .labelled("DEM (dε − C_e·dσ)"),
    );
    for (j, p) in s.predictions.iter().enumerate() {
        let c = palette(j);
        // The interpolated rule lies on the state's, and double shearing's
        // deviatoric part is the DEM's: dashed, so that what they cover shows.
        let dashed = |item: Item| {
            if matches!(p.model, PathModel::Interpolated | PathModel::DoubleShearing) {
                item.dashed()
            } else {
                item
            }
        };
        paths = paths.with(dashed(
            Item::line(p.points.iter().map(|q| dev(q.eps())).collect(), c, 2)
                .labelled(p.model.name()),
        ));
        vol = vol.with(dashed(Item::line(
            p.points
                .iter()
                .enumerate()
                .map(|(i, q)| (row_theta(i), k * q.eps().trace()))
                .collect(),
            c,
            2,
        )));
        psi = psi.with(dashed(Item::line(
            angles(s, |i| p.points[i].deps.total()),
            c,
            2,
        )));
        psi_p = psi_p.with(dashed(Item::line(
            angles(s, |i| p.points[i].deps.plastic),
            c,
            2,
        )));
    }
    let zero = |p: Panel| {
        let p = p.fit_ranges(true);
        let x = p.x;
        p.with(Item::line(vec![(x.0, 0.0), (x.1, 0.0)], GREY, 1))
    };
    Figure::grid(
        format!("rotation-{}", s.name),
        format!(
            "Rotation of the principal stress axes at constant p and q — state {} (η = {})",
            s.name,
            num(s.eta)
        ),
        (2, 2),
        (700, 560),
        vec![
            paths.fit_ranges(true).legend_at(Legend::UpperLeft),
            zero(vol),
            zero(psi),
            zero(psi_p),
        ],
    )
    .with_note(
        "Models integrated along the measured DEM stresses, each with the state's elastic compliance turning with the stress; ψ counter-clockwise from the stress axes.",
    )
}

/// The tables of the section.
pub struct Sections<'a> {
    /// The models' errors.
    pub errors: &'a ErrorTables,
    /// The DEM along the path.
    pub dem: &'a Pair,
    /// DEM against the rule's two mechanisms.
    pub mechanisms: &'a Pair,
    /// The re-probed states, where the run has them.
    pub reprobe: Option<&'a Pair>,
}

/// The Markdown of the section: what was run, the tables, the plain reading
/// of how far the rule holds, and the figures.
pub fn markdown(d: &RunData, states: &[RotatedState], t: &Sections<'_>, figures: bool) -> String {
    let tables = t.errors;
    let table = &tables.total;
    let mut o = String::new();
    let r = &d.scene.rotation;
    if states.is_empty() {
        if r.enabled {
            let _ = writeln!(
                o,
                "## Rotation of the principal stress axes\n\nThe scene asks for the rotation (`rotation.enabled = true`) but the run holds no rotation table of a fitted state: run `noncoax rotate {}`.\n",
                d.run.root().display()
            );
        }
        return o;
    }
    o.push_str("## Rotation of the principal stress axes\n\n");
    let _ = writeln!(
        o,
        "From each stored state, full stress control along `σ(θ) = −p·δ + q·(cos 2θ, −cos 2θ, sin 2θ)` at the state's p and q: the principal axes turn counter-clockwise{} in ramps of at most {}° at `|dσ/dt| = k̄·ε̇(I)`, I = {} (`RUN/rotation/<state>.csv`). A coaxial theory predicts no plastic strain for this path. Each model is the state's elastic compliance ({}, turning with the stress) plus its flow rule in the frame of the current stress, integrated along the measured stresses; the error is `|ε_model − ε_DEM|/|ε_DEM|` of the strain accumulated from the stored state. Double shearing is no flow rule: along the path it takes the deviatoric part of each step's DEM plastic strain as given and predicts only the volumetric part from its relation, so its angle error is zero by construction and its plastic error is that of the relation alone.\n",
        if r.back { ", and back to 0°" } else { "" },
        super::input(r.step_deg),
        super::input(r.inertial_number),
        elastic_source(d)
    );
    o.push_str("**Error in the accumulated strain**\n\n");
    o.push_str(&table.md.markdown());
    o.push('\n');
    let _ = writeln!(
        o,
        "**Error in the accumulated plastic strain, and in the angle of the plastic strain rate** (DEM: `Σ(dε − C_e·dσ)` with the state's elastic compliance; a coaxial rule predicts almost none, an error near 100 %. `Δψ = ψ_model − ψ_DEM` of the plastic strain increment summed over the last {}° before the angle, against the stress in the middle of that span; `–` where the model predicts no plastic strain)\n",
        super::input(RATE_WINDOW_DEG)
    );
    o.push_str(&tables.plastic.markdown());
    o.push('\n');
    let path = format!("tables/{}.csv", table.name);
    let _ = writeln!(o, "CSV: [{path}]({path})\n");
    o.push_str("**The DEM along the path**: the accumulated strain and its plastic part, and the non-coaxiality angles `ψ` of the strain rate and of the plastic strain rate (over the same spans; 45° is a rate purely along `q̂`)\n\n");
    o.push_str(&t.dem.md.markdown());
    let path = format!("tables/{}.csv", t.dem.name);
    let _ = writeln!(o, "\nCSV: [{path}]({path})\n");
    o.push_str("**Where the plastic strain goes: the DEM against the rule's two mechanisms.** The plastic strain of each span per unit of stress path (`Σ dε_p` in the frame `(d̂, ŝ, q̂)` of each step's stress over `Σ‖dσ‖`, times k̄). On this path `dσ` lies along `q̂`, so the calibrated rule's in-plane part (`d̂`, `ŝ`) is its mechanism 1, loaded by `M̂1·q̂·|dσ_q|` along `N̂1`, and its `q̂` part is mechanism 2, `K2·dσ_q`.\n\n");
    o.push_str(&t.mechanisms.md.markdown());
    let path = format!("tables/{}.csv", t.mechanisms.name);
    let _ = writeln!(o, "\nCSV: [{path}]({path})\n");
    if let Some(rp) = t.reprobe {
        let _ = writeln!(
            o,
            "**The state along the rotation, probed again.** At {} a copy of the rotating packing was relaxed at its stress (as a stored state is) and probed in {}×{} directions{}, beside the stored state itself at 0° in the same directions (`RUN/rotation/at<angle>/`, each an ordinary run folder). Each is fitted in the frame of its own stress, so an unchanged material gives ratios of 1 and angles of 0.\n",
            r.reprobe_deg
                .iter()
                .map(|a| format!("{}°", super::input(*a)))
                .collect::<Vec<_>>()
                .join(" and "),
            r.reprobe_rings,
            r.reprobe_per_ring,
            if d.scene.probes.pole {
                " and the pole"
            } else {
                ""
            }
        );
        o.push_str(&rp.md.markdown());
        let path = format!("tables/{}.csv", rp.name);
        let _ = writeln!(o, "\nCSV: [{path}]({path})\n");
    }
    o.push_str("On this path η is held, so the η-interpolated parameters are those of the state up to the servo's error in η: the two rows differ only there.\n\n");
    for s in states {
        let Some(state) = s.predictions.iter().find(|p| p.model == PathModel::State) else {
            continue;
        };
        let (up_to, whole) = holds_up_to(s, state);
        let end = s.rows.iter().map(|r| r.theta_deg).fold(0.0, f64::max);
        let verdict = if whole {
            format!(
                "the rule calibrated at this state keeps the accumulated strain within {:.0} % of DEM over the whole outward path (to {end:.0}°)",
                100.0 * HOLDS_WITHIN
            )
        } else if up_to == 0.0 {
            format!(
                "the rule calibrated at this state is off by more than {:.0} % from the first step",
                100.0 * HOLDS_WITHIN
            )
        } else {
            format!(
                "the rule calibrated at this state holds within {:.0} % up to θ = {up_to:.0}° and not beyond",
                100.0 * HOLDS_WITHIN
            )
        };
        let coax = s
            .predictions
            .iter()
            .find(|p| p.model == PathModel::Coaxial)
            .map(|p| holds_up_to(s, p));
        let compare = coax
            .map(|(c, w)| {
                let how = if w {
                    "over the whole path".to_owned()
                } else if c == 0.0 {
                    "not even over the first step".to_owned()
                } else {
                    format!("up to {c:.0}°")
                };
                format!("; coaxial plasticity holds {how}")
            })
            .unwrap_or_default();
        // The plastic part at the farthest angle of the table reached.
        let dem_p = dem_plastic(s);
        let far = TABLE_ANGLES
            .iter()
            .rev()
            .find_map(|&a| row_at(&s.rows, a).map(|i| (a, i)));
        let plastic = far
            .map(|(a, i)| {
                let of = |m: PathModel| {
                    s.predictions
                        .iter()
                        .find(|p| p.model == m)
                        .and_then(|p| plastic_error(&dem_p, p, i))
                        .map_or("–".to_owned(), |e| format!("{:.0} %", 100.0 * e))
                };
                let dem = s.rows[i].eps().norm();
                let elastic = if dem > 0.0 {
                    format!(
                        "; the elastic strain, the same in every model, is {:.0} % of the DEM strain there",
                        100.0 * state.points[i].eps_elastic.norm() / dem
                    )
                } else {
                    String::new()
                };
                format!(
                    " Its plastic part alone is off by {} at {a:.0}° (Tsutsumi–Hashiguchi {}, coaxial {}){elastic}.",
                    of(PathModel::State),
                    of(PathModel::Hashiguchi),
                    of(PathModel::Coaxial)
                )
            })
            .unwrap_or_default();
        let lag = s
            .rows
            .iter()
            .map(|r| r.theta_deg - r.fabric_axis_deg)
            .fold(0.0_f64, |m, v| if v.abs() > m.abs() { v } else { m });
        let a0 = s.rows[0].anisotropy;
        let a_end = s.rows.last().map_or(a0, |r| r.anisotropy);
        let (a_min, a_max) = s.rows.iter().fold((a0, a0), |(lo, hi), r| {
            (lo.min(r.anisotropy), hi.max(r.anisotropy))
        });
        let _ = writeln!(
            o,
            "- State {} (η = {}): {verdict}{compare}.{plastic} Along the path the fabric's axis lags the stress's by up to {:.1}° (negative: ahead) and its anisotropy goes from {} to {} (between {} and {} on the way).",
            s.name,
            num(s.eta),
            lag,
            num(a0),
            num(a_end),
            num(a_min),
            num(a_max)
        );
    }
    o.push_str("\nAn incremental rule calibrated at one state describes increments from that state. As the axes turn, the fabric turns behind them and changes, so the assembly leaves the state that was probed: where the rule stops holding measures how far one state's probes reach along this path.\n\n");
    for s in states {
        super::figure(
            &mut o,
            figures,
            &format!("rotation-{}", s.name),
            &format!(
                "State {}: strain paths, volumetric strain and non-coaxiality against θ, DEM and the models",
                s.name
            ),
        );
    }
    o
}

/// The span of the rows (degrees) over which the angle of a strain rate is
/// read at an angle of the table: the increments of the rows of the last
/// `RATE_WINDOW_DEG` before it, summed, against the stress at the middle of
/// that span (a single 1° row's plastic increment is small against the
/// packing's noise).
pub const RATE_WINDOW_DEG: f64 = 5.0;

/// The non-coaxiality angle (degrees, strain ahead of stress > 0) of the
/// sum of `deps(j)` over the rows of the [`RATE_WINDOW_DEG`] window ending
/// at row `i`; `None` where the sum has no deviator.
fn window_psi(s: &RotatedState, i: usize, deps: impl Fn(usize) -> Sym2) -> Option<f64> {
    if i == 0 || s.rows.len() < 2 {
        return None;
    }
    let d = (s.rows[1].theta_deg - s.rows[0].theta_deg).abs().max(1e-12);
    let w = ((RATE_WINDOW_DEG / d).round() as usize).clamp(1, i);
    let start = i - w;
    let sum = (start + 1..=i).map(deps).fold(Sym2::ZERO, |a, b| a + b);
    step_non_coaxiality(&sum, &s.rows[start].sigma(), &s.rows[i].sigma()).map(|p| -p.to_degrees())
}

/// `a − b` for angles of axes (degrees, defined modulo 180°), in
/// `(−90°, 90°]`.
fn axial_difference(a: f64, b: f64) -> f64 {
    let w = (a - b).rem_euclid(180.0);
    if w > 90.0 { w - 180.0 } else { w }
}

/// Mean and standard deviation of angles of axes (degrees, modulo 180°):
/// those of the doubled angles, halved, so that −89° and 89° average to
/// 90°, not 0°.
fn axial_mean_std(v: &[f64]) -> (Option<f64>, Option<f64>) {
    let doubled: Vec<f64> = v.iter().map(|a| 2.0 * a).collect();
    (
        study::stats::circular_mean_deg(&doubled).map(|m| m / 2.0),
        study::stats::circular_std_deg(&doubled).map(|s| s / 2.0),
    )
}

/// The DEM at an angle of the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemAt {
    /// The angle θ (degrees).
    pub theta: f64,
    /// The strain accumulated from the stored state.
    pub eps: Sym2,
    /// Its plastic part, `Σ(dε − C_e·dσ)`.
    pub eps_plastic: Sym2,
    /// The non-coaxiality angle of the strain rate there (degrees, over
    /// [`RATE_WINDOW_DEG`]).
    pub psi_deg: Option<f64>,
    /// That of the plastic strain rate.
    pub psi_plastic_deg: Option<f64>,
}

/// A model against the DEM at the angles of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelMetrics {
    /// The model.
    pub model: PathModel,
    /// `|ε_model − ε_DEM|/|ε_DEM|`, accumulated strain.
    pub total: Vec<Option<f64>>,
    /// The same for the plastic part.
    pub plastic: Vec<Option<f64>>,
    /// `ψ_model − ψ_DEM` of the plastic strain rate (degrees), `None` where
    /// either has no deviator (coaxial plasticity predicts no plastic
    /// strain on this path).
    pub psi_error_deg: Vec<Option<f64>>,
}

/// The plastic strain of a span of the path, per unit of stress path:
/// `Σ dε_p` in the frame `(d̂, ŝ, q̂)` of each step's midpoint stress over
/// `Σ‖dσ‖`, times `k̄` (a compliance, as `K1·k̄`). Of the calibrated rule,
/// the `d̂` and `ŝ` parts are its mechanism 1 (`N̂1` is in-plane) and the
/// `q̂` part its mechanism 2 (`K2·dσ_q`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// From (degrees).
    pub from: f64,
    /// To (degrees).
    pub to: f64,
    /// The DEM's.
    pub dem: Components,
    /// The calibrated rule's (the state's parameters), where it has one.
    pub rule: Option<Components>,
    /// Double shearing's, where it is calibrated: the DEM's deviatoric
    /// parts and the volumetric part of its relation, `A·dε_p,s`.
    pub double_shearing: Option<Components>,
}

/// Everything the tables say of one rotated state.
#[derive(Debug, Clone, PartialEq)]
pub struct StateMetrics {
    /// The state.
    pub name: String,
    /// Its η.
    pub eta: f64,
    /// The DEM at each angle of [`TABLE_ANGLES`] (`None` where the path
    /// does not reach it).
    pub dem: Vec<Option<DemAt>>,
    /// Each model.
    pub models: Vec<ModelMetrics>,
    /// The spans between the angles of the table, from 0°.
    pub spans: Vec<Span>,
}

/// The [`StateMetrics`] of a rotated state.
pub fn metrics(s: &RotatedState) -> StateMetrics {
    let dem_p = dem_plastic(s);
    let at: Vec<Option<usize>> = TABLE_ANGLES.iter().map(|&a| row_at(&s.rows, a)).collect();
    let dem_psi: Vec<Option<f64>> = at
        .iter()
        .map(|i| i.and_then(|i| window_psi(s, i, |j| dem_plastic_increment(s, j))))
        .collect();
    let dem = at
        .iter()
        .zip(&dem_psi)
        .map(|(i, &psi_p)| {
            i.map(|i| DemAt {
                theta: s.rows[i].theta_deg,
                eps: s.rows[i].eps(),
                eps_plastic: dem_p[i],
                psi_deg: window_psi(s, i, |j| dem_increment(s, j)),
                psi_plastic_deg: psi_p,
            })
        })
        .collect();
    let models = s
        .predictions
        .iter()
        .map(|p| ModelMetrics {
            model: p.model,
            total: at
                .iter()
                .map(|i| i.and_then(|i| strain_error(s, p, i)))
                .collect(),
            plastic: at
                .iter()
                .map(|i| i.and_then(|i| plastic_error(&dem_p, p, i)))
                .collect(),
            psi_error_deg: at
                .iter()
                .zip(&dem_psi)
                .map(|(i, d)| {
                    let m = i.and_then(|i| window_psi(s, i, |j| p.points[j].deps.plastic))?;
                    Some(axial_difference(m, (*d)?))
                })
                .collect(),
        })
        .collect();
    let rule = s.predictions.iter().find(|p| p.model == PathModel::State);
    let ds = s
        .predictions
        .iter()
        .find(|p| p.model == PathModel::DoubleShearing);
    let mut spans = Vec::new();
    let mut from = (0.0, Some(0));
    for (k, &a) in TABLE_ANGLES.iter().enumerate() {
        if let (Some(i0), Some(i1)) = (from.1, at[k]) {
            let per = |deps: &dyn Fn(usize) -> Sym2| {
                let mut c = Components::new(0.0, 0.0, 0.0);
                let mut path = 0.0;
                for j in i0 + 1..=i1 {
                    let (a, b) = (s.rows[j - 1].sigma(), s.rows[j].sigma());
                    if let Ok(basis) = StressBasis::of(&plasticity::path::midpoint(&a, &b)) {
                        c += basis.components(&deps(j));
                        path += (b - a).norm();
                    }
                }
                c * (s.kbar / path.max(f64::MIN_POSITIVE))
            };
            spans.push(Span {
                from: from.0,
                to: a,
                dem: per(&|j| dem_plastic_increment(s, j)),
                rule: rule.map(|p| per(&|j| p.points[j].deps.plastic)),
                double_shearing: ds.map(|p| per(&|j| p.points[j].deps.plastic)),
            });
        }
        from = (a, at[k]);
    }
    StateMetrics {
        name: s.name.clone(),
        eta: s.eta,
        dem,
        models,
        spans,
    }
}

/// The DEM along the path at the angles of the table (`tables/rotation-dem.csv`).
pub fn dem_table(metrics: &[StateMetrics]) -> Pair {
    let mut md = Table::new(&[
        "state",
        "η",
        "θ",
        "|ε| × 10³",
        "|ε_p| × 10³",
        "|ε_p|/|ε|",
        "ψ(dε)",
        "ψ(dε_p)",
    ]);
    let mut csv = Table::new(&[
        "state",
        "eta",
        "theta_deg",
        "eps_xx",
        "eps_yy",
        "eps_xy",
        "eps_p_xx",
        "eps_p_yy",
        "eps_p_xy",
        "psi_deg",
        "psi_plastic_deg",
    ]);
    let deg = |x: Option<f64>| x.map_or("–".into(), |v| format!("{v:.1}°"));
    for m in metrics {
        for d in m.dem.iter().flatten() {
            let n = d.eps.norm();
            md.push(vec![
                m.name.clone(),
                num(m.eta),
                format!("{:.0}°", d.theta),
                format!("{:.3}", 1e3 * n),
                format!("{:.3}", 1e3 * d.eps_plastic.norm()),
                if n > 0.0 {
                    format!("{:.2}", d.eps_plastic.norm() / n)
                } else {
                    "–".into()
                },
                deg(d.psi_deg),
                deg(d.psi_plastic_deg),
            ]);
            csv.push(vec![
                m.name.clone(),
                format!("{}", m.eta),
                format!("{}", d.theta),
                format!("{}", d.eps.xx),
                format!("{}", d.eps.yy),
                format!("{}", d.eps.xy),
                format!("{}", d.eps_plastic.xx),
                format!("{}", d.eps_plastic.yy),
                format!("{}", d.eps_plastic.xy),
                full(d.psi_deg),
                full(d.psi_plastic_deg),
            ]);
        }
    }
    Pair {
        name: "rotation-dem",
        md,
        csv,
    }
}

/// The plastic strain per unit of stress path of each span, DEM against
/// the calibrated rule's two mechanisms (`tables/rotation-mechanisms.csv`).
pub fn mechanisms_table(metrics: &[StateMetrics]) -> Pair {
    let mut md = Table::new(&[
        "state",
        "η",
        "span",
        "DEM d̂",
        "DEM ŝ",
        "DEM q̂",
        "rule d̂ (mech. 1)",
        "rule ŝ (mech. 1)",
        "rule q̂ (mech. 2)",
        "double shearing d̂ (A·DEM ŝ)",
    ]);
    let mut csv = Table::new(&[
        "state",
        "eta",
        "from_deg",
        "to_deg",
        "dem_d",
        "dem_s",
        "dem_q",
        "rule_d",
        "rule_s",
        "rule_q",
        "double_shearing_d",
    ]);
    let f = |x: f64| format!("{x:.3}");
    for m in metrics {
        for sp in &m.spans {
            let r = sp.rule;
            let rc = |g: fn(&Components) -> f64| r.map_or("–".into(), |c| f(g(&c)));
            let rf = |g: fn(&Components) -> f64| r.map_or(String::new(), |c| format!("{}", g(&c)));
            md.push(vec![
                m.name.clone(),
                num(m.eta),
                format!("{:.0}–{:.0}°", sp.from, sp.to),
                f(sp.dem.d),
                f(sp.dem.s),
                f(sp.dem.q),
                rc(|c| c.d),
                rc(|c| c.s),
                rc(|c| c.q),
                sp.double_shearing.map_or("–".into(), |c| f(c.d)),
            ]);
            csv.push(vec![
                m.name.clone(),
                format!("{}", m.eta),
                format!("{}", sp.from),
                format!("{}", sp.to),
                format!("{}", sp.dem.d),
                format!("{}", sp.dem.s),
                format!("{}", sp.dem.q),
                rf(|c| c.d),
                rf(|c| c.s),
                rf(|c| c.q),
                sp.double_shearing
                    .map_or(String::new(), |c| format!("{}", c.d)),
            ]);
        }
    }
    Pair {
        name: "rotation-mechanisms",
        md,
        csv,
    }
}

/// A state probed again along its rotation: its fit in
/// `RUN/rotation/at<angle>/fits.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct Reprobed {
    /// The angle (degrees; 0 for the stored state itself).
    pub angle: f64,
    /// The state's record there.
    pub record: loading::StateRecord,
    /// Its fit, or why it has none.
    pub fit: std::result::Result<calib::FitRow, String>,
}

/// The re-probed states of the run (`rotation.reprobe_deg`), by state and
/// angle, 0° first; empty where the run has none.
pub fn reprobed(d: &RunData) -> Result<Vec<Reprobed>> {
    let r = &d.scene.rotation;
    let mut out = Vec::new();
    if r.reprobe_deg.is_empty() {
        return Ok(out);
    }
    for angle in std::iter::once(0.0).chain(r.reprobe_deg.iter().copied()) {
        let dir = d.run.rotated_run(angle);
        if !dir.fits_json().exists() {
            continue;
        }
        let records: Vec<loading::StateRecord> = read_json(&dir.states_json())?;
        let fits: Vec<calib::FitRow> = read_json(&dir.fits_json())?;
        let failures: Vec<calib::FitFailure> = if dir.fit_errors_json().exists() {
            read_json(&dir.fit_errors_json())?
        } else {
            Vec::new()
        };
        for record in records {
            let fit = fits
                .iter()
                .find(|f| f.state == record.name)
                .cloned()
                .ok_or_else(|| {
                    failures
                        .iter()
                        .find(|f| f.state == record.name)
                        .map_or("not fitted".to_owned(), |f| f.error.clone())
                });
            out.push(Reprobed { angle, record, fit });
        }
    }
    let order = d.scene.state_names();
    let at = |r: &Reprobed| order.iter().position(|n| *n == r.record.name);
    out.sort_by(|a, b| at(a).cmp(&at(b)).then(a.angle.total_cmp(&b.angle)));
    Ok(out)
}

/// One re-probed state against the same state at 0°: `K1/K1(0°)`,
/// `K2/K2(0°)` and the angles of `M̂1` and `N̂1` from theirs (degrees);
/// `None` where either has no fit.
pub fn drift(at: &Reprobed, zero: &Reprobed) -> Option<[f64; 4]> {
    let (a, z) = (at.fit.as_ref().ok()?, zero.fit.as_ref().ok()?);
    Some([
        a.k1_kbar / z.k1_kbar,
        a.k2_kbar / z.k2_kbar,
        study::stats::angle_deg(&a.m1, &z.m1)?,
        study::stats::angle_deg(&a.n1, &z.n1)?,
    ])
}

/// The table of the re-probed states (`tables/rotation-reprobe.csv`).
pub fn reprobe_table(rows: &[Reprobed]) -> Pair {
    let mut md = Table::new(&[
        "state",
        "θ",
        "η",
        "z (w/o rattlers)",
        "a",
        "K1·k̄",
        "K2·k̄",
        "M̂1 (d, s, q)",
        "N̂1 (d, s)",
        "K1/K1(0°)",
        "K2/K2(0°)",
        "∠M̂1, M̂1(0°)",
        "∠N̂1, N̂1(0°)",
    ]);
    let mut csv = Table::new(&[
        "state",
        "theta_deg",
        "eta",
        "coordination_no_rattlers",
        "anisotropy",
        "k1_kbar",
        "k2_kbar",
        "m1_d",
        "m1_s",
        "m1_q",
        "n1_d",
        "n1_s",
        "k1_ratio",
        "k2_ratio",
        "m1_angle_deg",
        "n1_angle_deg",
        "fit_error",
    ]);
    for r in rows {
        let zero = rows
            .iter()
            .find(|z| z.angle == 0.0 && z.record.name == r.record.name);
        let dr = zero.and_then(|z| drift(r, z));
        let head = vec![
            r.record.name.clone(),
            format!("{}°", super::input(r.angle)),
            num(r.record.eta),
            format!("{:.3}", r.record.coordination_no_rattlers),
            format!("{:.3}", r.record.anisotropy),
        ];
        let mut m = head;
        let mut c = vec![
            r.record.name.clone(),
            format!("{}", r.angle),
            format!("{}", r.record.eta),
            format!("{}", r.record.coordination_no_rattlers),
            format!("{}", r.record.anisotropy),
        ];
        match &r.fit {
            Ok(f) => {
                m.extend([
                    num(f.k1_kbar),
                    num(f.k2_kbar),
                    format!("({:.3}, {:.3}, {:.3})", f.m1[0], f.m1[1], f.m1[2]),
                    format!("({:.3}, {:.3})", f.n1[0], f.n1[1]),
                ]);
                c.extend(
                    [
                        f.k1_kbar, f.k2_kbar, f.m1[0], f.m1[1], f.m1[2], f.n1[0], f.n1[1],
                    ]
                    .map(|v| format!("{v}")),
                );
            }
            Err(_) => {
                m.extend(["–".into(), "–".into(), "–".into(), "–".into()]);
                c.extend(std::iter::repeat_n(String::new(), 7));
            }
        }
        match dr {
            Some([k1, k2, am, an]) => {
                m.extend([
                    format!("{k1:.3}"),
                    format!("{k2:.3}"),
                    format!("{am:.1}°"),
                    format!("{an:.1}°"),
                ]);
                c.extend([k1, k2, am, an].map(|v| format!("{v}")));
            }
            None => {
                m.extend(std::iter::repeat_n("–".to_owned(), 4));
                c.extend(std::iter::repeat_n(String::new(), 4));
            }
        }
        c.push(r.fit.as_ref().err().cloned().unwrap_or_default());
        md.push(m);
        csv.push(c);
    }
    Pair {
        name: "rotation-reprobe",
        md,
        csv,
    }
}

/// `mean ± std` of `v` with its count, `–` where it is empty; `scale` and
/// `unit` shape each number.
fn mean_std(v: &[f64], scale: f64, digits: usize, unit: &str) -> String {
    show_mean_std(
        study::stats::mean(v),
        study::stats::std(v),
        scale,
        digits,
        unit,
    )
}

/// [`mean_std`] of angles of axes ([`axial_mean_std`]), in degrees.
fn axial_text(v: &[f64]) -> String {
    let (m, s) = axial_mean_std(v);
    show_mean_std(m, s, 1.0, 1, "°")
}

fn show_mean_std(
    mean: Option<f64>,
    std: Option<f64>,
    scale: f64,
    digits: usize,
    unit: &str,
) -> String {
    match (mean, std) {
        (Some(m), Some(s)) => format!(
            "{:.*}{unit} ± {:.*}{unit}",
            digits,
            scale * m,
            digits,
            scale * s
        ),
        (Some(m), None) => format!("{:.*}{unit}", digits, scale * m),
        _ => "–".into(),
    }
}

/// The rotation over the members of an ensemble: the per-seed quantities of
/// [`metrics`] and [`reprobed`], as mean ± standard deviation over the
/// seeds that have them (the scatter between packings).
pub struct EnsembleRotation {
    /// Errors of each model: plastic strain and the angle of its rate.
    pub errors: Pair,
    /// The DEM along the path.
    pub dem: Pair,
    /// DEM against the rule's two mechanisms.
    pub mechanisms: Pair,
    /// The drift of the re-probed parameters, where the members have them.
    pub reprobe: Option<Pair>,
    /// Seeds with a rotation.
    pub seeds: Vec<u64>,
    /// The strain paths of every seed, DEM against the calibrated rule.
    pub figure: Figure,
}

/// The strain paths of every seed's rotated states: per state, the
/// deviatoric part of the accumulated strain (top) and of its plastic part
/// (bottom), DEM against the rule calibrated at the state.
fn ensemble_figure(per_seed: &[Vec<RotatedState>]) -> Figure {
    let k = 1e3;
    let dev = |e: Sym2| (k * 0.5 * (e.xx - e.yy), k * e.xy);
    let names: Vec<(String, f64)> = per_seed[0]
        .iter()
        .map(|s| (s.name.clone(), s.eta))
        .collect();
    let mut total = Vec::new();
    let mut plastic = Vec::new();
    for (name, eta) in &names {
        let title = |what: &str| format!("{what}, {name} (η = {})", num(*eta));
        let mut t = Panel::new(title("strain"), "(ε_xx − ε_yy)/2 × 10³", "ε_xy × 10³");
        let mut p = Panel::new(
            title("plastic strain"),
            "(ε_p,xx − ε_p,yy)/2 × 10³",
            "ε_p,xy × 10³",
        );
        for (j, seed) in per_seed.iter().enumerate() {
            let Some(s) = seed.iter().find(|s| &s.name == name) else {
                continue;
            };
            let first = j == 0;
            let label = |item: Item, text: &str| if first { item.labelled(text) } else { item };
            t = t.with(label(
                Item::line(s.rows.iter().map(|r| dev(r.eps())).collect(), INK, 2),
                "DEM",
            ));
            p = p.with(label(
                Item::line(dem_plastic(s).into_iter().map(dev).collect(), INK, 2),
                "DEM (ε − Σ C_e·dσ)",
            ));
            for (c, model) in [(0, PathModel::State), (3, PathModel::Hashiguchi)] {
                if let Some(pr) = s.predictions.iter().find(|x| x.model == model) {
                    let colour = palette(c);
                    t = t.with(label(
                        Item::line(pr.points.iter().map(|q| dev(q.eps())).collect(), colour, 1)
                            .dashed(),
                        model.name(),
                    ));
                    p = p.with(label(
                        Item::line(
                            pr.points.iter().map(|q| dev(q.eps_plastic)).collect(),
                            colour,
                            1,
                        )
                        .dashed(),
                        model.name(),
                    ));
                }
            }
        }
        total.push(t.fit_ranges(true).legend_at(Legend::UpperLeft));
        plastic.push(p.fit_ranges(true).legend_at(Legend::UpperLeft));
    }
    let cols = total.len();
    total.extend(plastic);
    Figure::grid(
        "ensemble-rotation".to_owned(),
        format!(
            "Rotation of the stress axes at constant p and q: {} seeds, DEM and models",
            per_seed.len()
        ),
        (2, cols),
        (560, 480),
        total,
    )
    .with_note("Dashed: the models integrated along each seed's measured stresses, with its state's elastic compliance turning with the stress.")
}

/// [`EnsembleRotation`] of the members `(seed, run data)`; `None` where no
/// member has a rotation.
pub fn ensemble(members: &[(u64, RunData)]) -> Result<Option<EnsembleRotation>> {
    let mut per: Vec<(u64, Vec<StateMetrics>, Vec<Reprobed>)> = Vec::new();
    let mut rotated = Vec::new();
    for (seed, d) in members {
        let states = load(d)?;
        if states.is_empty() {
            continue;
        }
        per.push((*seed, states.iter().map(metrics).collect(), reprobed(d)?));
        rotated.push(states);
    }
    if per.is_empty() {
        return Ok(None);
    }
    let figure = ensemble_figure(&rotated);
    let names: Vec<(String, f64)> = per[0].1.iter().map(|m| (m.name.clone(), m.eta)).collect();
    let of = |name: &str| -> Vec<&StateMetrics> {
        per.iter()
            .filter_map(|(_, ms, _)| ms.iter().find(|m| m.name == name))
            .collect()
    };
    let values = |v: Vec<Option<f64>>| -> Vec<f64> { v.into_iter().flatten().collect() };
    let cols = |prefix: &str| -> Vec<String> {
        TABLE_ANGLES
            .iter()
            .map(|a| format!("{prefix} at {a}°"))
            .collect()
    };
    let (pe, pa) = (cols("error"), cols("Δψ(dε_p)"));
    let mut h = vec!["state", "model", "seeds"];
    h.extend(pe.iter().map(String::as_str));
    h.extend(pa.iter().map(String::as_str));
    let mut md = Table::new(&h);
    let mut ch = vec![
        "state".to_owned(),
        "eta".into(),
        "model".into(),
        "seeds".into(),
    ];
    for what in ["plastic_error", "psi_plastic_error", "error"] {
        for a in TABLE_ANGLES {
            ch.push(format!("{what}_{a}deg_mean"));
            ch.push(format!("{what}_{a}deg_std"));
        }
    }
    let mut csv = Table::new(&ch.iter().map(String::as_str).collect::<Vec<_>>());
    let full =
        |v: &[f64]| -> [String; 2] { [full(study::stats::mean(v)), full(study::stats::std(v))] };
    for (name, eta) in &names {
        let ms = of(name);
        for model in PathModel::ALL {
            let mm: Vec<&ModelMetrics> = ms
                .iter()
                .filter_map(|m| m.models.iter().find(|x| x.model == model))
                .collect();
            if mm.is_empty() {
                continue;
            }
            let at = |k: usize, f: fn(&ModelMetrics) -> &Vec<Option<f64>>| {
                values(mm.iter().map(|m| f(m)[k]).collect())
            };
            let mut row = vec![name.clone(), model.name().into(), mm.len().to_string()];
            for k in 0..TABLE_ANGLES.len() {
                row.push(mean_std(&at(k, |m| &m.plastic), 100.0, 0, " %"));
            }
            for k in 0..TABLE_ANGLES.len() {
                row.push(axial_text(&at(k, |m| &m.psi_error_deg)));
            }
            md.push(row);
            let mut c = vec![
                name.clone(),
                format!("{eta}"),
                model.name().into(),
                mm.len().to_string(),
            ];
            for f in [
                (|m: &ModelMetrics| &m.plastic) as fn(&ModelMetrics) -> &Vec<Option<f64>>,
                |m| &m.psi_error_deg,
                |m| &m.total,
            ] {
                for k in 0..TABLE_ANGLES.len() {
                    c.extend(full(&at(k, f)));
                }
            }
            csv.push(c);
        }
    }
    let errors = Pair {
        name: "ensemble-rotation",
        md,
        csv,
    };

    let mut md = Table::new(&["state", "θ", "|ε_p|/|ε|", "|ε_p| × 10³", "ψ(dε)", "ψ(dε_p)"]);
    let mut csv = Table::new(&[
        "state",
        "theta_deg",
        "plastic_fraction_mean",
        "plastic_fraction_std",
        "eps_p_norm_mean",
        "eps_p_norm_std",
        "psi_mean_deg",
        "psi_std_deg",
        "psi_plastic_mean_deg",
        "psi_plastic_std_deg",
    ]);
    for (name, _) in &names {
        let ms = of(name);
        for (k, a) in TABLE_ANGLES.iter().enumerate() {
            let ds: Vec<&DemAt> = ms.iter().filter_map(|m| m.dem[k].as_ref()).collect();
            if ds.is_empty() {
                continue;
            }
            let frac: Vec<f64> = ds
                .iter()
                .filter(|d| d.eps.norm() > 0.0)
                .map(|d| d.eps_plastic.norm() / d.eps.norm())
                .collect();
            let np: Vec<f64> = ds.iter().map(|d| d.eps_plastic.norm()).collect();
            let psi = values(ds.iter().map(|d| d.psi_deg).collect());
            let psi_p = values(ds.iter().map(|d| d.psi_plastic_deg).collect());
            md.push(vec![
                name.clone(),
                format!("{a}°"),
                mean_std(&frac, 1.0, 2, ""),
                mean_std(&np, 1e3, 3, ""),
                axial_text(&psi),
                axial_text(&psi_p),
            ]);
            let mut c = vec![name.clone(), format!("{a}")];
            for v in [&frac, &np] {
                c.extend(full(v));
            }
            for v in [&psi, &psi_p] {
                let (m, s) = axial_mean_std(v);
                c.extend([m, s].map(super::tables::full));
            }
            csv.push(c);
        }
    }
    let dem = Pair {
        name: "ensemble-rotation-dem",
        md,
        csv,
    };

    let mut md = Table::new(&[
        "state",
        "span",
        "DEM ŝ",
        "rule ŝ (mech. 1)",
        "DEM q̂",
        "rule q̂ (mech. 2)",
        "DEM q̂ / rule q̂",
        "DEM d̂",
        "double shearing d̂",
    ]);
    let mut csv = Table::new(&[
        "state",
        "from_deg",
        "to_deg",
        "dem_s_mean",
        "dem_s_std",
        "rule_s_mean",
        "rule_s_std",
        "dem_q_mean",
        "dem_q_std",
        "rule_q_mean",
        "rule_q_std",
        "q_ratio_mean",
        "q_ratio_std",
        "dem_d_mean",
        "dem_d_std",
        "double_shearing_d_mean",
        "double_shearing_d_std",
    ]);
    for (name, _) in &names {
        let ms = of(name);
        for k in 0..ms[0].spans.len() {
            let sp: Vec<&Span> = ms.iter().filter_map(|m| m.spans.get(k)).collect();
            let pick = |f: fn(&Components) -> f64, rule: bool| -> Vec<f64> {
                sp.iter()
                    .filter_map(|s| {
                        if rule {
                            s.rule.map(|c| f(&c))
                        } else {
                            Some(f(&s.dem))
                        }
                    })
                    .collect()
            };
            let ratio: Vec<f64> = sp
                .iter()
                .filter_map(|s| s.rule.filter(|r| r.q != 0.0).map(|r| s.dem.q / r.q))
                .collect();
            let (ds, rs, dq, rq) = (
                pick(|c| c.s, false),
                pick(|c| c.s, true),
                pick(|c| c.q, false),
                pick(|c| c.q, true),
            );
            let dd = pick(|c| c.d, false);
            let shd: Vec<f64> = sp
                .iter()
                .filter_map(|s| s.double_shearing.map(|c| c.d))
                .collect();
            md.push(vec![
                name.clone(),
                format!("{:.0}–{:.0}°", sp[0].from, sp[0].to),
                mean_std(&ds, 1.0, 3, ""),
                mean_std(&rs, 1.0, 3, ""),
                mean_std(&dq, 1.0, 3, ""),
                mean_std(&rq, 1.0, 3, ""),
                mean_std(&ratio, 1.0, 2, ""),
                mean_std(&dd, 1.0, 3, ""),
                mean_std(&shd, 1.0, 3, ""),
            ]);
            let mut c = vec![
                name.clone(),
                format!("{}", sp[0].from),
                format!("{}", sp[0].to),
            ];
            for v in [&ds, &rs, &dq, &rq, &ratio, &dd, &shd] {
                c.extend(full(v));
            }
            csv.push(c);
        }
    }
    let mechanisms = Pair {
        name: "ensemble-rotation-mechanisms",
        md,
        csv,
    };

    let with_reprobe: Vec<&Vec<Reprobed>> = per
        .iter()
        .map(|(_, _, r)| r)
        .filter(|r| !r.is_empty())
        .collect();
    let reprobe = (!with_reprobe.is_empty()).then(|| {
        let mut md = Table::new(&[
            "state",
            "θ",
            "seeds",
            "a",
            "K1/K1(0°)",
            "K2/K2(0°)",
            "∠M̂1, M̂1(0°)",
            "∠N̂1, N̂1(0°)",
        ]);
        let mut csv = Table::new(&[
            "state",
            "theta_deg",
            "seeds",
            "anisotropy_mean",
            "anisotropy_std",
            "k1_ratio_mean",
            "k1_ratio_std",
            "k2_ratio_mean",
            "k2_ratio_std",
            "m1_angle_mean_deg",
            "m1_angle_std_deg",
            "n1_angle_mean_deg",
            "n1_angle_std_deg",
        ]);
        let mut keys: Vec<(String, f64)> = Vec::new();
        for r in with_reprobe[0] {
            keys.push((r.record.name.clone(), r.angle));
        }
        for (name, angle) in keys {
            let mut drifts = Vec::new();
            let mut aniso = Vec::new();
            for rows in &with_reprobe {
                let find = |a: f64| rows.iter().find(|r| r.record.name == name && r.angle == a);
                if let (Some(at), Some(zero)) = (find(angle), find(0.0)) {
                    aniso.push(at.record.anisotropy);
                    if let Some(dr) = drift(at, zero) {
                        drifts.push(dr);
                    }
                }
            }
            let col = |k: usize| -> Vec<f64> { drifts.iter().map(|d| d[k]).collect() };
            md.push(vec![
                name.clone(),
                format!("{}°", super::input(angle)),
                drifts.len().to_string(),
                mean_std(&aniso, 1.0, 3, ""),
                mean_std(&col(0), 1.0, 3, ""),
                mean_std(&col(1), 1.0, 3, ""),
                mean_std(&col(2), 1.0, 1, "°"),
                mean_std(&col(3), 1.0, 1, "°"),
            ]);
            let mut c = vec![name.clone(), format!("{angle}"), drifts.len().to_string()];
            c.extend(full(&aniso));
            for k in 0..4 {
                c.extend(full(&col(k)));
            }
            csv.push(c);
        }
        Pair {
            name: "ensemble-rotation-reprobe",
            md,
            csv,
        }
    });
    Ok(Some(EnsembleRotation {
        errors,
        dem,
        mechanisms,
        reprobe,
        seeds: per.iter().map(|(s, _, _)| *s).collect(),
        figure,
    }))
}
