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
use crate::data::{RunData, StateData};
use anyhow::{Context, Result};
use baselines::DoubleShearing;
use baselines::Model;
use loading::rotation::RotationRow;
use plasticity::path::{EtaTable, MaterialAt, PathPoint, integrate, step_non_coaxiality};
use plasticity::tensor::axial_difference_deg;
use plasticity::{
    Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule, StrainIncrement, StressBasis,
    Sym2,
};
use probe::elastic::StateElastic;
use run_folder::read_json;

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
pub fn elastic_source(d: &RunData) -> &'static str {
    if static_elastic(d) {
        "the state's static elastic tensor"
    } else {
        "fitted to its elastic twins"
    }
}
/// Whether the run's elastic part is the static solve's.
pub fn static_elastic(d: &RunData) -> bool {
    d.scene.probes.elastic == scene::ElasticMethod::Static
}
/// The state's elastic compliance, stated in the frame of its stress: its
/// static tensor where the run's elastic part is static (`tensors`), else
/// the constant compliance of its elastic twins (used probes).
pub fn elastic_of(s: &StateData, tensors: Option<&[StateElastic]>) -> Result<ElasticCompliance> {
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
                PathModel::Coaxial => s.model_rule(Model::Coaxial).map(rule),
                PathModel::Hashiguchi => s.model_rule(Model::Hashiguchi).map(rule),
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
pub fn row_at(rows: &[RotationRow], theta: f64) -> Option<usize> {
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
pub fn dem_plastic(s: &RotatedState) -> Vec<Sym2> {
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
/// Counter-clockwise non-coaxiality angles (degrees) of the rows' strain
/// increments `deps(i)` against the stresses, at `θ` of the row; rows whose
/// increment has no deviator are left out.
pub fn angles(s: &RotatedState, deps: impl Fn(usize) -> Sym2) -> Vec<(f64, f64)> {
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
pub fn dem_increment(s: &RotatedState, i: usize) -> Sym2 {
    s.rows[i].eps() - s.rows[i - 1].eps()
}
/// The DEM plastic strain increment of row `i`, estimated with the state's
/// elastic compliance in the frame of the step's midpoint stress.
pub fn dem_plastic_increment(s: &RotatedState, i: usize) -> Sym2 {
    dem_split(&s.rows, &s.elastic, i).plastic
}
/// The DEM strain increment of row `i` split into an elastic part, the
/// compliance `elastic` in the frame of the step's midpoint stress applied
/// to the step's stress increment, and the rest, the plastic part.
pub fn dem_split(rows: &[RotationRow], elastic: &ElasticCompliance, i: usize) -> StrainIncrement {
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
pub fn double_shearing_path(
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
/// The span of the rows (degrees) over which the angle of a strain rate is
/// read at an angle of the table: the increments of the rows of the last
/// `RATE_WINDOW_DEG` before it, summed, against the stress at the middle of
/// that span (a single 1° row's plastic increment is small against the
/// packing's noise).
pub const RATE_WINDOW_DEG: f64 = 5.0;
/// The non-coaxiality angle (degrees, strain ahead of stress > 0) of the
/// sum of `deps(j)` over the rows of the [`RATE_WINDOW_DEG`] window ending
/// at row `i`; `None` where the sum has no deviator.
pub fn window_psi(s: &RotatedState, i: usize, deps: impl Fn(usize) -> Sym2) -> Option<f64> {
    if i == 0 || s.rows.len() < 2 {
        return None;
    }
    let d = (s.rows[1].theta_deg - s.rows[0].theta_deg).abs().max(1e-12);
    let w = ((RATE_WINDOW_DEG / d).round() as usize).clamp(1, i);
    let start = i - w;
    let sum = (start + 1..=i).map(deps).fold(Sym2::ZERO, |a, b| a + b);
    step_non_coaxiality(&sum, &s.rows[start].sigma(), &s.rows[i].sigma()).map(|p| -p.to_degrees())
}
/// Mean and standard deviation of angles of axes (degrees, modulo 180°):
/// those of the doubled angles, halved, so that −89° and 89° average to
/// 90°, not 0°.
pub fn axial_mean_std(v: &[f64]) -> (Option<f64>, Option<f64>) {
    let doubled: Vec<f64> = v.iter().map(|a| 2.0 * a).collect();
    (
        crate::stats::circular_mean_deg(&doubled).map(|m| m / 2.0),
        crate::stats::circular_std_deg(&doubled).map(|s| s / 2.0),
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
                    Some(axial_difference_deg(m, (*d)?))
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
        let records = loading::stored_states(&dir)?;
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
        crate::stats::angle_deg(&a.m1, &z.m1)?,
        crate::stats::angle_deg(&a.n1, &z.n1)?,
    ])
}
