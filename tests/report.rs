//! The report on a tiny run: every listed file is written, the PNGs decode
//! and are not blank, the SVGs parse, the VTK files read back with the right
//! number of discs and contacts, and the report's numbers are those of
//! `fits.json`.

use baselines::{BaselineRow, Model};
use calib::FitRow;
use dem_cell::Assembly;
use loading::StateRecord;
use results::RunData;
use run_folder::RunDir;
use scene::Scene;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::common;

/// Three hundred discs, two stored states, nine directions.
fn tiny_scene() -> Scene {
    common::small_scene("tiny-report", 300, &[0.2, 0.3])
}

pub(crate) struct Fixture {
    pub(crate) run: RunDir,
    pub(crate) report: report::Report,
}

/// The tiny run with its report, made once per test binary.
pub(crate) fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-tiny");
        let _ = std::fs::remove_dir_all(&root);
        let run = RunDir::new(&root);
        let scene = tiny_scene();
        std::fs::create_dir_all(&root).unwrap();
        let file = root.with_extension("toml");
        std::fs::write(&file, scene.to_toml()).unwrap();
        let loaded = scene::load_scene(file.to_str().unwrap()).unwrap();
        study::stages::prepare(&loaded, &run).unwrap();
        common::probe(&run).unwrap();
        study::stages::fit(&run).unwrap();
        let report = report::report(&run).unwrap();
        Fixture { run, report }
    })
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> T {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn states(run: &RunDir) -> Vec<StateRecord> {
    read_json(&run.states_json())
}

fn fits(run: &RunDir) -> Vec<FitRow> {
    read_json(&run.root().join("fits.json"))
}

fn files_with(f: &Fixture, ext: &str) -> Vec<PathBuf> {
    f.report
        .files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .cloned()
        .collect()
}

#[test]
fn every_listed_file_is_written() {
    let f = fixture();
    let root = f.run.root();
    let listed: BTreeSet<String> = f
        .report
        .files
        .iter()
        .map(|p| {
            let meta = std::fs::metadata(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(meta.len() > 0, "{} is empty", p.display());
            p.strip_prefix(root).unwrap().to_string_lossy().into_owned()
        })
        .collect();
    let mut expected = BTreeSet::new();
    let fitted: Vec<String> = fits(&f.run).into_iter().map(|r| r.state).collect();
    assert_eq!(fitted, ["eta020", "eta030"]);
    let mut stems = vec![
        "loading".to_owned(),
        "k2-over-k1".to_owned(),
        "source".to_owned(),
    ];
    for s in &fitted {
        for (prefix, _) in report::figures::PER_STATE {
            stems.push(format!("{prefix}-{s}"));
        }
    }
    for stem in &stems {
        expected.insert(format!("figures/{stem}.png"));
        expected.insert(format!("figures/{stem}.svg"));
    }
    for s in states(&f.run) {
        for part in ["discs", "contacts", "cell"] {
            expected.insert(format!("vtk/{}-{part}.vtu", s.name));
        }
    }
    for t in [
        "states",
        "elastic",
        "mobilisation",
        "unloading",
        "checks",
        "fits",
        "k2-bins",
        "baselines",
        "comparison",
        "timings",
    ] {
        expected.insert(format!("tables/{t}.csv"));
    }
    expected.insert("comparison.json".into());
    expected.insert("report.md".into());
    expected.insert("report.html".into());
    assert_eq!(listed, expected);
    // The report embeds every PNG it lists, with relative links.
    let md = std::fs::read_to_string(&f.report.markdown).unwrap();
    for stem in &stems {
        assert!(
            md.contains(&format!("](figures/{stem}.png)")),
            "{stem} not embedded"
        );
    }
    // Its wall time is recorded with the other stages'.
    let t: run_folder::Timings = read_json(&root.join("timings.json"));
    for stage in ["prepare", "probe", "fit", "report"] {
        assert!(t.contains_key(stage), "{stage} missing from timings.json");
    }
}

#[test]
fn each_png_decodes_and_is_not_blank() {
    let f = fixture();
    let pngs = files_with(f, "png");
    assert!(!pngs.is_empty());
    for path in pngs {
        let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert!(
            info.width >= 600 && info.height >= 500,
            "{}",
            path.display()
        );
        let channels = info.color_type.samples();
        assert!(channels >= 3, "{}: {:?}", path.display(), info.color_type);
        let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks(channels).collect();
        let colours: BTreeSet<[u8; 3]> = pixels.iter().map(|p| [p[0], p[1], p[2]]).collect();
        let inked = pixels.iter().filter(|p| p[..3] != [255, 255, 255]).count();
        let dark = pixels
            .iter()
            .filter(|p| p[..3].iter().all(|&c| c < 80))
            .count();
        let name = path.display();
        assert!(colours.len() > 30, "{name}: {} colours", colours.len());
        assert!(inked * 50 > pixels.len(), "{name}: {inked} inked pixels");
        // Text and axes are dark: fonts rendered.
        assert!(dark > 2000, "{name}: {dark} dark pixels");
    }
}

#[test]
fn each_svg_parses_with_its_title_and_marks() {
    let f = fixture();
    for path in files_with(f, "svg") {
        let text = std::fs::read_to_string(&path).unwrap();
        let doc =
            roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        let texts: Vec<String> = doc
            .descendants()
            .filter(|n| n.tag_name().name() == "text")
            .filter_map(|n| n.text().map(str::to_owned))
            .collect();
        assert!(
            texts.len() > 10,
            "{}: {} texts",
            path.display(),
            texts.len()
        );
        // Every text names the embedded font of the PNGs first.
        for n in doc.descendants().filter(|n| n.tag_name().name() == "text") {
            let family = n.attribute("font-family").unwrap_or_default();
            assert!(
                family.starts_with("DejaVu Sans,"),
                "{}: font-family {family:?}",
                path.display()
            );
        }
        let marks = doc
            .descendants()
            .filter(|n| matches!(n.tag_name().name(), "circle" | "polyline" | "path" | "line"))
            .count();
        assert!(marks > 10, "{}: {marks} marks", path.display());
    }
}

fn piece(path: &Path) -> vtkio::model::UnstructuredGridPiece {
    use vtkio::model::{DataSet, Piece};
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    match vtk.data {
        DataSet::UnstructuredGrid { mut pieces, .. } => {
            assert_eq!(pieces.len(), 1);
            match pieces.remove(0) {
                Piece::Inline(p) => *p,
                other => panic!("{}: piece {other:?}", path.display()),
            }
        }
        other => panic!("{}: not an unstructured grid: {other:?}", path.display()),
    }
}

fn array(attrs: &[vtkio::model::Attribute], name: &str) -> Vec<f64> {
    attrs
        .iter()
        .find_map(|a| match a {
            vtkio::model::Attribute::DataArray(d) if d.name == name => d.data.cast_into::<f64>(),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no array {name}"))
}

#[test]
fn vtk_files_read_back_with_every_disc_and_contact() {
    use vtkio::model::CellType;
    let f = fixture();
    for s in states(&f.run) {
        let a = Assembly::load(&f.run.state(&s.name)).unwrap();
        let n = a.state.discs.len();
        let active: Vec<usize> = a.state.contacts.active().collect();
        let vtk = f.run.vtk_dir();

        let discs = piece(&vtk.join(format!("{}-discs.vtu", s.name)));
        assert_eq!(discs.num_points(), n);
        assert_eq!(discs.cells.num_cells(), n);
        assert!(discs.cells.types.iter().all(|t| *t == CellType::Vertex));
        let radius = array(&discs.data.point, "radius");
        assert_eq!(radius, a.state.discs.radius);
        let contacts = array(&discs.data.point, "contacts");
        assert_eq!(contacts.iter().sum::<f64>() as usize, 2 * active.len());
        assert_eq!(array(&discs.data.point, "velocity").len(), 3 * n);
        // Points are the wrapped centres.
        let pts = discs.points.cast_into::<f64>().unwrap();
        for (i, x) in a.state.discs.pos.iter().enumerate() {
            let w = a.cell.wrap(*x);
            assert_eq!(
                [pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]],
                [w.x, w.y, 0.0]
            );
        }
        // The disc stresses add up to the cell's Love–Weber stress.
        let stress = array(&discs.data.point, "stress");
        let mut total = [0.0; 4];
        for (i, r) in a.state.discs.radius.iter().enumerate() {
            let w = std::f64::consts::PI * r * r / a.cell.area();
            for (k, idx) in [0, 1, 3, 4].into_iter().enumerate() {
                total[k] += w * stress[9 * i + idx];
            }
        }
        let (sigma, _) = a.stress();
        let p = sigma.pressure();
        assert!(
            (total[0] - sigma.xx).abs() < 1e-9 * p,
            "{total:?} {sigma:?}"
        );
        assert!((total[3] - sigma.yy).abs() < 1e-9 * p);
        assert!((0.5 * (total[1] + total[2]) - sigma.xy).abs() < 1e-9 * p);

        let net = piece(&vtk.join(format!("{}-contacts.vtu", s.name)));
        assert_eq!(net.cells.num_cells(), active.len());
        assert_eq!(net.num_points(), 2 * active.len());
        assert!(net.cells.types.iter().all(|t| *t == CellType::Line));
        let fnorm = array(&net.data.cell, "normal_force");
        let expect: Vec<f64> = active
            .iter()
            .map(|&k| a.state.contacts.normal_force[k])
            .collect();
        assert_eq!(fnorm, expect);
        // Lines are branch vectors: no line spans the cell.
        let pts = net.points.cast_into::<f64>().unwrap();
        let longest = 2.0 * a.state.discs.max_radius();
        for c in 0..active.len() {
            let (x0, y0, x1, y1) = (pts[6 * c], pts[6 * c + 1], pts[6 * c + 3], pts[6 * c + 4]);
            assert!((x1 - x0).hypot(y1 - y0) <= longest);
        }

        let cell = piece(&vtk.join(format!("{}-cell.vtu", s.name)));
        assert_eq!(cell.num_points(), 4);
        assert_eq!(cell.cells.types, vec![CellType::Quad]);
    }
}

/// The number and interval of a cell `v [lo, hi]`.
fn parse_cell(cell: &str) -> (f64, Option<[f64; 2]>) {
    let cell = cell.trim();
    match cell.split_once(" [") {
        Some((v, rest)) => {
            let rest = rest.trim_end_matches(']');
            let (lo, hi) = rest.split_once(", ").unwrap();
            (
                v.parse().unwrap(),
                Some([lo.parse().unwrap(), hi.parse().unwrap()]),
            )
        }
        None => (cell.parse().unwrap(), None),
    }
}

/// The rows of the Markdown table after the line `heading`.
fn md_table(md: &str, heading: &str) -> Vec<Vec<String>> {
    let start = md.find(heading).unwrap_or_else(|| panic!("no {heading}"));
    md[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            l.trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().to_owned())
                .collect()
        })
        .collect()
}

/// `printed` is `value` to the report's four significant digits.
fn close(printed: f64, value: f64) -> bool {
    (printed - value).abs() <= 5e-4 * value.abs() + 1e-300
}

fn check(cell: &str, value: f64, ci: Option<[f64; 2]>, what: &str) {
    let (v, c) = parse_cell(cell);
    assert!(close(v, value), "{what}: {v} vs {value}");
    assert_eq!(c.is_some(), ci.is_some(), "{what}: interval");
    if let (Some(c), Some(ci)) = (c, ci) {
        assert!(
            close(c[0], ci[0]) && close(c[1], ci[1]),
            "{what}: {c:?} vs {ci:?}"
        );
    }
}

#[test]
fn the_reports_numbers_are_those_of_fits_json() {
    let f = fixture();
    let md = std::fs::read_to_string(&f.report.markdown).unwrap();
    let fits = fits(&f.run);
    let moduli = md_table(&md, "**Moduli**");
    let dirs = md_table(&md, "**Directions**");
    assert_eq!(moduli.len(), fits.len());
    assert_eq!(dirs.len(), fits.len());
    for ((row, dir), fit) in moduli.iter().zip(&dirs).zip(&fits) {
        assert_eq!(row[0], fit.state);
        assert_eq!(dir[0], fit.state);
        check(&row[1], fit.eta.unwrap(), None, "eta");
        check(&row[2], fit.k1_kbar, fit.k1_kbar_ci, "K1");
        check(&row[3], fit.k2_kbar, fit.k2_kbar_ci, "K2");
        check(&row[4], fit.k2_over_k1, fit.k2_over_k1_ci, "K2/K1");
        check(&row[5], fit.r2_in_plane.unwrap(), None, "R² in-plane");
        check(
            &row[6],
            fit.r2_out_of_plane.unwrap(),
            None,
            "R² out-of-plane",
        );
        let ci = |c: Option<[[f64; 2]; 3]>, k: usize| c.map(|c| c[k]);
        for k in 0..3 {
            check(&dir[1 + k], fit.m1[k], ci(fit.m1_ci, k), "M1");
        }
        for k in 0..2 {
            check(&dir[4 + k], fit.n1[k], ci(fit.n1_ci, k), "N1");
        }
    }
    // The CSV twin holds the same values at full precision.
    let mut r = csv::Reader::from_path(f.run.tables_dir().join("fits.csv")).unwrap();
    let headers = r.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    for (rec, fit) in r.records().map(Result::unwrap).zip(&fits) {
        let get = |name: &str| rec[col(name)].parse::<f64>().unwrap();
        assert_eq!(&rec[col("state")], fit.state);
        assert_eq!(get("k1_kbar"), fit.k1_kbar);
        assert_eq!(get("k1_kbar_lo"), fit.k1_kbar_ci.unwrap()[0]);
        assert_eq!(get("k2_kbar_hi"), fit.k2_kbar_ci.unwrap()[1]);
        assert_eq!(get("k2_over_k1"), fit.k2_over_k1);
        assert_eq!(get("m1_q"), fit.m1[2]);
        assert_eq!(get("n1_s"), fit.n1[1]);
    }
    // The baseline table too.
    let rows: Vec<BaselineRow> = read_json(&f.run.root().join("baselines.json"));
    let table = md_table(&md, "## Comparison with the baselines");
    assert_eq!(table.len(), rows.len());
    for (cells, b) in table.iter().zip(&rows) {
        assert_eq!(cells[0], b.state);
        assert_eq!(cells[1].trim_end_matches(" †"), b.model.name());
        check(&cells[2], b.score.rms_all.unwrap(), None, "rms_all");
        // The out-of-sample score beside it.
        let cv = b.cross_validated.expect("cross-validated");
        check(&cells[5], cv.score.rms_all.unwrap(), None, "cv rms_all");
    }
    assert!(md.contains("**in sample**") && md.contains("**out of sample**"));
}

/// The tiny run stores η = 0.2 and 0.3: only its η = 0.3 state is the
/// source's, and the report says which published states it could not
/// compare.
#[test]
fn the_comparison_with_the_source_matches_states_by_eta() {
    use results::reference::{Comparison, PARAMETERS, Published};
    let f = fixture();
    let c: Comparison = read_json(&f.run.comparison_json());
    let published = Published::embedded().unwrap();
    assert_eq!(c.states.len(), 1);
    let st = &c.states[0];
    assert_eq!((st.state.as_str(), st.eta_published), ("eta030", 0.30));
    assert_eq!(c.unmatched_published, [0.15, 0.40]);
    assert_eq!(c.unmatched_ours, ["eta020"]);
    // Every parameter, ours from fits.json and states.json, theirs from
    // the embedded table, with the ratio and the interval test.
    let fit = fits(&f.run)
        .into_iter()
        .find(|r| r.state == "eta030")
        .unwrap();
    let rec = states(&f.run)
        .into_iter()
        .find(|r| r.name == "eta030")
        .unwrap();
    let theirs = published.state[1];
    let names: Vec<&str> = st.rows.iter().map(|r| r.parameter.as_str()).collect();
    assert_eq!(names, PARAMETERS.map(|p| p.key()));
    let row = |name: &str| st.rows.iter().find(|r| r.parameter == name).unwrap();
    assert_eq!(row("k1_kbar").ours, fit.k1_kbar);
    assert_eq!(row("k1_kbar").ours_ci, fit.k1_kbar_ci);
    assert_eq!(row("k1_kbar").published, theirs.k1_kbar);
    assert_eq!(row("k1_kbar").ratio, Some(fit.k1_kbar / theirs.k1_kbar));
    assert_eq!(row("m1_q").ours, fit.m1[2]);
    assert_eq!(row("m1_q").published, theirs.m1[2]);
    let [lo, hi] = fit.m1_ci.unwrap()[2];
    assert_eq!(
        row("m1_q").published_in_interval,
        Some(lo <= theirs.m1[2] && theirs.m1[2] <= hi)
    );
    assert_eq!(row("k2_over_k1").published, theirs.k2_kbar / theirs.k1_kbar);
    assert_eq!(row("anisotropy").ours, rec.anisotropy);
    assert_eq!(row("anisotropy").ours_ci, None);
    let iso = states(&f.run)
        .into_iter()
        .find(|r| r.name == "iso")
        .unwrap();
    let compaction = c.compaction.as_ref().unwrap();
    assert_eq!(compaction.ours, iso.porosity);
    assert_eq!(
        compaction.published,
        published.source.porosity_after_compaction
    );
    // The report says what it could not compare and prints the matched
    // state's numbers.
    let md = std::fs::read_to_string(&f.report.markdown).unwrap();
    assert!(
        md.contains("**Not compared:** the published state(s) at η = 0.1500, 0.4000"),
        "{md}"
    );
    let table = md_table(&md, "## Against the source");
    assert_eq!(table.len(), 1 + PARAMETERS.len());
    let k1 = table.iter().find(|r| r[2] == "K1·k̄").unwrap();
    assert_eq!(k1[0], "eta030");
    check(&k1[3], fit.k1_kbar, fit.k1_kbar_ci, "K1 against the source");
    check(&k1[4], theirs.k1_kbar, None, "published K1");
}

#[test]
fn the_rebuilt_rule_and_compliance_are_the_fitted_ones() {
    let f = fixture();
    let d = RunData::load(&f.run).unwrap();
    let rows: Vec<BaselineRow> = read_json(&f.run.root().join("baselines.json"));
    for s in &d.probed {
        // The rule rebuilt from fits.json scores as the fitted rule did.
        let rule = s.rule.expect("a valid rule");
        let score = baselines::score(&rule, &s.set).unwrap();
        let fitted = rows
            .iter()
            .find(|b| b.state == s.record.name && b.model == Model::NonCoaxial)
            .unwrap();
        let (a, b) = (score.rms_all.unwrap(), fitted.score.rms_all.unwrap());
        assert!((a - b).abs() < 1e-9 * b, "{}: {a} vs {b}", s.record.name);
        // The constant compliance refitted on the table is the fit's.
        let lin = s.linear.as_ref().unwrap();
        let (a, b) = (lin.r2.unwrap(), s.fit.linear_r2.unwrap());
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        // Double shearing's A is that of baselines.json.
        let ds = rows
            .iter()
            .find(|b| b.state == s.record.name && b.model == Model::DoubleShearing)
            .unwrap();
        assert_eq!(s.double_shearing.unwrap().a(), ds.a.unwrap());
    }
}

#[test]
fn a_missing_file_is_named_with_the_stage_that_makes_it() {
    let f = fixture();
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        ("fits.json", "noncoax fit"),
        ("baselines.json", "noncoax fit"),
        ("checks.json", "noncoax probe"),
        ("probes/eta030.csv", "noncoax probe"),
        ("states/eta020.bin", "noncoax prepare"),
        ("loading.csv", "noncoax prepare"),
    ];
    for (i, (file, stage)) in cases.iter().enumerate() {
        let dir = tmp.path().join(format!("run{i}"));
        common::copy_dir(f.run.root(), &dir);
        std::fs::remove_file(dir.join(file)).unwrap();
        let err = report::report(&RunDir::new(&dir)).unwrap_err().to_string();
        assert!(
            err.contains(file) && err.contains("missing"),
            "{file}: {err}"
        );
        assert!(err.contains(stage), "{file}: {err}");
    }
    let err = report::report(&RunDir::new(tmp.path().join("nothing")))
        .unwrap_err()
        .to_string();
    assert!(err.contains("not a run folder"), "{err}");
}

#[test]
fn a_scene_without_figures_or_vtk_writes_neither() {
    let f = fixture();
    let copy = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-tiny-bare");
    let _ = std::fs::remove_dir_all(&copy);
    std::fs::create_dir_all(&copy).unwrap();
    for entry in [
        "scene.toml",
        "states.json",
        "loading.csv",
        "checks.json",
        "fits.json",
        "baselines.json",
        "probes",
        "states",
    ] {
        let from = f.run.root().join(entry);
        let to = copy.join(entry);
        if from.is_dir() {
            std::fs::create_dir_all(&to).unwrap();
            for e in std::fs::read_dir(&from).unwrap() {
                let e = e.unwrap();
                if e.file_type().unwrap().is_file() {
                    std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
                }
            }
        } else {
            std::fs::copy(from, to).unwrap();
        }
    }
    let scene = copy.join("scene.toml");
    let mut text = std::fs::read_to_string(&scene).unwrap();
    text = text.replace(
        "[report]\nfigures = true\nvtk = true",
        "[report]\nfigures = false\nvtk = false",
    );
    assert!(
        text.contains("figures = false"),
        "scene.toml has a [report] table"
    );
    std::fs::write(&scene, text).unwrap();
    let run = RunDir::new(&copy);
    let r = report::report(&run).unwrap();
    assert!(!r.files.iter().any(|p| {
        p.extension()
            .is_some_and(|e| e == "png" || e == "svg" || e == "vtu")
    }));
    let md = std::fs::read_to_string(copy.join("report.md")).unwrap();
    assert!(
        !md.contains("](figures/"),
        "no links to figures that were not drawn"
    );
    assert!(md.contains("## Fitted flow rule"));
}

/// The pole probe (pure `dσ_q`) is marked and named in every per-state
/// figure, and the loading-mechanism plot is coloured by `dσ_q` with a
/// colour bar, the out-of-plane plot by the loading measure.
#[test]
fn the_pole_probe_is_marked_and_the_mechanism_plots_are_coloured() {
    let f = fixture();
    let dir = f.run.figures_dir();
    let texts = |stem: &str| -> Vec<String> {
        let text = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        doc.descendants()
            .filter(|n| n.tag_name().name() == "text")
            .filter_map(|n| n.text().map(|t| t.trim().to_owned()))
            .collect()
    };
    for s in ["eta020", "eta030"] {
        for (prefix, _) in report::figures::PER_STATE {
            let t = texts(&format!("{prefix}-{s}"));
            assert!(
                t.iter().any(|x| x.contains("pole probe (pure dσ_q)")),
                "{prefix}-{s}: no pole probe"
            );
        }
        assert!(texts(&format!("k1-{s}")).iter().any(|x| x == "dσ_q/Δσ"));
        assert!(texts(&format!("k2-{s}")).iter().any(|x| x == "<M̂1:dσ>/Δσ"));
        // One panel per model in the predicted-against-measured figure,
        // each with both of its scores.
        let t = texts(&format!("predicted-{s}"));
        for m in Model::ALL {
            assert!(
                t.iter()
                    .any(|x| x.starts_with(&format!("{}: error", m.name()))
                        && x.contains("out of sample")),
                "predicted-{s}: {}",
                m.name()
            );
        }
    }
}

/// `noncoax report RUN --for-commit DIR`: the committed form holds no
/// binary, PNG or VTK file, its report links only to files it holds, and
/// its page carries its figures as SVG.
#[test]
fn the_committed_form_is_small_and_whole() {
    let f = fixture();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("committed");
    let files = report::commit::write(&f.run, &out).unwrap();
    assert!(files.len() > 20, "{} files", files.len());
    for p in &files {
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
        assert!(
            matches!(ext, "json" | "toml" | "csv" | "svg" | "md" | "html"),
            "{} in the committed form",
            p.display()
        );
    }
    for must in [
        "fits.json",
        "states.json",
        "scene.toml",
        "tables/fits.csv",
        "report.md",
    ] {
        assert!(out.join(must).exists(), "{must} missing");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(!md.contains(".png"), "a PNG left in report.md");
    // Every relative link of the report is a file of the committed form.
    for (_, target) in md.split("](").skip(1).map(|s| ((), s)) {
        let link = target.split(')').next().unwrap();
        if link.contains("://") || link.starts_with('#') || link.starts_with("../") {
            continue;
        }
        let path = link.split('#').next().unwrap();
        if path.is_empty() || !path.contains('.') {
            continue;
        }
        assert!(
            out.join(path).exists(),
            "report.md links to {path}, not committed"
        );
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(
        html.matches("<img src=\"data:image/svg+xml;base64,")
            .count(),
        md.matches("![").count()
    );
}
