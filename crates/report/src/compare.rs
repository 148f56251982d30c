//! Two run folders probed on the same stored states, side by side
//! (`noncoax compare A B --out DIR`): probe by probe (the same direction
//! index of the same state), the total, elastic and plastic strain
//! increments of both, and state by state the fitted rule of both and the
//! elastic compliance each run's elastic responses imply.
//!
//! The runs may come from two engines (a run folder whose probe results
//! were made by YADE from `noncoax export --format yade`), from two
//! settings of this one, or from the static solve against dynamic twins:
//! anything with the same states and direction set.
//!
//! Written into `DIR`: `comparison.json` (every figure below),
//! `comparison.md` (its tables), `probes-<state>.csv` (one row per paired
//! probe, normalised as the report normalises: strains by `Δσ/k̄`,
//! components on the state's frame `(d̂, ŝ, q̂)`), and
//! `figures/strains-<state>.{png,svg}` (B against A for each strain, with
//! the 1:1 line).

use crate::plot::{Figure, Item, Legend, Marker, Panel, palette};
use anyhow::{Context, Result};
use plasticity::Components;
use results::compare::*;
use results::data::{Probe, RunData};
use run_folder::RunDir;
use std::fmt::Write as _;
use std::path::Path;

fn table(c: &Comparison) -> String {
    let (la, lb) = (&c.label_a, &c.label_b);
    let mut o = String::new();
    let _ = writeln!(o, "# {lb} against {la} on the same states\n");
    let _ = writeln!(
        o,
        "Strains normalised by Δσ/k̄ on the frame (d̂, ŝ, q̂); a probe is paired when its direction converged in both runs. \
         `rms` is ‖{lb} − {la}‖/‖{la}‖ over the paired probes, `median` and `max` the probes' own, `slope` that of {lb} on {la}.\n"
    );
    o.push_str("## The fitted rule\n\n");
    let _ = writeln!(
        o,
        "| state | η | K1·k̄ {la} | K1·k̄ {lb} | ratio | K2·k̄ {la} | K2·k̄ {lb} | ratio | M̂1 {la} | M̂1 {lb} | max Δ | N̂1·d̂ {la} | N̂1·d̂ {lb} |"
    );
    o.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let v = |m: &[f64; 3]| format!("[{:.3}, {:.3}, {:.3}]", m[0], m[1], m[2]);
    for s in &c.states {
        let _ = writeln!(
            o,
            "| {} | {:.2} | {:.4} | {:.4} | {:.3} | {:.4} | {:.4} | {:.3} | {} | {} | {:.3} | {:.3} | {:.3} |",
            s.state,
            s.eta,
            s.rule_a.k1_kbar,
            s.rule_b.k1_kbar,
            s.k1_ratio,
            s.rule_a.k2_kbar,
            s.rule_b.k2_kbar,
            s.k2_ratio,
            v(&s.rule_a.m1),
            v(&s.rule_b.m1),
            s.m1_difference,
            s.rule_a.n1[0],
            s.rule_b.n1[0],
        );
    }
    o.push_str("\n## Probe by probe\n\n");
    o.push_str("| state | paired | total rms | median | max | slope | elastic rms | median | max | slope | plastic rms | median | max | slope |\n");
    o.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let g = |a: &Agreement| {
        format!(
            "{:.4} | {:.4} | {:.4} | {:.4}",
            a.relative_rms, a.median, a.max, a.slope
        )
    };
    for s in &c.states {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            s.state,
            s.paired,
            g(&s.total),
            g(&s.elastic),
            g(&s.plastic)
        );
    }
    o.push_str("\n## Elastic compliance k̄·C on (d̂, ŝ, q̂)\n\n");
    let _ = writeln!(
        o,
        "| state | C_dd {la} | C_dd {lb} | C_ss {la} | C_ss {lb} | C_qq {la} | C_qq {lb} | C_ds {la} | C_ds {lb} |"
    );
    o.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for s in &c.states {
        let entry = |c: &Option<[[f64; 3]; 3]>, i: usize, j: usize| {
            c.map_or_else(|| "—".to_owned(), |c| format!("{:.4}", c[i][j]))
        };
        let (a, b) = (&s.compliance_a, &s.compliance_b);
        let cells: Vec<String> = [(0, 0), (1, 1), (2, 2), (0, 1)]
            .iter()
            .flat_map(|&(i, j)| [entry(a, i, j), entry(b, i, j)])
            .collect();
        let _ = writeln!(o, "| {} | {} |", s.state, cells.join(" | "));
    }
    o
}

fn csv(p: &Paired) -> String {
    let mut o = String::from("index,elevation_deg,azimuth_deg");
    for run in ["a", "b"] {
        for q in ["dsig", "deps", "deps_e", "deps_p"] {
            for c in ["d", "s", "q"] {
                let _ = write!(o, ",{q}_{c}_{run}");
            }
        }
    }
    o.push('\n');
    for (i, el, az, a, b) in &p.probes {
        let _ = write!(o, "{i},{el},{az}");
        for x in [a, b] {
            for c in [x.dsigma, x.deps, x.deps_e, x.deps_p] {
                let _ = write!(o, ",{},{},{}", c.d, c.s, c.q);
            }
        }
        o.push('\n');
    }
    o
}

fn figure(p: &Paired, labels: (&str, &str)) -> Figure {
    let panel = |title: &str, f: fn(&Probe) -> Components| {
        let mut panel = Panel::new(
            title,
            format!("{} (dε·k̄/Δσ)", labels.0),
            format!("{} (dε·k̄/Δσ)", labels.1),
        )
        .legend_at(Legend::UpperLeft);
        let markers = [Marker::Dot, Marker::Ring, Marker::Triangle];
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for (k, (name, pick)) in [
            ("d̂", (|c: &Components| c.d) as fn(&Components) -> f64),
            ("ŝ", |c: &Components| c.s),
            ("q̂", |c: &Components| c.q),
        ]
        .into_iter()
        .enumerate()
        {
            let pts: Vec<(f64, f64)> = p
                .probes
                .iter()
                .map(|(_, _, _, a, b)| (pick(&f(a)), pick(&f(b))))
                .collect();
            for &(x, y) in &pts {
                lo = lo.min(x).min(y);
                hi = hi.max(x).max(y);
            }
            panel = panel.with(Item::points(pts, palette(k), markers[k]).labelled(name));
        }
        let pad = 0.06 * (hi - lo).max(1e-30);
        let (lo, hi) = (lo - pad, hi + pad);
        panel
            .with(Item::line(vec![(lo, lo), (hi, hi)], palette(3), 1).labelled("1:1"))
            .ranges((lo, hi), (lo, hi))
    };
    Figure::grid(
        format!("strains-{}", p.state),
        format!(
            "{}: {} against {}, probe by probe",
            p.state, labels.1, labels.0
        ),
        (1, 3),
        (460, 440),
        vec![
            panel("total dε", |p| p.deps),
            panel("elastic dε_e", |p| p.deps_e),
            panel("plastic dε_p", |p| p.deps_p),
        ],
    )
}

/// Compare run `a` with run `b` and write the files into `out`.
pub fn write(a: &RunDir, b: &RunDir, labels: (&str, &str), out: &Path) -> Result<Comparison> {
    let da = RunData::load(a).with_context(|| format!("reading run {}", a.root().display()))?;
    let db = RunData::load(b).with_context(|| format!("reading run {}", b.root().display()))?;
    let (c, paired) = compare(&da, &db, labels)?;
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).with_context(|| format!("creating {}", figures.display()))?;
    run_folder::write_atomic(
        &out.join("comparison.json"),
        serde_json::to_string_pretty(&c)?.as_bytes(),
    )?;
    run_folder::write_atomic(&out.join("comparison.md"), table(&c).as_bytes())?;
    for p in &paired {
        run_folder::write_atomic(
            &out.join(format!("probes-{}.csv", p.state)),
            csv(p).as_bytes(),
        )?;
        figure(p, labels).write(&figures)?;
    }
    Ok(c)
}
