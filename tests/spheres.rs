//! The source's recipe in three dimensions, on a small `quick3d`: the
//! compaction reaches `p0` (the stiffness number κ = 200), the loading
//! holds the mean stress and the Lode parameter, the states are stored at
//! their ratios without shear; a run killed during the loading resumes to
//! the same states byte for byte, whatever the thread count; and the later
//! stages say they are the plane's; the YADE file of a 3D state carries its
//! first force evaluation, and the LAMMPS and VTK files its spheres and
//! contacts.

use dem_cell::{SphereAssembly, Tensor};
use loading::recipe::{SphereLoadingRow, lode_of};
use plasticity::Sym3;
use run_folder::{RunDir, read_csv, read_json};
use scene::Scene;
use std::process::Command;

use crate::common::write_scene;

/// Two hundred and fifty spheres, two stored states.
fn small() -> Scene {
    let mut s = Scene::resolve("quick3d").unwrap();
    s.name = "small3d".into();
    s.packing.n = 250;
    s.loading.stored_ratios = vec![0.35, 0.7];
    s.loading.checkpoint_interval = 2000;
    s
}

#[test]
fn the_3d_recipe_holds_the_mean_stress_and_the_lode_parameter() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small();
    let run = RunDir::new(tmp.path().join("run"));
    loading::prepare(&scene, &run).unwrap();
    let p0 = scene.p0();
    assert!((p0 - 5e-3 * 0.75 / 1.5).abs() < 1e-15, "κ = k̄/(p0·d̄) = 200");
    let records: Vec<loading::StateRecord<[f64; 6]>> = read_json(&run.states_json()).unwrap();
    let names: Vec<&str> = records.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["iso", "eta035", "eta070"]);
    for r in &records {
        let [xx, yy, zz, yz, xz, xy] = r.sigma;
        let sigma = Sym3::new(xx, yy, zz, yz, xz, xy);
        assert!(r.converged, "{}", r.name);
        assert!(
            (sigma.pressure() / p0 - 1.0).abs() < 2e-4,
            "{}: {sigma:?}",
            r.name
        );
        assert!(
            yz.abs().max(xz.abs()).max(xy.abs()) < 2e-4 * p0,
            "{}",
            r.name
        );
        if r.name != "iso" {
            assert!((sigma.q() / (r.eta * p0) - 1.0).abs() < 1e-3, "{}", r.name);
            assert!((lode_of(&sigma) - 0.5).abs() < 2e-3, "{}: b", r.name);
            assert!(-zz > -xx && -xx > -yy, "z major, y minor: {sigma:?}");
        }
        // The state file is a sphere assembly at that stress.
        let a = SphereAssembly::open(&run.state(&r.name)).unwrap();
        let (s, _) = a.stress();
        assert!((s.pressure() / p0 - 1.0).abs() < 2e-4);
        assert!((4.5..8.0).contains(&a.summary().coordination));
    }
    let curve: Vec<SphereLoadingRow> = read_csv(&run.loading_csv()).unwrap();
    let last = curve.iter().rposition(|r| !r.stored.is_empty()).unwrap();
    assert!(last > 3, "rows of the loading");
    for r in &curve[1..=last] {
        assert!((r.p / p0 - 1.0).abs() < 5e-3, "p drifted: {r:?}");
        if r.eta > 0.2 {
            assert!((r.lode - 0.5).abs() < 0.02, "b drifted: {r:?}");
        }
    }
    assert!(curve[last].axial_strain > 0.0 && curve[last].eta >= 0.7 - 1e-3);
}

#[test]
fn a_killed_3d_preparation_resumes_to_the_same_states_on_any_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = small();
    let file = write_scene(tmp.path(), &scene);
    let exe = env!("CARGO_BIN_EXE_noncoax");
    let prepare = |dir: &std::path::Path, threads: &str| {
        Command::new(exe)
            .args([
                "--threads",
                threads,
                "prepare",
                file.to_str().unwrap(),
                "--out",
            ])
            .arg(dir)
            .output()
            .unwrap()
    };
    let full = tmp.path().join("full");
    assert!(prepare(&full, "1").status.success());
    // Kill a run once the loading has checkpointed past the compaction.
    let cut = tmp.path().join("cut");
    let mut child = Command::new(exe)
        .args(["--threads", "2", "prepare", file.to_str().unwrap(), "--out"])
        .arg(&cut)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ckpt = RunDir::new(cut.clone()).loading_checkpoint();
    let t0 = std::time::Instant::now();
    while !ckpt.exists() && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    std::thread::sleep(std::time::Duration::from_millis(50));
    child.kill().unwrap();
    child.wait().unwrap();
    let stored = |dir: &std::path::Path| std::fs::read_dir(dir.join("states")).unwrap().count();
    assert!(stored(&cut) < 3, "killed before the last state");
    let out = prepare(&cut, "2");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["iso", "eta035", "eta070"] {
        let file = format!("states/{name}.bin");
        let a = std::fs::read(full.join(&file)).unwrap();
        let b = std::fs::read(cut.join(&file)).unwrap();
        assert!(a == b, "{name} differs after resuming");
    }
    assert_eq!(
        std::fs::read(full.join("loading.csv")).unwrap(),
        std::fs::read(cut.join("loading.csv")).unwrap()
    );
}

#[test]
fn a_3d_study_prepares_probes_fits_and_reports() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = small();
    scene.packing.n = 120;
    scene.loading.stored_ratios = vec![0.35];
    // The coarsest set: the six axes of the frame and −d̂, −ŝ, −ŵ.
    scene.probes.coaxial_spacing = Some(90.0);
    scene.probes.shear_spacing = Some(90.0);
    let file = write_scene(tmp.path(), &scene);
    let out = Command::new(env!("CARGO_BIN_EXE_noncoax"))
        .args(["study", file.to_str().unwrap(), "--out"])
        .arg(tmp.path().join("run"))
        .output()
        .unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{said}");
    assert!(tmp.path().join("run/states/eta035.bin").exists());
    probed_along_the_principal_frame(&RunDir::new(tmp.path().join("run")), &scene);
    fitted_and_reported(&RunDir::new(tmp.path().join("run")));
    // Another probe design shares the prepared states.
    let mut other = scene.clone();
    other.probes.coaxial_spacing = Some(45.0);
    let shared = RunDir::new(tmp.path().join("shared"));
    assert!(
        loading::share_prepared(&other, &RunDir::new(tmp.path().join("run")), &shared).unwrap()
    );
    assert!(shared.state("eta035").exists() && shared.loading_checkpoint().exists());
    // A disc assembly is not read from a sphere state.
    let e = dem_cell::Assembly::load(&tmp.path().join("run/states/eta035.bin")).unwrap_err();
    assert!(e.to_string().contains("noncoax/assembly3d"), "{e}");
    // The state for YADE: its first force evaluation's stress is the
    // state's (up to the motion of the last step), every contact listed
    // with its spring; other formats are refused.
    let run = RunDir::new(tmp.path().join("run"));
    let text = interchange::yade3d::export(&run, "eta035", true).unwrap();
    let y: interchange::yade3d::State3 = serde_json::from_str(&text).unwrap();
    assert_eq!(
        (y.format.as_str(), y.spheres.x.len()),
        ("noncoax-yade3d", 120)
    );
    let records: Vec<loading::StateRecord<[f64; 6]>> = read_json(&run.states_json()).unwrap();
    let record = records.iter().find(|r| r.name == "eta035").unwrap();
    for (got, want) in y.stress.iter().zip(record.sigma) {
        assert!(
            (got - want).abs() < 1e-4 * record.p,
            "{:?} against {:?}",
            y.stress,
            record.sigma
        );
    }
    let c = &y.contacts;
    assert!(c.a.len() > 100 && c.tangential_force.len() == c.a.len());
    // Its probe plan: every direction with its twin, each target of the
    // probe size and the shears orthogonal to the stress.
    let twins = y.probes.iter().filter(|p| p.friction.is_none()).count();
    assert_eq!(twins, 9);
    for p in y
        .probes
        .iter()
        .filter(|p| p.task.kind == probe::probes::Kind::Direction)
    {
        let (t, sigma) = (
            Sym3::from_components(p.target),
            Sym3::from_components(p.sigma0),
        );
        assert!((t.norm() / (scene.probes.size * record.p) - 1.0).abs() < 1e-3);
        if p.task.direction >= 6 {
            assert!(t.ddot(&sigma).abs() < 1e-9 * t.norm() * sigma.norm());
        }
    }
    assert!(c.a.iter().zip(&c.b).all(|(a, b)| a < b));
    let out = tmp.path().join("x.csv");
    let e =
        interchange::export::export(&run, "eta035", interchange::Format::Csv, &out).unwrap_err();
    assert!(e.to_string().contains("--format yade"), "{e}");
    lammps_file_keeps_every_contact(&run, tmp.path());
    vtk_files_hold_every_sphere_and_contact(&run, tmp.path());
}

fn vtk_piece(path: &std::path::Path) -> vtkio::model::UnstructuredGridPiece {
    use vtkio::model::{DataSet, Piece};
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    let DataSet::UnstructuredGrid { mut pieces, .. } = vtk.data else {
        panic!("{}: not an unstructured grid", path.display())
    };
    match pieces.remove(0) {
        Piece::Inline(p) => *p,
        other => panic!("{}: piece {other:?}", path.display()),
    }
}

fn vtk_array(attrs: &[vtkio::model::Attribute], name: &str) -> Vec<f64> {
    attrs
        .iter()
        .find_map(|a| match a {
            vtkio::model::Attribute::DataArray(d) if d.name == name => d.data.cast_into::<f64>(),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no array {name}"))
}

/// `noncoax export --format vtk` of a 3D state: every sphere at its
/// wrapped centre with a spin vector, the spheres' stresses adding up to
/// the cell's Love–Weber stress, every contact with its spring vector, and
/// the cell a hexahedron of the cell's volume.
fn vtk_files_hold_every_sphere_and_contact(run: &RunDir, tmp: &std::path::Path) {
    use vtkio::model::CellType;
    let dir = tmp.join("vtk");
    interchange::export::export(run, "eta035", interchange::Format::Vtk, &dir).unwrap();
    let a = SphereAssembly::open(&run.state("eta035")).unwrap();
    let n = a.state.discs.len();
    let spheres = vtk_piece(&dir.join("eta035-discs.vtu"));
    assert_eq!(spheres.num_points(), n);
    assert!(spheres.cells.types.iter().all(|t| *t == CellType::Vertex));
    assert_eq!(
        vtk_array(&spheres.data.point, "angular_velocity").len(),
        3 * n
    );
    let pts = spheres.points.cast_into::<f64>().unwrap();
    for (i, x) in a.state.discs.pos.iter().enumerate() {
        let w = a.cell.wrap(*x);
        assert_eq!(
            [pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]],
            [w.x, w.y, w.z]
        );
    }
    let stress = vtk_array(&spheres.data.point, "stress");
    let volume = a.cell.volume();
    let mut total = [0.0; 9];
    for (i, r) in a.state.discs.radius.iter().enumerate() {
        let w = 4.0 / 3.0 * std::f64::consts::PI * r * r * r / volume;
        for (t, v) in total.iter_mut().zip(&stress[9 * i..9 * i + 9]) {
            *t += w * v;
        }
    }
    let (sigma, _) = a.stress();
    let scale = sigma.norm();
    for (k, want) in [sigma.xx, sigma.yy, sigma.zz].into_iter().enumerate() {
        assert!(
            (total[4 * k] - want).abs() < 1e-9 * scale,
            "{total:?} against {sigma:?}"
        );
    }
    let contacts = vtk_piece(&dir.join("eta035-contacts.vtu"));
    let active = a.state.contacts.active().count();
    assert_eq!(contacts.cells.num_cells(), active);
    assert_eq!(
        vtk_array(&contacts.data.cell, "tangential_force").len(),
        3 * active
    );
    let cell = vtk_piece(&dir.join("eta035-cell.vtu"));
    assert_eq!(cell.cells.types, vec![CellType::Hexahedron]);
    assert_eq!(vtk_array(&cell.data.cell, "volume"), vec![volume]);
}

/// The LAMMPS data file of a 3D state: every sphere inside the box, and
/// every contact's branch vector, as LAMMPS's minimum image finds it in
/// the file's box, the engine's in length.
fn lammps_file_keeps_every_contact(run: &RunDir, tmp: &std::path::Path) {
    let out = tmp.join("eta035.data");
    interchange::export::export(run, "eta035", interchange::Format::Lammps, &out).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let num = |l: &str, k: usize| l.split_whitespace().nth(k).unwrap().parse::<f64>().unwrap();
    let line = |suffix: &str| text.lines().find(|l| l.ends_with(suffix)).unwrap();
    let (lx, ly, lz) = (
        num(line("xlo xhi"), 1),
        num(line("ylo yhi"), 1),
        num(line("zlo zhi"), 1),
    );
    let tilt = text.lines().find(|l| l.ends_with("xy xz yz"));
    let (xy, xz, yz) = tilt.map_or((0.0, 0.0, 0.0), |l| (num(l, 0), num(l, 1), num(l, 2)));
    let atoms: Vec<[f64; 4]> = text
        .lines()
        .skip_while(|l| !l.starts_with("Atoms"))
        .skip(2)
        .take_while(|l| !l.is_empty())
        .map(|l| [num(l, 2) / 2.0, num(l, 4), num(l, 5), num(l, 6)])
        .collect();
    let a = SphereAssembly::open(&run.state("eta035")).unwrap();
    assert_eq!(atoms.len(), a.state.discs.len());
    // Fractional coordinates of the upper-triangular box (LAMMPS's h).
    let frac = |x: [f64; 3]| {
        let s2 = x[2] / lz;
        let s1 = (x[1] - yz * s2) / ly;
        [(x[0] - xy * s1 - xz * s2) / lx, s1, s2]
    };
    for p in &atoms {
        let s = frac([p[1], p[2], p[3]]);
        assert!(
            s.iter().all(|&v| (-1e-12..1.0 + 1e-12).contains(&v)),
            "{p:?}"
        );
    }
    let c = &a.state.contacts;
    let mut checked = 0;
    for k in c.active() {
        let (i, j) = (c.a()[k] as usize, c.b()[k] as usize);
        let l = c.branch(k, &a.state.discs.pos, &a.cell.h);
        let mut d = frac([
            atoms[j][1] - atoms[i][1],
            atoms[j][2] - atoms[i][2],
            atoms[j][3] - atoms[i][3],
        ]);
        for v in &mut d {
            *v -= v.round();
        }
        let x = [
            lx * d[0] + xy * d[1] + xz * d[2],
            ly * d[1] + yz * d[2],
            lz * d[2],
        ];
        let dist = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        assert!((dist - l.norm()).abs() < 1e-9 * l.norm(), "pair {i}-{j}");
        assert!(dist < atoms[i][0] + atoms[j][0]);
        checked += 1;
    }
    assert!(checked > 100);
}

/// The probes of a 3D state: nine directions along the axes of its
/// principal frame, each with its twin; the twins' compliance symmetric and above the affine
/// (Voigt) bound of the contact network, the plastic strain of each total
/// run the difference of the two, the table written.
fn probed_along_the_principal_frame(run: &RunDir, scene: &Scene) {
    let checks: Vec<probe::space::SpaceChecks> = read_json(&run.checks_json()).unwrap();
    assert_eq!(checks.len(), 1);
    let c = &checks[0];
    assert_eq!((c.n_probes, c.n_converged), (9, 9), "{c:?}");
    assert!((c.lode - 0.5).abs() < 5e-3, "{c:?}");
    let e = c.elastic.as_ref().expect("six converged twins");
    assert!(e.asymmetry < 0.05, "{e:?}");
    assert!(e.bulk > 0.0 && e.shear.iter().all(|&g| g > 0.0), "{e:?}");
    // Voigt: the network is no stiffer than its affine deformation, so
    // uᵀ·C·u ≥ uᵀ·K_aff⁻¹·u for every direction u.
    let a = SphereAssembly::open(&run.state("eta035")).unwrap();
    let k = dem_cell::affine_stiffness(&a.state, &a.cell.h);
    let bound = k.try_inverse().unwrap();
    let cm = nalgebra::SMatrix::<f64, 6, 6>::from_fn(|i, j| e.compliance[i][j]);
    for i in 0..6 {
        let u = nalgebra::SVector::<f64, 6>::from_fn(|j, _| f64::from(u8::from(i == j)));
        let (got, voigt) = ((u.transpose() * cm * u)[0], (u.transpose() * bound * u)[0]);
        assert!(got > 0.98 * voigt, "component {i}: {got} against {voigt}");
    }
    // The static solve of the same network (without the terms of the
    // carried forces) is the twins' compliance within a few per cent, and
    // exactly above the affine bound: its fluctuations only relax.
    let st = c.static_elastic.as_ref().expect("a static tensor");
    assert!(c.static_vs_twins.unwrap() < 0.05, "{c:?}");
    let cs = nalgebra::SMatrix::<f64, 6, 6>::from_fn(|i, j| st.compliance[i][j]);
    assert!((cs - cs.transpose()).norm() < 1e-9 * cs.norm());
    for i in 0..6 {
        let u = nalgebra::SVector::<f64, 6>::from_fn(|j, _| f64::from(u8::from(i == j)));
        let (got, voigt) = ((u.transpose() * cs * u)[0], (u.transpose() * bound * u)[0]);
        assert!(
            got >= voigt * (1.0 - 1e-9),
            "static {i}: {got} against {voigt}"
        );
    }
    let text = std::fs::read_to_string(run.probe_csv("eta035")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), probe::space::header().join(","));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 9);
    let col = |name: &str| {
        probe::space::header()
            .iter()
            .position(|h| h == name)
            .unwrap()
    };
    for r in &rows {
        let v = |name: &str| r[col(name)].parse::<f64>().unwrap();
        for comp in probe::space::COMPONENTS {
            let (t, el, p) = (
                v(&format!("deps_{comp}")),
                v(&format!("deps_e_{comp}")),
                v(&format!("deps_p_{comp}")),
            );
            assert!((t - el - p).abs() <= 1e-12 * t.abs().max(1e-12));
        }
    }
    assert_eq!(scene::directions::runs_per_state(scene), 23);
}

/// The fit of a 3D run: the rule of its state, whose prediction of its own
/// probes is better than a coaxial rule's, the models side by side and a
/// report that shows them.
fn fitted_and_reported(run: &RunDir) {
    let fits: Vec<calib::space::SpaceFitRow> = read_json(&run.fits_json()).unwrap();
    assert_eq!(fits.len(), 1);
    let f = &fits[0];
    assert_eq!((f.state.as_str(), f.n), ("eta035", 9));
    let k1 = f.rule.mechanisms[0].k;
    assert!(k1 > 0.0 && k1.is_finite(), "{f:?}");
    let models: Vec<baselines::space::SpaceBaselineRow> = read_json(&run.baselines_json()).unwrap();
    assert_eq!(models.len(), 4);
    let in_sample = |m: &str| {
        models
            .iter()
            .find(|r| r.model == m)
            .and_then(|r| r.score)
            .and_then(|s| s.rms_all)
            .unwrap()
    };
    assert!(
        in_sample("non_coaxial") < in_sample("coaxial"),
        "{models:?}"
    );
    let md = std::fs::read_to_string(run.report_md()).unwrap();
    assert!(
        md.contains("## The flow rule") && md.contains("| eta035 | non_coaxial |"),
        "{md}"
    );
    assert!(run.root().join("report.html").exists());
    for fig in ["space-mechanism-eta035", "space-shear-eta035"] {
        assert!(md.contains(&format!("figures/{fig}.png")), "{md}");
        assert!(
            run.figures_dir().join(format!("{fig}.svg")).exists(),
            "{fig}"
        );
    }
}
