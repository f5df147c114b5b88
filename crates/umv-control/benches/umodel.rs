//! One full U-model IMC controller step (mismatch, nLMS update, filter, inverse with its
//! restart from the box centre, limits, commit) in steady state, r = n = 3 (target: ≤ 500 ns
//! for N = 3, K = 5; docs/PERFORMANCE.md).
//!
//! Each controller first runs 40 s of the ROV waypoint experiment in closed loop with a
//! fixture plant (`tests/rov_axes.rs`: the ROV's axes, or for the matched case a plant that
//! is itself a U-model of the controller's structure); the benchmark then replays the recorded references
//! and measurements from a snapshot of the controller taken at 5 s, so every timed step is
//! exactly a step of that closed loop (the snapshot is cloned, untimed, at each replay).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use umv_control::{Controller, UModelController};

#[path = "../tests/rov_axes.rs"]
mod rov_axes;

use rov_axes::{MatchedPlant, Plant3, RovAxes, Trajectory, closed_loop};

/// Samples of the recorded run, and the sample at which the replay starts.
const SAMPLES: usize = 4000;
const WARM_UP: usize = 500;

/// Benchmarks the steps `WARM_UP..SAMPLES` of `controller`'s closed loop.
fn bench_step<P: Plant3>(
    c: &mut Criterion,
    name: &str,
    controller: UModelController,
    plant: impl Fn() -> P,
) {
    let mut snapshot = controller.clone();
    let warm_up = closed_loop(&mut snapshot, &mut plant(), WARM_UP);
    let mut recorder = controller;
    let Trajectory {
        references,
        measurements,
        iterations,
    } = closed_loop(&mut recorder, &mut plant(), SAMPLES);
    assert_eq!(warm_up.measurements[..], measurements[..WARM_UP]);
    let steady = &iterations[WARM_UP..];
    eprintln!(
        "{name}: {:.2} inverse iterations per step on average (max {})",
        steady.iter().map(|&i| f64::from(i)).sum::<f64>() / steady.len() as f64,
        steady.iter().max().copied().unwrap_or(0),
    );
    let replay = WARM_UP..SAMPLES;
    c.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let mut elapsed = Duration::ZERO;
            let mut left = iters;
            let mut command = [0.0; 3];
            while left > 0 {
                let mut controller = snapshot.clone();
                let steps = (left as usize).min(replay.len());
                let start = Instant::now();
                for k in replay.start..replay.start + steps {
                    controller
                        .step(
                            black_box(&references[k]),
                            black_box(&measurements[k]),
                            &mut command,
                        )
                        .expect("three channels");
                    black_box(&command);
                }
                elapsed += start.elapsed();
                left -= steps as u64;
            }
            elapsed
        });
    });
}

fn imc_steps(c: &mut Criterion) {
    bench_step(
        c,
        "umodel/imc step 3x3 N=3 K=5 H=1 (paper)",
        rov_axes::paper(),
        RovAxes::default,
    );
    bench_step(
        c,
        "umodel/imc step 3x3 N=3 K=5 H=1 (paper structure, matched model)",
        rov_axes::matched(),
        MatchedPlant::new,
    );
    bench_step(
        c,
        "umodel/imc step 3x3 N=1 H=10 linear+bias adaptive (ours)",
        rov_axes::ours(),
        RovAxes::default,
    );
}

criterion_group!(benches, imc_steps);
criterion_main!(benches);
