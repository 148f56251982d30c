//! What a dynamic probe run costs besides its steps, on a stored state of a
//! run folder: loading the state, the setup, the first step (the pair list
//! and the step's layout built afresh), against the steady cost of a step,
//! on one thread.
//!
//! ```sh
//! cargo run --release -p probe --example probe_cost -- RUN STATE [RUNS]
//! ```

use dem_cell::Assembly;
use dem_core::{Request, Stepper};
use loading::programme::execution_for;
use probe::probes::{Kind, Task, Twin, setup};
use run_folder::RunDir;
use std::time::Instant;

type Failure = Box<dyn std::error::Error + Send + Sync>;

fn main() -> Result<(), Failure> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(root), Some(state)) = (args.get(1), args.get(2)) else {
        return Err("usage: probe_cost RUN STATE [RUNS]".into());
    };
    let runs: usize = args.get(3).map_or(Ok(3), |r| r.parse())?;
    let run = RunDir::new(root);
    let scene = scene::loaded::run_scene(&run)?.scene;
    let path = run.state(state);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    pool.install(|| -> Result<(), Failure> {
        for k in 0..runs {
            let task = Task {
                state: state.clone(),
                kind: Kind::Direction,
                direction: k,
                twin: Twin::Total,
            };
            // The whole run, as `noncoax probe` makes it.
            let t0 = Instant::now();
            let mut a = Assembly::load(&path)?;
            let t_load = t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let s = setup(&scene, &task, &a)?;
            a.servo.config = s.servo;
            a.state.params.dt = s.dt;
            a.state.params.damping = s.damping;
            a.reset_reference();
            let mut stepper = Stepper::new(execution_for(scene.packing.n));
            let t_setup = t1.elapsed().as_secs_f64();
            let t2 = Instant::now();
            let out = a.run_stage(&mut stepper, &s.stage, |_, _| true)?;
            let t_run = t2.elapsed().as_secs_f64();
            // The same start: its first step alone, then steady steps.
            let mut b = Assembly::load(&path)?;
            b.servo.config = s.servo;
            b.state.params.dt = s.dt;
            b.state.params.damping = s.damping;
            b.reset_reference();
            b.servo.set_controls(s.stage.controls);
            let mut stepper = Stepper::new(execution_for(scene.packing.n));
            let t3 = Instant::now();
            b.step(&mut stepper, Request::NONE)?;
            let t_first = t3.elapsed().as_secs_f64();
            let steady = 300;
            let t4 = Instant::now();
            for _ in 0..steady {
                b.step(&mut stepper, Request::NONE)?;
            }
            let per_step = t4.elapsed().as_secs_f64() / steady as f64;
            let steps = out.steps as f64;
            println!(
                "{state} d{k}: load {:.1} ms, setup {:.1} ms, run {:.3} s = {} steps; first step {:.1} ms, a step {:.2} ms; besides the steps {:.1} % of the run",
                1e3 * t_load,
                1e3 * t_setup,
                t_run,
                out.steps,
                1e3 * t_first,
                1e3 * per_step,
                100.0 * (t_load + t_setup + t_run - steps * per_step) / (t_load + t_setup + t_run)
            );
        }
        Ok(())
    })
}
