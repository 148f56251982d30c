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
use super::tables::{Pair, Table, num};
use anyhow::{Context, Result};
use baselines::Model;
use plasticity::path::{EtaTable, MaterialAt, PathPoint, integrate, step_non_coaxiality};
use plasticity::{Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule, StressBasis, Sym2};
use probe::rotation::RotationRow;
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
}

impl PathModel {
    /// All, in table order.
    pub const ALL: [PathModel; 4] = [
        PathModel::State,
        PathModel::Interpolated,
        PathModel::Coaxial,
        PathModel::Hashiguchi,
    ];

    /// Its name in tables and legends.
    pub fn name(self) -> &'static str {
        match self {
            PathModel::State => "non-coaxial (state)",
            PathModel::Interpolated => "non-coaxial (η-interpolated)",
            PathModel::Coaxial => "coaxial",
            PathModel::Hashiguchi => "Tsutsumi–Hashiguchi",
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
}

/// The constant compliance of a state's elastic twins (used probes), stated
/// in the frame of its stress.
fn elastic_of(s: &StateData) -> Result<ElasticCompliance> {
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
    let mut table = Vec::new();
    for s in &d.probed {
        if let (Some(rule), Ok(e)) = (s.rule, elastic_of(s)) {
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
        let rows: Vec<RotationRow> = probe::run::read_csv(&path)?;
        if rows.len() < 2 {
            continue;
        }
        let elastic = elastic_of(s)?;
        let stresses: Vec<Sym2> = rows.iter().map(RotationRow::sigma).collect();
        let mut predictions = Vec::new();
        for model in PathModel::ALL {
            let material: Option<Box<dyn MaterialAt>> = match model {
                PathModel::State => s.rule.map(|r| -> Box<dyn MaterialAt> {
                    Box::new(ElastoPlastic::new(elastic, r).expect("checked elastic"))
                }),
                PathModel::Interpolated => interpolated
                    .clone()
                    .map(|t| -> Box<dyn MaterialAt> { Box::new(t) }),
                PathModel::Coaxial | PathModel::Hashiguchi => {
                    let m = if model == PathModel::Coaxial {
                        Model::Coaxial
                    } else {
                        Model::Hashiguchi
                    };
                    baseline_rule(s, m).map(|r| -> Box<dyn MaterialAt> {
                        Box::new(ElastoPlastic::new(elastic, r).expect("checked elastic"))
                    })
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
/// each model holds, and the same errors of the plastic part alone.
pub struct ErrorTables {
    /// Total strain: Markdown and the CSV of both tables.
    pub total: Pair,
    /// Plastic strain, Markdown.
    pub plastic: Table,
}

/// The [`ErrorTables`] of the rotated states: a row per state and model.
pub fn errors(states: &[RotatedState]) -> ErrorTables {
    let mut headers = vec!["state", "η", "model"];
    let labels: Vec<String> = TABLE_ANGLES
        .iter()
        .map(|a| format!("error at {a}°"))
        .collect();
    headers.extend(labels.iter().map(String::as_str));
    let mut plastic = Table::new(&headers);
    headers.push("holds (≤ 20 %) up to");
    let mut md = Table::new(&headers);
    let mut csv_headers = vec!["state", "eta", "model"];
    let total_cols: Vec<String> = TABLE_ANGLES
        .iter()
        .map(|a| format!("error_{a}deg"))
        .collect();
    let plastic_cols: Vec<String> = TABLE_ANGLES
        .iter()
        .map(|a| format!("plastic_error_{a}deg"))
        .collect();
    csv_headers.extend(total_cols.iter().map(String::as_str));
    csv_headers.extend(plastic_cols.iter().map(String::as_str));
    csv_headers.extend(["holds_up_to_deg", "holds_whole_path"]);
    let mut csv = Table::new(&csv_headers);
    let pct = |e: &Option<f64>| e.map_or("–".into(), |e| format!("{:.1} %", 100.0 * e));
    let full = |e: &Option<f64>| e.map_or(String::new(), |e| format!("{e}"));
    for s in states {
        let dem_p = dem_plastic(s);
        for p in &s.predictions {
            let at = |f: &dyn Fn(usize) -> Option<f64>| -> Vec<Option<f64>> {
                TABLE_ANGLES
                    .iter()
                    .map(|&a| row_at(&s.rows, a).and_then(f))
                    .collect()
            };
            let errs = at(&|i| strain_error(s, p, i));
            let perrs = at(&|i| plastic_error(&dem_p, p, i));
            let (up_to, whole) = holds_up_to(s, p);
            let head = vec![s.name.clone(), num(s.eta), p.model.name().to_owned()];
            let mut m = head.clone();
            m.extend(errs.iter().map(pct));
            m.push(if whole {
                format!("{up_to:.0}° (whole path)")
            } else {
                format!("{up_to:.0}°")
            });
            md.push(m);
            let mut m = head;
            m.extend(perrs.iter().map(pct));
            plastic.push(m);
            let mut c = vec![
                s.name.clone(),
                format!("{}", s.eta),
                p.model.name().to_owned(),
            ];
            c.extend(errs.iter().map(full));
            c.extend(perrs.iter().map(full));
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
    let (a, b) = (s.rows[i - 1].sigma(), s.rows[i].sigma());
    let e = match StressBasis::of(&plasticity::path::midpoint(&a, &b)) {
        Ok(basis) => s.elastic.at(&basis).apply(&(b - a)),
        Err(_) => Sym2::ZERO,
    };
    dem_increment(s, i) - e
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
        let dashed = |item: Item| if j == 1 { item.dashed() } else { item };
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

/// The Markdown of the section: what was run, the table, the plain reading
/// of how far the rule holds, and the figures.
pub fn markdown(
    d: &RunData,
    states: &[RotatedState],
    tables: &ErrorTables,
    figures: bool,
) -> String {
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
        "From each stored state, full stress control along `σ(θ) = −p·δ + q·(cos 2θ, −cos 2θ, sin 2θ)` at the state's p and q: the principal axes turn counter-clockwise{} in ramps of at most {}° at `|dσ/dt| = k̄·ε̇(I)`, I = {} (`RUN/rotation/<state>.csv`). A coaxial theory predicts no plastic strain for this path. Each model is the state's elastic compliance (fitted to its elastic twins, turning with the stress) plus its flow rule in the frame of the current stress, integrated along the measured stresses; the error is `|ε_model − ε_DEM|/|ε_DEM|` of the strain accumulated from the stored state.\n",
        if r.back { ", and back to 0°" } else { "" },
        super::input(r.step_deg),
        super::input(r.inertial_number)
    );
    o.push_str("**Error in the accumulated strain**\n\n");
    o.push_str(&table.md.markdown());
    o.push('\n');
    o.push_str("**Error in the accumulated plastic strain** (DEM: `Σ(dε − C_e·dσ)` with the state's elastic compliance; a coaxial rule predicts almost none, an error near 100 %)\n\n");
    o.push_str(&tables.plastic.markdown());
    o.push('\n');
    let path = format!("tables/{}.csv", table.name);
    let _ = writeln!(o, "CSV: [{path}]({path})\n");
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
        let a_min = s.rows.iter().map(|r| r.anisotropy).fold(a0, f64::min);
        let _ = writeln!(
            o,
            "- State {} (η = {}): {verdict}{compare}.{plastic} Along the path the fabric's axis lags the stress's by up to {:.1}° (negative: ahead) and its anisotropy goes from {} down to {}.",
            s.name,
            num(s.eta),
            lag,
            num(a0),
            num(a_min)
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
