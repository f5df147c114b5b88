//! The online hot path (observe + update + free response + commit) allocates nothing in
//! steady state. Its own test binary: the counting allocator is global to the binary.

use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;
use umv_ident::{
    Adaptation, FreeResponse, LearningRate, LinearTerms, OnlineLearner, RbfConfig,
    RobustAdaptation, UModel, UModelConfig,
};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn run(config: UModelConfig, adaptation: Adaptation) -> usize {
    let (r, n) = (config.outputs, config.inputs);
    let model = UModel::new(config).expect("valid");
    let mut learner = OnlineLearner::new(model, adaptation).expect("valid");
    let mut y = [0.0; 6];
    let mut u = [0.0; 6];
    let signal = |k: usize, out: &mut [f64]| {
        for (i, v) in out.iter_mut().enumerate() {
            *v = ((k * (i + 3)) as f64 * 0.01).sin();
        }
    };
    // Warm up past the horizon so the ring is full.
    for k in 0..100 {
        signal(k, &mut y[..r]);
        learner.observe(&y[..r]).expect("finite");
        signal(k + 7, &mut u[..n]);
        learner.commit(&u[..n]).expect("finite");
    }
    let region = Region::new(GLOBAL);
    for k in 100..10_100 {
        signal(k, &mut y[..r]);
        learner.observe(&y[..r]).expect("finite");
        std::hint::black_box(learner.free_response_scaled());
        signal(k + 7, &mut u[..n]);
        learner.commit(&u[..n]).expect("finite");
    }
    let change = region.change();
    change.allocations + change.reallocations
}

/// The whole check, run by `main`: the counter is global, so nothing else may run at the
/// same time.
fn online_learning_allocates_nothing() {
    // The counter sees an allocation when there is one.
    let region = Region::new(GLOBAL);
    std::hint::black_box(Vec::<f64>::with_capacity(4));
    assert_eq!(region.change().allocations, 1);

    let paper = UModelConfig::paper(3, 3, RbfConfig::paper_rov());
    assert_eq!(run(paper, Adaptation::paper()), 0);

    let rich = UModelConfig {
        horizon: umv_ident::Horizon::PerRow(vec![20, 150]),
        free_response: FreeResponse {
            rbf: Some(RbfConfig::paper_usv()),
            linear: Some(LinearTerms {
                lags: 0,
                difference_scale: vec![0.01, 0.01],
                coupled: true,
            }),
            bias: true,
        },
        input_scale: vec![2.0, 0.5],
        output_scale: vec![1.0, 0.5],
        ..UModelConfig::paper(2, 2, RbfConfig::paper_usv())
    };
    let robust = Adaptation {
        learning_rate: LearningRate::paper_adaptive(),
        robust: RobustAdaptation {
            dead_zone: Some(1e-4),
            leakage: Some(1e-3),
            projection_radius: Some(10.0),
            excitation_threshold: Some(1e-9),
            hold_tolerance: Some(0.5),
        },
    };
    assert_eq!(run(rich, robust), 0);
}

/// The binary has no test harness (`harness = false`): its only thread is this one, so the
/// global counter sees nothing but the code under test.
fn main() {
    online_learning_allocates_nothing();
    println!("test result: ok. 1 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out");
}
