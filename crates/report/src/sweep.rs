//! The tables and figures of a sweep (`noncoax tradeoff`): `tradeoff.md`
//! (the trade table and the per-state tables), the Pareto plot and, where
//! the plan's settings have `x` values, the convergence figure, drawn from
//! the rows the study computed.

use crate::plot::{Figure, GREY, INK, Item, Legend, Marker, Panel, palette};
use anyhow::Result;
use results::sweep::{StateRow, TradeRow};
use run_folder::write_atomic;
use scene::sweep::Plan;
use std::path::Path;

/// Write `tradeoff.md`, the Pareto plot and, where the settings have `x`
/// values, the convergence figure into `dir`.
pub fn write(plan: &Plan, rows: &[TradeRow], states: &[StateRow], dir: &Path) -> Result<()> {
    let md = markdown(plan, rows) + &state_markdown(plan, states);
    write_atomic(&dir.join("tradeoff.md"), md.as_bytes())?;
    pareto(plan, rows).write(dir)?;
    if let Some(f) = convergence(plan, states) {
        f.write(dir)?;
    }
    Ok(())
}

fn markdown(plan: &Plan, rows: &[TradeRow]) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "# Speed–accuracy trade\n\nBase scene `{}`, seeds {:?}; distances from the setting `{}`.\n\n",
        plan.base, plan.seeds, plan.reference
    ));
    s.push_str("| setting | changes | n | seeds | wall s | particle-steps | K1 scatter | K2/K1 scatter | M̂1 scatter | N̂1 scatter | distance | K1 dist. | K2/K1 dist. | M̂1 dist. | N̂1 dist. | elastic R² min | homog. err. | converged | error |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {:.1} | {:.2e} | {:.3} | {:.3} | {:.3} | {:.4} | {} | {:.3} | {:.3} | {:.3} | {:.4} | {:.5} | {:.3} | {:.3} | {:.3} |\n",
            r.setting,
            r.changes,
            r.n,
            r.seeds,
            r.wall_s,
            r.particle_steps,
            r.k1_scatter,
            r.ratio_scatter,
            r.m1_scatter,
            r.n1_scatter,
            if r.paired { "paired" } else { "means" },
            r.k1_distance,
            r.ratio_distance,
            r.m1_distance,
            r.n1_distance,
            r.elastic_r2_min,
            r.homogeneity_error,
            r.converged_fraction,
            r.error
        ));
    }
    s.push_str("\nScatter: across seeds (relative for K1, K2/K1; rms distance of unit vectors for M̂1, N̂1), mean over states — the sampling error of one packing. Distance: *paired* for a setting that probes the reference's very packings (each seed against the reference run of the same seed: the scatter cancels and what is left is the setting's numerical error); *means* for a setting that changes the packings (disc count, time step, damping: seed means against the reference's, so sampling scatter is part of the distance). Error: root sum of squares of the four distances. Particle-steps: discs times the steps of the loading and of every probe run, the same on every machine; wall time: prepare + probe + fit on this machine, in whatever else it was running.\n\n![Pareto plot](pareto.svg)\n");
    s
}

/// The settings on the plane of cost (log10 particle-steps of a study: the
/// same on every machine, unlike its wall time) and error, one colour per
/// series of the plan, with the Pareto front (no other setting both
/// cheaper and more accurate) drawn and named. Names that would overlap an
/// earlier one are left out: the table has every setting.
fn pareto(plan: &Plan, rows: &[TradeRow]) -> Figure {
    let series_of = |r: &TradeRow| {
        plan.setting
            .iter()
            .find(|s| s.name == r.setting)
            .and_then(|s| s.series.clone())
            .unwrap_or_else(|| "settings".to_owned())
    };
    let mut series: Vec<String> = rows.iter().map(series_of).collect();
    series.dedup();
    let mut unique: Vec<String> = Vec::new();
    for s in series {
        if !unique.contains(&s) {
            unique.push(s);
        }
    }
    let panel = |title: &str, y_label: &str, pick: &dyn Fn(&TradeRow) -> Option<f64>| {
        let pts: Vec<(usize, f64, f64)> = rows
            .iter()
            .enumerate()
            .filter_map(|(i, r)| Some((i, r.particle_steps.max(1.0).log10(), pick(r)?)))
            .collect();
        let mut p = Panel::new(title, "log10 particle-steps of a study", y_label)
            .legend_at(Legend::UpperRight);
        for (k, name) in unique.iter().enumerate() {
            let mine: Vec<(f64, f64)> = pts
                .iter()
                .filter(|(i, _, _)| series_of(&rows[*i]) == *name)
                .map(|&(_, x, y)| (x, y))
                .collect();
            if !mine.is_empty() {
                let dots = Item::Points {
                    pts: mine,
                    colour: palette(k),
                    marker: Marker::Dot,
                    size: 5,
                    label: None,
                };
                p = p.with(if unique.len() > 1 {
                    dots.labelled(name.clone())
                } else {
                    dots
                });
            }
        }
        let mut front: Vec<(usize, f64, f64)> = pts
            .iter()
            .copied()
            .filter(|&(_, x, y)| {
                !pts.iter()
                    .any(|&(_, x2, y2)| x2 <= x && y2 <= y && (x2 < x || y2 < y))
            })
            .collect();
        front.sort_by(|a, b| a.1.total_cmp(&b.1));
        if front.len() > 1 {
            p = p.with(
                Item::line(front.iter().map(|&(_, x, y)| (x, y)).collect(), GREY, 1)
                    .labelled("Pareto front"),
            );
        }
        // Names of the front, each kept clear of the ones already placed
        // (in fractions of the data's span: a name is about 0.25 wide).
        let span = |f: &dyn Fn(&(usize, f64, f64)) -> f64| {
            let (lo, hi) = pts
                .iter()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            (hi - lo).max(1e-12)
        };
        let (sx, sy) = (span(&|q| q.1), span(&|q| q.2));
        let mut placed: Vec<(f64, f64)> = Vec::new();
        for &(i, x, y) in &front {
            let clear = placed
                .iter()
                .all(|&(px, py)| (x - px).abs() / sx > 0.25 || (y - py).abs() / sy > 0.06);
            if clear {
                placed.push((x, y));
                p = p.with(Item::Text {
                    at: (x, y),
                    text: format!(" {}", rows[i].setting),
                    colour: INK,
                });
            }
        }
        p.fit_ranges(false)
    };
    let numerical = panel(
        "numerical error of probe settings (same packings as the reference)",
        "error: distance from the reference, paired by seed",
        &|r| r.paired.then_some(r.error),
    );
    let panels = if rows.iter().any(|r| r.seeds > 1) {
        let sampling = panel(
            "sampling error (scatter across packings)",
            "relative scatter of K1 across seeds",
            &|r| (r.seeds > 1).then_some(r.k1_scatter),
        );
        vec![numerical, sampling]
    } else {
        vec![numerical]
    };
    let cols = panels.len();
    Figure::grid(
        "pareto",
        "Speed–accuracy trade",
        (1, cols),
        (800, 640),
        panels,
    )
    .with_note("Lower left is better: cheaper and more accurate. Named: the Pareto front (names that would overlap are left out; the table has every setting).")
}

fn state_markdown(plan: &Plan, rows: &[StateRow]) -> String {
    let pct = |v: f64| format!("{:+.1} %", 100.0 * v);
    let opt = |v: Option<f64>, d: usize| v.map_or("–".to_owned(), |v| format!("{v:.d$}"));
    let mut s = format!(
        "\n## Per state\n\nMeans over seeds; `vs {}` columns paired by seed against the reference setting. K1 scatter: standard deviation over seeds relative to the mean (0 for one seed), and √N times it, N the disc count (constant when the scatter falls as `1/√N`). Sliding: fraction of contacts at the Coulomb limit; ≥ 0.9: fraction with mobilised friction `|f_t|/(μ f_n)` of at least 0.9.\n\n| setting | state | K1·k̄ | K1 scatter | √N · K1 scatter | K1 vs ref | K2·k̄ | K2 vs ref | M̂1 q̂ | Δ M̂1 q̂ | N̂1 d̂ | porosity | coordination | anisotropy | sliding | ≥ 0.9 | mean mobilisation |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        plan.reference
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {:.3} | {:.1} % | {:.2} | {} ± {:.1} % | {:.3} | {} | {:.3} | {:+.3} | {:.3} | {:.4} | {:.3} | {:.3} | {} | {} | {} |\n",
            r.setting,
            r.state,
            r.k1_kbar,
            100.0 * r.k1_scatter,
            r.k1_scatter_sqrt_n,
            pct(r.k1_vs_ref),
            100.0 * r.k1_vs_ref_sd,
            r.k2_kbar,
            pct(r.k2_vs_ref),
            r.m1_q,
            r.m1_q_vs_ref,
            r.n1_d,
            r.porosity,
            r.coordination,
            r.anisotropy,
            opt(r.sliding_fraction, 4),
            opt(r.near_limit_fraction, 3),
            opt(r.mobilisation, 3),
        ));
    }
    s.push_str(&format!(
        "\n## Per state: the probes\n\nMeans over seeds; `vs {}` paired by seed. Ramp: `probes.ramp_steps` in shear-wave crossings of the cell (from the state's static elastic tensor); homogeneity: `|dε(2Δσ)|/(2|dε(Δσ)|)`, 1 when first-order homogeneous; drift: the null probe's strain over the median probe's.\n\n| setting | state | ramp (crossings) | median steps | K2/K1 | \\|Δ N̂1\\| | homogeneity | drift |\n|---|---|---|---|---|---|---|---|\n",
        plan.reference
    ));
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.0} | {:.3} | {:.4} | {} | {} |\n",
            r.setting,
            r.state,
            opt(r.ramp_crossings, 2),
            r.median_steps,
            r.k2_over_k1,
            r.n1_vs_ref,
            opt(r.homogeneity_ratio, 4),
            opt(r.null_drift_ratio, 4),
        ));
    }
    if plan.x_label.is_some() {
        s.push_str("\n![Convergence per state](convergence.svg)\n");
    }
    s
}

/// The per-state quantities against the settings' `x` (log scale), one line
/// per state and series; `None` unless every setting has an `x`.
fn convergence(plan: &Plan, rows: &[StateRow]) -> Option<Figure> {
    let label = plan.x_label.as_ref()?;
    if plan.setting.iter().any(|s| s.x.is_none_or(|x| x <= 0.0)) {
        return None;
    }
    let mut lines: Vec<(&str, Option<&str>)> = rows
        .iter()
        .map(|r| (r.state.as_str(), r.series.as_deref()))
        .collect();
    lines.sort_unstable();
    lines.dedup();
    let xl = format!("log10 {label}");
    let panel = |title: &str, y: &str, pick: &dyn Fn(&StateRow) -> Option<(f64, f64)>| {
        let mut p = Panel::new(title, xl.clone(), y).legend_at(Legend::UpperRight);
        for (i, (st, series)) in lines.iter().enumerate() {
            let name = match series {
                Some(s) => format!("{st} {s}"),
                None => (*st).to_owned(),
            };
            let pts: Vec<(f64, f64, f64, f64)> = rows
                .iter()
                .filter(|r| r.state == *st && r.series.as_deref() == *series)
                .filter_map(|r| {
                    let (v, e) = pick(r)?;
                    Some((r.x?.log10(), v, v - e, v + e))
                })
                .collect();
            p = p
                .with(Item::line(
                    pts.iter().map(|q| (q.0, q.1)).collect(),
                    palette(i),
                    2,
                ))
                .with(Item::ErrorBars {
                    pts,
                    colour: palette(i),
                    label: Some(name),
                });
        }
        p.fit_ranges(false)
    };
    Some(
        Figure::grid(
            "convergence",
            "Convergence per state",
            (2, 2),
            (1000, 800),
            vec![
                panel(
                    "K1 against the reference (paired by seed)",
                    "K1/K1_ref − 1",
                    &|r| Some((r.k1_vs_ref, r.k1_vs_ref_sd)),
                ),
                panel(
                    "K2 against the reference (paired by seed)",
                    "K2/K2_ref − 1",
                    &|r| Some((r.k2_vs_ref, 0.0)),
                ),
                panel("out-of-plane part of M̂1", "M̂1 · q̂", &|r| {
                    Some((r.m1_q, 0.0))
                }),
                panel(
                    "contacts near the Coulomb limit",
                    "fraction with |f_t|/(μ f_n) ≥ 0.9",
                    &|r| r.near_limit_fraction.map(|v| (v, 0.0)),
                ),
            ],
        )
        .with_note(format!(
            "Means over seeds; bars: ± one standard deviation over seeds; reference setting {}.",
            plan.reference
        )),
    )
}
