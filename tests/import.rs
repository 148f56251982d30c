//! Import of another code's packing (`noncoax import`): a stored state
//! exported as CSV, as a LAMMPS data file (orthogonal and triclinic) and as
//! the YADE snippet's text comes back with the same discs and cell bit for
//! bit; bad files are refused naming the file and the line; an imported
//! state relaxes close to the state it came from and is probed and fitted;
//! an imported packing is compacted and loaded.

use crate::common::{self, failed, noncoax, ok, small_scene, write_scene};
use dem_cell::Assembly;
use dem_core::{Mat2, Vec2};
use interchange::export;
use interchange::import::{self, Format, ImportAs, Tolerances};
use loading::StateRecord;
use run_folder::RunDir;
use scene::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("import")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A prepared tiny run: 200 discs, the state eta030, nine probe directions.
fn run() -> &'static (RunDir, Scene) {
    static R: OnceLock<(RunDir, Scene)> = OnceLock::new();
    R.get_or_init(|| {
        let dir = tmp("source");
        let scene = small_scene("import-source", 200, &[0.3]);
        let file = write_scene(&dir, &scene);
        let loaded = scene::load_scene(file.to_str().unwrap()).unwrap();
        let run = RunDir::new(dir.join("run"));
        study::stages::prepare(&loaded, &run).unwrap();
        (run, scene)
    })
}

fn state(name: &str) -> Assembly {
    Assembly::load(&run().0.state(name)).unwrap()
}

fn records(run: &RunDir) -> Vec<StateRecord> {
    loading::stored_states(run).unwrap()
}

/// Import `file` under the source run's scene into `dir/run`.
fn import_into(dir: &Path, file: &Path, format: Format, as_: ImportAs) -> RunDir {
    let out = RunDir::new(dir.join("run"));
    import::import(file, format, &run().1, as_, &out, &Tolerances::default()).unwrap();
    out
}

fn imported(run: &RunDir) -> Assembly {
    Assembly::load(&run.import()).unwrap()
}

fn bits(v: Vec2) -> [u64; 2] {
    [v.x.to_bits(), v.y.to_bits()]
}

fn cell_bits(h: &Mat2) -> [u64; 4] {
    [h.xx, h.xy, h.yx, h.yy].map(f64::to_bits)
}

#[test]
fn a_csv_export_imports_to_the_same_discs_and_cell_bit_for_bit() {
    let dir = tmp("csv");
    let file = dir.join("eta030.csv");
    export::export(&run().0, "eta030", interchange::Format::Csv, &file).unwrap();
    let b = imported(&import_into(&dir, &file, Format::Csv, ImportAs::State));
    let a = state("eta030");
    assert_eq!(cell_bits(&b.cell.h), cell_bits(&a.cell.h));
    assert_eq!(b.cell.l, Mat2::ZERO);
    let (da, db) = (&a.state.discs, &b.state.discs);
    assert_eq!(db.len(), da.len());
    for i in 0..da.len() {
        let x = a.cell.wrap(da.pos[i]);
        assert_eq!(bits(db.pos[i]), bits(x), "disc {i}");
        assert_eq!(db.radius[i].to_bits(), da.radius[i].to_bits());
        // Absolute velocities: the fluctuation plus the cell's flow.
        assert_eq!(bits(db.vel[i]), bits(da.vel[i] + a.cell.l.apply(x)));
        assert_eq!(db.spin[i].to_bits(), da.spin[i].to_bits());
        assert_eq!(db.angle[i].to_bits(), da.angle[i].to_bits());
        assert_eq!(db.mass[i].to_bits(), da.mass[i].to_bits());
    }
    // No contact history: the springs start at zero, the normal forces are
    // those of the overlaps.
    let c = &b.state.contacts;
    assert!(c.n_active() > da.len());
    assert!((0..c.len()).all(|k| c.pair(k).ft == 0.0));
}

/// The packing of `a` rotated, in a cell spanned by other vectors of the
/// same lattice (`a`, `a + b`), moving: the triclinic case of the LAMMPS
/// file, with the same contacts.
fn triclinic(a: &Assembly) -> Assembly {
    let (s, c) = 0.3f64.sin_cos();
    let g = Mat2::new(c, -s, s, c);
    let mut b = a.clone();
    for (i, x) in b.state.discs.pos.iter_mut().enumerate() {
        *x = g.apply(*x);
        b.state.discs.vel[i] = Vec2::new(1e-3 * (i as f64).sin(), -2e-3 * (i as f64).cos());
    }
    b.cell.h = g.mul_mat(&a.cell.h).mul_mat(&Mat2::new(1.0, 1.0, 0.0, 1.0));
    b.cell.l = Mat2::new(1e-4, 3e-4, -2e-4, -5e-5);
    b
}

/// The lines of a LAMMPS file that carry data (no title, no comment).
fn data_lines(text: &str) -> Vec<&str> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim_start().starts_with('#'))
        .collect()
}

#[test]
fn a_lammps_export_imports_and_exports_again_to_the_same_file() {
    let rho = run().1.packing.density;
    for (case, a) in [
        ("orthogonal", state("eta030")),
        ("triclinic", triclinic(&state("eta030"))),
    ] {
        let dir = tmp(&format!("lammps-{case}"));
        let file = dir.join("state.data");
        let text = interchange::lammps::write(&a, "state", rho).unwrap();
        std::fs::write(&file, &text).unwrap();
        let b = imported(&import_into(&dir, &file, Format::Lammps, ImportAs::State));
        let bx = interchange::lammps::LammpsBox::of(&a.cell.h).unwrap();
        assert_eq!(
            cell_bits(&b.cell.h),
            cell_bits(&Mat2::new(bx.lx, bx.xy, 0.0, bx.ly)),
            "{case}"
        );
        let again = interchange::lammps::write(&b, "state", rho).unwrap();
        assert_eq!(data_lines(&again), data_lines(&text), "{case}");
        if case == "triclinic" {
            assert!(text.contains("xy xz yz") && bx.theta != 0.0);
        }
    }
}

#[test]
fn the_yade_snippets_text_imports_wrapped_into_the_cell() {
    let dir = tmp("yade");
    let a = state("eta030");
    let h = &a.cell.h;
    let d = &a.state.discs;
    // What the snippet of docs/import.md writes: hSize, then the spheres at
    // their unwrapped positions (Python's repr reads back exactly, as
    // Rust's shortest form does).
    let mut text = format!("# from YADE\ncell {} {} {} {}\n", h.xx, h.xy, h.yx, h.yy);
    for i in 0..d.len() {
        let shifted = d.pos[i] + h.apply_image([(i % 3) as i32 - 1, 0]);
        let _ = writeln!(
            text,
            "{} {} {} {} {} {}",
            shifted.x, shifted.y, d.radius[i], d.vel[i].x, d.vel[i].y, d.spin[i]
        );
    }
    let file = dir.join("packing.txt");
    std::fs::write(&file, text).unwrap();
    let b = imported(&import_into(&dir, &file, Format::Yade, ImportAs::State));
    assert_eq!(cell_bits(&b.cell.h), cell_bits(h));
    for i in 0..d.len() {
        let shifted = d.pos[i] + h.apply_image([(i % 3) as i32 - 1, 0]);
        assert_eq!(bits(b.state.discs.pos[i]), bits(a.cell.wrap(shifted)));
        assert_eq!(b.state.discs.radius[i], d.radius[i]);
        assert_eq!(bits(b.state.discs.vel[i]), bits(d.vel[i]));
    }
}

/// A CSV of three discs in a 10 × 10 cell (lines 4 to 6), with `row`
/// replacing the line of the second disc and `cell` the cell's side.
fn csv_with(row: &str, side: f64) -> String {
    format!(
        "# cell vector a: {side} 0\n# cell vector b: 0 {side}\nx,y,radius\n2,2,1\n{row}\n8,2,0.8\n"
    )
}

fn refused(name: &str, text: &str, format: Format) -> String {
    let dir = tmp(&format!("bad-{name}"));
    let file = dir.join(format!("{name}.in"));
    std::fs::write(&file, text).unwrap();
    let out = RunDir::new(dir.join("run"));
    let err = import::import(
        &file,
        format,
        &run().1,
        ImportAs::Packing,
        &out,
        &Tolerances::default(),
    )
    .expect_err(name);
    let err = format!("{err:#}");
    assert!(err.contains(&file.display().to_string()), "{name}: {err}");
    assert!(!out.import().exists(), "{name}: a refused file was stored");
    err
}

#[test]
fn bad_files_are_refused_naming_the_file_and_the_line() {
    let cases = [
        ("zero-radius", csv_with("5,5,0", 10.0), "line 5: radius 0"),
        (
            "negative-radius",
            csv_with("5,5,-1", 10.0),
            "line 5: radius -1",
        ),
        (
            "outside",
            csv_with("11,5,1", 10.0),
            "line 5: the disc at (11.0, 5.0) is outside the cell",
        ),
        (
            "overlap",
            csv_with("3.2,2,1", 10.0),
            "lines 4 and 5: the two discs overlap by 0.800",
        ),
        (
            "small-cell",
            csv_with("1,1,0.5", 2.0),
            "too small for the largest disc (radius 1.0, line 4)",
        ),
        (
            "number",
            csv_with("5,five,1", 10.0),
            "line 5: y `five` is not a number",
        ),
        ("no-cell", "x,y,radius\n1,1,1\n".into(), "no cell"),
        (
            "column",
            "# cell vector a: 10 0\n# cell vector b: 0 10\nx,y,rad\n".into(),
            "unknown column `rad`",
        ),
    ];
    for (name, text, expected) in &cases {
        let err = refused(name, text, Format::Csv);
        assert!(err.contains(expected), "{name}: {err}");
    }
    // Lengths 5 % short for the scene's stiffness: overlaps of several per
    // cent of a radius everywhere, a pressure far above p0.
    let mut shrunk = state("eta030");
    for x in &mut shrunk.state.discs.pos {
        *x = *x * 0.95;
    }
    shrunk.cell.h = shrunk.cell.h * 0.95;
    let text = interchange::csv::write(&shrunk, "shrunk", run().1.packing.density);
    let err = refused("units", &text, Format::Csv);
    assert!(
        err.contains("more than 10.0 times the scene's p0 = 0.005·k̄")
            && err.contains("in different units"),
        "{err}"
    );
    // A small overlap is data, not an error.
    let dir = tmp("fine");
    let file = dir.join("fine.csv");
    std::fs::write(&file, csv_with("3.99,2,1", 10.0)).unwrap();
    let out = RunDir::new(dir.join("run"));
    let done = import::import(
        &file,
        Format::Csv,
        &run().1,
        ImportAs::Packing,
        &out,
        &Tolerances::default(),
    )
    .unwrap();
    assert!((done.checked.max_overlap - 0.01).abs() < 1e-9);
    assert_eq!(done.checked.contacts, 1);
    // LAMMPS and YADE files are checked as strictly.
    let lammps = "title\n\n2 atoms\n0 10 xlo xhi\n0 10 ylo yhi\n\nAtoms # sphere\n\n1 1 2 1 2 2 0\n2 1 2 1 12 2 0\n";
    let err = refused("lammps-outside", lammps, Format::Lammps);
    assert!(
        err.contains("line 10: the disc at (12.0, 2.0) is outside the cell"),
        "{err}"
    );
    let err = refused(
        "lammps-count",
        &lammps.replace("2 atoms", "3 atoms"),
        Format::Lammps,
    );
    assert!(
        err.contains("the header says 3 atoms, the `Atoms` section has 2"),
        "{err}"
    );
    let err = refused(
        "lammps-style",
        &lammps.replace("# sphere", "# atomic"),
        Format::Lammps,
    );
    assert!(err.contains("line 7: atom style `atomic`"), "{err}");
    let err = refused(
        "yade-radius",
        "cell 10 0 0 10\n1 1 1\n4 4 0\n",
        Format::Yade,
    );
    assert!(err.contains("line 3: radius 0"), "{err}");
    let err = refused("yade-no-cell", "1 1 1\n4 4 1\n", Format::Yade);
    assert!(err.contains("no `cell hxx hxy hyx hyy` line"), "{err}");
    // The command line says the same, and refuses to overwrite a run.
    let dir = tmp("cli");
    let file = dir.join("bad.csv");
    std::fs::write(&file, csv_with("5,5,0", 10.0)).unwrap();
    let out = dir.join("run");
    let err = failed(&noncoax(&[
        "import",
        file.to_str().unwrap(),
        "--scene",
        "quick",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(err.contains("bad.csv, line 5: radius 0"), "{err}");
    std::fs::write(&file, csv_with("5,5,1", 10.0)).unwrap();
    let said = ok(&noncoax(&[
        "import",
        file.to_str().unwrap(),
        "--scene",
        "quick",
        "--as",
        "packing",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(said.contains("3 discs, 0 contacts"), "{said}");
    let scene = Scene::from_toml(
        &std::fs::read_to_string(out.join("scene.toml")).unwrap(),
        "s",
    )
    .unwrap();
    assert_eq!(scene.packing.source, scene::PackingSource::ImportedPacking);
    assert_eq!(
        (scene.packing.n, scene.packing.r_min, scene.packing.r_max),
        (3, 0.8, 1.0)
    );
    let err = failed(&noncoax(&[
        "import",
        file.to_str().unwrap(),
        "--scene",
        "quick",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(err.contains("already a run folder"), "{err}");
}

#[test]
fn an_imported_state_relaxes_close_to_its_source_and_is_probed_and_fitted() {
    let dir = tmp("state");
    let file = dir.join("eta030.csv");
    export::export(&run().0, "eta030", interchange::Format::Csv, &file).unwrap();
    let run_dir = import_into(&dir, &file, Format::Csv, ImportAs::State);
    let loaded = scene::run_scene(&run_dir).unwrap();
    let prepared = study::stages::prepare(&loaded, &run_dir).unwrap();
    let [relaxed] = prepared.states.as_slice() else {
        panic!("{:?}", prepared.states)
    };
    assert_eq!(relaxed.name, "imported");
    assert!(relaxed.converged);
    let source = records(&run().0)
        .into_iter()
        .find(|r| r.name == "eta030")
        .unwrap();
    // Relaxed at the file's stress, the source's; only the tangential
    // springs were lost, and re-mobilising them moves the porosity little
    // and the fabric more (docs/import.md).
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs();
    assert!(close(relaxed.p, source.p, 1e-3), "{relaxed:?} {source:?}");
    assert!(
        close(relaxed.eta, source.eta, 1e-3),
        "{relaxed:?} {source:?}"
    );
    assert!((relaxed.porosity - source.porosity).abs() < 1e-3);
    assert!((relaxed.anisotropy - source.anisotropy).abs() < 0.05);
    // A second prepare finds it done.
    assert!(
        study::stages::prepare(&loaded, &run_dir)
            .unwrap()
            .resumed_complete
    );
    let checks = common::probe(&run_dir).unwrap();
    assert_eq!(checks.len(), 1);
    assert_eq!(checks[0].state, "imported");
    let (fits, _) = study::stages::fit(&run_dir).unwrap();
    assert_eq!(fits[0].state, "imported");
    assert!(fits[0].k1_kbar > 0.0 && fits[0].k2_kbar > 0.0);
}

#[test]
fn an_imported_packing_is_compacted_and_loaded() {
    let dir = tmp("packing");
    let file = dir.join("iso.csv");
    export::export(&run().0, "iso", interchange::Format::Csv, &file).unwrap();
    let run_dir = import_into(&dir, &file, Format::Csv, ImportAs::Packing);
    let loaded = scene::run_scene(&run_dir).unwrap();
    let prepared = study::stages::prepare(&loaded, &run_dir).unwrap();
    let names: Vec<&str> = prepared.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["iso", "eta030"]);
    let source = records(&run().0);
    for (ours, theirs) in prepared.states.iter().zip(&source) {
        assert!(ours.converged);
        // The same packing compacted again at the same p0: the same density.
        assert!(
            (ours.porosity - theirs.porosity).abs() < 0.01,
            "{ours:?} {theirs:?}"
        );
    }
}
