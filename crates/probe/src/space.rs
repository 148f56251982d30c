//! The probe stage of a 3D run once its runs are done: the probe table of
//! each state, `RUN/probes/<state>.csv`, and its checks with the elastic
//! compliance of its twins, `RUN/checks.json`.
//!
//! A 3D state is probed along the directions of its scene's set
//! (`scene::directions::space`): its coaxial sphere and the directions
//! leaning from it towards each principal plane's shear. The elastic twins
//! give the state's 6×6 elastic compliance, `C` with `dε_e = C·dσ` on
//! Mandel vectors (least squares over the twins; exact for six independent
//! directions), and the plastic strain of each total run is its strain
//! less its twin's.

use crate::probes::{
    Checks, Kind, ProbeResult, RowCheck, Task, Twin, basic_checks_in, read_result_of,
};
use dem_cell::Tensor;
use dem_core::Three;
use loading::StageError;
use loading::programme::StateRecord;
use nalgebra::SMatrix;
use plasticity::{StressBasis3, Sym3};
use run_folder::{FolderError, RunDir, write_atomic, write_json};
use scene::{Scene, directions};
use serde::{Deserialize, Serialize};

/// The tensor components of a 3D table's columns, in the order of the
/// results (`xx, yy, zz, yz, xz, xy`; shears unscaled).
pub const COMPONENTS: [&str; 6] = ["xx", "yy", "zz", "yz", "xz", "xy"];

/// A 6×6 matrix on Mandel vectors.
pub type Mandel66 = [[f64; 6]; 6];

/// One row of a 3D probe table: a direction with its total and elastic
/// runs, as tensor components and on the state's principal frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceRow {
    /// Direction index in the scene's set ([`directions::space`]).
    pub index: usize,
    /// Its group: `coaxial`, or the shear it leans towards.
    pub group: &'static str,
    /// Target `dσ`.
    pub target: [f64; 6],
    /// Achieved `dσ` of the total run.
    pub dsigma: [f64; 6],
    /// Total strain `dε`.
    pub deps: [f64; 6],
    /// Elastic strain: that of the twin (none without twins).
    pub deps_e: Option<[f64; 6]>,
    /// Plastic strain `dε − dε_e`.
    pub deps_p: Option<[f64; 6]>,
    /// The twin's achieved `dσ`.
    pub dsigma_e: Option<[f64; 6]>,
    /// `dσ`, `dε` and `dε_p` on the frame `(d̂, ŝ, ŵ, q̂₂₃, q̂₁₃, q̂₁₂)` of the
    /// state's stress.
    pub frame: [Option<[f64; 6]>; 3],
    /// Steps of the total run and of the twin.
    pub steps: (u64, Option<u64>),
    /// Equilibrium reached by the total run and by the twin.
    pub converged: (bool, Option<bool>),
}

impl SpaceRow {
    /// The total run, and the twin where there is one, reached equilibrium.
    pub fn converged_all(&self) -> bool {
        self.converged.0 && self.converged.1.unwrap_or(true)
    }
}

/// The state's elastic response from its six twins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpaceElastic {
    /// `C` with `dε_e = C·dσ` on Mandel vectors of `(xx, yy, zz, yz, xz, xy)`.
    pub compliance: Mandel66,
    /// The same on the state's principal frame `(d̂, ŝ, ŵ, q̂₂₃, q̂₁₃, q̂₁₂)`.
    pub compliance_on_frame: Mandel66,
    /// `|C − Cᵀ|/(2|C|)` (zero for a hyperelastic network).
    pub asymmetry: f64,
    /// Bulk modulus `1/(3·C_dd)`.
    pub bulk: f64,
    /// Shear moduli `1/(2·C_ii)` along `ŝ`, `ŵ`, `q̂₂₃`, `q̂₁₃`, `q̂₁₂`.
    pub shear: [f64; 5],
}

/// One object of a 3D run's `RUN/checks.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpaceChecks {
    /// State.
    pub state: String,
    /// Its stress ratio `q/p`.
    pub eta: f64,
    /// Its Lode parameter.
    pub lode: f64,
    /// The elastic response of its twins (all six directions run with
    /// twins, every twin converged).
    pub elastic: Option<SpaceElastic>,
    /// The static elastic tensor of its network (`statics::spheres`), or
    /// why it has none.
    #[serde(default)]
    pub static_elastic: Option<statics::SphereElastic>,
    /// Why the state has no static elastic tensor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_error: Option<String>,
    /// `‖C_static − C_twins‖/‖C_twins‖` (Frobenius, Mandel), where both
    /// exist.
    #[serde(default)]
    pub static_vs_twins: Option<f64>,
    /// `|dε(2Δσ)|/(2|dε(Δσ)|)`, 1 when first-order homogeneous.
    pub homogeneity_ratio: Option<f64>,
    /// Null-probe strain over the median probe strain.
    pub null_drift_ratio: Option<f64>,
    /// Probes in the table.
    pub n_probes: usize,
    /// Probes whose runs converged.
    pub n_converged: usize,
    /// Steps of the null probe.
    pub null_steps: Option<u64>,
    /// Median steps of a probe.
    pub median_steps: u64,
}

fn mandel(c: &[f64; 6]) -> [f64; 6] {
    Sym3::from_components(*c).mandel().0
}

/// The table of one 3D state from its results, written to
/// `RUN/probes/<state>.csv`. Every result must exist.
pub fn gather_state(
    scene: &Scene,
    run: &RunDir,
    record: &StateRecord<[f64; 6]>,
) -> Result<Vec<SpaceRow>, StageError> {
    let basis = crate::probes::probe_basis3(&Sym3::from_components(record.sigma), scene)
        .map_err(|e| StageError::Scene(format!("state {} has no probe frame: {e}", record.name)))?;
    let on_frame = |a: &[f64; 6]| {
        let c = basis.components(&Sym3::from_components(*a));
        [c.d, c.s, c.w, c.q[0], c.q[1], c.q[2]]
    };
    let set = directions::space(scene);
    let mut rows = Vec::new();
    for index in directions::selected_indices(scene) {
        let task = |twin| Task {
            state: record.name.clone(),
            kind: Kind::Direction,
            direction: index,
            twin,
        };
        let t: ProbeResult<[f64; 6]> = read_result_of(run, &task(Twin::Total))?;
        let e: Option<ProbeResult<[f64; 6]>> = if scene.runs_twins() {
            Some(read_result_of(run, &task(Twin::Elastic))?)
        } else {
            None
        };
        let deps_e = e.as_ref().map(|e| e.deps);
        let deps_p = deps_e.map(|de| std::array::from_fn(|k| t.deps[k] - de[k]));
        rows.push(SpaceRow {
            index,
            group: set[index].group(),
            target: t.target,
            dsigma: t.dsigma,
            deps: t.deps,
            deps_e,
            deps_p,
            dsigma_e: e.as_ref().map(|e| e.dsigma),
            frame: [
                Some(on_frame(&t.dsigma)),
                Some(on_frame(&t.deps)),
                deps_p.map(|p| on_frame(&p)),
            ],
            steps: (t.steps, e.as_ref().map(|e| e.steps)),
            converged: (t.converged, e.as_ref().map(|e| e.converged)),
        });
    }
    write_table(&run.probe_csv(&record.name), &rows)?;
    Ok(rows)
}

/// The header of a 3D probe table.
pub fn header() -> Vec<String> {
    let mut h = vec!["index".to_owned(), "direction".to_owned()];
    for part in ["target_dsig", "dsig", "deps", "deps_e", "deps_p", "dsig_e"] {
        h.extend(COMPONENTS.iter().map(|c| format!("{part}_{c}")));
    }
    for part in ["dsig", "deps", "deps_p"] {
        h.extend(directions::SPACE.iter().map(|c| format!("{part}_{c}")));
    }
    h.extend(["steps", "steps_elastic", "converged", "converged_elastic"].map(str::to_owned));
    h
}

fn write_table(path: &std::path::Path, rows: &[SpaceRow]) -> Result<(), FolderError> {
    let format = |e: csv::Error| FolderError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header()).map_err(format)?;
    let cells = |v: Option<[f64; 6]>| -> Vec<String> {
        match v {
            Some(a) => a.iter().map(f64::to_string).collect(),
            None => vec![String::new(); 6],
        }
    };
    let opt = |v: Option<String>| v.unwrap_or_default();
    for r in rows {
        let mut rec = vec![r.index.to_string(), r.group.to_owned()];
        for v in [
            Some(r.target),
            Some(r.dsigma),
            Some(r.deps),
            r.deps_e,
            r.deps_p,
            r.dsigma_e,
        ] {
            rec.extend(cells(v));
        }
        for v in r.frame {
            rec.extend(cells(v));
        }
        rec.push(r.steps.0.to_string());
        rec.push(opt(r.steps.1.map(|s| s.to_string())));
        rec.push(r.converged.0.to_string());
        rec.push(opt(r.converged.1.map(|c| c.to_string())));
        w.write_record(rec).map_err(format)?;
    }
    let bytes = w.into_inner().map_err(|e| FolderError::Format {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// The elastic response of a state from the twins of `rows`: the
/// compliance that maps each twin's achieved `dσ` to its strain, exactly
/// for six independent directions (least squares for more). `None` with
/// fewer than six converged twins or a singular set.
pub fn elastic_of(rows: &[SpaceRow], basis: &StressBasis3) -> Option<SpaceElastic> {
    let twins: Vec<([f64; 6], [f64; 6])> = rows
        .iter()
        .filter(|r| r.converged.1 == Some(true))
        .filter_map(|r| Some((mandel(&r.dsigma_e?), mandel(&r.deps_e?))))
        .collect();
    if twins.len() < 6 {
        return None;
    }
    type M6 = SMatrix<f64, 6, 6>;
    let mut ss = M6::zeros();
    let mut es = M6::zeros();
    for (ds, de) in &twins {
        let s = nalgebra::SVector::<f64, 6>::from(*ds);
        let e = nalgebra::SVector::<f64, 6>::from(*de);
        ss += s * s.transpose();
        es += e * s.transpose();
    }
    let c = es * ss.try_inverse()?;
    let b = M6::from_fn(|i, j| {
        if i < 3 {
            basis.coaxial[i].0[j]
        } else {
            basis.shears[i - 3].0[j]
        }
    });
    let cf = b * c * b.transpose();
    let rows_of =
        |m: &M6| -> Mandel66 { std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])) };
    let asymmetry = (c - c.transpose()).norm() / (2.0 * c.norm());
    Some(SpaceElastic {
        compliance: rows_of(&c),
        compliance_on_frame: rows_of(&cf),
        asymmetry,
        bulk: 1.0 / (3.0 * cf[(0, 0)]),
        shear: std::array::from_fn(|k| 1.0 / (2.0 * cf[(k + 1, k + 1)])),
    })
}

/// `‖a − b‖/‖b‖` (Frobenius).
fn distance(a: &Mandel66, b: &Mandel66) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (ra, rb) in a.iter().zip(b) {
        for (x, y) in ra.iter().zip(rb) {
            num += (x - y) * (x - y);
            den += y * y;
        }
    }
    (num / den).sqrt()
}

/// Once every probe run of a 3D run is done: each probed state's table and
/// checks, written to `RUN/checks.json`.
pub fn gather(scene: &Scene, run: &RunDir) -> Result<Vec<SpaceChecks>, StageError> {
    let records = loading::stored_states_of::<[f64; 6]>(run)?;
    let mut all = Vec::new();
    for rec in crate::probes::probed_states(scene, &records) {
        let rows = gather_state(scene, run, rec)?;
        let table: Vec<RowCheck> = rows
            .iter()
            .map(|r| RowCheck {
                index: r.index,
                strain: Sym3::from_components(r.deps).norm(),
                steps: r.steps.0,
                converged: r.converged_all(),
            })
            .collect();
        let basic = basic_checks_in::<Three, 6>(scene, run, &rec.name, &table)?;
        let basis = crate::probes::probe_basis3(&Sym3::from_components(rec.sigma), scene)
            .map_err(|e| StageError::Scene(format!("state {}: {e}", rec.name)))?;
        let elastic = elastic_of(&rows, &basis);
        let a = dem_cell::SphereAssembly::open(&run.state(&rec.name))?;
        let stat = statics::sphere_elastic_tensor(&a.state, &a.cell.h);
        let static_vs_twins = match (&stat, &elastic) {
            (Ok(s), Some(t)) => Some(distance(&s.compliance, &t.compliance)),
            _ => None,
        };
        all.push(SpaceChecks {
            state: rec.name.clone(),
            eta: rec.eta,
            lode: basis.b,
            elastic,
            static_error: stat.as_ref().err().map(|e| e.to_string()),
            static_elastic: stat.ok(),
            static_vs_twins,
            homogeneity_ratio: basic.homogeneity_ratio,
            null_drift_ratio: basic.null_drift_ratio,
            n_probes: basic.n_probes,
            n_converged: basic.n_converged,
            null_steps: basic.null_steps,
            median_steps: basic.median_steps,
        });
    }
    write_json(&run.checks_json(), &all)?;
    Ok(all)
}

impl From<&SpaceChecks> for Checks {
    /// The checks a 3D state shares with a plane one (for the command
    /// line's summary; `RUN/checks.json` of a 3D run holds the
    /// [`SpaceChecks`] themselves).
    fn from(c: &SpaceChecks) -> Checks {
        Checks {
            state: c.state.clone(),
            eta: c.eta,
            elastic_r2: None,
            elastic_asymmetry: c.elastic.as_ref().map(|e| e.asymmetry),
            static_vs_twins: None,
            homogeneity_ratio: c.homogeneity_ratio,
            null_drift_ratio: c.null_drift_ratio,
            n_probes: c.n_probes,
            n_converged: c.n_converged,
            null_steps: c.null_steps,
            median_steps: c.median_steps,
            ramp_crossings: None,
        }
    }
}

/// A row of a 3D probe table as a fit reads it: the direction, its
/// achieved stress increment and plastic strain on the state's principal
/// frame, and whether both of its runs converged.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceTableRow {
    /// Direction index.
    pub index: usize,
    /// Its group (`coaxial`, `q23`, `q13`, `q12`).
    pub group: String,
    /// `dσ` on `(d̂, ŝ, ŵ, q̂₂₃, q̂₁₃, q̂₁₂)`.
    pub dsigma: [f64; 6],
    /// `dε_p` on the same frame (none without twins).
    pub deps_p: Option<[f64; 6]>,
    /// Both runs converged.
    pub converged: bool,
}

/// The rows of the 3D probe table `RUN/probes/<state>.csv`; an error naming
/// the file, line and column of a missing or unreadable cell.
pub fn read_table(run: &RunDir, state: &str) -> Result<Vec<SpaceTableRow>, FolderError> {
    let path = run.require(run_folder::File::ProbeTable, &[state])?;
    let bad = |detail: String| FolderError::Format {
        path: path.clone(),
        detail,
    };
    let mut r = csv::Reader::from_path(&path).map_err(|e| bad(e.to_string()))?;
    let head: Vec<String> = r
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(str::to_owned)
        .collect();
    let col = |name: &str| {
        head.iter()
            .position(|h| h == name)
            .ok_or_else(|| bad(format!("no column {name}")))
    };
    let frame = |part: &str| -> Result<[usize; 6], FolderError> {
        let mut out = [0; 6];
        for (k, c) in directions::SPACE.iter().enumerate() {
            out[k] = col(&format!("{part}_{c}"))?;
        }
        Ok(out)
    };
    let (ds, dp) = (frame("dsig")?, frame("deps_p")?);
    let (index, group, conv, conv_e) = (
        col("index")?,
        col("direction")?,
        col("converged")?,
        col("converged_elastic")?,
    );
    let mut rows = Vec::new();
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let at = |c: usize| bad(format!("line {}, column {}", line + 2, head[c]));
        let num = |c: usize| rec[c].parse::<f64>().map_err(|_| at(c));
        let six = |cols: [usize; 6]| -> Result<[f64; 6], FolderError> {
            let mut out = [0.0; 6];
            for (k, &c) in cols.iter().enumerate() {
                out[k] = num(c)?;
            }
            Ok(out)
        };
        let deps_p = if rec[dp[0]].is_empty() {
            None
        } else {
            Some(six(dp)?)
        };
        let flag = |c: usize| match &rec[c] {
            "true" => Ok(true),
            "false" => Ok(false),
            "" => Ok(true),
            _ => Err(at(c)),
        };
        rows.push(SpaceTableRow {
            index: rec[index].parse().map_err(|_| at(index))?,
            group: rec[group].to_owned(),
            dsigma: six(ds)?,
            deps_p,
            converged: flag(conv)? && flag(conv_e)?,
        });
    }
    Ok(rows)
}
