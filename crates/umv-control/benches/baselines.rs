//! One step of each 3-channel baseline (FLC, SMC with equivalent control, PID), as the
//! ROV runs them: x, y, z at 100 Hz with the thrust limits of the realistic mode.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_control::{
    CommandLimits, Controller, DerivativeSource, FuzzyController, FuzzySettings, NominalModel,
    PidController, PidSettings, SlidingModeController, SlidingModeSettings,
};

const H: f64 = 0.01;

fn limits() -> CommandLimits {
    CommandLimits::new(vec![-100.0, -70.7, -70.7], vec![100.0, 70.7, 70.7]).expect("limits")
}

/// Steps `controller` through a fixed, seeded sequence of measurements around a waypoint.
fn bench_controller(c: &mut Criterion, name: &str, controller: &mut dyn Controller) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let measurements: Vec<[f64; 3]> = (0..1024)
        .map(|_| {
            [
                rng.random_range(0.0..6.0),
                rng.random_range(0.0..6.0),
                rng.random_range(0.0..1.5),
            ]
        })
        .collect();
    let reference = [5.0, 5.0, 1.0];
    let mut command = [0.0; 3];
    let mut k = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let y = &measurements[k % measurements.len()];
            k += 1;
            controller
                .step(black_box(&reference), black_box(y), &mut command)
                .expect("dims");
            black_box(command)
        });
    });
}

fn baselines(c: &mut Criterion) {
    let fuzzy = FuzzySettings {
        error_gain: 0.2,
        rate_gain: 1.0,
        output_gain: 100.0 / 0.75,
        derivative_filter_s: 0.05,
        ..FuzzySettings::default()
    };
    let mut flc = FuzzyController::new(&[fuzzy; 3], H, limits()).expect("valid");
    bench_controller(c, "flc_step_3ch", &mut flc);

    let nominal = NominalModel {
        mass: 115.0,
        linear_damping: 26.114,
        quadratic_damping: 145.76,
    };
    let mut smc_settings =
        SlidingModeSettings::paper_rov([100.0, 70.7, 70.7]).expect("valid scales");
    for s in &mut smc_settings {
        s.nominal = Some(nominal);
    }
    let mut smc = SlidingModeController::new(&smc_settings, H, limits()).expect("valid");
    bench_controller(c, "smc_step_3ch", &mut smc);

    let pid_settings = PidSettings {
        kp: 115.0,
        ki: 10.0,
        kd: 204.0,
        derivative_filter_s: 0.05,
        derivative_source: DerivativeSource::Measurement,
    };
    let mut pid = PidController::new(&[pid_settings; 3], H, limits()).expect("valid");
    bench_controller(c, "pid_step_3ch", &mut pid);
}

criterion_group!(benches, baselines);
criterion_main!(benches);
