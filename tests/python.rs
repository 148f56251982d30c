//! The Python script of `docs/python.md`, run on a small study where
//! Python with pandas and matplotlib is installed (skipped with a message
//! otherwise, except where `NONCOAX_REQUIRE_PYTHON` is set, as CI sets it:
//! there a missing package fails the test).

use run_folder::RunDir;
use std::io::Write;
use std::process::{Command, Stdio};

use crate::common;

#[test]
fn the_python_page_redraws_the_k2_figure_from_a_run() {
    let code = common::python_page_block(|_| true);
    if !common::python_can_import(
        "tomllib, pandas, matplotlib",
        "pip install pandas matplotlib",
        "the script of docs/python.md",
    ) {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::small_scene("python", 300, &[0.3]);
    let run = RunDir::new(tmp.path().join("run"));
    loading::prepare(&scene, &run).unwrap();
    common::probe(&run).unwrap();
    let (fits, _) = study::stages::fit(&run).unwrap();
    let mut child = Command::new("python3")
        .args(["-", run.root().to_str().unwrap(), "eta030"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(code.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // It read K2·k̄ from fits.json and found the same slope in the table.
    let line = stdout.lines().next().unwrap();
    let numbers: Vec<f64> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .filter_map(|w| w.parse().ok())
        .collect();
    let k2 = fits[0].k2_kbar;
    assert!(numbers.len() >= 2, "{line}");
    let (from_fits, from_table) = (numbers[numbers.len() - 2], numbers[numbers.len() - 1]);
    assert!(
        (from_fits - k2).abs() <= 1e-5 * k2.abs(),
        "{line} against {k2}"
    );
    assert!(
        (from_table - k2).abs() <= 1e-5 * k2.abs(),
        "{line} against {k2}"
    );
    let png = std::fs::read(run.root().join("figures").join("k2-eta030-python.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "not a PNG");
}
