//! Static probes (`probes.method = "static"`, the incremental solve of a
//! state's contact network) against the dynamic probes of the same stored
//! states, and their scene checks.

use probe::probes::{Kind, ProbeResult, ProbeRow, Task, Twin};
use run_folder::RunDir;
use run_folder::{read_csv, read_json};
use scene::{ElasticMethod, ProbeMethod};

use crate::common;

use common::copy_dir;

/// The stored result of direction `index`'s total probe of `eta015` in `run`.
fn direction_result(run: &RunDir, index: usize) -> ProbeResult {
    let task = Task {
        state: "eta015".into(),
        kind: Kind::Direction,
        direction: index,
        twin: Twin::Total,
    };
    read_json(&task.result_path(run)).unwrap()
}

fn norm(a: &[f64; 3]) -> f64 {
    plasticity::Sym2::from_array(*a).norm()
}

#[test]
fn static_probes_follow_the_dynamic_ones_on_the_same_states() {
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = common::small_scene("static", 400, &[0.15]);
    scene.probes.elastic = ElasticMethod::Static;
    let dynamic = RunDir::new(tmp.path().join("dynamic"));
    loading::prepare(&scene, &dynamic).unwrap();
    let stat = RunDir::new(tmp.path().join("static"));
    copy_dir(dynamic.root(), stat.root());
    common::probe(&dynamic).unwrap();
    scene.probes.method = ProbeMethod::Static;
    std::fs::write(stat.scene(), scene.to_toml()).unwrap();
    // The same numbers whatever the number of threads.
    common::on_pool(2, || common::probe(&stat)).unwrap();
    let again = RunDir::new(tmp.path().join("again"));
    copy_dir(stat.root(), again.root());
    std::fs::remove_dir_all(again.probe_dir("eta015")).unwrap();
    common::on_pool(1, || common::probe(&again)).unwrap();
    assert_eq!(
        std::fs::read(stat.probe_csv("eta015")).unwrap(),
        std::fs::read(again.probe_csv("eta015")).unwrap(),
        "one thread and two give other static probes"
    );

    let dyn_rows: Vec<ProbeRow> = read_csv(&dynamic.probe_csv("eta015")).unwrap();
    let rows: Vec<ProbeRow> = read_csv(&stat.probe_csv("eta015")).unwrap();
    assert_eq!(rows.len(), dyn_rows.len());
    let mut compared = 0;
    let mut flagged = Vec::new();
    for (s, d) in rows.iter().zip(&dyn_rows) {
        assert_eq!(s.index, d.index);
        // No step of dynamics, and the stress increment reached is the
        // target to the linearisation over a sub-increment (second order
        // in a probe of 1e-2·p: well below 1e-3 of it).
        assert_eq!(s.steps, 0);
        let r = direction_result(&stat, s.index);
        let info = r
            .statics
            .as_ref()
            .expect("a static probe records its solve");
        assert!(!info.fell_back);
        if !info.outcome.converged() {
            flagged.push(s.index);
            continue;
        }
        // The stress increment reached is the target as closely as a
        // dynamic probe must reach it (`probes.stress_tol`, of the pressure).
        assert!(
            r.stress_error < scene.probes.stress_tol,
            "direction {}: reached {:?} for {:?} ({info:?})",
            s.index,
            r.dsigma,
            r.target
        );
        assert!(info.second_order_work.is_some_and(|w| w > 0.0));
        // The total strain of a settled static probe is the dynamic one's
        // to the difference measured at 4,000 discs (the static plastic
        // strain 5–8 % above the dynamic, `docs/physics.md`), here on a
        // packing ten times smaller: 10 % of the total strain.
        let (st, dt) = (
            [s.deps_xx, s.deps_yy, s.deps_xy],
            [d.deps_xx, d.deps_yy, d.deps_xy],
        );
        let gap = [0, 1, 2].map(|k| st[k] - dt[k]);
        assert!(
            norm(&gap) < 0.1 * norm(&dt),
            "direction {}: static {st:?} against dynamic {dt:?}",
            s.index
        );
        // Its plastic part points where the dynamic one does, where there
        // is one (not in the unloading directions, whose plastic strain is
        // the noise of either method).
        let (sp, dp) = (s.plastic_strain().unwrap(), d.plastic_strain().unwrap());
        if norm(&dp) < 0.1 * norm(&dt) {
            compared += 1;
            continue;
        }
        let cos = (sp[0] * dp[0] + sp[1] * dp[1] + 2.0 * sp[2] * dp[2]) / (norm(&sp) * norm(&dp));
        assert!(
            cos > 0.9,
            "direction {}: plastic strains at cos {cos}",
            s.index
        );
        compared += 1;
    }
    // Most settle; those that do not are flagged, as data (at 4,000 discs
    // 1–13 % of them, `docs/physics.md`).
    assert!(
        compared * 2 >= rows.len(),
        "{compared} of {} settled",
        rows.len()
    );
    assert_eq!(compared + flagged.len(), rows.len());
    for r in &rows {
        assert_eq!(r.converged, !flagged.contains(&r.index));
    }
    // The solve's low-rank updates (the default) answer as a fresh
    // factorisation of every solve does, on this DEM state too, with far
    // fewer factorisations.
    let state = dem_cell::Assembly::load(&stat.state("eta015")).unwrap();
    let mu = scene.friction.shearing.friction().unwrap().mu();
    let (mut passes, mut factorisations) = (0, 0);
    for s in &rows {
        let r = direction_result(&stat, s.index);
        let info = r.statics.as_ref().unwrap();
        let opts = statics::IncrementOptions {
            mu,
            substeps: scene.probes.static_substeps,
            updates: 0,
            ..Default::default()
        };
        let fresh =
            statics::stress_increment(&state.state, &state.cell.h, r.target, &opts).unwrap();
        assert_eq!(
            (fresh.outcome, fresh.passes),
            (info.outcome, info.passes),
            "direction {}",
            s.index
        );
        let gap = [0, 1, 2].map(|k| fresh.deps[k] - r.deps[k]);
        assert!(
            norm(&gap) < 1e-9 * norm(&fresh.deps),
            "direction {}: {:?} against {:?} with updates",
            s.index,
            fresh.deps,
            r.deps
        );
        passes += info.passes;
        factorisations += info.factorisations;
    }
    assert!(
        2 * factorisations < passes,
        "{factorisations} factorisations for {passes} solves"
    );

    // A null probe is zero, and the doubled direction doubles the strain
    // to the change of the branches over the larger probe.
    let null: ProbeResult = read_json(
        &Task {
            state: "eta015".into(),
            kind: Kind::Null,
            direction: 0,
            twin: Twin::Total,
        }
        .result_path(&stat),
    )
    .unwrap();
    assert_eq!(null.deps, [0.0; 3]);
    let checks: Vec<probe::probes::Checks> = read_json(&stat.checks_json()).unwrap();
    let h = checks[0].homogeneity_ratio.unwrap();
    assert!((h - 1.0).abs() < 0.1, "homogeneity ratio {h}");

    // `probes.static_unstable = "dynamic"`: the flagged probes run
    // dynamically instead, and say so; the settled ones are the same.
    if flagged.is_empty() {
        return;
    }
    let fallback = RunDir::new(tmp.path().join("fallback"));
    copy_dir(stat.root(), fallback.root());
    std::fs::remove_dir_all(fallback.probe_dir("eta015")).unwrap();
    scene.probes.static_unstable = scene::StaticFallback::Dynamic;
    std::fs::write(fallback.scene(), scene.to_toml()).unwrap();
    common::probe(&fallback).unwrap();
    let fb: Vec<ProbeRow> = read_csv(&fallback.probe_csv("eta015")).unwrap();
    for (f, s) in fb.iter().zip(&rows) {
        let r = direction_result(&fallback, f.index);
        let fell_back = r.statics.as_ref().unwrap().fell_back;
        assert_eq!(fell_back, flagged.contains(&f.index));
        if fell_back {
            assert!(f.steps > 0 && f.converged, "direction {}", f.index);
        } else {
            assert_eq!(
                (f.deps_xx, f.deps_yy, f.deps_xy),
                (s.deps_xx, s.deps_yy, s.deps_xy)
            );
        }
    }
}

#[test]
fn a_static_probe_with_a_dynamic_elastic_twin_is_refused() {
    let mut scene = common::small_scene("refused", 300, &[0.15]);
    scene.probes.method = ProbeMethod::Static;
    scene.probes.elastic = ElasticMethod::Dynamic;
    let err = scene::Scene::from_toml(&scene.to_toml(), "refused.toml").unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("probes.method") && text.contains("probes.elastic"),
        "{text}"
    );
}
