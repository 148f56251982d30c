//! Seed ensembles: one scene studied on several packings (seeds), and the
//! packing-to-packing scatter of every fitted parameter and state measure.
//!
//! ```text
//! RUN/ensemble.toml        the scene as run, its `seeds` the ensemble's
//! RUN/seeds/<seed>/        one ordinary run folder per seed (the scene with
//!                          `seed` replaced), resumable on its own
//! RUN/ensemble.json        per state: mean, standard deviation and standard
//!                          error over seeds of every parameter and measure,
//!                          beside each seed's value; the fits that failed
//! RUN/report.md            the ensemble's report (RUN/tables/, RUN/figures/)
//! RUN/timings.json         wall time of the ensemble's stages
//! RUN/slurm/               the job array over every seed's probes
//! ```
//!
//! The stages run over the seeds as over the members of any run set
//! ([`crate::set`]). Each member is the run folder a study of that seed
//! alone would make, with the same bytes, so an ensemble resumes (and grows
//! by seeds) like a study.

use crate::set::{Member, RunSet};
use anyhow::{Context, Result, bail};
use results::ensemble::{EnsembleResult, SeedData, aggregate};
use run_folder::RunDir;
use run_folder::write_atomic;
use scene::Scene;
use scene::{Loaded, load_scene_text};
use std::path::{Path, PathBuf};

/// The file that makes a folder an ensemble root.
pub const ENSEMBLE_TOML: &str = "ensemble.toml";

/// True when `root` holds an ensemble (`RUN/ensemble.toml`).
pub fn is_root(root: &Path) -> bool {
    RunDir::new(root).ensemble_scene().exists()
}

/// The seeds of `--seeds`: a count `N` (seeds 1 to N) or a comma-separated
/// list (`1,4,7`).
pub fn parse_seeds(text: &str) -> Result<Vec<u64>> {
    let t = text.trim();
    let bad = |w: &str| {
        anyhow::anyhow!(
            "--seeds {text}: `{w}` is not a seed (give a count N for seeds 1 to N, or a list such as 1,4,7 of integers ≥ 0)"
        )
    };
    if !t.contains(',') {
        let n: u64 = t.parse().map_err(|_| bad(t))?;
        if n == 0 {
            bail!("--seeds 0: an ensemble needs at least one seed");
        }
        return Ok((1..=n).collect());
    }
    let mut seeds = Vec::new();
    for w in t.split(',').map(str::trim) {
        let s: u64 = w.parse().map_err(|_| bad(w))?;
        if seeds.contains(&s) {
            bail!("--seeds {text}: seed {s} appears twice");
        }
        seeds.push(s);
    }
    Ok(seeds)
}

/// The seeds a command runs: those of `--seeds` where given, else the
/// scene's `seeds`; `None` for a single study.
pub fn seeds_of(scene: &Scene, flag: Option<&str>) -> Result<Option<Vec<u64>>> {
    match flag {
        Some(f) => parse_seeds(f).map(Some),
        None if scene.seeds.is_empty() => Ok(None),
        None => Ok(Some(scene.seeds.clone())),
    }
}

/// The scene of one member: `scene` with `seed` replaced and no `seeds`.
pub fn seed_scene(scene: &Scene, seed: u64) -> Scene {
    let mut s = scene.clone();
    s.seed = seed;
    s.seeds.clear();
    s
}

/// An ensemble: the scene, its seeds and its root folder.
pub struct Ensemble {
    /// The root folder.
    pub root: RunDir,
    /// The scene, `seeds` holding the ensemble's seeds.
    pub loaded: Loaded,
}

/// `RUN/seeds/<seed>`.
pub fn member_dir(root: &Path, seed: u64) -> PathBuf {
    RunDir::new(root).seed_run(seed).root().to_owned()
}

impl Ensemble {
    /// Set up (or reopen, to resume or to add seeds) the ensemble of
    /// `loaded` over `seeds` in `root`: writes `RUN/ensemble.toml`. A root
    /// that holds a single run, or an ensemble of another scene, is refused.
    pub fn create(loaded: &Loaded, seeds: &[u64], root: &Path) -> Result<Ensemble> {
        if seeds.is_empty() {
            bail!("an ensemble needs at least one seed");
        }
        let run = RunDir::new(root);
        if run.scene().exists() {
            bail!(
                "{} holds a single run (scene.toml), not an ensemble: choose another output folder for the ensemble",
                root.display()
            );
        }
        let mut scene = loaded.scene.clone();
        scene.seeds = seeds.to_vec();
        scene
            .validate("--seeds")
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let path = RunDir::new(root).ensemble_scene();
        if path.exists() {
            let old = Ensemble::open(root)?;
            let (a, b) = (
                seed_scene(&old.loaded.scene, 0),
                seed_scene(&loaded.scene, 0),
            );
            if a != b {
                let detail = a
                    .to_toml()
                    .lines()
                    .zip(b.to_toml().lines())
                    .find(|(x, y)| x != y)
                    .map(|(x, y)| format!("`{x}` there, `{y}` here"))
                    .unwrap_or_else(|| "they differ".into());
                bail!(
                    "{} holds an ensemble of a different scene ({detail}); choose another output folder or remove it",
                    path.display()
                );
            }
        }
        std::fs::create_dir_all(root).with_context(|| format!("creating {}", root.display()))?;
        write_atomic(&path, scene.to_toml().as_bytes())?;
        Ensemble::open(root)
    }

    /// The ensemble in `root` (from `RUN/ensemble.toml`).
    pub fn open(root: &Path) -> Result<Ensemble> {
        let path = RunDir::new(root).ensemble_scene();
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "reading {}: run `noncoax study SCENE --seeds …` or `noncoax prepare SCENE --seeds …` first",
                path.display()
            )
        })?;
        let loaded = load_scene_text(&text, &path.display().to_string())?;
        if loaded.scene.seeds.is_empty() {
            bail!("{}: `seeds` is empty", path.display());
        }
        Ok(Ensemble {
            root: RunDir::new(root),
            loaded,
        })
    }

    /// The seeds, in the order given.
    pub fn seeds(&self) -> &[u64] {
        &self.loaded.scene.seeds
    }

    /// Every member, in the order of the seeds.
    pub fn members(&self) -> Vec<Member> {
        self.seeds()
            .iter()
            .map(|&seed| Member {
                seed,
                run: RunDir::new(member_dir(self.root.root(), seed)),
                loaded: Loaded {
                    scene: seed_scene(&self.loaded.scene, seed),
                    fit: self.loaded.fit.clone(),
                },
            })
            .collect()
    }
}

/// Read every member of a set and combine them.
pub fn aggregate_set(set: &RunSet) -> Result<EnsembleResult> {
    let data = set
        .members
        .iter()
        .map(|m| SeedData::load(m.seed, &m.run))
        .collect::<Result<Vec<_>>>()?;
    Ok(aggregate(
        &set.loaded.scene.name,
        set.loaded.scene.packing.n,
        &data,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_a_count_or_a_list() {
        assert_eq!(parse_seeds("5").unwrap(), [1, 2, 3, 4, 5]);
        assert_eq!(parse_seeds("1,4,7").unwrap(), [1, 4, 7]);
        assert_eq!(parse_seeds(" 3, 0 ").unwrap(), [3, 0]);
        for (bad, says) in [
            ("0", "at least one seed"),
            ("x", "`x` is not a seed"),
            ("1,-2", "`-2` is not a seed"),
            ("1,,2", "`` is not a seed"),
            ("2,2", "seed 2 appears twice"),
        ] {
            let e = parse_seeds(bad).unwrap_err().to_string();
            assert!(e.contains("--seeds") && e.contains(says), "{bad}: {e}");
        }
    }
}
