//! The report of a seed ensemble (`RUN/report.md` of its root): the mean,
//! standard deviation and standard error over seeds of the fitted
//! parameters and state measures per state, each seed's own values, the
//! fits that failed, and the parameters against η with the seeds' scatter
//! as error bars.
//!
//! ```text
//! RUN/report.md                        the ensemble's report
//! RUN/tables/ensemble-fits.csv         per state and quantity: n, mean, std, stderr, std/|mean|
//! RUN/tables/ensemble-values.csv       per state, quantity and seed: the seed's value
//! RUN/tables/ensemble-scatter.csv      relative scatter of K1, K2, K2/K1 and spread of M̂1, N̂1, mean over states
//! RUN/figures/ensemble-fits.png, .svg  the parameters against η, seeds and their scatter
//! RUN/figures/ensemble-states.png, .svg the state measures against η
//! ```

use crate::plot::{Figure, GREY, Item, Legend, Marker, Panel, palette};
use crate::tables::{Pair, Table, full, num, opt};
use crate::{Report, csv_link, make_dir, table};
use anyhow::Result;
use results::ensemble::{EnsembleResult, EnsembleState};
use results::stats::Stat;
use run_folder::RunDir;
use run_folder::{read_json, write_atomic};
use scene::Scene;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `mean ± std (se)`, or what of it is defined.
fn cell(s: Option<&Stat>) -> String {
    let Some(s) = s else { return "–".into() };
    match (s.mean, s.std, s.stderr) {
        (Some(m), Some(sd), Some(se)) => format!("{} ± {} ({})", num(m), num(sd), num(se)),
        (Some(m), _, _) => num(m),
        _ => "–".into(),
    }
}

fn fits_table(r: &EnsembleResult) -> Table {
    let mut t = Table::new(&[
        "state",
        "η",
        "seeds fitted",
        "K1·k̄",
        "K2·k̄",
        "K2/K1",
        "M̂1 (d̂, ŝ, q̂)",
        "M̂1 spread",
        "N̂1 (d̂, ŝ)",
        "N̂1 spread",
        "K1 bootstrap ½-width",
    ]);
    for s in r.states.iter().filter(|s| !s.fitted.is_empty()) {
        let dir = |name: &str, k: usize| {
            let d = s.directions.iter().find(|d| d.name == name)?.mean?;
            let comps: Vec<String> = d.direction[..k].iter().map(|&c| num(c)).collect();
            Some((
                format!("[{}]", comps.join(", ")),
                d.spread_deg.map_or("–".into(), |sp| {
                    format!("{sp:.2}° ({:.2}°)", d.stderr_deg.unwrap_or(0.0))
                }),
            ))
        };
        let (m1, m1s) = dir("m1", 3).unwrap_or(("–".into(), "–".into()));
        let (n1, n1s) = dir("n1", 2).unwrap_or(("–".into(), "–".into()));
        let failed = if s.failed.is_empty() {
            String::new()
        } else {
            format!(" (failed: {})", join(&s.failed))
        };
        t.push(vec![
            s.state.clone(),
            opt(s.get("eta").and_then(|e| e.mean)),
            format!("{}/{}{failed}", s.fitted.len(), s.seeds.len()),
            cell(s.get("k1_kbar")),
            cell(s.get("k2_kbar")),
            cell(s.get("k2_over_k1")),
            m1,
            m1s,
            n1,
            n1s,
            s.get("k1_ci_half_width")
                .and_then(|h| h.mean)
                .map_or("–".into(), |h| format!("{:.1} %", 100.0 * h)),
        ]);
    }
    t
}

/// How far the ensemble's mean is from a published value of one packing of
/// `published_discs`, in units of its uncertainty: `(mean − published) /
/// √(SE² + σ_pub²)`, with `SE` the standard error of the mean and
/// `σ_pub = std·√(discs/published_discs)` the scatter between packings at
/// the published size (the `1/√N` rule). `None` without a scatter.
pub fn z_score(stat: &Stat, discs: usize, published_discs: usize, published: f64) -> Option<f64> {
    let (mean, std, se) = (stat.mean?, stat.std?, stat.stderr?);
    let sampling = std * (discs as f64 / published_discs.max(1) as f64).sqrt();
    let sigma = (se * se + sampling * sampling).sqrt();
    (sigma > 0.0).then(|| (mean - published) / sigma)
}

/// The ensemble against the source's published values: per matched state
/// and parameter, ours (mean ± std, standard error), the published value,
/// the ratio and the z-score of [`z_score`]. `None` where no state matches.
fn comparison_table(r: &EnsembleResult) -> Result<Option<Pair>> {
    let published = results::reference::Published::embedded()?;
    let mut md = Table::new(&["state", "parameter", "ours", "published", "ratio", "z"]);
    let mut csv = Table::new(&[
        "state",
        "parameter",
        "mean",
        "std",
        "stderr",
        "published",
        "ratio",
        "z",
    ]);
    for st in &r.states {
        let Some(eta) = st.get("eta").and_then(|s| s.mean) else {
            continue;
        };
        let Some(p) = published
            .state
            .iter()
            .find(|p| (p.eta - eta).abs() <= results::reference::ETA_TOLERANCE)
        else {
            continue;
        };
        for quantity in results::reference::PARAMETERS {
            let name = quantity.key();
            let Some(stat) = st.get(name) else { continue };
            let Some(mean) = stat.mean else { continue };
            let value = results::reference::published_value(p, quantity);
            let z = z_score(stat, r.discs, published.source.discs as usize, value);
            let ratio = (value != 0.0).then(|| mean / value);
            md.push(vec![
                st.state.clone(),
                name.to_owned(),
                match (stat.std, stat.stderr) {
                    (Some(sd), Some(se)) => format!("{} ± {} ({})", num(mean), num(sd), num(se)),
                    _ => num(mean),
                },
                num(value),
                opt(ratio),
                z.map_or("–".into(), |z| format!("{z:+.1}")),
            ]);
            csv.push(vec![
                st.state.clone(),
                name.to_owned(),
                full(Some(mean)),
                full(stat.std),
                full(stat.stderr),
                full(Some(value)),
                full(ratio),
                full(z),
            ]);
        }
    }
    if csv.rows.is_empty() {
        return Ok(None);
    }
    Ok(Some(Pair {
        name: "ensemble-comparison",
        md,
        csv,
    }))
}

fn scatter_table(r: &EnsembleResult) -> Pair {
    let fitted: Vec<&EnsembleState> = r.states.iter().filter(|s| !s.fitted.is_empty()).collect();
    let mut headers = vec!["parameter".to_owned()];
    headers.extend(fitted.iter().map(|s| s.state.clone()));
    headers.push("mean over states".into());
    let h: Vec<&str> = headers.iter().map(String::as_str).collect();
    let mut md = Table::new(&h);
    let mut csv = Table::new(&["parameter", "state", "value"]);
    let labels = [
        ("k1_kbar", "K1 (std/mean)"),
        ("k2_kbar", "K2 (std/mean)"),
        ("k2_over_k1", "K2/K1 (std/mean)"),
        ("m1", "M̂1 (rms angle, °)"),
        ("n1", "N̂1 (rms angle, °)"),
    ];
    for (name, label) in labels {
        let angle = matches!(name, "m1" | "n1");
        let value = |s: &EnsembleState| -> Option<f64> {
            if angle {
                s.directions
                    .iter()
                    .find(|d| d.name == name)?
                    .mean?
                    .spread_deg
            } else {
                s.get(name)?.relative_std
            }
        };
        let show = |v: Option<f64>| match v {
            Some(v) if angle => format!("{v:.2}°"),
            Some(v) => format!("{:.1} %", 100.0 * v),
            None => "–".into(),
        };
        let mut row = vec![label.to_owned()];
        for s in &fitted {
            let v = value(s);
            row.push(show(v));
            csv.push(vec![name.into(), s.state.clone(), full(v)]);
        }
        let mean = r
            .scatter
            .iter()
            .find(|x| x.name == name)
            .and_then(|x| x.mean_over_states);
        row.push(show(mean));
        csv.push(vec![name.into(), "mean".into(), full(mean)]);
        md.push(row);
    }
    Pair {
        name: "ensemble-scatter",
        md,
        csv,
    }
}

fn states_table(r: &EnsembleResult) -> Table {
    let mut t = Table::new(&[
        "state",
        "seeds",
        "η",
        "porosity",
        "z",
        "z w/o rattlers",
        "anisotropy a",
        "sliding",
        "≥ 0.9",
        "mean mobilisation",
    ]);
    for s in &r.states {
        t.push(vec![
            s.state.clone(),
            s.seeds.len().to_string(),
            cell(s.get("eta")),
            cell(s.get("porosity")),
            cell(s.get("coordination")),
            cell(s.get("coordination_no_rattlers")),
            cell(s.get("anisotropy")),
            cell(s.get("sliding_fraction")),
            cell(s.get("near_limit_fraction")),
            cell(s.get("mobilisation")),
        ]);
    }
    t
}

/// Every quantity's statistics, one CSV row per state and quantity.
fn stats_csv(r: &EnsembleResult) -> Table {
    let mut t = Table::new(&[
        "state",
        "quantity",
        "n",
        "mean",
        "std",
        "stderr",
        "relative_std",
        "circular",
        "failed_seeds",
    ]);
    for s in &r.states {
        for q in s.measures.iter().chain(&s.fit) {
            t.push(vec![
                s.state.clone(),
                q.name.clone(),
                q.n.to_string(),
                full(q.mean),
                full(q.std),
                full(q.stderr),
                full(q.relative_std),
                q.circular.to_string(),
                join(&s.failed),
            ]);
        }
        for d in &s.directions {
            let m = d.mean;
            for (k, c) in ["d", "s", "q"].iter().enumerate() {
                t.push(vec![
                    s.state.clone(),
                    format!("{}_mean_direction_{c}", d.name),
                    d.n.to_string(),
                    full(m.map(|m| m.direction[k])),
                    String::new(),
                    String::new(),
                    String::new(),
                    "false".into(),
                    join(&s.failed),
                ]);
            }
            t.push(vec![
                s.state.clone(),
                format!("{}_spread_deg", d.name),
                d.n.to_string(),
                full(m.and_then(|m| m.spread_deg)),
                String::new(),
                full(m.and_then(|m| m.stderr_deg)),
                String::new(),
                "false".into(),
                join(&s.failed),
            ]);
        }
    }
    t
}

/// Each seed's value of every quantity.
fn values_csv(r: &EnsembleResult) -> Table {
    let mut t = Table::new(&["state", "quantity", "seed", "value"]);
    for s in &r.states {
        for q in s.measures.iter().chain(&s.fit) {
            for v in &q.values {
                t.push(vec![
                    s.state.clone(),
                    q.name.clone(),
                    v.seed.to_string(),
                    full(Some(v.value)),
                ]);
            }
        }
    }
    t
}

/// Each seed's main values, one row per seed and fitted state.
fn seeds_table(r: &EnsembleResult) -> Table {
    let mut t = Table::new(&[
        "state",
        "seed",
        "η",
        "K1·k̄",
        "K2·k̄",
        "K2/K1",
        "M̂1 (d̂, ŝ, q̂)",
        "N̂1 (d̂, ŝ)",
        "porosity",
        "z",
        "anisotropy a",
    ]);
    let value = |s: &EnsembleState, q: &str, seed: u64| -> Option<f64> {
        s.get(q)?
            .values
            .iter()
            .find(|v| v.seed == seed)
            .map(|v| v.value)
    };
    for s in r
        .states
        .iter()
        .filter(|s| !s.fitted.is_empty() || !s.failed.is_empty())
    {
        for &seed in &s.seeds {
            let fitted = s.fitted.contains(&seed);
            let v = |q: &str| opt(value(s, q, seed));
            let dir = |q: &str, k: usize| {
                s.directions
                    .iter()
                    .find(|d| d.name == q)
                    .and_then(|d| d.values.iter().find(|v| v.seed == seed))
                    .map_or("–".into(), |v| {
                        let c: Vec<String> = v.value[..k].iter().map(|&c| num(c)).collect();
                        format!("[{}]", c.join(", "))
                    })
            };
            t.push(vec![
                s.state.clone(),
                seed.to_string(),
                v("eta"),
                if fitted {
                    v("k1_kbar")
                } else {
                    "**not fitted**".into()
                },
                v("k2_kbar"),
                v("k2_over_k1"),
                dir("m1", 3),
                dir("n1", 2),
                v("porosity"),
                v("coordination"),
                v("anisotropy"),
            ]);
        }
    }
    t
}

fn join(seeds: &[u64]) -> String {
    seeds
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(" ")
}

/// A panel of quantity `q` against η: each seed's value (grey), the mean
/// over seeds ± one standard deviation (bars) and ± one standard error
/// (narrow bars beside them).
fn against_eta(r: &EnsembleResult, q: &str, title: &str, y: &str) -> Panel {
    let mut seeds = Vec::new();
    let mut sd = Vec::new();
    let mut se = Vec::new();
    let mut line = Vec::new();
    let span = r
        .states
        .iter()
        .filter_map(|s| s.get("eta")?.mean)
        .fold(0.0_f64, f64::max)
        .max(0.1);
    for s in &r.states {
        let Some(stat) = s.get(q) else { continue };
        for v in &stat.values {
            let eta = s
                .get("eta")
                .and_then(|e| e.values.iter().find(|e| e.seed == v.seed))
                .map(|e| e.value);
            if let Some(eta) = eta {
                seeds.push((eta, v.value));
            }
        }
        let (Some(eta), Some(m)) = (s.get("eta").and_then(|e| e.mean), stat.mean) else {
            continue;
        };
        line.push((eta, m));
        if let (Some(d), Some(e)) = (stat.std, stat.stderr) {
            sd.push((eta, m, m - d, m + d));
            se.push((eta + 0.02 * span, m, m - e, m + e));
        }
    }
    let mut p = Panel::new(title, "η = q/p", y).legend_at(Legend::UpperLeft);
    p = p
        .with(
            Item::points(seeds, GREY, Marker::Ring)
                .sized(4)
                .labelled("one seed"),
        )
        .with(Item::line(line, palette(0), 2))
        .with(Item::ErrorBars {
            pts: sd,
            colour: palette(0),
            label: Some("mean ± std".into()),
        })
        .with(Item::ErrorBars {
            pts: se,
            colour: palette(3),
            label: Some("± stderr".into()),
        });
    p.fit_ranges(true)
}

fn figures(r: &EnsembleResult) -> Vec<Figure> {
    let n = r.seeds.len();
    let note = format!(
        "{n} seeds of {} discs. Grey: each seed; blue: mean ± std over seeds (scatter between packings); red: ± standard error of the mean.",
        r.discs
    );
    let fits = Figure::grid(
        "ensemble-fits",
        "Fitted parameters over the seeds",
        (2, 2),
        (520, 420),
        vec![
            against_eta(r, "k1_kbar", "plastic modulus K1", "K1·k̄"),
            against_eta(r, "k2_kbar", "non-coaxial modulus K2", "K2·k̄"),
            against_eta(r, "k2_over_k1", "non-coaxiality K2/K1", "K2/K1"),
            against_eta(r, "m1_q", "out-of-plane part of M̂1", "M̂1 · q̂"),
        ],
    )
    .with_note(note.clone());
    let states = Figure::grid(
        "ensemble-states",
        "State measures over the seeds",
        (2, 2),
        (520, 420),
        vec![
            against_eta(r, "porosity", "porosity", "1 − Σπr²/A"),
            against_eta(r, "coordination", "coordination number", "z"),
            against_eta(r, "anisotropy", "fabric anisotropy", "a = 2(Φ1 − Φ2)"),
            against_eta(
                r,
                "near_limit_fraction",
                "contacts near the Coulomb limit",
                "fraction with |f_t|/(μ f_n) ≥ 0.9",
            ),
        ],
    )
    .with_note(note);
    vec![fits, states]
}

/// The rotation section of an ensemble's report: every table of the seeds'
/// rotation sections as mean ± standard deviation over the seeds.
fn rotation_section(
    o: &mut String,
    run: &RunDir,
    scene: &scene::Scene,
    rot: &crate::rotation::EnsembleRotation,
) {
    let r = &scene.rotation;
    o.push_str("## Rotation of the principal stress axes\n\n");
    let _ = writeln!(
        o,
        "Each seed's stored states rotated at constant p and q to {}° at I = {} (the seeds' reports give the path, the models and the figures of each packing); here every quantity of their rotation sections as mean ± standard deviation over the seeds {} (the scatter between packings). Error: `|ε_p,model − ε_p,DEM|/|ε_p,DEM|` of the accumulated plastic strain; `Δψ = ψ_model − ψ_DEM` of the plastic strain rate over the last {}° before the angle.\n",
        crate::input(r.final_angle_deg),
        crate::input(r.inertial_number),
        join(&rot.seeds),
        crate::input(results::rotation::RATE_WINDOW_DEG)
    );
    table(o, run, &rot.errors);
    if scene.report.figures {
        o.push_str("![Strain paths of every seed, DEM against the rule calibrated at its state](figures/ensemble-rotation.png)\n\n*Strain paths of every seed, DEM against the rule calibrated at its state* ([SVG](figures/ensemble-rotation.svg))\n\n");
    }
    o.push_str("**The DEM along the path**\n\n");
    table(o, run, &rot.dem);
    o.push_str("**The DEM against the rule's two mechanisms** (plastic strain per unit of stress path × k̄; on this path the rule's `ŝ` part is mechanism 1 and its `q̂` part mechanism 2)\n\n");
    table(o, run, &rot.mechanisms);
    if let Some(rp) = &rot.reprobe {
        let _ = writeln!(
            o,
            "**The states probed again along the rotation** ({}×{} directions; each against the same packing's stored state probed in the same directions: an unchanged material gives ratios of 1 and angles of 0)\n",
            r.reprobe_rings, r.reprobe_per_ring
        );
        table(o, run, rp);
    }
}

/// Write the ensemble's tables, figures and `RUN/report.md` in its root
/// folder `run` from `result` (as written to `RUN/ensemble.json`); `scene`
/// is the ensemble's scene and `members` its seeds' run folders.
pub fn report(
    run: &RunDir,
    scene: &Scene,
    members: &[(u64, RunDir)],
    r: &EnsembleResult,
) -> Result<Report> {
    let start = std::time::Instant::now();
    let (fig_dir, tab_dir) = (run.figures_dir(), run.tables_dir());
    make_dir(&fig_dir)?;
    make_dir(&tab_dir)?;
    let mut files: Vec<PathBuf> = vec![run.ensemble_json()];
    let fits = Pair {
        name: "ensemble-fits",
        md: fits_table(r),
        csv: stats_csv(r),
    };
    let values = Pair {
        name: "ensemble-values",
        md: seeds_table(r),
        csv: values_csv(r),
    };
    let scatter = scatter_table(r);
    for t in [&fits, &values, &scatter] {
        files.push(t.write(&tab_dir)?);
    }
    let on = scene.report.figures;
    if on {
        for f in figures(r) {
            files.extend(f.write(&fig_dir)?);
        }
    }

    let mut o = String::new();
    let _ = writeln!(
        o,
        "# Ensemble `{}` (scene `{}`, {} seeds)\n",
        run.root().display(),
        r.scene,
        r.seeds.len()
    );
    let links: Vec<String> = r
        .seeds
        .iter()
        .map(|&s| {
            let rel = RunDir::new("").seed_run(s).root().join("report.md");
            if !run.root().join(&rel).exists() {
                return format!("{s} (none: no state fitted)");
            }
            let rel = rel.to_string_lossy().replace('\\', "/");
            format!("[{s}]({rel})")
        })
        .collect();
    let _ = writeln!(
        o,
        "Built by `noncoax report` from the seeds' run folders (`seeds/<seed>/`, each an ordinary run of the scene with its `seed`; their reports: {}). {} discs per packing; every quantity per state over the seeds: mean ± sample standard deviation (standard error of the mean `std/√n` in brackets). The standard deviation is the scatter between packings, the uncertainty of one study's value; the standard error is that of the ensemble's mean. A seed's bootstrap intervals (in its own report) hold only the scatter over the probes of its one packing. Full precision: `ensemble.json` and the CSV files.\n",
        links.join(", "),
        r.discs
    );
    if !r.failures.is_empty() {
        o.push_str("## Fits that failed\n\n");
        for f in &r.failures {
            let _ = writeln!(
                o,
                "- **seed {}, state {} (η = {})** was not fitted: {} — left out of the state's fitted means (its `fit-errors.json`).",
                f.seed,
                f.state,
                num(f.eta),
                f.error
            );
        }
        o.push('\n');
    }
    o.push_str("## Fitted flow rule\n\n");
    o.push_str("`dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q` per state; compliances times k̄; directions as the mean direction of the seeds' unit vectors (their resultant, normalised) in the frame `(d̂, ŝ, q̂)`, with the rms angle of the seeds' directions from it (standard error in brackets). K1 bootstrap ½-width: the mean over seeds of half the bootstrap interval over K1, to set beside the scatter between seeds.\n\n");
    o.push_str(&fits.md.markdown());
    o.push('\n');
    o.push_str(&csv_link(run, &fits));
    o.push('\n');
    if on {
        o.push_str("![The fitted parameters against η over the seeds](figures/ensemble-fits.png)\n\n*The fitted parameters against η: each seed, and the mean with the scatter between seeds* ([SVG](figures/ensemble-fits.svg))\n\n");
    }
    o.push_str("## Scatter between packings\n\n");
    o.push_str("The relative standard deviation over seeds of the moduli and the rms angle of the directions, per state and their mean over the states (the *scatter* columns of `noncoax tradeoff`).\n\n");
    table(&mut o, run, &scatter);
    if let Some(c) = comparison_table(r)? {
        o.push_str("## Against the source\n\n");
        o.push_str("Each state beside the published values of the source study (`data/reference/pouragha2021.toml`, one packing of its disc count), matched by `η` within 0.01. Ours: mean ± standard deviation over the seeds (standard error). `z`: the difference over `√(SE² + σ_pub²)`, where `σ_pub = std·√(discs/published discs)` is the scatter one packing of the published size carries (the `1/√N` rule); `|z| ≤ 2` is agreement within the sampling of both.\n\n");
        table(&mut o, run, &c);
        files.push(c.write(&run.tables_dir())?);
    }
    o.push_str("## State measures\n\n");
    o.push_str(&states_table(r).markdown());
    o.push('\n');
    if on {
        o.push_str("![The state measures against η over the seeds](figures/ensemble-states.png)\n\n*The state measures against η* ([SVG](figures/ensemble-states.svg))\n\n");
    }
    if scene.rotation.enabled {
        let members: Vec<(u64, results::data::RunData)> = members
            .iter()
            .filter(|(_, run)| run.fits_json().exists())
            .map(|(seed, run)| Ok((*seed, results::data::RunData::load(run)?)))
            .collect::<Result<_>>()?;
        if let Some(rot) = crate::rotation::ensemble(&members)? {
            rotation_section(&mut o, run, scene, &rot);
            if on {
                files.extend(rot.figure.write(&fig_dir)?);
            }
            for t in [&rot.errors, &rot.dem, &rot.mechanisms]
                .into_iter()
                .chain(rot.reprobe.as_ref())
            {
                files.push(t.write(&tab_dir)?);
            }
        }
    }
    o.push_str("## Each seed\n\n");
    table(&mut o, run, &values);
    o.push_str("## Wall time\n\n");
    let timings: run_folder::Timings =
        read_json(&run.root().join("timings.json")).unwrap_or_default();
    let mut t = Table::new(&["stage", "wall time (s)"]);
    for stage in ["prepare", "probe", "fit", "rotate"] {
        if let Some(v) = timings.get(stage) {
            t.push(vec![stage.into(), format!("{v:.1}")]);
        }
    }
    o.push_str(&t.markdown());
    o.push_str("\nThe ensemble's stages on all seeds at once (the last time each computed something); each seed's own report gives its stages alone.\n");
    let markdown = run.report_md();
    write_atomic(&markdown, o.as_bytes())?;
    files.push(crate::html::write(&markdown)?);
    files.push(markdown.clone());
    Ok(Report {
        markdown,
        files,
        seconds: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stat(values: &[f64]) -> Stat {
        let seeds = values
            .iter()
            .enumerate()
            .map(|(i, &value)| results::stats::SeedValue {
                seed: i as u64 + 1,
                value,
            })
            .collect();
        Stat::of("k1_kbar", seeds, false)
    }

    #[test]
    fn the_z_score_counts_both_samplings() {
        // Mean 2, std 1, SE 0.5; at 4 times the discs the published packing
        // scatters by 0.5: σ = √(0.25 + 0.25).
        let s = stat(&[1.0, 2.0, 3.0, 2.0, 2.0]);
        let std = s.std.unwrap();
        let se = s.stderr.unwrap();
        let pub_sigma = std * 0.5;
        let z = z_score(&s, 1000, 4000, 1.0).unwrap();
        assert!((z - 1.0 / (se * se + pub_sigma * pub_sigma).sqrt()).abs() < 1e-12);
        // The same packing size: the published value scatters as ours.
        let z_same = z_score(&s, 1000, 1000, 1.0).unwrap();
        assert!(z_same < z);
        // One seed has no scatter: no score, not a division by zero.
        assert_eq!(z_score(&stat(&[2.0]), 1000, 4000, 1.0), None);
    }
}
