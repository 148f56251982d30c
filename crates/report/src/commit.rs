//! The committed form of a run's report (`noncoax report RUN --for-commit
//! DIR`): what others will want to compare against, small and free of the
//! run's binaries, in one step — the run folder's JSON, TOML and CSV files
//! (scene, states, loading curve, probe tables, elastic tensors, checks,
//! fits, baselines, the comparison, timings, rotation tables, an
//! ensemble's combined statistics), the tables, the figures as SVG,
//! `report.md` with its figures pointing at the SVGs and without links to
//! an ensemble's members (which are not committed), and its `report.html`.
//! Not copied: checkpoints and states (`*.bin`), the probe runs' own result
//! files, the PNGs, the VTK files, exports, Slurm files and the members of
//! an ensemble.

use anyhow::{Context, Result, bail};
use run_folder::RunDir;
use std::path::{Path, PathBuf};

/// Whether the file at `rel` (relative to the run folder) belongs to the
/// committed form, copied as it is (`report.md` and `report.html` are
/// written, not copied).
fn committed(rel: &Path) -> bool {
    let parts: Vec<&str> = rel.iter().filter_map(|p| p.to_str()).collect();
    let ext = rel.extension().and_then(|e| e.to_str());
    match parts.as_slice() {
        [name] => {
            matches!(ext, Some("json" | "toml" | "csv"))
                && !name.starts_with('.')
                && !name.ends_with(".tmp")
        }
        ["tables", _] => ext == Some("csv"),
        ["figures", _] => ext == Some("svg"),
        ["probes", _] => ext == Some("csv"),
        ["rotation", _] => matches!(ext, Some("csv" | "json")),
        _ => false,
    }
}

/// Whether a link of the report points at a file of the committed form.
fn kept(target: &str) -> bool {
    let path = target.split('#').next().unwrap_or("");
    target.contains("://")
        || target.starts_with('#')
        || target.starts_with("../")
        || path.is_empty()
        || matches!(path, "report.md" | "report.html")
        || committed(Path::new(path))
}

/// `report.md` as committed: its figures as SVG, and its links to files
/// the committed form leaves behind (VTK files, an ensemble's members)
/// reduced to their text, as code where the text is the path.
fn rewrite(md: &str) -> String {
    let md = md.replace(".png)", ".svg)");
    let mut out = String::with_capacity(md.len());
    let mut rest = md.as_str();
    while let Some(at) = rest.find("](") {
        let close = rest[at..].find(')').map_or(rest.len(), |c| at + c);
        let target = &rest[at + 2..close];
        let open = rest[..at].rfind('[');
        match open {
            Some(open) if !kept(target) && !rest[..open].ends_with('!') => {
                let text = &rest[open + 1..at];
                out.push_str(&rest[..open]);
                if text == target {
                    out.push('`');
                    out.push_str(text);
                    out.push('`');
                } else {
                    out.push_str(text);
                }
                rest = &rest[(close + 1).min(rest.len())..];
            }
            _ => {
                out.push_str(&rest[..at + 2]);
                rest = &rest[at + 2..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// Write the committed form of `run`'s report into `dir` (made, and
/// emptied of nothing: files of the same names are replaced). The run must
/// have its report (`noncoax report RUN`). Returns the files written.
pub fn write(run: &RunDir, dir: &Path) -> Result<Vec<PathBuf>> {
    let md_path = run.report_md();
    if !md_path.exists() {
        bail!(
            "{} has no report: run `noncoax report {}` first",
            run.root().display(),
            run.root().display()
        );
    }
    let mut written = Vec::new();
    let mut todo = vec![run.root().to_path_buf()];
    while let Some(d) = todo.pop() {
        let entries = std::fs::read_dir(&d).with_context(|| format!("reading {}", d.display()))?;
        for e in entries {
            let path = e?.path();
            let rel = path
                .strip_prefix(run.root())
                .expect("inside the run")
                .to_path_buf();
            if path.is_dir() {
                if matches!(
                    rel.to_str(),
                    Some("tables" | "figures" | "probes" | "rotation")
                ) {
                    todo.push(path);
                }
            } else if committed(&rel) {
                let to = dir.join(&rel);
                let bytes =
                    std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
                run_folder::write_atomic(&to, &bytes)?;
                written.push(to);
            }
        }
    }
    let md = std::fs::read_to_string(&md_path)
        .with_context(|| format!("reading {}", md_path.display()))?;
    let to = dir.join("report.md");
    run_folder::write_atomic(&to, rewrite(&md).as_bytes())?;
    written.push(crate::html::write(&to)?);
    written.push(to);
    written.sort();
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binaries_pngs_and_members_stay_behind() {
        for (rel, yes) in [
            ("fits.json", true),
            ("scene.toml", true),
            ("loading.csv", true),
            ("loading.bin", false),
            ("states/eta030.bin", false),
            ("probes/eta030.csv", true),
            ("probes/eta030/d0001-total.json", false),
            ("figures/k1-eta030.svg", true),
            ("figures/k1-eta030.png", false),
            ("tables/fits.csv", true),
            ("vtk/eta030-discs.vtu", false),
            ("rotation/eta030.csv", true),
            ("rotation/eta030.bin", false),
            ("rotation/done.json", true),
            ("seeds/1/fits.json", false),
            ("slurm/tasks.json", false),
        ] {
            assert_eq!(committed(Path::new(rel)), yes, "{rel}");
        }
    }

    #[test]
    fn the_markdown_points_at_the_svgs_and_not_at_the_members() {
        let md = "![K1](figures/k1.png)\n\n*K1* ([SVG](figures/k1.svg))\n\n| seed | report |\n|---|---|\n| 1 | [seed 1](seeds/1/report.md) |\n\n- [vtk/a.vtu](vtk/a.vtu), [fits](fits.json), [see](https://example.org/x)\n";
        let out = rewrite(md);
        assert!(out.contains("![K1](figures/k1.svg)"), "{out}");
        assert!(out.contains("([SVG](figures/k1.svg))"), "{out}");
        assert!(out.contains("| 1 | seed 1 |"), "{out}");
        assert!(!out.contains("seeds/"), "{out}");
        assert!(
            out.contains("- `vtk/a.vtu`, [fits](fits.json), [see](https://example.org/x)"),
            "{out}"
        );
    }
}
