//! `docs/tutorial.md` as a user runs it: every shell block from its first
//! study on, in order, in an empty folder with the binary on the `PATH`;
//! then the page's statements about the results, against the files the
//! commands wrote.

use std::path::{Path, PathBuf};
use std::process::Command;

fn page() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/tutorial.md")).unwrap()
}

/// The page's ```sh blocks, in order, with the line each starts on.
fn shell_blocks(text: &str) -> Vec<(usize, String)> {
    let mut blocks = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        match (&mut current, line.trim_start()) {
            (None, "```sh") => current = Some((i + 1, String::new())),
            (Some(_), "```") => blocks.push(current.take().unwrap()),
            (Some((_, body)), _) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, _) => {}
        }
    }
    assert!(current.is_none(), "an unclosed ```sh block");
    blocks
}

fn json(path: PathBuf) -> serde_json::Value {
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn the_tutorial_runs_as_written_and_says_what_it_gives() {
    let text = page();
    let blocks = shell_blocks(&text);
    // The install command is the one block not run: it would install.
    assert!(
        blocks[0].1.starts_with("cargo install --path ."),
        "{:?}",
        blocks[0]
    );
    let blocks = &blocks[1..];
    assert!(blocks.len() >= 3, "{blocks:?}");
    let dir = tempfile::tempdir().unwrap();
    let bin = Path::new(env!("CARGO_BIN_EXE_noncoax")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for (line, body) in blocks {
        assert!(
            body.lines().all(|l| !l.starts_with("cargo ")),
            "docs/tutorial.md:{line}: the blocks run must use the binary"
        );
        let out = Command::new("bash")
            .args(["-euo", "pipefail", "-c", body])
            .current_dir(dir.path())
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "docs/tutorial.md:{line} failed:\n{body}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let runs = dir.path().join("runs");

    // Section 1: K1 grows steeply with η.
    let fits = json(runs.join("quick/fits.json"));
    let k1: Vec<f64> = fits
        .as_array()
        .unwrap()
        .iter()
        .map(|f| num(&f["k1_kbar"]))
        .collect();
    assert_eq!(k1.len(), 3);
    assert!(
        k1[0] < k1[1] && k1[1] < k1[2] && k1[2] > 5.0 * k1[0],
        "{k1:?}"
    );
    for f in ["report.md", "figures/loading.png", "figures/k1-eta030.png"] {
        assert!(runs.join("quick").join(f).exists(), "{f}");
    }

    // Section 3: the shorter ramp leaves the elastic strains and raises the
    // plastic ones and K1, by several per cent, most at η = 0.40.
    let cmp = json(runs.join("quick-vs-short/comparison.json"));
    let states = cmp["states"].as_array().unwrap();
    assert_eq!(states.len(), 3);
    for s in states {
        let name = s["state"].as_str().unwrap();
        assert!(
            num(&s["elastic"]["relative_rms"]) < 0.02,
            "{name}: {}",
            s["elastic"]
        );
        assert!(
            num(&s["plastic"]["slope"]) > 1.02,
            "{name}: {}",
            s["plastic"]
        );
        assert!(num(&s["k1_ratio"]) > 1.02, "{name}: {}", s["k1_ratio"]);
    }
    let k1_ratio: Vec<f64> = states.iter().map(|s| num(&s["k1_ratio"])).collect();
    let total_rms: Vec<f64> = states
        .iter()
        .map(|s| num(&s["total"]["relative_rms"]))
        .collect();
    assert!(
        k1_ratio[2] > k1_ratio[0] && k1_ratio[2] > k1_ratio[1],
        "{k1_ratio:?}"
    );
    assert!(
        total_rms[2] > total_rms[0] && total_rms[2] > total_rms[1],
        "{total_rms:?}"
    );

    // Section 4: the error falls as the ramp grows, paired.
    let mut table = csv::Reader::from_path(runs.join("ramp/tradeoff.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = table.records().map(Result::unwrap).collect();
    let headers = table.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let error: Vec<(String, f64)> = rows
        .iter()
        .map(|r| {
            (
                r[col("setting")].to_owned(),
                r[col("error")].parse().unwrap(),
            )
        })
        .collect();
    let names: Vec<&str> = error.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["ramp100", "ramp400", "ramp1500"]);
    assert!(rows.iter().all(|r| &r[col("paired")] == "true"));
    assert!(
        error[0].1 > error[1].1 && error[1].1 > error[2].1,
        "{error:?}"
    );
    assert_eq!(error[2].1, 0.0, "the reference against itself");
    assert!(runs.join("ramp/convergence.png").exists());
}
