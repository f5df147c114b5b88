//! `samples` online-identification samples (observe + commit) of the paper's 3×3 structure,
//! N = 3, K = 5, on the (precomputed) signals of `benches/nlms.rs`: a fixed workload for counting
//! instructions. Instructions per sample = the difference of two runs' counts over the
//! difference of their sample counts (docs/PERFORMANCE.md):
//!
//! ```text
//! cargo build --release -p umv-ident --example learner_samples
//! valgrind --tool=callgrind target/release/examples/learner_samples 10000
//! ```

use std::hint::black_box;

use umv_ident::{Adaptation, IdentError, OnlineLearner, RbfConfig, UModel, UModelConfig};

#[path = "../benches/signals.rs"]
mod signals;

fn main() -> Result<(), IdentError> {
    let samples: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let model = UModel::new(UModelConfig::paper(3, 3, RbfConfig::paper_rov()))?;
    let mut learner = OnlineLearner::new(model, Adaptation::paper())?;
    let signals = signals::signals();
    for k in 0..samples {
        black_box(learner.observe(black_box(&signals[k % signals.len()]))?);
        black_box(learner.free_response_scaled());
        learner.commit(black_box(&[0.3, -0.2, 0.1]))?;
    }
    println!("{:?}", &learner.model().parameters()[..3]);
    Ok(())
}
