//! Fixtures shared by the cross-crate tests: small scenes and folder copies.
#![allow(dead_code)]

use scene::Scene;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The quick scene cut down for tests: `n` discs, the given stored ratios,
/// nine probe directions (the in-plane ring at θ = 0°, 90°, 180°, 270°, a
/// ring at 45° and the pole) and one doubled direction.
pub fn small_scene(name: &str, n: usize, ratios: &[f64]) -> Scene {
    let mut s = Scene::resolve("quick").unwrap();
    s.name = name.into();
    s.packing.n = n;
    s.loading.stored_ratios = ratios.to_vec();
    s.probes.rings = 2;
    s.probes.per_ring = 4;
    s.probes.homogeneity_directions = 1;
    s
}

/// Write `scene` as `<dir>/<name>.toml`.
pub fn write_scene(dir: &Path, scene: &Scene) -> PathBuf {
    let path = dir.join(format!("{}.toml", scene.name));
    std::fs::write(&path, scene.to_toml()).unwrap();
    path
}

/// Copy a folder tree.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &t);
        } else {
            std::fs::copy(e.path(), t).unwrap();
        }
    }
}

/// Run `f` on a rayon pool of `threads` threads.
pub fn on_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Run the `noncoax` binary with `args`.
pub fn noncoax(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_noncoax"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap()
}

/// The standard output of a command that must succeed.
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The standard error of a command that must fail.
pub fn failed(out: &Output) -> String {
    assert!(
        !out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Run (or resume) every probe of the run folder `run` and gather its
/// tables and self-checks: the probe stage on the run's set.
pub fn probe(run: &run_folder::RunDir) -> anyhow::Result<Vec<probe::probes::Checks>> {
    let set = study::RunSet::open(run.root())?;
    Ok(study::set::probe(&set)?.remove(0).1)
}

/// Whether `python3` can import `modules` (a comma-separated list). Where
/// it cannot, a test that needs them is skipped with a message saying what
/// was not run, except where `NONCOAX_REQUIRE_PYTHON` is set, as CI sets
/// it: there the missing packages fail the test (CI installs them, so
/// these tests are never skipped there).
pub fn python_can_import(modules: &str, install: &str, not_run: &str) -> bool {
    let ok = std::process::Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var_os("NONCOAX_REQUIRE_PYTHON").is_none(),
            "NONCOAX_REQUIRE_PYTHON is set but python3 cannot import {modules}: `{install}`"
        );
        eprintln!(
            "skipped: python3 cannot import {modules} (`{install}`), so {not_run} was not run"
        );
    }
    ok
}

/// The first ```python block of `docs/python.md` for which `pick` is true.
pub fn python_page_block(pick: impl Fn(&str) -> bool) -> String {
    let page = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("docs")
            .join("python.md"),
    )
    .unwrap();
    page.split("```python\n")
        .skip(1)
        .map(|b| &b[..b.find("```").expect("the block's end")])
        .find(|b| pick(b))
        .expect("a python block of docs/python.md")
        .to_owned()
}
