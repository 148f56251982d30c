//! The report's tables: each as a Markdown table for `report.md` (numbers
//! to four significant digits) and as a CSV file under `RUN/tables/` (the
//! same values at full precision).

use anyhow::{Context, Result};
use baselines::Model;
use results::data::RunData;
use results::reference::{self, Comparison, Row};
use std::path::{Path, PathBuf};

/// A number to four significant digits (plain notation from 1e-3 to 1e5,
/// scientific outside), `0` for zero. Parsing it back gives the value to a
/// relative error of at most 5e-4.
pub fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = a.log10().floor() as i32;
        let decimals = (3 - digits).max(0) as usize;
        let s = format!("{x:.decimals$}");
        // Rounding can carry into a new digit (9.9996 → 10.000): keep 4
        // significant digits there too.
        let t: f64 = s.parse().unwrap_or(x);
        if t.abs().log10().floor() as i32 > digits && decimals > 0 {
            format!("{x:.prec$}", prec = decimals - 1)
        } else {
            s
        }
    } else {
        format!("{x:.3e}")
    }
}

/// An optional number, `–` for none.
pub fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "–".into(), num)
}

/// A value with its interval: `v [lo, hi]`, or `v` alone.
pub fn with_ci(v: f64, ci: Option<[f64; 2]>) -> String {
    match ci {
        Some([lo, hi]) => format!("{} [{}, {}]", num(v), num(lo), num(hi)),
        None => num(v),
    }
}

/// A value at full precision for CSV (shortest text that reads back to the
/// same `f64`), empty for none.
pub fn full(x: Option<f64>) -> String {
    x.map_or(String::new(), |v| format!("{v}"))
}

/// A table: column headers and rows of cells.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column headers.
    pub headers: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these column headers.
    pub fn new(headers: &[&str]) -> Table {
        Table {
            headers: headers.iter().map(|h| (*h).to_owned()).collect(),
            rows: Vec::new(),
        }
    }

    /// Append a row (one cell per header).
    pub fn push(&mut self, row: Vec<String>) {
        debug_assert_eq!(row.len(), self.headers.len());
        self.rows.push(row);
    }

    /// As a Markdown table (`|` in cells escaped).
    pub fn markdown(&self) -> String {
        let cell = |s: &String| s.replace('|', "\\|");
        let mut out = String::new();
        out.push_str(&format!(
            "| {} |\n",
            self.headers
                .iter()
                .map(cell)
                .collect::<Vec<_>>()
                .join(" | ")
        ));
        out.push_str(&format!(
            "|{}\n",
            self.headers.iter().map(|_| " --- |").collect::<String>()
        ));
        for r in &self.rows {
            out.push_str(&format!(
                "| {} |\n",
                r.iter().map(cell).collect::<Vec<_>>().join(" | ")
            ));
        }
        out
    }

    /// Write as CSV.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.headers)?;
        for r in &self.rows {
            w.write_record(r)?;
        }
        let bytes = w.into_inner().context("CSV buffer")?;
        run_folder::write_atomic(path, &bytes)?;
        Ok(())
    }
}

/// A table for `report.md` and its CSV twin.
#[derive(Debug, Clone, PartialEq)]
pub struct Pair {
    /// File stem of the CSV (`tables/<name>.csv`).
    pub name: &'static str,
    /// The Markdown table.
    pub md: Table,
    /// The CSV table.
    pub csv: Table,
}

impl Pair {
    /// Write the CSV under `dir`; returns its path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        let path = dir.join(format!("{}.csv", self.name));
        self.csv.write_csv(&path)?;
        Ok(path)
    }
}

/// Porosity, coordination, anisotropy and equilibrium of every state.
pub fn states(d: &RunData) -> Pair {
    let p0 = d.scene.p0();
    let mut md = Table::new(&[
        "state",
        "η",
        "p/p0",
        "porosity",
        "z",
        "z w/o rattlers",
        "anisotropy a",
        "axial strain",
        "unbalanced",
        "steps",
        "converged",
    ]);
    let mut csv = Table::new(&[
        "state",
        "eta",
        "p",
        "q",
        "sigma_xx",
        "sigma_yy",
        "sigma_xy",
        "porosity",
        "coordination",
        "coordination_no_rattlers",
        "anisotropy",
        "axial_strain",
        "unbalanced",
        "steps",
        "converged",
        "kbar",
    ]);
    for s in &d.states {
        md.push(vec![
            s.name.clone(),
            num(s.eta),
            num(s.p / p0),
            num(s.porosity),
            num(s.coordination),
            num(s.coordination_no_rattlers),
            num(s.anisotropy),
            num(s.axial_strain),
            num(s.unbalanced),
            s.steps.to_string(),
            if s.converged { "yes" } else { "**no**" }.into(),
        ]);
        csv.push(vec![
            s.name.clone(),
            full(Some(s.eta)),
            full(Some(s.p)),
            full(Some(s.q)),
            full(Some(s.sigma[0])),
            full(Some(s.sigma[1])),
            full(Some(s.sigma[2])),
            full(Some(s.porosity)),
            full(Some(s.coordination)),
            full(Some(s.coordination_no_rattlers)),
            full(Some(s.anisotropy)),
            full(Some(s.axial_strain)),
            full(Some(s.unbalanced)),
            s.steps.to_string(),
            s.converged.to_string(),
            full(Some(s.kbar)),
        ]);
    }
    Pair {
        name: "states",
        md,
        csv,
    }
}

/// The engine self-checks of `checks.json`.
pub fn checks(d: &RunData) -> Pair {
    let mut md = Table::new(&[
        "state",
        "elastic R²",
        "elastic asymmetry",
        "homogeneity",
        "null drift",
        "converged",
        "median steps",
        "ramp (wave crossings)",
    ]);
    let mut csv = Table::new(&[
        "state",
        "eta",
        "elastic_r2",
        "elastic_asymmetry",
        "homogeneity_ratio",
        "null_drift_ratio",
        "n_probes",
        "n_converged",
        "null_steps",
        "median_steps",
        "ramp_crossings",
    ]);
    for c in &d.checks {
        md.push(vec![
            c.state.clone(),
            opt(c.elastic_r2),
            opt(c.elastic_asymmetry),
            opt(c.homogeneity_ratio),
            opt(c.null_drift_ratio),
            format!("{}/{}", c.n_converged, c.n_probes),
            c.median_steps.to_string(),
            c.ramp_crossings.map_or("–".into(), |v| format!("{v:.2}")),
        ]);
        csv.push(vec![
            c.state.clone(),
            full(Some(c.eta)),
            full(c.elastic_r2),
            full(c.elastic_asymmetry),
            full(c.homogeneity_ratio),
            full(c.null_drift_ratio),
            c.n_probes.to_string(),
            c.n_converged.to_string(),
            c.null_steps.map_or(String::new(), |v| v.to_string()),
            c.median_steps.to_string(),
            full(c.ramp_crossings),
        ]);
    }
    Pair {
        name: "checks",
        md,
        csv,
    }
}

/// The Markdown tables of the fitted parameters (moduli; directions;
/// diagnostics) and the CSV of every number of `fits.json` but the bins.
pub fn fits(d: &RunData) -> (Vec<Table>, Pair) {
    let mut moduli = Table::new(&[
        "state",
        "η",
        "K1·k̄",
        "K2·k̄",
        "K2/K1",
        "R² (K1 fit)",
        "R² (K2 fit)",
    ]);
    let mut dirs = Table::new(&["state", "M̂1 d̂", "M̂1 ŝ", "M̂1 q̂", "N̂1 d̂", "N̂1 ŝ"]);
    let mut diag = Table::new(&[
        "state",
        "probes used",
        "loading",
        "hinge",
        "N̂1 line fraction",
        "linear R²",
        "linear rel. RMS",
        "elastic R²",
        "bootstrap (failed)",
    ]);
    let mut headers = vec!["state", "eta"];
    let ci_cols = [
        "k1_kbar",
        "k2_kbar",
        "k2_over_k1",
        "m1_d",
        "m1_s",
        "m1_q",
        "n1_d",
        "n1_s",
        "n1_q",
    ];
    let ci_names: Vec<[String; 3]> = ci_cols
        .iter()
        .map(|c| [c.to_string(), format!("{c}_lo"), format!("{c}_hi")])
        .collect();
    for n in &ci_names {
        headers.extend(n.iter().map(String::as_str));
    }
    headers.extend([
        "r2_in_plane",
        "r2_out_of_plane",
        "n_probes",
        "n_converged",
        "n_used",
        "n_loading",
        "hinge_status",
        "hinge_iterations",
        "n1_line_fraction",
        "linear_r2",
        "linear_relative_rms",
        "elastic_r2",
        "elastic_asymmetry",
        "bootstrap_resamples",
        "bootstrap_failed",
    ]);
    let mut csv = Table::new(&headers);
    for s in &d.probed {
        let f = &s.fit;
        let comp_ci = |ci: Option<[[f64; 2]; 3]>, k: usize| ci.map(|c| c[k]);
        moduli.push(vec![
            f.state.clone(),
            opt(f.eta),
            with_ci(f.k1_kbar, f.k1_kbar_ci),
            with_ci(f.k2_kbar, f.k2_kbar_ci),
            with_ci(f.k2_over_k1, f.k2_over_k1_ci),
            opt(f.r2_in_plane),
            opt(f.r2_out_of_plane),
        ]);
        dirs.push(vec![
            f.state.clone(),
            with_ci(f.m1[0], comp_ci(f.m1_ci, 0)),
            with_ci(f.m1[1], comp_ci(f.m1_ci, 1)),
            with_ci(f.m1[2], comp_ci(f.m1_ci, 2)),
            with_ci(f.n1[0], comp_ci(f.n1_ci, 0)),
            with_ci(f.n1[1], comp_ci(f.n1_ci, 1)),
        ]);
        diag.push(vec![
            f.state.clone(),
            format!("{}/{}", f.n_used, f.n_probes),
            f.n_loading.to_string(),
            format!("{} ({} zones searched)", status(f), f.hinge_iterations),
            num(f.n1_line_fraction),
            opt(f.linear_r2),
            opt(f.linear_relative_rms),
            opt(f.elastic_r2),
            format!("{} ({})", f.bootstrap_resamples, f.bootstrap_failed),
        ]);
        let values: [(f64, Option<[f64; 2]>); 9] = [
            (f.k1_kbar, f.k1_kbar_ci),
            (f.k2_kbar, f.k2_kbar_ci),
            (f.k2_over_k1, f.k2_over_k1_ci),
            (f.m1[0], comp_ci(f.m1_ci, 0)),
            (f.m1[1], comp_ci(f.m1_ci, 1)),
            (f.m1[2], comp_ci(f.m1_ci, 2)),
            (f.n1[0], comp_ci(f.n1_ci, 0)),
            (f.n1[1], comp_ci(f.n1_ci, 1)),
            (f.n1[2], comp_ci(f.n1_ci, 2)),
        ];
        let mut row = vec![f.state.clone(), full(f.eta)];
        for (v, ci) in values {
            row.push(full(Some(v)));
            row.push(full(ci.map(|c| c[0])));
            row.push(full(ci.map(|c| c[1])));
        }
        row.extend([
            full(f.r2_in_plane),
            full(f.r2_out_of_plane),
            f.n_probes.to_string(),
            f.n_converged.to_string(),
            f.n_used.to_string(),
            f.n_loading.to_string(),
            status(f),
            f.hinge_iterations.to_string(),
            full(Some(f.n1_line_fraction)),
            full(f.linear_r2),
            full(f.linear_relative_rms),
            full(f.elastic_r2),
            full(f.elastic_asymmetry),
            f.bootstrap_resamples.to_string(),
            f.bootstrap_failed.to_string(),
        ]);
        csv.push(row);
    }
    (
        vec![moduli, dirs, diag],
        Pair {
            name: "fits",
            md: Table::default(),
            csv,
        },
    )
}

/// The hinge status as written in `fits.json`.
fn status(f: &calib::FitRow) -> String {
    serde_json::to_value(f.hinge_status)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_else(|| format!("{:?}", f.hinge_status))
}

/// `K2` per bin of the loading measure.
pub fn k2_bins(d: &RunData) -> Pair {
    let mut md = Table::new(&[
        "state",
        "zone",
        "⟨M̂1:dσ̂⟩ from",
        "to",
        "probes",
        "K2·k̄",
        "R²",
    ]);
    let mut csv = Table::new(&["state", "zone", "lo", "hi", "n", "k2_kbar", "r2"]);
    for s in &d.probed {
        for b in &s.fit.k2_bins {
            let zone = serde_json::to_value(b.zone)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_else(|| format!("{:?}", b.zone));
            md.push(vec![
                s.fit.state.clone(),
                zone.clone(),
                num(b.lo),
                num(b.hi),
                b.n.to_string(),
                opt(b.k2_kbar),
                opt(b.r2),
            ]);
            csv.push(vec![
                s.fit.state.clone(),
                zone,
                full(Some(b.lo)),
                full(Some(b.hi)),
                b.n.to_string(),
                full(b.k2_kbar),
                full(b.r2),
            ]);
        }
    }
    Pair {
        name: "k2-bins",
        md,
        csv,
    }
}

/// The comparison of the four models of `baselines.json`.
pub fn baselines(d: &RunData) -> Pair {
    let mut md = Table::new(&[
        "state",
        "model",
        "in sample: all",
        "in-plane probes",
        "out-of-plane probes",
        "out of sample: all",
        "in-plane",
        "out-of-plane",
        "K1·k̄",
        "K2·k̄",
        "A",
        "R² in-plane",
    ]);
    let mut csv = Table::new(&[
        "state",
        "eta",
        "model",
        "rms_all",
        "rms_in_plane",
        "rms_out_of_plane",
        "n_all",
        "n_in",
        "n_out",
        "cv_folds",
        "cv_failed_folds",
        "cv_rms_all",
        "cv_rms_in_plane",
        "cv_rms_out_of_plane",
        "k1_kbar",
        "k2_kbar",
        "m1_d",
        "m1_s",
        "m1_q",
        "n1_d",
        "n1_s",
        "n1_q",
        "a",
        "r2_in_plane",
        "r2_out_of_plane",
    ]);
    for b in &d.baselines {
        let cv = b.cross_validated;
        md.push(vec![
            b.state.clone(),
            if b.model == Model::DoubleShearing {
                format!("{} †", b.model.name())
            } else {
                b.model.name().to_owned()
            },
            opt(b.score.rms_all),
            format!("{} (n = {})", opt(b.score.rms_in_plane), b.score.n_in),
            format!("{} (n = {})", opt(b.score.rms_out_of_plane), b.score.n_out),
            opt(cv.and_then(|c| c.score.rms_all)),
            opt(cv.and_then(|c| c.score.rms_in_plane)),
            opt(cv.and_then(|c| c.score.rms_out_of_plane)),
            opt(b.k1_kbar),
            opt(b.k2_kbar),
            opt(b.a),
            opt(b.r2_in_plane),
        ]);
        let m = |v: Option<[f64; 3]>, k: usize| full(v.map(|a| a[k]));
        csv.push(vec![
            b.state.clone(),
            full(b.eta),
            b.model.name().to_owned(),
            full(b.score.rms_all),
            full(b.score.rms_in_plane),
            full(b.score.rms_out_of_plane),
            b.score.n_all.to_string(),
            b.score.n_in.to_string(),
            b.score.n_out.to_string(),
            cv.map_or(String::new(), |c| c.folds.to_string()),
            cv.map_or(String::new(), |c| c.failed_folds.to_string()),
            full(cv.and_then(|c| c.score.rms_all)),
            full(cv.and_then(|c| c.score.rms_in_plane)),
            full(cv.and_then(|c| c.score.rms_out_of_plane)),
            full(b.k1_kbar),
            full(b.k2_kbar),
            m(b.m1, 0),
            m(b.m1, 1),
            m(b.m1, 2),
            m(b.n1, 0),
            m(b.n1, 1),
            m(b.n1, 2),
            full(b.a),
            full(b.r2_in_plane),
            full(b.r2_out_of_plane),
        ]);
    }
    Pair {
        name: "baselines",
        md,
        csv,
    }
}

/// The run against the published values: one row per parameter of each
/// matched state, and the porosity after compaction.
pub fn comparison(c: &Comparison) -> Pair {
    let mut md = Table::new(&[
        "state",
        "η (published)",
        "parameter",
        "this run [interval]",
        "published",
        "ratio",
        "published in interval",
    ]);
    let mut csv = Table::new(&[
        "state",
        "eta",
        "eta_published",
        "parameter",
        "ours",
        "ours_lo",
        "ours_hi",
        "published",
        "ratio",
        "published_in_interval",
    ]);
    let label = |p: &str| {
        reference::PARAMETERS
            .iter()
            .find(|q| q.key() == p)
            .map_or(p.to_owned(), |q| q.label().to_owned())
    };
    let yes_no = |v: Option<bool>| match v {
        Some(true) => "yes".to_owned(),
        Some(false) => "**no**".to_owned(),
        None => "–".to_owned(),
    };
    let mut push = |state: &str, eta: Option<(f64, f64)>, r: &Row, name: String| {
        md.push(vec![
            state.to_owned(),
            eta.map_or("compaction".into(), |(a, b)| {
                format!("{} ({})", num(a), num(b))
            }),
            name,
            with_ci(r.ours, r.ours_ci),
            num(r.published),
            opt(r.ratio),
            yes_no(r.published_in_interval),
        ]);
        csv.push(vec![
            state.to_owned(),
            full(eta.map(|e| e.0)),
            full(eta.map(|e| e.1)),
            r.parameter.clone(),
            full(Some(r.ours)),
            full(r.ours_ci.map(|c| c[0])),
            full(r.ours_ci.map(|c| c[1])),
            full(Some(r.published)),
            full(r.ratio),
            r.published_in_interval
                .map_or(String::new(), |v| v.to_string()),
        ]);
    };
    if let Some(r) = &c.compaction {
        push("iso", None, r, "porosity after compaction".into());
    }
    for st in &c.states {
        for r in &st.rows {
            push(
                &st.state,
                Some((st.eta, st.eta_published)),
                r,
                label(&r.parameter),
            );
        }
    }
    Pair {
        name: "comparison",
        md,
        csv,
    }
}

/// Wall time per stage (from `timings.json`, plus the report itself).
pub fn timings(d: &RunData, report_seconds: f64) -> Pair {
    let mut md = Table::new(&["stage", "wall time (s)"]);
    let mut csv = Table::new(&["stage", "seconds"]);
    let mut all: Vec<(String, f64)> = d
        .timings
        .iter()
        .flatten()
        .filter(|(k, _)| k.as_str() != "report")
        .map(|(k, v)| (k.clone(), *v))
        .collect();
    let order = |s: &str| match s {
        "prepare" => 0,
        "probe" => 1,
        "fit" => 2,
        _ => 3,
    };
    all.sort_by_key(|(k, _)| (order(k), k.clone()));
    all.push(("report".into(), report_seconds));
    for (k, v) in all {
        md.push(vec![k.clone(), format!("{v:.1}")]);
        csv.push(vec![k, full(Some(v))]);
    }
    Pair {
        name: "timings",
        md,
        csv,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(num(0.2339548399550479), "0.2340");
        assert_eq!(num(3.20161), "3.202");
        assert_eq!(num(-0.01057429970834005), "-0.01057");
        assert_eq!(num(1234.56), "1235");
        assert_eq!(num(9.99996), "10.00");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(1.5e-6), "1.500e-6");
        for &v in &[0.123456, -42.4242, 9.99996e-2, 7.1e-5, 123456.7] {
            let back: f64 = num(v).parse().unwrap();
            assert!((back - v).abs() <= 5e-4 * v.abs(), "{v} → {}", num(v));
        }
    }

    #[test]
    fn markdown_escapes_pipes() {
        let mut t = Table::new(&["a", "b"]);
        t.push(vec!["x|y".into(), "1".into()]);
        assert_eq!(t.markdown(), "| a | b |\n| --- | --- |\n| x\\|y | 1 |\n");
    }
}
