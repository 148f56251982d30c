//! Another code's probes as a run folder (`noncoax fit --probes FILE`,
//! `docs/import.md`): a table of probes ([`TableRow`]: the state's stress
//! and `k̄`, the achieved stress increment, the total strain increment and
//! the elastic one, or an elastic compliance per state) in the table's own
//! sign and shear conventions ([`Convention`]), turned into the files a run
//! of ours has — `scene.toml`, `states.json`, `probes/<state>.csv` as
//! [`ProbeRow`]s, `checks.json`, an empty `loading.csv` — so that the fit stage
//! ([`crate::stages::fit`]) and the report read them as they read ours. The
//! table itself is kept as `RUN/imported-probes.csv`, which marks the
//! folder: every state of its `states.json` is fitted.
//!
//! A wrong convention is caught where the data can tell: a state whose
//! pressure comes out negative (a granular state is compressed: the stress
//! sign is wrong) and a probe whose elastic work `dσ:dε_e` is not positive
//! (an elastic response stores energy: the stress and strain signs
//! disagree). A shear strain read with the wrong factor of two cannot be
//! told from the data where the compliance couples normal and shear
//! components little; it shows only as an asymmetric elastic compliance
//! (`elastic_asymmetry` of `checks.json`).

use anyhow::{Context, Result, bail};
use loading::StateRecord;
use plasticity::flow::Compliance;
use plasticity::{StressBasis, Sym2};
use probe::probes::{self, Checks, ProbeRow, RowParts};
use run_folder::RunDir;
use run_folder::{File, read_csv, write_csv, write_json};
use serde::{Deserialize, Serialize};
use std::path::Path;

use results::probe_set;
use scene::Loaded;

/// Which sign of a stress or strain component is positive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Sign {
    /// Tension (extension) positive, as here.
    Tension,
    /// Compression positive, as in soil mechanics.
    Compression,
}

impl Sign {
    fn factor(self) -> f64 {
        match self {
            Sign::Tension => 1.0,
            Sign::Compression => -1.0,
        }
    }
}

/// How the table gives the shear strain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Shear {
    /// The tensor component `ε_xy`, as here.
    Tensor,
    /// The engineering shear strain `γ_xy = 2·ε_xy`.
    Engineering,
}

/// The sign and shear conventions of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Convention {
    /// The sign of the stress columns.
    pub stress: Sign,
    /// The sign of the strain columns.
    pub strain: Sign,
    /// The shear strain columns.
    pub shear: Shear,
}

impl Convention {
    /// Ours (`docs/conventions.md`): tension and extension positive, tensor
    /// shear strain.
    pub const OURS: Convention = Convention {
        stress: Sign::Tension,
        strain: Sign::Tension,
        shear: Shear::Tensor,
    };

    /// A stress of the table, `[xx, yy, xy]`, in ours.
    pub fn stress(&self, v: [f64; 3]) -> Sym2 {
        let s = self.stress.factor();
        Sym2::new(s * v[0], s * v[1], s * v[2])
    }

    /// A strain of the table in ours.
    pub fn strain(&self, v: [f64; 3]) -> Sym2 {
        let s = self.strain.factor();
        let shear = match self.shear {
            Shear::Tensor => 1.0,
            Shear::Engineering => 0.5,
        };
        Sym2::new(s * v[0], s * v[1], s * shear * v[2])
    }

    /// A Mandel compliance of the table (the table's stress to its strain;
    /// Mandel components do not depend on the shear convention) in ours.
    pub fn compliance(&self, c: &Compliance) -> Compliance {
        let s = self.stress.factor() * self.strain.factor();
        Compliance::new(c.rows().map(|r| r.map(|v| s * v)))
    }
}

/// One row of the probe table: a probe of a state. Stresses in any unit,
/// the same for `sigma_*`, `kbar`, `dsig_*` and the compliance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableRow {
    /// The state's name (letters, digits, `-`, `_`).
    pub state: String,
    /// The state's stress `σ_xx` (the same on every row of the state).
    pub sigma_xx: f64,
    /// `σ_yy`.
    pub sigma_yy: f64,
    /// `σ_xy`.
    pub sigma_xy: f64,
    /// The stiffness scale `k̄` of the state, in the stress unit (`E·r̄` for
    /// discs of mean radius `r̄` and contact modulus `E`).
    pub kbar: f64,
    /// The achieved stress increment `dσ_xx`.
    pub dsig_xx: f64,
    /// `dσ_yy`.
    pub dsig_yy: f64,
    /// `dσ_xy`.
    pub dsig_xy: f64,
    /// The total strain increment `dε_xx`.
    pub deps_xx: f64,
    /// `dε_yy`.
    pub deps_yy: f64,
    /// `dε_xy` (or `γ_xy`).
    pub deps_xy: f64,
    /// The elastic strain increment `dε^e_xx` (empty where a compliance is
    /// given).
    #[serde(default)]
    pub deps_e_xx: Option<f64>,
    /// `dε^e_yy`.
    #[serde(default)]
    pub deps_e_yy: Option<f64>,
    /// `dε^e_xy` (or `γ^e_xy`).
    #[serde(default)]
    pub deps_e_xy: Option<f64>,
    /// The probe reached equilibrium (default: true); the fit leaves out
    /// the probes that did not, as it does ours.
    #[serde(default)]
    pub converged: Option<bool>,
}

/// The columns of the table.
const COLUMNS: &[&str] = &[
    "state",
    "sigma_xx",
    "sigma_yy",
    "sigma_xy",
    "kbar",
    "dsig_xx",
    "dsig_yy",
    "dsig_xy",
    "deps_xx",
    "deps_yy",
    "deps_xy",
    "deps_e_xx",
    "deps_e_yy",
    "deps_e_xy",
    "converged",
];

/// One row of the compliance table: a state's elastic compliance, rows of
/// the Mandel matrix (`c12` maps `dσ_yy` to `dε_xx`; `c13` maps `√2·dσ_xy`
/// to `dε_xx`, `c31` maps `dσ_xx` to `√2·dε_xy`), in the table's stress
/// unit and signs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct ComplianceRow {
    pub state: String,
    pub c11: f64,
    pub c12: f64,
    pub c13: f64,
    pub c21: f64,
    pub c22: f64,
    pub c23: f64,
    pub c31: f64,
    pub c32: f64,
    pub c33: f64,
}

impl ComplianceRow {
    fn compliance(&self) -> Compliance {
        Compliance::new([
            [self.c11, self.c12, self.c13],
            [self.c21, self.c22, self.c23],
            [self.c31, self.c32, self.c33],
        ])
    }
}

/// The line of the file of row `i` (0-based, after the header line).
fn line(i: usize) -> usize {
    i + 2
}

fn check_header(path: &Path, known: &[&str]) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let header = text.lines().next().unwrap_or("");
    for h in header.split(',').map(str::trim) {
        if !known.contains(&h) {
            bail!(
                "{}, line 1: unknown column `{h}`; the table has {}",
                path.display(),
                known.join(", ")
            );
        }
    }
    Ok(())
}

/// Read the probe table `path`.
pub fn read_table(path: &Path) -> Result<Vec<TableRow>> {
    check_header(path, COLUMNS)?;
    Ok(read_csv(path)?)
}

/// The states of a table, in the order of their first row, each with the
/// indices of its rows.
fn states_of(rows: &[TableRow]) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        match out.iter_mut().find(|(s, _)| *s == r.state) {
            Some((_, v)) => v.push(i),
            None => out.push((r.state.clone(), vec![i])),
        }
    }
    out
}

/// The files of a run folder synthesised from a table, before they are
/// written.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesised {
    /// `states.json`.
    pub states: Vec<StateRecord>,
    /// `probes/<state>.csv`, in the order of `states`.
    pub tables: Vec<Vec<ProbeRow>>,
}

/// A probe of the table as a row of ours: the direction of its achieved
/// increment in the state's frame (elevation above the in-plane plane,
/// azimuth from `d̂` towards `ŝ`), the increments, the plastic strain
/// `dε − dε_e` and the frame columns.
fn probe_row(
    index: usize,
    basis: &StressBasis,
    dsig: Sym2,
    deps: Sym2,
    deps_e: Sym2,
    converged: bool,
) -> ProbeRow {
    let c = basis.components(&dsig);
    let size = (c.d * c.d + c.s * c.s + c.q * c.q).sqrt();
    let ds = dsig.to_array();
    ProbeRow::new(
        RowParts {
            index,
            ring: 0,
            elevation_deg: (c.q / size).clamp(-1.0, 1.0).asin().to_degrees(),
            azimuth_deg: c.s.atan2(c.d).to_degrees().rem_euclid(360.0),
            target: ds,
            dsigma: ds,
            deps: deps.to_array(),
            deps_e: Some(deps_e.to_array()),
            twin: None,
            steps: 0,
            converged,
        },
        basis,
    )
}

/// The states and probe tables of `rows` (read from `path`) in our
/// conventions, under `scene`, with the compliances `compliances` where
/// the table gives no elastic strains. Errors name the file and line.
pub fn synthesise(
    path: &Path,
    rows: &[TableRow],
    compliances: &[ComplianceRow],
    convention: &Convention,
    scene: &scene::Scene,
) -> Result<Synthesised> {
    let file = path.display();
    if rows.is_empty() {
        bail!("{file}: no probes");
    }
    let mut out = Synthesised {
        states: Vec::new(),
        tables: Vec::new(),
    };
    for (name, idx) in states_of(rows) {
        let first = &rows[idx[0]];
        let at = line(idx[0]);
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            bail!("{file}, line {at}: state `{name}`: use letters, digits, '-' or '_'");
        }
        let sigma_of = |r: &TableRow| [r.sigma_xx, r.sigma_yy, r.sigma_xy];
        for &i in &idx {
            let r = &rows[i];
            if sigma_of(r) != sigma_of(first) || r.kbar != first.kbar {
                bail!(
                    "{file}, line {}: state {name}'s stress and k̄ differ from those of its first row (line {at})",
                    line(i)
                );
            }
        }
        if !(first.kbar.is_finite() && first.kbar > 0.0) {
            bail!("{file}, line {at}: kbar {}: must be positive", first.kbar);
        }
        let sigma = convention.stress(sigma_of(first));
        if sigma.pressure().is_nan() || sigma.pressure() <= 0.0 {
            bail!(
                "{file}, line {at}: state {name} has the pressure p = −tr σ/2 = {:.4e} ≤ 0 read as {:?} positive: a granular state is compressed, so the table's stress sign is the other (--stress-sign)",
                sigma.pressure(),
                convention.stress
            );
        }
        let basis = probes::probe_basis(&sigma, scene)
            .map_err(|e| anyhow::anyhow!("{file}, line {at}: state {name} has no frame: {e}"))?;
        let compliance = compliances
            .iter()
            .find(|c| c.state == name)
            .map(|c| convention.compliance(&c.compliance()));
        let mut table = Vec::with_capacity(idx.len());
        for (k, &i) in idx.iter().enumerate() {
            let r = &rows[i];
            let dsig = convention.stress([r.dsig_xx, r.dsig_yy, r.dsig_xy]);
            let deps = convention.strain([r.deps_xx, r.deps_yy, r.deps_xy]);
            let deps_e = match (r.deps_e_xx, r.deps_e_yy, r.deps_e_xy, &compliance) {
                (Some(xx), Some(yy), Some(xy), None) => convention.strain([xx, yy, xy]),
                (None, None, None, Some(c)) => c.apply(&dsig),
                (Some(_), Some(_), Some(_), Some(_)) => bail!(
                    "{file}, line {}: state {name} has both elastic strains and a compliance: give one",
                    line(i)
                ),
                _ => bail!(
                    "{file}, line {}: no elastic response: give deps_e_xx, deps_e_yy and deps_e_xy, or a compliance of state {name} (--compliance)",
                    line(i)
                ),
            };
            let work = dsig.ddot(&deps_e);
            if work.is_nan() || work <= 0.0 {
                bail!(
                    "{file}, line {}: the elastic work dσ:dε_e = {work:.4e} is not positive (stress read as {:?}, strain as {:?} positive): an elastic response stores energy, so the table's stress and strain signs are not those given (--stress-sign, --strain-sign)",
                    line(i),
                    convention.stress,
                    convention.strain
                );
            }
            table.push(probe_row(
                k,
                &basis,
                dsig,
                deps,
                deps_e,
                r.converged.unwrap_or(true),
            ));
        }
        out.states
            .push(StateRecord::of_stress(&name, &sigma, first.kbar));
        out.tables.push(table);
    }
    Ok(out)
}

/// The engine self-checks a table supports: the linearity and asymmetry
/// of a constant compliance fitted to its elastic strains, the probe
/// counts; the rest (homogeneity, drift, steps) are unknown.
fn checks(s: &Synthesised) -> Result<Vec<Checks>> {
    s.states
        .iter()
        .zip(&s.tables)
        .map(|(rec, rows)| {
            let set = probe_set(rec, rows)?;
            let (ds, de): (Vec<Sym2>, Vec<Sym2>) = set
                .samples
                .iter()
                .filter(|x| x.converged)
                .map(|x| (x.dsigma, x.deps_e))
                .unzip();
            let linear = calib::fit_linear(&ds, &de).ok();
            Ok(Checks {
                state: rec.name.clone(),
                eta: rec.eta,
                elastic_r2: linear.as_ref().and_then(|f| f.r2),
                elastic_asymmetry: linear.as_ref().and_then(|f| f.asymmetry),
                static_vs_twins: None,
                homogeneity_ratio: None,
                null_drift_ratio: None,
                n_probes: rows.len(),
                n_converged: rows.iter().filter(|r| r.converged_all()).count(),
                null_steps: None,
                median_steps: 0,
                ramp_crossings: None,
            })
        })
        .collect()
}

/// Make `run` the run folder of the probe table `table` (and the
/// compliances `compliance`, if given) in `convention`, with `loaded`'s
/// scene (its `[fit]` options): `scene.toml`, `states.json`,
/// `probes/<state>.csv`, `checks.json` and the table as given,
/// `imported-probes.csv`. A folder with a run of our own is refused.
pub fn write_run(
    table: &Path,
    compliance: Option<&Path>,
    convention: &Convention,
    loaded: &Loaded,
    run: &RunDir,
) -> Result<Vec<StateRecord>> {
    if run.scene().exists() && !run.imported_probes().exists() {
        bail!(
            "{} is a run folder of probes of its own: give `fit --probes` a new folder",
            run.root().display()
        );
    }
    let rows = read_table(table)?;
    let compliances: Vec<ComplianceRow> = match compliance {
        Some(p) => {
            check_header(
                p,
                &[
                    "state", "c11", "c12", "c13", "c21", "c22", "c23", "c31", "c32", "c33",
                ],
            )?;
            read_csv(p)?
        }
        None => Vec::new(),
    };
    let mut scene = loaded.scene.clone();
    scene.probes.elastic_twin = true;
    scene.probes.elastic = scene::ElasticMethod::Static;
    // No discs to draw.
    scene.report.vtk = false;
    let s = synthesise(table, &rows, &compliances, convention, &scene)?;
    std::fs::create_dir_all(run.root())
        .with_context(|| format!("creating {}", run.root().display()))?;
    run_folder::write_atomic(&run.scene(), scene.to_toml().as_bytes())?;
    let text = std::fs::read(table).with_context(|| format!("reading {}", table.display()))?;
    run_folder::write_atomic(&run.imported_probes(), &text)?;
    write_json(&run.states_json(), &s.states)?;
    for (rec, rows) in s.states.iter().zip(&s.tables) {
        write_csv(&run.probe_csv(&rec.name), rows)?;
    }
    write_json(&run.checks_json(), &checks(&s)?)?;
    // No loading made these states: the loading curve has no rows.
    write_csv::<loading::LoadingRow>(&run.loading_csv(), &[])?;
    Ok(s.states)
}

/// The probe table of our run `run` in the format of [`read_table`]: every
/// fitted state's probes, with their elastic strains, in our conventions.
pub fn table_of_run(run: &RunDir) -> Result<Vec<TableRow>> {
    let records: Vec<StateRecord> = run.read_json(File::States, &[])?;
    let fits: Vec<calib::FitRow> = run.read_json(File::Fits, &[])?;
    let mut out = Vec::new();
    for rec in records
        .iter()
        .filter(|r| fits.iter().any(|f| f.state == r.name))
    {
        let rows: Vec<ProbeRow> = run.read_csv(File::ProbeTable, &[&rec.name])?;
        for r in rows {
            let e = r.elastic_strain();
            out.push(TableRow {
                state: rec.name.clone(),
                sigma_xx: rec.sigma[0],
                sigma_yy: rec.sigma[1],
                sigma_xy: rec.sigma[2],
                kbar: rec.kbar,
                dsig_xx: r.dsig_xx,
                dsig_yy: r.dsig_yy,
                dsig_xy: r.dsig_xy,
                deps_xx: r.deps_xx,
                deps_yy: r.deps_yy,
                deps_xy: r.deps_xy,
                deps_e_xx: e.map(|v| v[0]),
                deps_e_yy: e.map(|v| v[1]),
                deps_e_xy: e.map(|v| v[2]),
                converged: Some(r.converged_all()),
            });
        }
    }
    Ok(out)
}
