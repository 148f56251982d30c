//! The plan of a sweep of the accuracy knobs (`noncoax tradeoff`): a base
//! scene, the settings that change some of its values, and the seeds each
//! is run on.
//!
//! A plan is TOML:
//!
//! ```toml
//! base = "quick"            # scene to vary: embedded name or file
//! seeds = [1, 2, 3]
//! reference = "reference"   # the most accurate setting
//! [[setting]]
//! name = "n1000"
//! set = { "packing.n" = 1000 }
//! [[setting]]
//! name = "n8000"
//! set = { "packing.n" = 8000 }
//! seeds = [1, 2]            # fewer seeds where a setting costs more
//! ```

use crate::Scene;
use anyhow::{Context, Result, bail};
use serde::Deserialize;

/// The embedded default plan.
pub const DEFAULT_PLAN: &str = include_str!("../../../data/tradeoff/default.toml");
/// A sweep.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// The scene the settings change.
    pub base: String,
    /// Seeds of the packing, one run per seed and setting.
    pub seeds: Vec<u64>,
    /// Name of the most accurate setting, the reference of the distances.
    pub reference: String,
    /// The settings.
    pub setting: Vec<Setting>,
    /// What the settings' `x` values are, where they vary one quantity (then
    /// the per-state table is also drawn against it, on a log scale).
    #[serde(default)]
    pub x_label: Option<String>,
    /// Run folders already prepared, by seed (`prepared = { 1 = "runs/paper" }`):
    /// a setting whose states those would equal (same packing, loading and
    /// seed) probes them instead of preparing its own.
    #[serde(default)]
    pub prepared: std::collections::BTreeMap<String, std::path::PathBuf>,
}
/// One setting: a name and scene values to change (dotted keys).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setting {
    /// Name (also the folder of its runs).
    pub name: String,
    /// Scene values, by dotted key (`"probes.size" = 3e-3`).
    #[serde(default)]
    pub set: toml::Table,
    /// The value of the plan's `x_label` quantity at this setting.
    #[serde(default)]
    pub x: Option<f64>,
    /// The line this setting belongs to in the convergence figure, where a
    /// plan varies `x` along several lines (e.g. two ramp shapes).
    #[serde(default)]
    pub series: Option<String>,
    /// Seeds of this setting, where they differ from the plan's (fewer for
    /// a costly setting); paired distances use the seeds it shares with
    /// the reference.
    #[serde(default)]
    pub seeds: Option<Vec<u64>>,
}
impl Plan {
    /// The plan in `path`, or the embedded [`DEFAULT_PLAN`] without one.
    pub fn read(path: Option<&std::path::Path>) -> anyhow::Result<Plan> {
        match path {
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| anyhow::anyhow!("reading {}: {e}", p.display()))?;
                Plan::from_toml(&text, &p.display().to_string())
            }
            None => Plan::from_toml(DEFAULT_PLAN, "(embedded)"),
        }
    }

    /// Parse and check a plan.
    pub fn from_toml(text: &str, origin: &str) -> Result<Plan> {
        let plan: Plan = toml::from_str(text).map_err(|e| anyhow::anyhow!("plan {origin}: {e}"))?;
        if plan.seeds.is_empty() {
            bail!("plan {origin}: `seeds` is empty");
        }
        if plan.setting.is_empty() {
            bail!("plan {origin}: no [[setting]]");
        }
        for (i, s) in plan.setting.iter().enumerate() {
            if s.name.is_empty() || s.name.contains(['/', '\\', '.']) {
                bail!(
                    "plan {origin}: setting {i} has an unusable name {:?}",
                    s.name
                );
            }
            if plan.setting[..i].iter().any(|o| o.name == s.name) {
                bail!("plan {origin}: setting name {:?} appears twice", s.name);
            }
            if s.seeds.as_ref().is_some_and(|v| v.is_empty()) {
                bail!("plan {origin}: setting {:?} has an empty `seeds`", s.name);
            }
        }
        for seed in plan.prepared.keys() {
            if !seed.parse::<u64>().is_ok_and(|s| plan.seeds.contains(&s)) {
                bail!("plan {origin}: `prepared` names {seed:?}, which is not one of the seeds");
            }
        }
        if !plan.setting.iter().any(|s| s.name == plan.reference) {
            bail!(
                "plan {origin}: reference {:?} is not one of the settings",
                plan.reference
            );
        }
        Ok(plan)
    }

    /// The seeds `setting` runs: its own, or the plan's.
    pub fn seeds_of<'a>(&'a self, setting: &'a Setting) -> &'a [u64] {
        setting.seeds.as_deref().unwrap_or(&self.seeds)
    }

    /// The scene of `setting` with `seed`, validated.
    pub fn scene(&self, setting: &Setting, seed: u64) -> Result<Scene> {
        let base = Scene::resolve(&self.base)?;
        let mut doc: toml::Table = base.to_toml().parse().expect("a scene's own TOML parses");
        for (key, value) in &setting.set {
            set_dotted(&mut doc, key, value.clone())
                .with_context(|| format!("setting {:?}", setting.name))?;
        }
        doc.insert("seed".into(), toml::Value::Integer(seed as i64));
        doc.remove("seeds");
        doc.insert(
            "name".into(),
            toml::Value::String(format!("{}-s{seed}", setting.name)),
        );
        let text = toml::to_string(&doc).expect("a table serialises");
        Scene::from_toml(&text, &format!("setting {:?} of the plan", setting.name))
            .map_err(Into::into)
    }
}
fn set_dotted(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<()> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().expect("split gives one part");
    let mut t = doc;
    for p in parts {
        t = t
            .entry(p.to_owned())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .with_context(|| format!("`{key}`: `{p}` is not a table"))?;
    }
    t.insert(last.to_owned(), value);
    Ok(())
}
