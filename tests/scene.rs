//! The scene reference: the table of keys against the code, the listing of
//! `noncoax scene --print`, `docs/scene.md`, and where a bad value is
//! reported.

use scene::keys::{self, KEYS};
use std::path::Path;
use std::process::Command;

fn noncoax(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_noncoax"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap()
}

#[test]
fn the_scene_reference_page_is_the_output_of_the_code() {
    let page = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene.md"))
        .unwrap();
    let generated = scene::loaded::scene_reference().unwrap();
    assert!(
        page == generated,
        "docs/scene.md is out of date: regenerate it with `cargo run --release -- scene --markdown > docs/scene.md`"
    );
    // Every key is on the page, with its default.
    for k in KEYS {
        let (_, name) = k.split();
        assert!(
            page.contains(&format!("| `{name}` | {} |", k.meaning)),
            "{}",
            k.path
        );
    }
    assert!(page.contains("| `bootstrap` |") && page.contains("| `200` |"));
}

#[test]
fn the_fit_keys_of_the_table_are_the_fitting_options() {
    let fields = keys::field_paths::<calib::FitOptions>().unwrap();
    let listed: Vec<&str> = KEYS
        .iter()
        .filter_map(|k| k.path.strip_prefix("fit."))
        .collect();
    assert_eq!(
        listed, fields,
        "the fit.* entries of keys::KEYS must be the fields of calib::FitOptions, in order"
    );
    // Each default passes the table's range, and a value the table refuses,
    // the fitting stage refuses too.
    let defaults = toml::Table::try_from(calib::FitOptions::default()).unwrap();
    for name in &fields {
        let k = keys::find(&format!("fit.{name}")).unwrap();
        k.range.check(&defaults[name.as_str()]).unwrap();
    }
    for (text, field) in [
        ("confidence = 1.0", "fit.confidence"),
        ("max_iterations = 0", "fit.max_iterations"),
        ("bootstrap = -3", "fit.bootstrap"),
        ("use_unconverged = 1", "fit.use_unconverged"),
    ] {
        let scene = format!("name = \"x\"\n[fit]\n{text}\n");
        let err = format!(
            "{:#}",
            scene::load_scene_text(&scene, "f.toml").err().unwrap()
        );
        assert!(
            err.contains(&format!("`{field}`")) && err.contains("line 3, column"),
            "{text}: {err}"
        );
        let value = text.split(" = ").nth(1).unwrap();
        assert!(err.ends_with(&format!("got {value}")), "{err}");
    }
}

#[test]
fn the_listing_of_every_scene_reads_back_to_the_same_scene_and_fit_options() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("mine.toml");
    std::fs::write(&file, "name = \"mine\"\n[fit]\nbootstrap = 17\n").unwrap();
    let file = file.to_str().unwrap().to_owned();
    for name in ["quick", "default", "paper", "quick3d", file.as_str()] {
        let loaded = scene::load_scene(name).unwrap();
        let text = scene::loaded::scene_listing(name).unwrap();
        let again = scene::load_scene_text(&text, "listing").unwrap();
        assert_eq!(again.fit, loaded.fit, "{name}");
        let mut scene = again.scene.clone();
        scene.fit = loaded.scene.fit.clone();
        assert_eq!(scene, loaded.scene, "{name}");
        // Every key of the table is printed, after its comment.
        for k in KEYS {
            if scene::SPACE_ONLY.contains(&k.path) && !loaded.scene.is_3d() {
                // A key of 3D scenes only.
                continue;
            }
            let (section, key) = k.split();
            let head = if section.is_empty() {
                0
            } else {
                text.find(&format!("\n[{section}]\n"))
                    .unwrap_or_else(|| panic!("{name}: no [{section}]"))
            };
            let at = head
                + text[head..]
                    .find(&format!("\n{key} = "))
                    .unwrap_or_else(|| panic!("{name}: {} not printed", k.path));
            let comment = text[..at].rsplit('\n').next().unwrap();
            assert!(
                comment.starts_with("# ") && comment.contains(&k.meaning.replace('`', "")),
                "{name}: {}: {comment}",
                k.path
            );
        }
    }
    assert!(
        scene::loaded::scene_listing("default")
            .unwrap()
            .contains("\nbootstrap = 200\n")
    );
    assert!(
        scene::loaded::scene_listing(&file)
            .unwrap()
            .contains("\nbootstrap = 17\n")
    );
    // The command prints the same text.
    let out = noncoax(&["scene", "--print", "quick"]);
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        scene::loaded::scene_listing("quick").unwrap()
    );
}

#[test]
fn the_list_of_scenes_counts_what_each_would_run() {
    let out = noncoax(&["scene", "--list"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for (name, _) in scene::EMBEDDED {
        let scene = scene::Scene::resolve(name).unwrap();
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(*name))
            .unwrap_or_else(|| panic!("{name} not listed: {text}"));
        // The probe runs of the stored states, as the probe stage lists
        // them.
        let records: Vec<loading::StateRecord> = scene
            .state_names()
            .into_iter()
            .map(|n| {
                serde_json::from_value(serde_json::json!({
                    "name": n, "eta": 0.1, "p": 1.0, "q": 0.1, "sigma": [-0.9, -1.1, 0.0],
                    "porosity": 0.2, "coordination": 4.0, "coordination_no_rattlers": 4.0,
                    "anisotropy": 0.0, "unbalanced": 0.0, "steps": 1, "converged": true,
                    "step": 1, "axial_strain": 0.0, "kbar": 1.0
                }))
                .unwrap()
            })
            .collect();
        let refs: Vec<&loading::StateRecord> = records.iter().collect();
        let runs = probe::probes::tasks(&scene, &refs).len();
        assert!(
            line.contains(&format!(
                " {} {}, ",
                scene.packing.n,
                if scene.is_3d() { "spheres" } else { "discs" }
            )) && line.contains(&format!(" {runs} probe runs")),
            "{line}"
        );
    }
}

#[test]
fn a_bad_value_is_reported_at_its_line_and_column_as_written() {
    let text = "name = \"x\"\n\n[friction]\nshearing = 0.5\ncompaction = -1e-308\n";
    let err = format!(
        "{:#}",
        scene::load_scene_text(text, "my.toml").err().unwrap()
    );
    assert!(
        err.contains("my.toml (line 5, column 14)")
            && err.contains("`friction.compaction`")
            && err.ends_with("got -1e-308"),
        "{err}"
    );
    assert!(!err.contains("Value("), "{err}");
    // A default checked against a value the file sets points at that value.
    let text = "name = \"x\"\n[probes]\nsize = 1e-5\nunbalanced_tol = 1e-7\n";
    let err = format!(
        "{:#}",
        scene::load_scene_text(text, "my.toml").err().unwrap()
    );
    assert!(
        err.contains("(line 3, column 8)")
            && err.contains("`probes.stress_tol`")
            && err.ends_with("got 2e-4 (the default)"),
        "{err}"
    );
    // A typo'd key and a value of the wrong type: the parser's place.
    for (text, at) in [
        (
            "name = \"x\"\n[packing]\nn = 10\ndensty = 2.0\n",
            "(line 4, column 1)",
        ),
        (
            "name = \"x\"\n[packing]\nn = \"many\"\n",
            "(line 3, column 5)",
        ),
        (
            "name = \"x\"\n[fit]\nbootstrapp = 3\n",
            "(line 3, column 1)",
        ),
    ] {
        let err = format!(
            "{:#}",
            scene::load_scene_text(text, "my.toml").err().unwrap()
        );
        assert!(err.contains(&format!("my.toml {at}")), "{text}: {err}");
    }
}

#[test]
fn completions_and_the_man_page_come_from_the_command_definitions() {
    let commands = [
        "study",
        "prepare",
        "probe",
        "slurm",
        "fit",
        "report",
        "export",
        "bench",
        "tradeoff",
        "scene",
        "completions",
        "man",
    ];
    for shell in ["bash", "zsh", "fish"] {
        let out = noncoax(&["completions", shell]);
        assert!(out.status.success(), "{shell}");
        let text = String::from_utf8(out.stdout).unwrap();
        for c in commands {
            assert!(text.contains(c), "{shell} completion lacks {c}");
        }
        assert!(
            text.contains("--threads") && text.contains("lammps"),
            "{shell}"
        );
    }
    let out = noncoax(&["man"]);
    assert!(out.status.success());
    let page = String::from_utf8(out.stdout).unwrap();
    assert!(
        page.starts_with(".ie") || page.contains(".TH noncoax"),
        "{page}"
    );
    for c in commands {
        assert!(page.contains(c), "man page lacks {c}");
    }
    let tmp = tempfile::tempdir().unwrap();
    let out = noncoax(&["man", "--out", tmp.path().to_str().unwrap()]);
    assert!(out.status.success());
    for page in ["noncoax.1", "noncoax-study.1", "noncoax-slurm-status.1"] {
        let text = std::fs::read_to_string(tmp.path().join(page)).unwrap();
        assert!(text.contains(".TH"), "{page}");
    }
    let status = std::fs::read_to_string(tmp.path().join("noncoax-slurm-status.1")).unwrap();
    assert!(status.contains("json"), "{status}");
}
