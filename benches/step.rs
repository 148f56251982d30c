//! Criterion benches of the engine step on dense packings, one stage
//! setting at a time: `step/<variant>/n=<N>`. Packings are made once and
//! cached (see `probe::bench`); their preparation is not timed.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_main};
use dem_core::{Execution, Request, Stepper};

fn steps(c: &mut Criterion) {
    let dir = loading::bench::cache_dir();
    let mut group = c.benchmark_group("step");
    group.sample_size(10);
    for n in [1000usize, 4000, 16000] {
        let packing = loading::bench::packing(n, &dir).expect("bench packing");
        group.throughput(Throughput::Elements(n as u64));
        for (name, request) in [
            ("plain", Request::NONE),
            (
                "stress",
                Request {
                    moment: true,
                    ..Request::NONE
                },
            ),
            ("all", Request::ALL),
        ] {
            group.bench_with_input(BenchmarkId::new(name, format!("n={n}")), &n, |b, _| {
                let mut a = packing.clone();
                let mut stepper = Stepper::new(Execution::Serial);
                b.iter(|| a.step(&mut stepper, request).expect("step"));
            });
        }
    }
    group.finish();
}

// The macro defines an undocumented public function.
#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::steps);
}
use group::benches;
criterion_main!(benches);
