//! Export of stored states: the CSV and the LAMMPS data file are read back
//! and every disc checked against the checkpoint, on a stored state and on
//! the same packing mapped into a rotated, sheared and moving cell (the
//! triclinic case).

use dem_cell::Assembly;
use dem_core::{Mat2, Vec2};
use interchange::export::{self, Format};
use interchange::lammps::LammpsBox;
use run_folder::RunDir;
use scene::Scene;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

/// A prepared tiny run (no probes needed).
fn run() -> &'static RunDir {
    static R: OnceLock<RunDir> = OnceLock::new();
    R.get_or_init(|| {
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("export-tiny");
        let _ = std::fs::remove_dir_all(&root);
        let mut s = Scene::resolve("quick").unwrap();
        s.name = "tiny-export".into();
        s.packing.n = 200;
        s.loading.stored_ratios = vec![0.3];
        let file = root.with_extension("toml");
        std::fs::create_dir_all(&root).unwrap();
        std::fs::write(&file, s.to_toml()).unwrap();
        let loaded = scene::load_scene(file.to_str().unwrap()).unwrap();
        let run = RunDir::new(&root);
        study::stages::prepare(&loaded, &run).unwrap();
        run
    })
}

fn density(run: &RunDir) -> f64 {
    scene::run_scene(run).unwrap().scene.packing.density
}

/// The packing of `a` mapped by `g` (positions, cell), with fluctuation
/// velocities, spins and a velocity gradient set, so that every conversion
/// of the export has something to do.
fn moved(a: &Assembly, g: Mat2) -> Assembly {
    let mut b = a.clone();
    let d = &mut b.state.discs;
    for (i, x) in d.pos.iter_mut().enumerate() {
        // Unwrapped positions: shift some by a lattice vector first.
        let shift = a.cell.h.apply_image([(i % 3) as i32 - 1, (i % 2) as i32]);
        *x = g.apply(*x + shift);
    }
    for (i, v) in d.vel.iter_mut().enumerate() {
        *v = Vec2::new(1e-3 * (i as f64).sin(), -2e-3 * (i as f64 * 0.7).cos());
    }
    for (i, w) in d.spin.iter_mut().enumerate() {
        *w = 1e-2 * (i as f64 * 1.3).sin();
    }
    b.cell.h = g.mul_mat(&a.cell.h);
    b.cell.l = Mat2::new(1e-4, 3e-4, -2e-4, -5e-5);
    b
}

/// Rotation by `t` after a simple shear `γ` along x.
fn rotated_shear(t: f64, gamma: f64) -> Mat2 {
    let (s, c) = t.sin_cos();
    Mat2::new(c, -s, s, c).mul_mat(&Mat2::new(1.0, gamma, 0.0, 1.0))
}

/// Rows of the CSV export and its `# key: values` comment lines.
fn read_csv(text: &str) -> (BTreeMap<String, Vec<f64>>, Vec<Vec<f64>>) {
    let mut meta = BTreeMap::new();
    for line in text.lines().filter(|l| l.starts_with('#')) {
        if let Some((k, v)) = line[1..].split_once(':') {
            let nums: Option<Vec<f64>> = v.split_whitespace().map(|x| x.parse().ok()).collect();
            if let Some(nums) = nums.filter(|n| !n.is_empty()) {
                meta.insert(k.trim().to_owned(), nums);
            }
        }
    }
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    assert_eq!(
        r.headers().unwrap().iter().collect::<Vec<_>>(),
        [
            "id", "x", "y", "radius", "vx", "vy", "omega", "mass", "angle"
        ]
    );
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|c| c.parse().unwrap()).collect())
        .collect();
    (meta, rows)
}

fn check_csv(a: &Assembly, text: &str) {
    let (meta, rows) = read_csv(text);
    let d = &a.state.discs;
    let (ca, cb) = (a.cell.h.column(0), a.cell.h.column(1));
    assert_eq!(meta["cell vector a"], [ca.x, ca.y]);
    assert_eq!(meta["cell vector b"], [cb.x, cb.y]);
    let l = &a.cell.l;
    assert_eq!(
        meta["velocity gradient L (xx xy yx yy)"],
        [l.xx, l.xy, l.yx, l.yy]
    );
    assert_eq!(rows.len(), d.len());
    let inv = a.cell.h.inverse().unwrap();
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], i as f64);
        let x = Vec2::new(r[1], r[2]);
        // The same disc, wrapped into the cell.
        let s = inv.apply(x);
        let inside = |t: f64| (-1e-12..1.0 + 1e-12).contains(&t);
        assert!(inside(s.x) && inside(s.y), "disc {i}: {s:?}");
        let n = inv.apply(d.pos[i] - x);
        assert!((n.x - n.x.round()).abs() < 1e-9 && (n.y - n.y.round()).abs() < 1e-9);
        assert_eq!(x, a.cell.wrap(d.pos[i]));
        assert_eq!(r[3], d.radius[i]);
        let v = d.vel[i] + a.cell.l.apply(x);
        assert_eq!([r[4], r[5]], [v.x, v.y], "disc {i}");
        assert_eq!(r[6], d.spin[i]);
        assert_eq!(r[7], d.mass[i]);
        assert_eq!(r[8], d.angle[i]);
    }
}

/// A LAMMPS data file as LAMMPS reads it: header counts and box, and the
/// `Atoms` and `Velocities` sections.
struct Lammps {
    atoms: usize,
    atom_types: usize,
    bounds: BTreeMap<&'static str, [f64; 2]>,
    tilt: [f64; 3],
    rows: Vec<Vec<f64>>,
    vel: Vec<Vec<f64>>,
}

fn read_lammps(text: &str) -> Lammps {
    let mut l = Lammps {
        atoms: 0,
        atom_types: 0,
        bounds: BTreeMap::new(),
        tilt: [0.0; 3],
        rows: Vec::new(),
        vel: Vec::new(),
    };
    let mut section = "";
    // The first line is a title; `#` starts a comment anywhere.
    for raw in text.lines().skip(1) {
        let line = raw.split('#').next().unwrap().trim();
        if line.is_empty() {
            continue;
        }
        match line {
            "Atoms" => {
                assert_eq!(raw.trim(), "Atoms # sphere");
                section = "atoms";
                continue;
            }
            "Velocities" => {
                section = "velocities";
                continue;
            }
            _ => {}
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let nums =
            |k: usize| -> Vec<f64> { words[..k].iter().map(|w| w.parse().unwrap()).collect() };
        match section {
            "atoms" => l.rows.push(nums(words.len())),
            "velocities" => l.vel.push(nums(words.len())),
            _ => match &words[words.len().saturating_sub(2)..] {
                ["atom", "types"] => l.atom_types = words[0].parse().unwrap(),
                [_, "atoms"] => l.atoms = words[0].parse().unwrap(),
                ["xlo", "xhi"] | ["ylo", "yhi"] | ["zlo", "zhi"] => {
                    let key = match words[2] {
                        "xlo" => "x",
                        "ylo" => "y",
                        _ => "z",
                    };
                    let v = nums(2);
                    l.bounds.insert(key, [v[0], v[1]]);
                }
                ["xz", "yz"] => {
                    assert_eq!(words[3], "xy");
                    let v = nums(3);
                    l.tilt = [v[0], v[1], v[2]];
                }
                other => panic!("unexpected header line {other:?}"),
            },
        }
    }
    l
}

fn check_lammps(a: &Assembly, text: &str, rho: f64, triclinic: bool) {
    let l = read_lammps(text);
    let d = &a.state.discs;
    let n = d.len();
    assert_eq!(l.atoms, n);
    assert_eq!(l.atom_types, 1);
    assert_eq!(l.rows.len(), n);
    assert_eq!(l.vel.len(), n);
    assert_eq!(l.bounds["z"], [-0.5, 0.5]);
    let [x0, x1] = l.bounds["x"];
    let [y0, y1] = l.bounds["y"];
    let (lx, ly, xy) = (x1 - x0, y1 - y0, l.tilt[0]);
    assert_eq!(l.tilt[1..], [0.0, 0.0]);
    assert_eq!(xy != 0.0, triclinic);
    assert!(xy.abs() <= 0.5 * lx + 1e-12, "tilt {xy} of {lx}");
    // The box is the cell rotated so that its first edge lies along +x.
    let (ca, cb) = (a.cell.h.column(0), a.cell.h.column(1));
    let theta = ca.y.atan2(ca.x);
    let (s, c) = theta.sin_cos();
    let to_box = |v: Vec2| Vec2::new(c * v.x + s * v.y, -s * v.x + c * v.y);
    let from_box = |v: Vec2| Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y);
    let tol = 1e-9 * lx;
    let ra = to_box(ca);
    assert!((ra.x - lx).abs() < tol && ra.y.abs() < tol);
    let rb = to_box(cb);
    assert!((rb.y - ly).abs() < tol);
    let k = (rb.x - xy) / lx;
    assert!(
        (k - k.round()).abs() < 1e-9,
        "b is not a lattice vector of the box"
    );
    assert!((lx * ly - a.cell.area()).abs() < 1e-9 * a.cell.area());
    let cell_inv = a.cell.h.inverse().unwrap();
    for i in 0..n {
        let r = &l.rows[i];
        assert_eq!(r[0], (i + 1) as f64);
        assert_eq!(r[1], 1.0);
        let radius = 0.5 * r[2];
        assert_eq!(radius, d.radius[i]);
        let mass = r[3] * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        assert!(
            (mass - d.mass[i]).abs() < 1e-12 * d.mass[i],
            "disc {i}: mass"
        );
        assert!((mass - rho * std::f64::consts::PI * radius * radius).abs() < 1e-12 * mass);
        assert_eq!(r[6], 0.0);
        // Inside the box: reduced coordinates in [0, 1).
        let (px, py) = (r[4], r[5]);
        let sb = (py - y0) / ly;
        let sa = (px - x0 - sb * xy) / lx;
        let inside = |s: f64| (-1e-12..1.0 + 1e-12).contains(&s);
        assert!(
            inside(sa) && inside(sb),
            "disc {i} outside the box: {sa} {sb}"
        );
        // The same disc, up to a lattice vector.
        let x = from_box(Vec2::new(px, py));
        let m = cell_inv.apply(d.pos[i] - x);
        assert!(
            (m.x - m.x.round()).abs() < 1e-9 && (m.y - m.y.round()).abs() < 1e-9,
            "disc {i}: {m:?}"
        );
        let v = &l.vel[i];
        assert_eq!(v[0], (i + 1) as f64);
        let want = d.vel[i] + a.cell.l.apply(x);
        let got = from_box(Vec2::new(v[1], v[2]));
        let vs = want.norm().max(1e-300);
        assert!(
            (got - want).norm() <= 1e-9 * vs,
            "disc {i}: {got:?} vs {want:?}"
        );
        assert_eq!(v[3..6], [0.0, 0.0, 0.0]);
        assert_eq!(v[6], d.spin[i]);
    }
}

fn stored(run: &RunDir) -> Assembly {
    Assembly::load(&run.state("eta030")).unwrap()
}

#[test]
fn the_csv_export_reads_back_disc_by_disc() {
    let run = run();
    let a = stored(run);
    check_csv(&a, &interchange::csv::write(&a, "t", density(run)));
    let m = moved(&a, rotated_shear(0.7, 0.35));
    check_csv(&m, &interchange::csv::write(&m, "t", density(run)));
}

#[test]
fn the_lammps_export_reads_back_disc_by_disc() {
    let run = run();
    let rho = density(run);
    let a = stored(run);
    let ortho = a.cell.h.xy == 0.0 && a.cell.h.yx == 0.0;
    check_lammps(
        &a,
        &interchange::lammps::write(&a, "t", rho).unwrap(),
        rho,
        !ortho,
    );
    // A rotated, strongly sheared, moving cell: restricted triclinic form
    // with a reduced tilt.
    for (t, gamma) in [(0.7, 0.35), (-2.5, 1.4), (0.0, -0.8)] {
        let m = moved(&a, rotated_shear(t, gamma));
        let bx = LammpsBox::of(&m.cell.h).unwrap();
        assert!(bx.xy.abs() <= 0.5 * bx.lx + 1e-12);
        check_lammps(
            &m,
            &interchange::lammps::write(&m, "t", rho).unwrap(),
            rho,
            true,
        );
    }
}

#[test]
fn the_export_command_writes_both_formats() {
    let run = run();
    let a = stored(run);
    let exe = env!("CARGO_BIN_EXE_noncoax");
    let tmp = tempfile::tempdir().unwrap();
    for (format, name) in [("csv", "s.csv"), ("lammps", "s.data")] {
        let out = tmp.path().join(name);
        let status = Command::new(exe)
            .args([
                "export",
                run.root().to_str().unwrap(),
                "eta030",
                "--format",
                format,
                "--out",
            ])
            .arg(&out)
            .status()
            .unwrap();
        assert!(status.success());
        let text = std::fs::read_to_string(&out).unwrap();
        match format {
            "csv" => check_csv(&a, &text),
            _ => {
                let ortho = a.cell.h.xy == 0.0 && a.cell.h.yx == 0.0;
                check_lammps(&a, &text, density(run), !ortho);
            }
        }
    }
    // The default output path.
    let status = Command::new(exe)
        .args(["export", run.root().to_str().unwrap(), "iso"])
        .status()
        .unwrap();
    assert!(status.success());
    assert!(export::default_path(run, "iso", Format::Csv).exists());
    // An unknown state names the ones there are.
    let out = Command::new(exe)
        .args(["export", run.root().to_str().unwrap(), "eta099"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("eta099") && err.contains("iso, eta030"),
        "{err}"
    );
    assert!("xyz".parse::<Format>().is_err());
}

/// The YADE file of `a`, read back: every disc bit for bit, every pair in
/// contact at these positions with its spring force, and the stress and
/// unbalanced-force ratio recomputed from the file alone.
fn check_yade(a: &Assembly, y: &interchange::yade::YadeState, dense: bool) {
    let d = &a.state.discs;
    let yd = &y.discs;
    assert_eq!(yd.x.len(), d.len());
    for i in 0..d.len() {
        // Unwrapped positions: the contacts' images refer to them.
        assert_eq!((yd.x[i], yd.y[i]), (d.pos[i].x, d.pos[i].y), "disc {i}");
        assert_eq!(yd.radius[i], d.radius[i]);
        let v = d.vel[i] + a.cell.l.apply(d.pos[i]);
        assert_eq!((yd.vx[i], yd.vy[i]), (v.x, v.y), "velocity of disc {i}");
        assert_eq!(yd.omega[i], d.spin[i]);
        assert_eq!(yd.mass[i], d.mass[i]);
        assert_eq!(yd.inertia[i], d.inertia[i]);
    }
    let h = Mat2::new(y.cell[0][0], y.cell[0][1], y.cell[1][0], y.cell[1][1]);
    assert_eq!(h, a.cell.h);
    let l = &y.velocity_gradient;
    assert_eq!(Mat2::new(l[0][0], l[0][1], l[1][0], l[1][1]), a.cell.l);
    assert_eq!(y.dt, a.state.params.dt);
    assert_eq!(y.damping, a.state.params.damping);
    assert_eq!(y.young, a.state.params.law.young);
    // Every tracked pair that overlaps is in the file, and nothing else.
    let c = &a.state.contacts;
    let yc = &y.contacts;
    let mut expected = BTreeMap::new();
    for k in 0..c.len() {
        let p = c.pair(k);
        let l = c.branch(k, &d.pos, &a.cell.h);
        if d.radius[p.a as usize] + d.radius[p.b as usize] > l.norm() {
            expected.insert((p.a, p.b, p.image), p.ft);
        }
    }
    assert_eq!(yc.a.len(), expected.len());
    if dense {
        assert!(
            yc.a.len() > d.len(),
            "a dense state has more contacts than discs"
        );
    }
    let mut moment = Mat2::ZERO;
    let mut resultant = vec![Vec2::ZERO; d.len()];
    let mut fsum = 0.0;
    for k in 0..yc.a.len() {
        let (ia, ib) = (yc.a[k] as usize, yc.b[k] as usize);
        assert!(ia < ib);
        assert_eq!(
            expected[&(yc.a[k], yc.b[k], yc.image[k])],
            yc.tangential_force[k]
        );
        let xa = Vec2::new(yd.x[ia], yd.y[ia]);
        let xb = Vec2::new(yd.x[ib], yd.y[ib]) + h.apply_image(yc.image[k]);
        let br = xb - xa;
        let (ra, rb) = (yd.radius[ia], yd.radius[ib]);
        let overlap = ra + rb - br.norm();
        assert!(overlap > 0.0);
        assert!((yc.overlap[k] - overlap).abs() <= 1e-12 * (ra + rb));
        let kn = y.young * 2.0 * ra * rb / (ra + rb);
        assert!((yc.normal_force[k] - kn * yc.overlap[k]).abs() <= 1e-12 * yc.normal_force[k]);
        let n = br * (1.0 / br.norm());
        let f = n * yc.normal_force[k] + n.perp() * yc.tangential_force[k];
        moment += f.outer(br);
        resultant[ib] += f;
        resultant[ia] -= f;
        fsum += f.norm();
    }
    let area = h.det();
    let s = [
        -moment.xx / area,
        -moment.yy / area,
        -0.5 * (moment.xy + moment.yx) / area,
    ];
    let scale = s[0].abs().max(s[1].abs());
    for (got, want) in y.stress.iter().zip(s) {
        assert!((got - want).abs() <= 1e-12 * scale, "{got} against {want}");
    }
    let r: f64 = resultant.iter().map(|f| f.norm()).sum();
    let unbalanced = (r / d.len() as f64) / (fsum / yc.a.len() as f64);
    assert!((y.unbalanced - unbalanced).abs() <= 1e-9 * unbalanced);
}

#[test]
fn the_yade_export_reads_back_with_its_contacts_and_probe_plan() {
    let run = run();
    let a = stored(run);
    let text = interchange::yade::export(run, "eta030", true).unwrap();
    let y = interchange::yade::from_text(&text).unwrap();
    assert_eq!(y.state, "eta030");
    check_yade(&a, &y, true);
    // A state at rest: its contact forces at the stored positions carry the
    // servo's stress.
    let servo = a.servo.stress().unwrap();
    let p = servo.pressure();
    for (got, want) in y.stress.iter().zip([servo.xx, servo.yy, servo.xy]) {
        assert!((got - want).abs() < 1e-3 * p, "{got} against {want}");
    }
    assert!(
        y.unbalanced < 1e-3,
        "stored at equilibrium: {}",
        y.unbalanced
    );
    // The plan: every direction with its elastic twin, then the doubled
    // directions and the null probe, as the scene runs them.
    let scene = scene::run_scene(run).unwrap().scene;
    let dirs = scene::directions::selected(&scene.probes).len();
    let twins = y
        .probes
        .iter()
        .filter(|q| q.task.twin == probe::probes::Twin::Elastic)
        .count();
    assert_eq!(twins, dirs);
    let added = if scene.runs_twins() { 0 } else { dirs };
    assert_eq!(
        y.probes.len(),
        scene::directions::runs_per_state(&scene) + added
    );
    assert!(
        y.probes
            .iter()
            .all(|q| q.friction.is_some() == (q.task.twin == probe::probes::Twin::Total))
    );
    // The plan is what this engine's probe runs: same start, same target.
    let q = &y.probes[2];
    let r = probe::probes::run_task(&scene, run, &q.task).unwrap();
    assert_eq!(r.sigma0, q.sigma0);
    assert_eq!(r.target, q.target);
    assert_eq!(q.ramp_steps, scene.probes.ramp_steps);
    assert_eq!(q.file, q.task.file_name());
    // Sizes: each direction's target has the probe radius dσ/p.
    for q in y
        .probes
        .iter()
        .filter(|q| q.task.kind == probe::probes::Kind::Direction)
    {
        let t = plasticity::Sym2::new(q.target[0], q.target[1], q.target[2]);
        let s0 = plasticity::Sym2::new(q.sigma0[0], q.sigma0[1], q.sigma0[2]);
        let rel = plasticity::Mandel::from(t).norm() / (scene.probes.size * s0.pressure());
        assert!((rel - 1.0).abs() < 1e-12, "{}: {rel}", q.file);
    }
    // The same packing turned by 0.7 rad in a moving cell: every contact
    // kept, with images on a cell whose vectors are no longer axes.
    let mut m = a.clone();
    let g = rotated_shear(0.7, 0.0);
    for x in m.state.discs.pos.iter_mut() {
        *x = g.apply(*x);
    }
    m.cell.h = g.mul_mat(&a.cell.h);
    m.cell.l = Mat2::new(1e-4, 3e-4, -2e-4, -5e-5);
    let record = pipeline_record(run);
    let ym = interchange::yade::yade_state(&m, &scene, &record, "t", false).unwrap();
    check_yade(&m, &ym, true);
    assert_eq!(ym.contacts.a.len(), y.contacts.a.len());
    // Not a YADE state file.
    let bad = text.replacen("noncoax-yade", "other", 1);
    let err = interchange::yade::from_text(&bad).unwrap_err().to_string();
    assert!(err.contains("noncoax-yade"), "{err}");
}

fn pipeline_record(run: &RunDir) -> loading::StateRecord {
    let records: Vec<loading::StateRecord> = run.read_json(run_folder::File::States, &[]).unwrap();
    records.into_iter().find(|r| r.name == "eta030").unwrap()
}
