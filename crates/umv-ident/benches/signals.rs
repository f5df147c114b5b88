//! The measurement signals of the learner benchmark (`benches/nlms.rs`) and of its
//! instruction-count workload (`examples/learner_samples.rs`), computed beforehand so that
//! libm's sin and cos are not timed. Not a benchmark of its own: both include it by path.

/// 4096 samples of slow sinusoids around the ROV waypoints, y_k for k = 1..=4096.
pub fn signals() -> Vec<[f64; 3]> {
    (1..=4096)
        .map(|k| {
            let t = k as f64 * 0.01;
            [5.0 + t.sin(), 5.0 + (1.3 * t).cos(), 1.0 + (0.7 * t).sin()]
        })
        .collect()
}
