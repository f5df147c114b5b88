//! Whole runs: the paper USV scenario, 240 s at 100 Hz (24,000 samples) in closed
//! loop with no file output (target ≤ 15 ms for the U-model); `umv reproduce` without files
//! or plots (target ≤ 0.5 s); and a Monte Carlo sweep batch on one and on two threads, for
//! runs per second.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use umv_scenario::{ControllerSpec, Scenario};
use umv_sim::sweep::{RunRow, Shard, SweepOptions};
use umv_sim::{Record, RunOptions, Vehicle, build_umodel, reproduction, run_loop, simulate, sweep};

fn scenario(file: &str, text: &str) -> Scenario {
    Scenario::from_toml(text, file).expect("valid scenario")
}

fn usv_paper() -> Scenario {
    scenario(
        "scenarios/usv_paper.toml",
        include_str!("../../../scenarios/usv_paper.toml"),
    )
}

/// `simulate` of the USV paper scenario per controller: building the plant and the controller
/// (for `u-model`, its 60 s batch-initialisation run and least-squares fit), then the
/// 24,000-sample loop recording into a preallocated [`Record`].
fn usv_runs(c: &mut Criterion) {
    let scenario = usv_paper();
    let options = RunOptions::default();
    let mut group = c.benchmark_group("sim/usv_paper 240 s");
    group.sample_size(20);
    for name in ["u-model", "u-model-paper", "pid", "smc"] {
        let spec = scenario.controller(name).expect("in the scenario");
        group.bench_function(format!("simulate {name}"), |b| {
            b.iter(|| simulate(black_box(&scenario), spec, &options).expect("runs"));
        });
    }
    // The loop alone: the batch-initialised controller is built once and cloned per run.
    let ControllerSpec::Umodel(spec) = scenario.controller("u-model").expect("in the scenario")
    else {
        panic!("u-model is a U-model");
    };
    let vehicle = Vehicle::new(&scenario.plant, None).expect("valid plant");
    let controller = build_umodel(&scenario, spec, &vehicle, scenario.seed).expect("builds");
    group.bench_function("closed loop only u-model", |b| {
        b.iter(|| {
            let vehicle = Vehicle::new(&scenario.plant, None).expect("valid plant");
            let mut record = Record::default();
            run_loop(
                &scenario,
                vehicle,
                Box::new(controller.clone()),
                &options,
                scenario.seed,
                &mut record,
            )
            .expect("runs");
            record
        });
    });
    group.finish();
}

/// `umv_sim::reproduction::run()`: every run of every paper scenario (in parallel), with
/// metrics and floors, no files and no plots.
fn reproduction(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim/reproduce");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(15));
    group.bench_function("run (no files, no plots)", |b| {
        b.iter(|| reproduction::run().expect("runs"));
    });
    group.finish();
}

/// A sweep batch of the USV sweep scenario's `u-model` (parameter uncertainty and faults
/// drawn per run) on a rayon pool of 1 and of 2 threads: runs per second = RUNS / time.
fn sweep_scaling(c: &mut Criterion) {
    const RUNS: usize = 8;
    let scenario = scenario(
        "scenarios/usv_sweep.toml",
        include_str!("../../../scenarios/usv_sweep.toml"),
    );
    let options = SweepOptions {
        runs: RUNS,
        seed: 1,
        shard: Shard::default(),
        controllers: vec!["u-model".to_string()],
        keep_records: false,
    };
    let no_records =
        |_: &RunRow, _: &Record| -> Result<(), String> { Err("no record was asked for".into()) };
    let mut group = c.benchmark_group("sim/usv_sweep u-model 8 runs");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        group.bench_function(format!("{threads} threads"), |b| {
            b.iter(|| {
                pool.install(|| sweep::run(&scenario, &options, &(), &no_records).expect("runs"))
            });
        });
    }
    group.finish();
}

criterion_group!(benches, usv_runs, reproduction, sweep_scaling);
criterion_main!(benches);
