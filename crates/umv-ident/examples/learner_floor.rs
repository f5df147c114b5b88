//! A floor for a learner kernel specialised to one size: the arithmetic of `samples`
//! samples of `learner_samples` (the paper's 3×3 structure, N = 3, K = 5, H = 1, the same
//! signals, rate and projection radius) in fixed-size arrays, with nothing else: no
//! reports, no missing or stale samples, no per-row horizons, no checks. Not the learner:
//! a measurement of how much of its time is arithmetic (docs/PERFORMANCE.md, "Floors for a
//! fixed-size learner kernel and for the ROV step"). Before the timed loop it runs beside
//! the real learner and must reproduce its parameters bit for bit.
//!
//! ```text
//! cargo build --profile bench -p umv-ident --example learner_floor
//! valgrind --tool=callgrind target/release/examples/learner_floor 10000
//! ```

// Index loops over the fixed sizes, as a kernel for one size is written (and unrolled).
#![allow(clippy::needless_range_loop)]

use std::hint::black_box;

use umv_ident::{
    Adaptation, DEFAULT_PROJECTION_FACTOR, IdentError, OnlineLearner, RbfConfig, UModel,
    UModelConfig,
};

#[path = "../src/exp.rs"]
#[allow(dead_code)]
mod exp;
#[path = "../benches/signals.rs"]
mod signals;

/// Outputs r, inputs n, neurons K, degree N and the row length P = K + N·n.
const R: usize = 3;
const INPUTS: usize = 3;
const K: usize = 5;
const DEGREE: usize = 3;
const P: usize = K + DEGREE * INPUTS;
/// The four independent partial sums of the learner's.
const LANES: usize = 4;
/// Samples of the side-by-side check before timing.
const CHECK_SAMPLES: usize = 2_000;
/// The command of every sample, as `learner_samples`'s.
const COMMAND: [f64; INPUTS] = [0.3, -0.2, 0.1];

/// The state of the specialised learner: θ, its anchor θ₀, Φ_{k−1} and Φ_k.
struct Floor {
    theta: [[f64; P]; R],
    anchor: [[f64; P]; R],
    past: [[f64; P]; R],
    current: [[f64; P]; R],
    centres: [f64; K],
    inv_width_sq: f64,
    radius: f64,
    free: [f64; R],
}

impl Floor {
    /// The paper's structure with every parameter 0.1 (`UModelConfig::paper`,
    /// `RbfConfig::paper_rov`, `Adaptation::paper`).
    fn new() -> Self {
        let anchor_norm_sq = 0.01 * P as f64;
        let radius = DEFAULT_PROJECTION_FACTOR * anchor_norm_sq.max(P as f64).sqrt();
        Self {
            theta: [[0.1; P]; R],
            anchor: [[0.1; P]; R],
            past: [[0.0; P]; R],
            current: [[0.0; P]; R],
            centres: [0.0, 2.5, 5.0, 7.5, 10.0],
            inv_width_sq: 1.0 / (2.5 * 2.5),
            radius,
            free: [0.0; R],
        }
    }

    /// Eqs. 15–16 for every row from (Φ_{k−1}, y_k), the projection, then the free part of
    /// Φ_k (Eq. 14) and the free response.
    #[inline(never)]
    fn observe(&mut self, y: &[f64; R]) {
        for row in 0..R {
            let (theta, phi, anchor) = (&mut self.theta[row], &self.past[row], &self.anchor[row]);
            let mut dot = [0.0; LANES];
            let mut norm_sq = [0.0; LANES];
            for i in 0..P {
                dot[i % LANES] += theta[i] * phi[i];
                norm_sq[i % LANES] += phi[i] * phi[i];
            }
            let prediction = (dot[0] + dot[1]) + (dot[2] + dot[3]);
            let norm_sq = (norm_sq[0] + norm_sq[1]) + (norm_sq[2] + norm_sq[3]);
            let error = y[row] - prediction;
            let step = 0.3 / (1e-6 + norm_sq);
            let mut candidate = [0.0; P];
            let mut distance_sq = [0.0; LANES];
            for i in 0..P {
                candidate[i] = theta[i] + step * (error * phi[i]);
                let d = candidate[i] - anchor[i];
                distance_sq[i % LANES] += d * d;
            }
            let distance_sq = (distance_sq[0] + distance_sq[1]) + (distance_sq[2] + distance_sq[3]);
            if distance_sq > self.radius * self.radius {
                let shrink = self.radius / distance_sq.sqrt();
                for (c, &a) in candidate.iter_mut().zip(anchor) {
                    *c = a + (*c - a) * shrink;
                }
            }
            *theta = candidate;
        }
        for row in 0..R {
            let z = y[row];
            for m in 0..K {
                let d = z - self.centres[m];
                self.current[row][m] = exp::exp_non_positive(-(d * d) * self.inv_width_sq);
            }
            self.free[row] = (0..K)
                .map(|m| self.theta[row][m] * self.current[row][m])
                .sum();
        }
    }

    /// Completes Φ_k with the powers of u_k and makes it the past regressor.
    #[inline(never)]
    fn commit(&mut self, u: &[f64; INPUTS]) {
        let mut powers = [0.0; DEGREE * INPUTS];
        for (i, &ui) in u.iter().enumerate() {
            let mut power = ui;
            for j in 0..DEGREE {
                powers[j * INPUTS + i] = power;
                power *= ui;
            }
        }
        for row in &mut self.current {
            row[K..].copy_from_slice(&powers);
        }
        self.past = self.current;
    }
}

/// Runs the floor beside the learner of `learner_samples` on the same signals and checks
/// after every sample that θ is the learner's, bit for bit (the floor must do the
/// learner's arithmetic, or it is no floor of it).
fn check_against_the_learner(signals: &[[f64; R]]) -> Result<(), IdentError> {
    let model = UModel::new(UModelConfig::paper(R, INPUTS, RbfConfig::paper_rov()))?;
    let mut learner = OnlineLearner::new(model, Adaptation::paper())?;
    let mut floor = Floor::new();
    for (k, y) in signals.iter().cycle().take(CHECK_SAMPLES).enumerate() {
        learner.observe(y)?;
        learner.commit(&COMMAND)?;
        floor.observe(y);
        floor.commit(&COMMAND);
        let theta = learner.model().parameters();
        let same = floor
            .theta
            .iter()
            .flatten()
            .zip(theta)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "sample {k}: the floor's θ is not the learner's");
    }
    Ok(())
}

fn main() -> Result<(), IdentError> {
    let samples: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let signals = signals::signals();
    check_against_the_learner(&signals)?;
    let mut floor = Floor::new();
    for k in 0..samples {
        floor.observe(black_box(&signals[k % signals.len()]));
        black_box(&floor.free);
        floor.commit(black_box(&COMMAND));
    }
    println!("{:?}", &floor.theta[0][..3]);
    Ok(())
}
