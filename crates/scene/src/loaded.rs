//! The loaded scene: a scene with its fit options checked once
//! ([`Loaded`]), from an embedded name, a file, TOML text or a run folder.
//! Every stage, the sweeps and the report read scenes through it; the
//! scene listings of `noncoax scene` are built from it.

use crate::Scene;
use anyhow::{Context, Result, bail};
use calib::FitOptions;
use run_folder::RunDir;

/// A scene with its fit options checked.
#[derive(Clone)]
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// Its calibration options.
    pub fit: FitOptions,
}

impl Loaded {
    /// A checked scene with its `[fit]` table checked (`origin` names it
    /// in errors).
    pub fn new(scene: Scene, origin: &str) -> Result<Loaded> {
        let fit = fit_options(&scene, origin)?;
        Ok(Loaded { scene, fit })
    }
}

/// Resolve a scene (embedded name or file) and check its `[fit]` table.
pub fn load_scene(name_or_path: &str) -> Result<Loaded> {
    Loaded::new(Scene::resolve(name_or_path)?, name_or_path)
}

/// A scene from TOML text (`origin` names it in errors), its `[fit]` table
/// checked.
pub fn load_scene_text(text: &str, origin: &str) -> Result<Loaded> {
    Loaded::new(Scene::from_toml(text, origin)?, origin)
}

fn fit_options(scene: &Scene, origin: &str) -> Result<FitOptions> {
    let opts: FitOptions = toml::Value::Table(scene.fit.clone())
        .try_into()
        .map_err(|e| anyhow::anyhow!("scene {origin}: invalid [fit] table: {e}"))?;
    opts.validate()
        .map_err(|e| anyhow::anyhow!("scene {origin}: invalid [fit]: {e}"))?;
    Ok(opts)
}

/// The scene a run folder was made with.
pub fn run_scene(run: &RunDir) -> Result<Loaded> {
    let path = run.scene();
    if !path.exists() {
        bail!(
            "{} is not a run folder (no scene.toml): run `noncoax prepare` or `noncoax study` first",
            run.root().display()
        );
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    load_scene_text(&text, &path.display().to_string())
}

/// A loaded scene as one table: every key with its value, the `[fit]`
/// options with their defaults filled in.
pub fn scene_table(loaded: &Loaded) -> Result<toml::Table> {
    let mut table = loaded.scene.to_listed_table();
    let fit = toml::Table::try_from(&loaded.fit).context("writing the [fit] options")?;
    table.insert("fit".into(), toml::Value::Table(fit));
    Ok(table)
}

/// A scene (embedded name or file) as TOML with every key, each after a
/// comment with its meaning, unit and accepted values (`noncoax scene
/// --print`). An embedded scene's own opening comment comes first.
pub fn scene_listing(name_or_path: &str) -> Result<String> {
    let loaded = load_scene(name_or_path)?;
    let mut header: Vec<String> = Scene::embedded_text(name_or_path)
        .map(|text| {
            text.lines()
                .take_while(|l| l.starts_with('#'))
                .map(|l| l.trim_start_matches('#').trim().to_owned())
                .collect()
        })
        .unwrap_or_default();
    if !header.is_empty() {
        header.push(String::new());
    }
    header.push(format!(
        "The scene `{}` with every key: its value here, the default where the scene sets none.",
        loaded.scene.name
    ));
    header.push("Each key's meaning, unit and accepted values: docs/scene.md.".into());
    Ok(crate::keys::documented(&scene_table(&loaded)?, &header))
}

/// The embedded scenes, one line each: name, discs, directions, stored
/// states, probe runs, and the scene's own first comment (`noncoax scene
/// --list`).
pub fn scene_list() -> Result<String> {
    let mut out = String::new();
    for (name, text) in crate::EMBEDDED {
        let scene = Scene::resolve(name)?;
        let states = if scene.has_probes() {
            if scene.probes.states.is_empty() {
                scene.loading.stored_ratios.len()
            } else {
                scene.probes.states.len()
            }
        } else {
            0
        };
        let about = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix('#'))
            .map(str::trim)
            .unwrap_or("");
        out.push_str(&format!(
            "{name:<9} {} {}, {} directions, {} states, {} probe runs  {about}\n",
            scene.packing.n,
            if scene.is_3d() { "spheres" } else { "discs" },
            crate::directions::selected_indices(&scene).len(),
            states,
            states * crate::directions::runs_per_state(&scene),
        ));
    }
    Ok(out)
}

/// The page `docs/scene.md`, from the table of keys and the embedded
/// scenes (`noncoax scene --markdown`).
pub fn scene_reference() -> Result<String> {
    let default_scene = Loaded {
        scene: Scene::from_toml("name = \"default-values\"\n", "(defaults)")?,
        fit: FitOptions::default(),
    };
    let mut defaults = scene_table(&default_scene)?;
    defaults.remove("name");
    let scenes = crate::EMBEDDED
        .iter()
        .map(|(name, _)| Ok((*name, scene_table(&load_scene(name)?)?)))
        .collect::<Result<Vec<_>>>()?;
    Ok(crate::keys::reference(&defaults, &scenes))
}
