//! The report of a 3D run: `RUN/report.md` and `RUN/report.html`, from its
//! stored states, the checks of its probes, the rule of each state
//! (`RUN/fits.json`) and the models side by side (`RUN/baselines.json`).
//! Moduli are in `k̄/d̄` and stresses in `k̄/d̄` (`σ·d̄/k̄`), so that 2D and
//! 3D numbers read alike.

use anyhow::Result;
use baselines::space::SpaceBaselineRow;
use calib::space::SpaceFitRow;
use loading::StateRecord;
use probe::space::SpaceChecks;
use run_folder::{RunDir, read_json};
use std::fmt::Write as _;
use std::time::Instant;

use crate::Report;
use crate::plot::{Figure, GREY, INK, Item, Legend, Marker, Panel, padded, palette};
use calib::space::SpaceSample;
use plasticity::SpaceRule;

/// The figures of a fitted 3D state: its loading mechanism, its
/// non-coaxial flow per plane, and every plastic strain component the rule
/// predicts against the measured one. Strains and increments are divided
/// by the probe size `Δσ` and read in `d̄/k̄`, as the moduli.
fn figures(f: &SpaceFitRow, probes: &[SpaceSample]) -> Vec<Figure> {
    let size = probes
        .iter()
        .map(|s| s.dsigma.iter().map(|v| v * v).sum::<f64>().sqrt())
        .fold(0.0_f64, f64::max);
    let u = f.stiffness_unit;
    // The rule in the units of the probes.
    let mut rule: SpaceRule = f.rule.clone();
    for m in &mut rule.mechanisms {
        m.k /= u;
    }
    for v in rule.kq.iter_mut().flatten() {
        *v /= u;
    }
    let strain = |e: f64| e * u / size;
    // One panel per mechanism: the coaxial plastic strain less the other
    // mechanisms' share, along its flow direction, against its loading.
    let mut mechanisms: Vec<Panel> = Vec::new();
    for (i, m) in rule.mechanisms.iter().enumerate() {
        let pts: Vec<(f64, f64)> = probes
            .iter()
            .map(|s| {
                let mut e = [s.deps_p[0], s.deps_p[1], s.deps_p[2]];
                for (j, o) in rule.mechanisms.iter().enumerate() {
                    if j != i {
                        let l = o.k * o.loading(&s.dsigma).max(0.0);
                        for (v, n) in e.iter_mut().zip(o.n) {
                            *v -= l * n;
                        }
                    }
                }
                let y = (0..3).map(|k| m.n[k] * e[k]).sum::<f64>();
                (m.loading(&s.dsigma) / size, strain(y))
            })
            .collect();
        let k = f.rule.mechanisms[i].k;
        let (x0, x1) = padded(pts.iter().map(|p| p.0), true);
        let (y0, y1) = padded(pts.iter().map(|p| p.1).chain([k * x1.max(0.0)]), true);
        // The second mechanism is 1b: K2 is the non-coaxial modulus.
        let n = ["1", "1b"][i.min(1)];
        mechanisms.push(
            Panel::new(
                format!("mechanism {n}: K{n} = {k:.4} d̄/k̄"),
                format!("M̂{n}:dσ̃/Δσ"),
                format!("N̂{n}:dε_p·k̄/(d̄·Δσ), the others' share removed"),
            )
            .with(Item::points(pts, palette(0), Marker::Dot))
            .with(
                Item::line(vec![(x0, 0.0), (0.0, 0.0), (x1, k * x1)], INK, 2)
                    .labelled(format!("K{n}·<M̂{n}:dσ̃>")),
            )
            .ranges((x0, x1), (y0, y1))
            .legend_at(Legend::UpperLeft),
        );
    }
    let planes = ["q̂₂₃", "q̂₁₃", "q̂₁₂"];
    let shear: Vec<Panel> = (0..3)
        .map(|k| {
            let pts: Vec<(f64, f64)> = probes
                .iter()
                .map(|s| (s.dsigma[3 + k] / size, strain(s.deps_p[3 + k])))
                .collect();
            let kk = f.rule.kq[k][k];
            let (x0, x1) = padded(pts.iter().map(|p| p.0), true);
            let (y0, y1) = padded(pts.iter().map(|p| p.1).chain([kk * x1]), true);
            Panel::new(
                format!("{}: K_q = {kk:.4} d̄/k̄", planes[k]),
                format!("dσ:{}/Δσ", planes[k]),
                format!("dε_p:{}·k̄/(d̄·Δσ)", planes[k]),
            )
            .with(Item::points(pts, palette(1), Marker::Dot))
            .with(Item::line(vec![(x0, kk * x0), (x1, kk * x1)], INK, 2))
            .ranges((x0, x1), (y0, y1))
        })
        .collect();
    let names = ["d", "s", "w", "q23", "q13", "q12"];
    let mut parity = Panel::new(
        "Each component of every probe's plastic strain",
        "measured ·k̄/(d̄·Δσ)",
        "the rule's ·k̄/(d̄·Δσ)",
    );
    let mut all = Vec::new();
    for (c, name) in names.iter().enumerate() {
        let pts: Vec<(f64, f64)> = probes
            .iter()
            .map(|s| (strain(s.deps_p[c]), strain(rule.on_frame(&s.dsigma)[c])))
            .collect();
        all.extend(pts.iter().flat_map(|p| [p.0, p.1]));
        parity = parity.with(Item::points(pts, palette(c), Marker::Dot).labelled(*name));
    }
    let (a, b) = padded(all.into_iter(), true);
    let parity = parity
        .with(Item::line(vec![(a, a), (b, b)], GREY, 1).dashed())
        .ranges((a, b), (a, b))
        .legend_at(Legend::UpperLeft);
    let title = |what: &str| format!("{what} at {} (η = {:.2})", f.state, f.eta);
    let cols = mechanisms.len() + 1;
    mechanisms.push(parity);
    vec![
        Figure::grid(
            format!("space-mechanism-{}", f.state),
            title("The coaxial mechanisms and the rule against the probes"),
            (1, cols),
            (560, 520),
            mechanisms,
        ),
        Figure::grid(
            format!("space-shear-{}", f.state),
            title("Non-coaxial flow of each principal plane"),
            (1, 3),
            (480, 440),
            shear,
        ),
    ]
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".to_owned(), |v| format!("{v:.digits$}"))
}

/// `v` to three significant digits of `scale` (the largest magnitude of
/// the numbers shown together).
fn sig(v: f64, scale: f64) -> String {
    let digits = if scale > 0.0 {
        (2 - scale.log10().floor() as i64).max(0) as usize
    } else {
        3
    };
    format!("{v:.digits$}")
}

/// A parameter with its interval, to three significant digits of its
/// value.
fn interval(row: &SpaceFitRow, name: &str) -> String {
    let Some(k) = row.names.iter().position(|n| n == name) else {
        return "–".to_owned();
    };
    let v = row.values[k];
    match row.intervals.intervals[k] {
        Some([lo, hi]) => {
            let m = v.abs();
            format!("{} [{}, {}]", sig(v, m), sig(lo, m), sig(hi, m))
        }
        None => sig(v, v.abs()),
    }
}

/// The report of the 3D run `run`; records its wall time.
pub fn report(run: &RunDir) -> Result<Report> {
    let start = Instant::now();
    let loaded = scene::run_scene(run)?;
    let scene = &loaded.scene;
    let states: Vec<StateRecord<[f64; 6]>> = read_json(&run.states_json())?;
    let checks: Vec<SpaceChecks> = read_json(&run.checks_json()).unwrap_or_default();
    let fits: Vec<SpaceFitRow> = read_json(&run.fits_json()).unwrap_or_default();
    let models: Vec<SpaceBaselineRow> = read_json(&run.baselines_json()).unwrap_or_default();
    let unit = |r: &StateRecord<[f64; 6]>| r.kbar / (2.0 * scene.mean_radius());
    let mut md = String::new();
    let _ = writeln!(md, "# {}: a 3D study\n", scene.name);
    let _ = writeln!(
        md,
        "{} spheres in a triply periodic cell, compacted without friction to the stiffness number κ = k̄/(p0·d̄) = {:.0}, then loaded at constant mean stress with the Lode parameter b = {} (μ = {}). Stresses and elastic moduli are in k̄/d̄ and plastic moduli K in d̄/k̄, the units that make 2D and 3D numbers read alike.\n",
        scene.packing.n,
        1.0 / scene.compaction.pressure_kbar,
        scene.lode(),
        scene.friction.shearing.friction().map_or(0.0, |f| f.mu()),
    );

    let _ = writeln!(md, "## States\n");
    let _ = writeln!(
        md,
        "| state | η = q/p | p | porosity | coordination | without rattlers | fabric anisotropy | axial strain |\n|---|---|---|---|---|---|---|---|"
    );
    for s in &states {
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.3e} | {:.4} | {:.3} | {:.3} | {:.3} | {:.4} |",
            s.name,
            s.eta,
            s.p / unit(s),
            s.porosity,
            s.coordination,
            s.coordination_no_rattlers,
            s.anisotropy,
            s.axial_strain
        );
    }

    if !checks.is_empty() {
        let _ = writeln!(md, "\n## Probes and the elastic response\n");
        let _ = writeln!(
            md,
            "Each direction is probed twice from the stored state, with friction and with sliding suppressed (its elastic twin); the plastic strain is the difference. The bulk and shear moduli are those of the twins' 6×6 compliance on the principal frame (shear along ŝ, ŵ and the three principal planes' shears), in k̄/d̄.\n"
        );
        let _ = writeln!(
            md,
            "| state | b | probes (converged) | bulk | shear ŝ | shear ŵ | shear q̂₂₃ | shear q̂₁₃ | shear q̂₁₂ | asymmetry | static vs twins | homogeneity | null drift |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for c in &checks {
            let u = states.iter().find(|s| s.name == c.state).map_or(1.0, &unit);
            let e = c.elastic.as_ref();
            let g = |k: usize| opt(e.map(|e| e.shear[k] / u), 3);
            let _ = writeln!(
                md,
                "| {} | {:.3} | {} ({}) | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                c.state,
                c.lode,
                c.n_probes,
                c.n_converged,
                opt(e.map(|e| e.bulk / u), 3),
                g(0),
                g(1),
                g(2),
                g(3),
                g(4),
                opt(e.map(|e| e.asymmetry), 4),
                opt(c.static_vs_twins, 4),
                opt(c.homogeneity_ratio, 3),
                opt(c.null_drift_ratio, 4),
            );
        }
    }

    if !fits.is_empty() {
        let _ = writeln!(md, "\n## The flow rule\n");
        let _ = writeln!(
            md,
            "`dε_p = Σᵢ Kᵢ·(N̂ᵢ + tᵢ)·<M̂ᵢ:dσ̃> + K_q·dσ_q` on the principal frame (d̂, ŝ, ŵ, q̂₂₃, q̂₁₃, q̂₁₂), `dσ̃` the increment with its shears by magnitude, `tᵢ` the shears that come with the flow of mechanism i (zero at a state with the symmetry of its principal frame). The coupling is the largest off-diagonal term of K_q over the mean of its diagonal; a coupled term is one whose interval excludes zero. The number of coaxial mechanisms is the one of lower out-of-sample error. Values with their {:.0} % bootstrap intervals.\n",
            fits[0].intervals.confidence * 100.0
        );
        let _ = writeln!(
            md,
            "| state | η | probes | mechanisms (CV error with 1, 2) | K1 | N̂1 (d, s, w) | t1 (q23, q13, q12) | M̂1 (d, s, w, q23, q13, q12) | K2 of each plane (K_q diagonal) | K2/K1 | coupling | coupled terms |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for f in &fits {
            let m = &f.rule.mechanisms[0];
            let v3 = |a: &[f64]| {
                a.iter()
                    .map(|v| format!("{v:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let _ = writeln!(
                md,
                "| {} | {:.3} | {} | {} ({}, {}) | {} | {} | {} | {} | {}; {}; {} | {} | {:.3} | {} |",
                f.state,
                f.eta,
                f.n,
                f.mechanisms,
                opt(f.cv_error[0], 3),
                opt(f.cv_error[1], 3),
                interval(f, "k1"),
                v3(&m.n),
                v3(&m.t),
                v3(&m.m),
                interval(f, "kq_23_23"),
                interval(f, "kq_13_13"),
                interval(f, "kq_12_12"),
                v3(&f.k2_over_k1),
                f.coupling,
                if f.coupled_terms.is_empty() {
                    "none".to_owned()
                } else {
                    f.coupled_terms.join(", ")
                },
            );
        }
    }

    if !models.is_empty() {
        let _ = writeln!(md, "\n## The models side by side\n");
        let _ = writeln!(
            md,
            "Relative RMS error of the predicted plastic strains, out of sample ({}-fold cross-validation over the directions) and in sample; the coaxial directions and those with shear increments apart. Double shearing is a plane theory and is not drawn in 3D.\n",
            loaded.fit.cv_folds
        );
        let _ = writeln!(
            md,
            "| state | model | out of sample | coaxial | shear | in sample |\n|---|---|---|---|---|---|"
        );
        for r in &models {
            let cv = r.cross_validated.as_ref();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} |",
                r.state,
                r.model,
                opt(cv.and_then(|s| s.rms_all), 3),
                opt(cv.and_then(|s| s.rms_coaxial), 3),
                opt(cv.and_then(|s| s.rms_shear), 3),
                opt(r.score.and_then(|s| s.rms_all), 3),
            );
        }
    }
    let mut files = Vec::new();
    if scene.report.figures && !fits.is_empty() {
        let dir = run.figures_dir();
        crate::make_dir(&dir)?;
        let _ = writeln!(md, "\n## Figures\n");
        for f in &fits {
            for fig in figures(
                f,
                &results::space_samples(run, &f.state, loaded.fit.use_unconverged)?,
            ) {
                files.extend(fig.write(&dir)?);
                let _ = writeln!(
                    md,
                    "![{t}](figures/{n}.png)\n\n*{t}* ([SVG](figures/{n}.svg))\n",
                    t = fig.title,
                    n = fig.name
                );
            }
        }
    }
    let markdown = run.report_md();
    run_folder::write_atomic(&markdown, md.as_bytes())?;
    let html = crate::html::write(&markdown)?;
    let seconds = start.elapsed().as_secs_f64();
    run_folder::record_time(run, run_folder::Stage::Report, seconds)?;
    files.extend([html, markdown.clone()]);
    Ok(Report {
        markdown,
        files,
        seconds,
    })
}
