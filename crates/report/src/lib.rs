//! The report of a run (`noncoax report RUN`, the last stage of `noncoax
//! study`): figures, tables, VTK files and `RUN/report.md`, built from the
//! run folder alone, without rerunning anything. What it reads and writes
//! is listed in the run folder's table, `run_folder::FILES`; the figures
//! are the loading curve, K2/K1 against η, the comparison with the source,
//! and per probed state: envelopes, flow, alpha, in-plane, k1, k2,
//! double-shearing, linearity, predicted; per rotated state: rotation.
//!
//! It renders: the numbers it draws come from the `results` crate (the
//! rules rebuilt from `fits.json` and `baselines.json`, the constant
//! compliances refitted on the probe tables, the comparison with the
//! source, the rotation's predictions), the VTK files from `interchange`.
//! `docs/report.md` describes each file.
//!
//! The report of a seed ensemble ([`ensemble`]), of the comparison of two
//! runs ([`compare`]) and the tables and figures of a sweep ([`sweep`]) are
//! drawn here too. Every report is also written as `report.html`, one
//! self-contained page with its figures inline ([`html`]); [`commit`]
//! writes a report's committed form.

pub mod commit;
pub mod compare;
mod elastic;
pub mod ensemble;
pub mod figures;
pub mod html;
pub mod plot;
pub mod rotation;
pub mod space;
pub mod sweep;
pub mod tables;

use anyhow::{Context, Result};
use rayon::prelude::*;
use run_folder::RunDir;
use scene::Mu;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use interchange::vtk;
pub use results::RunData;
use results::reference;

/// A report as written: its `report.md`, every file and the time taken.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// `RUN/report.md`.
    pub markdown: PathBuf,
    /// Every file written, `report.md` last (`report.html` before it).
    pub files: Vec<PathBuf>,
    /// Wall time (s).
    pub seconds: f64,
}

/// Create a folder and its parents.
pub fn make_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).with_context(|| format!("creating {}", path.display()))
}

/// Build the report of `run` from its files; records its wall time in
/// `RUN/timings.json` under `report`.
pub fn report(run: &RunDir) -> Result<Report> {
    if scene::run_scene(run)?.scene.is_3d() {
        return space::report(run);
    }
    let start = Instant::now();
    let d = RunData::load(run)?;
    let (fig_dir, tab_dir, vtk_dir) = (run.figures_dir(), run.tables_dir(), run.vtk_dir());
    for dir in [&fig_dir, &tab_dir, &vtk_dir] {
        make_dir(dir)?;
    }
    let mut files = Vec::new();

    // Figures, in parallel (each is independent), unless the scene turns
    // them off.
    let rotated = results::rotation::load(&d)?;
    let figs = if d.scene.report.figures {
        let mut f = figures::all(&d);
        f.extend(rotated.iter().map(rotation::figure));
        f
    } else {
        Vec::new()
    };
    let written: Vec<[PathBuf; 2]> = figs
        .par_iter()
        .map(|f| f.write(&fig_dir))
        .collect::<Result<_>>()?;
    files.extend(written.into_iter().flatten());

    // VTK files of every state with a checkpoint.
    let checkpoints: Vec<(String, PathBuf)> = d
        .states
        .iter()
        .filter(|_| d.scene.report.vtk)
        .map(|s| Ok((s.name.clone(), d.checkpoint(&s.name)?)))
        .collect::<Result<_>>()?;
    let vtk: Vec<vtk::StateFiles> = checkpoints
        .par_iter()
        .map(|(name, path)| vtk::write_checkpoint(path, name, &vtk_dir))
        .collect::<Result<_>>()?;
    for v in &vtk {
        files.extend([v.discs.clone(), v.contacts.clone(), v.cell.clone()]);
    }

    // Tables.
    let states = tables::states(&d);
    let checks = tables::checks(&d);
    let (fit_tables, fits_csv) = tables::fits(&d);
    let bins = tables::k2_bins(&d);
    let baselines = tables::baselines(&d);
    let elastic_t = elastic::elastic(&d)?;
    let mobilisation = elastic::mobilisation(&d);
    let unloading = elastic::unloading(&d)?;
    let comparison = reference::compare(&d, &d.published);
    let source = tables::comparison(&comparison);
    let mut written = vec![&states];
    written.extend(
        elastic_t
            .iter()
            .chain(mobilisation.iter())
            .chain(unloading.iter()),
    );
    if d.scene.has_probes() {
        written.push(&checks);
    }
    if d.scene.has_fits() {
        written.extend([&fits_csv, &bins, &baselines, &source]);
        let path = run.comparison_json();
        run_folder::write_json(&path, &comparison)?;
        files.push(path);
    }
    let rotation_metrics: Vec<results::rotation::StateMetrics> =
        rotated.iter().map(results::rotation::metrics).collect();
    let rotation_tables = rotation::errors(&rotated, &rotation_metrics);
    let rotation_dem = rotation::dem_table(&rotation_metrics);
    let rotation_mechanisms = rotation::mechanisms_table(&rotation_metrics);
    let reprobed = results::rotation::reprobed(&d)?;
    let rotation_reprobe = rotation::reprobe_table(&reprobed);
    if !rotated.is_empty() {
        written.extend([&rotation_tables.total, &rotation_dem, &rotation_mechanisms]);
    }
    if !reprobed.is_empty() {
        written.push(&rotation_reprobe);
    }
    for t in written {
        files.push(t.write(&tab_dir)?);
    }
    let seconds = start.elapsed().as_secs_f64();
    let timings = tables::timings(&d, seconds);
    files.push(timings.write(&tab_dir)?);

    let md = markdown(
        &d,
        &Sections {
            states: &states,
            checks: &checks,
            fits: &fit_tables,
            fits_csv: &fits_csv,
            bins: &bins,
            baselines: &baselines,
            comparison: &comparison,
            source: &source,
            timings: &timings,
            vtk: &vtk,
            elastic: elastic_t.as_ref(),
            mobilisation: mobilisation.as_ref(),
            unloading: unloading.as_ref(),
            rotation: &rotation::markdown(
                &d,
                &rotated,
                &rotation::Sections {
                    errors: &rotation_tables,
                    dem: &rotation_dem,
                    mechanisms: &rotation_mechanisms,
                    reprobe: (!reprobed.is_empty()).then_some(&rotation_reprobe),
                },
                d.scene.report.figures,
            ),
        },
    );
    let markdown = run.report_md();
    run_folder::write_atomic(&markdown, md.as_bytes())?;
    files.push(html::write(&markdown)?);
    files.push(markdown.clone());
    let seconds = start.elapsed().as_secs_f64();
    run_folder::record_time(run, run_folder::Stage::Report, seconds)?;
    Ok(Report {
        markdown,
        files,
        seconds,
    })
}

struct Sections<'a> {
    states: &'a tables::Pair,
    checks: &'a tables::Pair,
    fits: &'a [tables::Table],
    fits_csv: &'a tables::Pair,
    bins: &'a tables::Pair,
    baselines: &'a tables::Pair,
    comparison: &'a reference::Comparison,
    source: &'a tables::Pair,
    timings: &'a tables::Pair,
    vtk: &'a [vtk::StateFiles],
    elastic: Option<&'a tables::Pair>,
    mobilisation: Option<&'a tables::Pair>,
    unloading: Option<&'a tables::Pair>,
    rotation: &'a str,
}

/// A scene input as written (shortest form that reads back).
fn input(v: f64) -> String {
    format!("{v}")
}

fn mu(m: &Mu) -> String {
    match m {
        Mu::Value(v) => input(*v),
        Mu::Named(_) => "no sliding".into(),
    }
}

fn rel(run: &RunDir, path: &Path) -> String {
    path.strip_prefix(run.root())
        .unwrap_or(path)
        .to_string_lossy()
        .replace('\\', "/")
}

/// The Markdown link to the CSV twin of a table, from `RUN/report.md`.
pub fn csv_link(run: &RunDir, pair: &tables::Pair) -> String {
    let path = run.tables_dir().join(format!("{}.csv", pair.name));
    let r = rel(run, &path);
    format!("CSV: [{r}]({r})\n")
}

/// A table in Markdown followed by the link to its CSV twin.
pub fn table(out: &mut String, run: &RunDir, pair: &tables::Pair) {
    out.push_str(&pair.md.markdown());
    out.push('\n');
    out.push_str(&csv_link(run, pair));
    out.push('\n');
}

fn figure(out: &mut String, on: bool, stem: &str, caption: &str) {
    if !on {
        return;
    }
    let _ = writeln!(
        out,
        "![{caption}](figures/{stem}.png)\n\n*{caption}* ([SVG](figures/{stem}.svg))\n"
    );
}

/// The run as a report names it: its folder as given where that is a
/// relative path, its last component where it is absolute, so that no
/// report carries the path of the machine it was made on.
fn run_label(run: &RunDir) -> String {
    let root = run.root();
    if root.is_absolute() {
        root.file_name().map_or_else(
            || root.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    } else {
        root.display().to_string()
    }
}

/// How the scene section names the probes' elastic responses: after
/// `probes.elastic` where the probes have them (`probes.elastic_twin`).
fn elastic_response(p: &scene::Probes) -> &'static str {
    use scene::ElasticMethod;
    match (p.elastic_twin, p.elastic) {
        // The section on probes says the scene has none.
        (false, _) => "",
        (true, ElasticMethod::Dynamic) => ", each with its elastic twin (sliding suppressed)",
        (true, ElasticMethod::Static) => {
            ", elastic responses from one static solve of each state's contact network (sliding suppressed), no twin runs"
        }
    }
}

fn markdown(d: &RunData, t: &Sections<'_>) -> String {
    let s = &d.scene;
    let run = &d.run;
    let num = tables::num;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "# Report of run `{}` (scene `{}`)\n",
        run_label(run),
        s.name
    );
    let _ = writeln!(
        o,
        "Built by `noncoax report` from the run folder alone. Conventions (noncoax `docs/conventions.md`): tension and extension positive; `p = −tr σ/2`, `q = |s|/√2`, `η = q/p`; tensors as Mandel vectors `[A11, A22, √2·A12]`; stiffness scale `k̄ = E·r̄`.\n"
    );

    if run.imported_probes().exists() {
        o.push_str("**The probes of another code**, read by `noncoax fit --probes` from `imported-probes.csv`: only the states' stresses and `k̄`, the probes and the fit below are that code's. No packing, loading or probe run of this scene made them; the measures of the packing in the table of states (porosity, coordination, fabric, steps) are unknown and shown as 0, the loading curve is empty, and the scene below only supplies the fit's options.\n\n");
    }
    o.push_str("## Scene\n\n");
    let p = &s.packing;
    let _ = writeln!(
        o,
        "- {} discs, radii uniform in [{}, {}], areal density {}; seed {}.",
        p.n,
        input(p.r_min),
        input(p.r_max),
        input(p.density),
        s.seed
    );
    let _ = writeln!(
        o,
        "- Linear contacts, E = {}, k_t/k_n = {}, so k̄ = E·r̄ = {}; friction μ: compaction {}, shearing {}, elastic twins {}; local damping {}, time step {} × critical.",
        input(s.contact.young),
        input(s.contact.stiffness_ratio),
        num(s.kbar()),
        mu(&s.friction.compaction),
        mu(&s.friction.shearing),
        mu(&s.friction.elastic),
        input(s.integration.damping),
        input(s.integration.dt_safety)
    );
    let ratios: Vec<String> = s.loading.stored_ratios.iter().map(|&r| input(r)).collect();
    let end = if s.loading.curve_only {
        format!(
            "to an axial strain of {} (loading curve only)",
            input(s.loading.max_axial_strain)
        )
    } else {
        format!("stored states at η = {}", ratios.join(", "))
    };
    let _ = writeln!(
        o,
        "- Isotropic compaction to p0/k̄ = {} (p0 = {}), then isobaric loading (y compressed) at inertial number {}; {end}.",
        input(s.compaction.pressure_kbar),
        num(s.p0()),
        input(s.loading.inertial_number),
    );
    if let Some(w) = s.loading_rate_warning() {
        let _ = writeln!(o, "- **Warning**: {w}.");
    }
    let n_dir = scene::directions::selected(&s.probes).len();
    if !s.loading.curve_only {
        let _ = writeln!(
            o,
            "- Probes: {} directions ({} rings × {}{}{}) of size Δσ = {}·p, each ramped over {} steps at {} × critical with local damping {}{}; fit with {} bootstrap resamples, {} % intervals.\n",
            n_dir,
            s.probes.rings,
            s.probes.per_ring,
            if s.probes.pole { " + pole" } else { "" },
            if s.probes.full_sphere {
                ", full sphere"
            } else {
                ", half sphere dσ_q ≥ 0"
            },
            input(s.probes.size),
            s.probes.ramp_steps,
            input(s.probes.dt_safety.or(s.integration.dt_safety)),
            input(s.probes.damping.or(s.integration.damping)),
            elastic_response(&s.probes),
            d.fit_options.bootstrap,
            input(100.0 * d.fit_options.confidence)
        );
    } else {
        o.push('\n');
    }

    o.push_str("## States\n\n");
    o.push_str("Porosity `1 − Σπr²/A`, coordination number z (all discs and without rattlers), fabric anisotropy `a = 2(Φ1 − Φ2)`, unbalanced-force ratio at equilibrium; axial strain `−ε_yy` from the compacted state (for `iso`, the compaction strain from the loose packing).\n\n");
    table(&mut o, run, t.states);
    if let Some(m) = t.mobilisation {
        o.push_str("How close each state is to sliding: the mobilised friction `|f_t|/(μ·f_n)` of its contacts (1 at the Coulomb limit). Fabric and coordination do not show it, but the first plastic increments of a state come from the contacts at or near the limit.\n\n");
        table(&mut o, run, m);
    }
    if let Some(e) = t.elastic {
        o.push_str("The elastic tensor of each state, from one sparse solve of its contact network with sliding suppressed (`RUN/elastic.json`): moduli `K = d̂·D·d̂/2`, `G_dev = ŝ·D·ŝ/2` (`ŝ = [1, −1, 0]/√2`) and `G_xy = D_33/2` of the Mandel stiffness `D`, per `k̄`; symmetry defect `‖C − Cᵀ‖/‖C‖` of its compliance; *vs twins*: `‖C − C_twins‖/‖C_twins‖` against the compliance fitted to the dynamic elastic twins, where the run has them; the 1-norm condition estimate and size of the solve.\n\n");
        table(&mut o, run, e);
    }
    if let Some(u) = t.unloading {
        o.push_str("Spurious plastic strain on unloading: over the probes that clearly unload mechanism 1 (`M̂1:dσ̂ < −0.5`), the mean `|dε_p|` over the mean `|dε|`, with the elastic strain of the dynamic twins (where the run has them) and with that of the static tensor, `dε − C·dσ`. An elastic unloading leaves next to none.\n\n");
        table(&mut o, run, u);
    }
    figure(
        &mut o,
        d.scene.report.figures,
        "loading",
        "Loading curve: η and volumetric strain against axial strain, stored states marked",
    );

    if !d.scene.has_probes() {
        o.push_str("The scene asks for the loading curve only (`loading.curve_only = true`): no states were stored for probing, so there are no probes, fits or baselines.\n\n");
    } else {
        probe_sections(&mut o, d, t);
    }

    o.push_str(t.rotation);
    o.push_str("## Wall time\n\n");
    table(&mut o, run, t.timings);

    o.push_str("## Packings for ParaView and other codes\n\n");
    o.push_str("Each stored state as VTK unstructured grids (open the discs with the *Point Gaussian* representation scaled by `radius`, or a *Glyph* filter; colour the contacts by `normal_force`):\n\n");
    for v in t.vtk {
        let (a, b, c) = (rel(run, &v.discs), rel(run, &v.contacts), rel(run, &v.cell));
        let _ = writeln!(o, "- [{a}]({a}), [{b}]({b}), [{c}]({c})");
    }
    let _ = writeln!(
        o,
        "\n`noncoax export {} STATE --format csv|lammps|yade|vtk --out FILE` writes a state's discs and cell as CSV or as a LAMMPS data file, the state with its contacts and probe plan for YADE (`docs/validation.md`), or its VTK files into the folder FILE.",
        run_label(run)
    );
    o
}

/// `K1` and `M̂1` from the in-plane ring alone beside the published values.
fn ring_table(o: &mut String, c: &reference::Comparison) {
    if c.states.iter().all(|s| s.in_plane_ring.is_empty()) {
        return;
    }
    let num = tables::num;
    o.push_str("Fitted to the in-plane ring of probes alone (`M̂1·q̂` from the pole), as the source's Fig. 6 reads them; beside the fit over every probe above, this shows how much of K1 the out-of-plane probes carry (`in_plane_ring` in `comparison.json`):\n\n");
    o.push_str("| state | K1·k̄ | ratio | M̂1 d̂ | ratio | M̂1 ŝ | ratio | M̂1 q̂ | ratio |\n|---|---|---|---|---|---|---|---|---|\n");
    for s in c.states.iter().filter(|s| !s.in_plane_ring.is_empty()) {
        let _ = write!(o, "| {} |", s.state);
        for r in &s.in_plane_ring {
            let _ = write!(
                o,
                " {} | {} |",
                num(r.ours),
                r.ratio.map_or_else(|| "–".to_owned(), num)
            );
        }
        o.push('\n');
    }
    o.push('\n');
}

/// The section "Against the source": the published values beside ours.
fn source_section(o: &mut String, d: &RunData, t: &Sections<'_>) {
    let c = t.comparison;
    let num = tables::num;
    let src = &d.published.source;
    o.push_str("## Against the source\n\n");
    let _ = writeln!(
        o,
        "The published values of {} ({} discs; this run: {}), kept as data in `{}` and never used to tune the physics. A state of this run is compared with a published state when their stress ratios differ by at most {}. Ratio = this run / published; *published in interval*: whether the published value lies in our bootstrap interval, which holds the scatter over the probes of this one packing only (see above), not that between packings, nor the differences of size, rate or procedure between the two studies. Full precision in `comparison.json`.\n",
        c.source,
        src.discs,
        c.discs,
        reference::PUBLISHED_FILE,
        num(c.eta_tolerance)
    );
    if !c.unmatched_published.is_empty() {
        let etas: Vec<String> = c.unmatched_published.iter().map(|&e| num(e)).collect();
        let ours: Vec<String> = d.probed.iter().map(|s| num(s.record.eta)).collect();
        let _ = writeln!(
            o,
            "**Not compared:** the published state(s) at η = {} have no fitted state of this run within {} (this run's fitted states: η = {}).\n",
            etas.join(", "),
            num(c.eta_tolerance),
            if ours.is_empty() {
                "none".to_owned()
            } else {
                ours.join(", ")
            }
        );
    }
    if !c.unmatched_ours.is_empty() {
        let _ = writeln!(
            o,
            "States of this run without a published counterpart: {}.\n",
            c.unmatched_ours.join(", ")
        );
    }
    if c.states.is_empty() && c.compaction.is_none() {
        o.push_str("No state of this run matches a published one: nothing to compare.\n\n");
        return;
    }
    table(o, &d.run, t.source);
    ring_table(o, c);
    figure(
        o,
        d.scene.report.figures,
        "source",
        "The parameters against η: this run with its bootstrap intervals, the published values as triangles",
    );
}

/// The sections of a study with probes: self-checks, fits, baselines and
/// the per-state figures.
fn probe_sections(o: &mut String, d: &RunData, t: &Sections<'_>) {
    let s = &d.scene;
    let run = &d.run;
    let num = tables::num;
    o.push_str("## Engine self-checks\n\n");
    o.push_str("Elastic twins fitted by a constant compliance (R² near 1 and asymmetry near 0: the elastic response is incrementally linear and nearly symmetric); first-order homogeneity `|dε(2Δσ)|/(2|dε(Δσ)|)` (1 when homogeneous); null-probe drift over the median probe strain.\n\n");
    table(o, run, t.checks);
    if !s.has_fits() {
        let tables: Vec<String> = d
            .states
            .iter()
            .filter(|st| run.probe_csv(&st.name).exists())
            .map(|st| {
                let r = rel(run, &run.probe_csv(&st.name));
                format!("[{r}]({r})")
            })
            .collect();
        let _ = writeln!(
            o,
            "The scene probes without elastic twins (`probes.elastic_twin = false`): plastic strains are unknown, so there are no fits or baselines. The total response of each probe is in {}.\n",
            tables.join(", ")
        );
        return;
    }

    o.push_str("## Fitted flow rule\n\n");
    for f in &d.fit_failures {
        let _ = writeln!(
            o,
            "**State {} (η = {}) was not fitted:** {}\n",
            f.state,
            num(f.eta),
            f.error
        );
    }
    o.push_str("`dε_p = K1·N̂1·<M̂1:dσ> + K2·dσ_q`, fitted per state (`fits.json`); `K1·M̂1` by the hinge regression's exhaustive search over loading zones (the global minimum of its least squares). Directions as components in the frame `(d̂, ŝ, q̂)` of the state's stress (`d̂ = [1, 1, 0]/√2`, `ŝ = s/|s|`, `q̂ = ŝ × d̂`); compliances times k̄.\n\n");
    let _ = writeln!(
        o,
        "`[low, high]` are bootstrap intervals: the {} % percentile range of the parameter over {} refits of the state's probes drawn with replacement. They measure how well the probes of this one packing determine the parameter. They do not measure how much it changes from one packing to another: every resample comes from the same discs, so the scatter between packings (another seed, another random assembly of the same scene) is not in them, and a single run cannot show it.\n",
        input(100.0 * d.fit_options.confidence),
        d.fit_options.bootstrap
    );
    let captions = ["Moduli", "Directions", "Fit diagnostics"];
    for (table, caption) in t.fits.iter().zip(captions) {
        let _ = writeln!(o, "**{caption}**\n");
        o.push_str(&table.markdown());
        o.push('\n');
    }
    o.push_str(&csv_link(run, t.fits_csv));
    o.push('\n');
    figure(
        o,
        d.scene.report.figures,
        "k2-over-k1",
        "K2/K1 and the moduli against η, with intervals",
    );
    if !t.bins.md.rows.is_empty() {
        o.push_str("**K2 per bin of the loading measure** `<M̂1:dσ̂>` (unloading zone first)\n\n");
        table(o, run, t.bins);
    }

    source_section(o, d, t);

    o.push_str("## Comparison with the baselines\n\n");
    let folds = d.fit_options.cv_folds;
    let _ = writeln!(
        o,
        "Each model calibrated on the same probes and scored by the relative RMS error `sqrt(Σ|dε_p,pred − dε_p|²/Σ|dε_p|²)` over all probes and over the in-plane and out-of-plane probes (`baselines.json`), twice:\n\n- **in sample**: on the probes the model was fitted to. The models are nested (the non-coaxial rule contains Tsutsumi–Hashiguchi, which contains the coaxial rule), so on these probes the richer model cannot do worse: this ranking holds by construction and is no test of the models.\n- **out of sample**: {}\n",
        if folds > 0 {
            format!(
                "by a {folds}-fold cross-validation over the probe directions: each probe predicted by the model calibrated on the other folds (probe `j` of the table in fold `j mod {folds}`), so that no probe is predicted by a model that saw it. This is the score that can rank the models."
            )
        } else {
            "not computed (`[fit] cv_folds = 0`).".to_owned()
        }
    );
    table(o, run, t.baselines);
    o.push_str("† Not comparable with the rules' errors: double shearing is given the measured deviatoric plastic strain and predicts only the volumetric part, which is small. Its relation `dε_d = A·dε_s` is judged by its R² (last column).\n\n");

    o.push_str("## Figures per state\n\n");
    for st in &d.probed {
        let _ = writeln!(
            o,
            "### State {} (η = {}, Δσ = {}·p)\n",
            st.name(),
            num(st.record.eta),
            input(s.probes.size)
        );
        for (prefix, caption) in figures::PER_STATE {
            figure(
                o,
                d.scene.report.figures,
                &format!("{prefix}-{}", st.name()),
                caption,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{elastic_response, run_label};

    #[test]
    fn a_report_names_its_run_without_the_machine_path() {
        let abs = run_folder::RunDir::new(std::env::temp_dir().join("some-run"));
        assert_eq!(run_label(&abs), "some-run");
        let relative = run_folder::RunDir::new("runs/default");
        assert_eq!(run_label(&relative), "runs/default");
    }
    use scene::{ElasticMethod, Probes};

    fn probes(elastic_twin: bool, elastic: ElasticMethod) -> Probes {
        Probes {
            elastic_twin,
            elastic,
            ..Probes::default()
        }
    }

    /// The scene line follows `probes.elastic`: a static study runs no
    /// twins and must not say it does.
    #[test]
    fn the_elastic_wording_follows_the_method() {
        let stat = elastic_response(&probes(true, ElasticMethod::Static));
        assert!(stat.contains("static solve"), "{stat}");
        assert!(!stat.contains("elastic twin"), "{stat}");
        let dynamic = elastic_response(&probes(true, ElasticMethod::Dynamic));
        assert!(dynamic.contains("each with its elastic twin"), "{dynamic}");
        assert!(!dynamic.contains("static"), "{dynamic}");
        for m in [ElasticMethod::Static, ElasticMethod::Dynamic] {
            assert_eq!(elastic_response(&probes(false, m)), "");
        }
    }
}
