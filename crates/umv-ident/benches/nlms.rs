//! One sample of online identification for r = n = 3, N = 3, K = 5 (the ROV's size):
//! predict + nLMS update + free response + commit. Target ≤ 150 ns (docs/PERFORMANCE.md).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use umv_ident::{Adaptation, Nlms, OnlineLearner, RbfConfig, UModel, UModelConfig};

#[path = "signals.rs"]
mod signals;

fn online_sample(c: &mut Criterion) {
    let model = UModel::new(UModelConfig::paper(3, 3, RbfConfig::paper_rov())).expect("valid");
    let mut learner = OnlineLearner::new(model.clone(), Adaptation::paper()).expect("valid");
    let signals = signals::signals();
    let mut k = 0usize;
    c.bench_function("ident/observe+commit 3x3 N=3 K=5", |b| {
        b.iter(|| {
            let y = &signals[k];
            k = if k + 1 == signals.len() { 0 } else { k + 1 };
            let observation = learner.observe(black_box(y)).expect("finite");
            black_box(observation);
            black_box(learner.free_response_scaled());
            learner
                .commit(black_box(&[0.3, -0.2, 0.1]))
                .expect("finite");
        })
    });

    let mut model = model;
    let mut nlms = Nlms::new(Adaptation::paper(), &model).expect("valid");
    let mut phi = model.new_regressor();
    let mut history = model.new_history();
    history.push(&[5.0, 4.0, 1.0]);
    model
        .write_free_regressor(&history, &mut phi)
        .expect("sizes");
    model
        .write_input_regressor(&[0.3, -0.2, 0.1], &mut phi)
        .expect("sizes");
    c.bench_function("ident/nlms update 3x3 N=3 K=5", |b| {
        b.iter(|| {
            let report = nlms
                .update(&mut model, black_box(&phi), black_box(&[5.01, 4.02, 0.99]))
                .expect("finite");
            black_box(report);
        })
    });
}

criterion_group!(benches, online_sample);
criterion_main!(benches);
