//! Dense packings for throughput measurements, cached on disk.
//!
//! The packing of a benchmark is the compacted state of the `default` scene
//! with `n` discs (frictionless isotropic compaction to `p0/k̄ = 5e-3`), or
//! of `quick3d` with `n` spheres (to the stiffness number κ = 200), then
//! timed with the shearing friction in a fixed cell — the setting of the
//! LAMMPS granular reference runs in 2D and 3D.

use crate::StageError;
use crate::programme::{compacted, execution_for};
use crate::recipe::Recipe;
use dem_cell::{Assembly, Control};
use dem_core::{Execution, Request, Stepper, Two};
use scene::Scene;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The scene of a benchmark packing of `n` discs.
pub fn scene(n: usize) -> Scene {
    scene_in(2, n)
}

/// The scene of a benchmark packing of `n` particles in `dimension` 2
/// (`default`) or 3 (`quick3d`).
pub fn scene_in(dimension: u8, n: usize) -> Scene {
    let base = if dimension == 3 { "quick3d" } else { "default" };
    let mut s = Scene::resolve(base).expect("the embedded scenes are valid");
    s.packing.n = n;
    s.name = if dimension == 3 {
        format!("bench3d-{n}")
    } else {
        format!("bench-{n}")
    };
    s
}

/// Where packings are cached: `$NONCOAX_BENCH_CACHE`, else
/// `target/noncoax-bench`.
pub fn cache_dir() -> PathBuf {
    std::env::var_os("NONCOAX_BENCH_CACHE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target").join("noncoax-bench"))
}

/// The compacted benchmark packing of `n` discs, made once and cached in
/// `dir`.
pub fn packing(n: usize, dir: &Path) -> Result<Assembly, StageError> {
    packing_in::<Two, 3>(n, dir)
}

/// The compacted benchmark packing of `n` particles of dimension `D`, made
/// once and cached in `dir`.
pub fn packing_in<D: Recipe<K>, const K: usize>(
    n: usize,
    dir: &Path,
) -> Result<Assembly<D, K>, StageError> {
    // The file name carries the checkpoint format, so that a packing of an
    // older format is made again rather than misread.
    let prefix = if D::N == 3 { "spheres" } else { "packing" };
    let path = dir.join(format!(
        "{prefix}-n{n}-f{}.bin",
        dem_cell::CHECKPOINT_VERSION
    ));
    if let Ok(a) = Assembly::<D, K>::open(&path) {
        return Ok(a);
    }
    let scene = scene_in(D::N as u8, n);
    let mut stepper = Stepper::new(execution_for(n));
    let (mut a, _) = compacted::<D, K>(&scene, &mut stepper)?;
    a.set_friction(scene.friction.shearing.friction().expect("valid"));
    a.servo.set_controls([Control::StrainRate(0.0); K]);
    a.save(&path)?;
    Ok(a)
}

/// One throughput measurement.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Throughput {
    /// Discs.
    pub n: usize,
    /// Threads (1: the serial engine).
    pub threads: usize,
    /// Steps timed.
    pub steps: u64,
    /// Wall time of the timed steps.
    pub wall_s: f64,
    /// `n·steps/wall_s`.
    pub particle_steps_per_s: f64,
    /// Coordination number: contacts per disc, each contact counted at both
    /// its discs (`2·contacts/discs`).
    pub coordination: f64,
    /// Contact pairs per disc, half the coordination number (kept for
    /// readers of older output).
    pub contacts_per_particle: f64,
    /// Pair-list rebuilds during the timed steps.
    pub rebuilds: u64,
    /// Share of the wall time in the force stage.
    pub forces_share: f64,
    /// Share in the integration stage.
    pub integrate_share: f64,
    /// Share in neighbour decisions and rebuilds.
    pub neighbours_share: f64,
}

/// Time `steps` steps of `a` (a copy is stepped) with `threads` threads.
pub fn time_steps<D: Recipe<K>, const K: usize>(
    a: &Assembly<D, K>,
    steps: u64,
    threads: usize,
    request: Request,
) -> Result<Throughput, StageError> {
    let mut a = a.clone();
    let exec = if threads <= 1 {
        Execution::Serial
    } else {
        Execution::Parallel
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| StageError::Scene(format!("thread pool: {e}")))?;
    let n = a.state.discs.len();
    pool.install(|| {
        let mut stepper = Stepper::new(exec);
        // One untimed step builds the pair list and layout.
        a.step(&mut stepper, Request::NONE)?;
        let r0 = a.state.contacts.rebuilds;
        let t0 = stepper.times();
        let start = Instant::now();
        for _ in 0..steps {
            a.step(&mut stepper, request)?;
        }
        let wall = start.elapsed().as_secs_f64();
        let t1 = stepper.times();
        let share = |x: std::time::Duration, y: std::time::Duration| (x - y).as_secs_f64() / wall;
        Ok(Throughput {
            n,
            threads: threads.max(1),
            steps,
            wall_s: wall,
            particle_steps_per_s: (n as f64 * steps as f64) / wall,
            coordination: 2.0 * a.state.contacts.n_active() as f64 / n as f64,
            contacts_per_particle: a.state.contacts.n_active() as f64 / n as f64,
            rebuilds: a.state.contacts.rebuilds - r0,
            forces_share: share(t1.forces, t0.forces),
            integrate_share: share(t1.integrate, t0.integrate),
            neighbours_share: share(t1.neighbours, t0.neighbours),
        })
    })
}

/// A throughput measurement with, where asked, its one-thread baseline of
/// the same sitting (`noncoax bench --baseline`).
#[derive(Debug, Clone, Serialize)]
pub struct Measurement {
    /// The measurement on the threads asked for.
    #[serde(flatten)]
    pub throughput: Throughput,
    /// The one-thread baseline's particle-steps per second.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline_particle_steps_per_s: Option<f64>,
    /// `particle_steps_per_s` over the baseline's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speedup: Option<f64>,
}

/// Time `steps` steps of the benchmark packing of `n` discs on `threads`
/// threads and, with `baseline` and more than one thread, on one thread.
pub fn measure(
    n: usize,
    steps: u64,
    threads: usize,
    baseline: bool,
    request: Request,
) -> Result<Measurement, StageError> {
    measure_in::<Two, 3>(n, steps, threads, baseline, request)
}

/// [`measure`] of `n` particles of dimension `D` (`noncoax bench
/// --dimension`).
pub fn measure_in<D: Recipe<K>, const K: usize>(
    n: usize,
    steps: u64,
    threads: usize,
    baseline: bool,
    request: Request,
) -> Result<Measurement, StageError> {
    let a = packing_in::<D, K>(n, &cache_dir())?;
    let t = time_steps(&a, steps, threads, request)?;
    let base = if baseline && threads > 1 {
        Some(time_steps(&a, steps, 1, request)?.particle_steps_per_s)
    } else {
        None
    };
    Ok(Measurement {
        speedup: base.map(|b| t.particle_steps_per_s / b),
        baseline_particle_steps_per_s: base,
        throughput: t,
    })
}
