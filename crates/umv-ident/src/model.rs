//! The MIMO U-model: its parameters, regressor and prediction (Eqs. 4–14).

use alloc::vec;
use alloc::vec::Vec;

use crate::IdentError;
use crate::config::{Layout, MAX_DIM, UModelConfig};
use crate::history::OutputHistory;
use crate::rbf::Rbf;

/// A coupled MIMO U-model, linear in its parameters θ (Eqs. 5, 12, 13):
///
/// ```text
/// ŷ_ρ = θ_ρ · Φ_ρ,   Φ_ρ = [φ(z_ρ); z; 1; u; u^{∘2}; …; u^{∘N}],   ρ = 1..r
/// ```
///
/// in scaled units. The regressor of all rows is a flat slice of r·P entries, row after
/// row, laid out by [`Layout`]; every method that takes one checks its length. Dimensions are
/// fixed at construction: nothing here allocates after [`UModel::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct UModel {
    config: UModelConfig,
    layout: Layout,
    theta: Vec<f64>,
    rbf: Option<Rbf>,
    input_scale: Vec<f64>,
    output_scale: Vec<f64>,
    /// [`UModel::history_depth`], fixed by the configuration.
    history_depth: usize,
    /// The linear features z of every row, F after F (r·F entries), in their order in Φ.
    linear_features: Vec<LinearFeature>,
}

/// One entry of the linear features z_k of a row (Eq. 13's A_ρ z_k), resolved from the
/// configuration once: which output it reads and what it divides by.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LinearFeature {
    /// The output it reads.
    source: usize,
    /// What it reads: y_{k−lag} of `source`, or (`None`) its difference y_k − y_{k−1}.
    lag: Option<usize>,
    /// The output scale (a lagged output) or the difference scale (a velocity).
    divisor: f64,
}

impl UModel {
    /// A model with every parameter at `config.initial_parameter` (the paper: 0.1).
    ///
    /// # Errors
    ///
    /// [`UModelConfig::validate`]'s: [`IdentError::OutOfRange`] for one number out of range
    /// (K = 0, N = 0, a non-positive width, …), [`IdentError::Invalid`] for mismatched
    /// lengths.
    pub fn new(config: UModelConfig) -> Result<Self, IdentError> {
        config.validate()?;
        let layout = Layout::of(&config);
        let resolve = |scales: &[f64], len| {
            if scales.is_empty() {
                vec![1.0; len]
            } else {
                scales.to_vec()
            }
        };
        let input_scale = resolve(&config.input_scale, config.inputs);
        let output_scale = resolve(&config.output_scale, config.outputs);
        let linear_features = linear_features(&config, &output_scale);
        // The layout counts the features of a row as the list lists them.
        debug_assert_eq!(linear_features.len(), layout.outputs * layout.features);
        Ok(Self {
            theta: vec![config.initial_parameter; layout.len()],
            rbf: config.free_response.rbf.as_ref().map(Rbf::new),
            history_depth: history_depth(&config),
            linear_features,
            layout,
            config,
            input_scale,
            output_scale,
        })
    }

    /// The configuration the model was built from.
    pub fn config(&self) -> &UModelConfig {
        &self.config
    }

    /// Where each parameter sits.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Number of outputs r.
    pub fn outputs(&self) -> usize {
        self.layout.outputs
    }

    /// Number of inputs n.
    pub fn inputs(&self) -> usize {
        self.layout.inputs
    }

    /// The prediction horizon H_ρ of row `row`.
    pub fn horizon(&self, row: usize) -> usize {
        self.config.horizon.of(row)
    }

    /// The longest prediction horizon over the rows.
    pub fn max_horizon(&self) -> usize {
        self.config.horizon.max()
    }

    /// Entries per row P.
    pub fn row_len(&self) -> usize {
        self.layout.row_len()
    }

    /// All parameters θ, row after row (r·P entries).
    pub fn parameters(&self) -> &[f64] {
        &self.theta
    }

    /// The parameters θ_ρ of one output row.
    pub fn row_parameters(&self, row: usize) -> &[f64] {
        let p = self.row_len();
        &self.theta[row * p..(row + 1) * p]
    }

    /// Trades θ for `other` (of the same length: checked by the caller), for the update
    /// laws in this crate, which build the next θ in a buffer of their own.
    pub(crate) fn swap_parameters(&mut self, other: &mut Vec<f64>) {
        debug_assert_eq!(other.len(), self.theta.len());
        core::mem::swap(&mut self.theta, other);
    }

    /// Replaces every parameter.
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for a wrong length and [`IdentError::NonFinite`] for a
    /// non-finite entry; the model is then unchanged.
    pub fn set_parameters(&mut self, theta: &[f64]) -> Result<(), IdentError> {
        check_len("parameters", theta, self.theta.len())?;
        check_finite("parameters", theta)?;
        self.theta.copy_from_slice(theta);
        Ok(())
    }

    /// Puts every parameter back at the configured initial value.
    pub fn reset_parameters(&mut self) {
        self.theta.fill(self.config.initial_parameter);
    }

    /// Per-input scale (the model sees `u_i / input_scale[i]`).
    pub fn input_scale(&self) -> &[f64] {
        &self.input_scale
    }

    /// Per-output scale (the model predicts `y_ρ / output_scale[ρ]`).
    pub fn output_scale(&self) -> &[f64] {
        &self.output_scale
    }

    /// How many past measurements the free response needs, including the newest.
    pub fn history_depth(&self) -> usize {
        self.history_depth
    }

    /// An output history of the depth this model needs.
    pub fn new_history(&self) -> OutputHistory {
        OutputHistory::new(self.outputs(), self.history_depth())
    }

    /// A zeroed regressor buffer of r·P entries.
    pub fn new_regressor(&self) -> Vec<f64> {
        vec![0.0; self.layout.len()]
    }

    /// Writes the free part of every row of Φ_k from the measured outputs in `history`
    /// (newest = y_k): the RBF activations φ(z_{k,ρ}) of Eq. 14, the linear features z_k
    /// (scaled outputs, lags, velocities) and the bias 1.
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] when `phi` is not r·P long or the history has other
    /// dimensions than [`UModel::new_history`].
    pub fn write_free_regressor(
        &self,
        history: &OutputHistory,
        phi: &mut [f64],
    ) -> Result<(), IdentError> {
        check_len("regressor", phi, self.layout.len())?;
        if history.depth() < self.history_depth() {
            return Err(IdentError::Dimension {
                what: "output history depth",
                expected: self.history_depth(),
                got: history.depth(),
            });
        }
        let (neurons, features) = (self.layout.neurons, self.layout.features);
        // The two newest measurements, looked up once for every row's velocity features.
        let (newest, previous) = (history.lagged(0), history.lagged(1));
        for (row, phi_row) in phi.chunks_exact_mut(self.row_len()).enumerate() {
            if let (Some(rbf), Some(config)) = (&self.rbf, &self.config.free_response.rbf) {
                rbf.activations(history.get(config.lag, row), &mut phi_row[..neurons]);
            }
            let row_features = &self.linear_features[row * features..(row + 1) * features];
            for (slot, feature) in phi_row[neurons..neurons + features]
                .iter_mut()
                .zip(row_features)
            {
                let source = feature.source;
                *slot = match feature.lag {
                    Some(lag) => history.get(lag, source) / feature.divisor,
                    None => (newest[source] - previous[source]) / feature.divisor,
                };
            }
            if self.layout.bias {
                phi_row[neurons + features] = 1.0;
            }
        }
        Ok(())
    }

    /// Writes the input part of every row of Φ_k: the scaled powers u_s, u_s^{∘2}, …,
    /// u_s^{∘N} of Eq. 6 (u_s = u / input_scale, `u` in physical units).
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for wrong lengths.
    pub fn write_input_regressor(&self, u: &[f64], phi: &mut [f64]) -> Result<(), IdentError> {
        check_len("input", u, self.inputs())?;
        check_len("regressor", phi, self.layout.len())?;
        let (free, p, n) = (self.layout.free_len(), self.row_len(), self.inputs());
        // Every row carries the same powers: compute them once into the first row, copy
        // them from there into the others.
        let powers = &mut phi[free..p];
        for (i, (&ui, &scale)) in u.iter().zip(&self.input_scale).enumerate() {
            let us = ui / scale;
            let mut power = us;
            for j in 0..self.layout.degree {
                powers[j * n + i] = power;
                power *= us;
            }
        }
        let mut start = p;
        while start < phi.len() {
            phi.copy_within(free..p, start + free);
            start += p;
        }
        Ok(())
    }

    /// The scaled prediction of one row, θ_ρ · Φ_ρ.
    pub fn predict_row_scaled(&self, row: usize, phi: &[f64]) -> f64 {
        let p = self.row_len();
        dot(self.row_parameters(row), &phi[row * p..(row + 1) * p])
    }

    /// The scaled predictions θ_ρ·Φ_ρ and the squared norms ‖Φ_ρ‖² of every row, with
    /// row ρ of the regressor given by `phi_row(ρ)` (P entries, checked by the caller: a
    /// learner takes each row from its own past regressor), both sums of a row in one
    /// pass, each split over [`LANES`] independent partial sums (so neither waits on the
    /// other, and the compiler vectorises them).
    pub(crate) fn predictions_and_norms<'a>(
        &self,
        phi_row: impl Fn(usize) -> &'a [f64],
    ) -> ([f64; MAX_DIM], [f64; MAX_DIM]) {
        let p = self.row_len();
        let mut predictions = [0.0; MAX_DIM];
        let mut norms = [0.0; MAX_DIM];
        for (row, (theta_row, (prediction, norm))) in self
            .theta
            .chunks_exact(p)
            .zip(predictions.iter_mut().zip(norms.iter_mut()))
            .enumerate()
        {
            let mut dot = [0.0; LANES];
            let mut norm_sq = [0.0; LANES];
            let (theta_lanes, theta_rest) = theta_row.as_chunks::<LANES>();
            let (phi_lanes, phi_rest) = phi_row(row).as_chunks::<LANES>();
            for (t, f) in theta_lanes.iter().zip(phi_lanes) {
                for lane in 0..LANES {
                    dot[lane] += t[lane] * f[lane];
                    norm_sq[lane] += f[lane] * f[lane];
                }
            }
            for (lane, (&t, &f)) in theta_rest.iter().zip(phi_rest).enumerate() {
                dot[lane] += t * f;
                norm_sq[lane] += f * f;
            }
            *prediction = (dot[0] + dot[1]) + (dot[2] + dot[3]);
            *norm = (norm_sq[0] + norm_sq[1]) + (norm_sq[2] + norm_sq[3]);
        }
        (predictions, norms)
    }

    /// The prediction ŷ = θ Φ (Eq. 5) in physical units, into `y_hat` (length r).
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for wrong lengths.
    pub fn predict(&self, phi: &[f64], y_hat: &mut [f64]) -> Result<(), IdentError> {
        check_len("regressor", phi, self.layout.len())?;
        check_len("prediction", y_hat, self.outputs())?;
        for (row, (out, scale)) in y_hat.iter_mut().zip(&self.output_scale).enumerate() {
            *out = self.predict_row_scaled(row, phi) * scale;
        }
        Ok(())
    }

    /// The scaled free response c_ρ = W_ρ φ + A_ρ z + b_ρ of every row (the constant of the
    /// polynomial that the inverse solves, Eq. 17), into `c` (length r).
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for wrong lengths.
    pub fn free_response_scaled(&self, phi: &[f64], c: &mut [f64]) -> Result<(), IdentError> {
        check_len("regressor", phi, self.layout.len())?;
        check_len("free response", c, self.outputs())?;
        let p = self.row_len();
        let free = self.layout.free_len();
        for (row, out) in c.iter_mut().enumerate() {
            *out = dot(
                &self.theta[row * p..row * p + free],
                &phi[row * p..row * p + free],
            );
        }
        Ok(())
    }

    /// The scaled input coefficient B_{j,ρ,i} of Eq. 12: how u_{s,i}^j enters row ρ.
    pub fn input_coefficient(&self, power: usize, row: usize, input: usize) -> f64 {
        self.theta[row * self.row_len() + self.layout.input_power_index(power, input)]
    }

    /// The scaled Jacobian ∂ŷ_s/∂u_s = Σ_j j B_j diag(u_s^{∘(j−1)}) at the scaled input
    /// `u_scaled`, row-major into `jacobian` (r·n entries).
    ///
    /// # Errors
    ///
    /// [`IdentError::Dimension`] for wrong lengths.
    pub fn jacobian_scaled(
        &self,
        u_scaled: &[f64],
        jacobian: &mut [f64],
    ) -> Result<(), IdentError> {
        let n = self.inputs();
        check_len("input", u_scaled, n)?;
        check_len("jacobian", jacobian, self.outputs() * n)?;
        for (row, out_row) in jacobian.chunks_exact_mut(n).enumerate() {
            for (i, (out, &u)) in out_row.iter_mut().zip(u_scaled).enumerate() {
                let mut derivative = 0.0;
                let mut u_power = 1.0;
                for j in 1..=self.layout.degree {
                    derivative += j as f64 * self.input_coefficient(j, row, i) * u_power;
                    u_power *= u;
                }
                *out = derivative;
            }
        }
        Ok(())
    }
}

/// The linear features of every row of a validated `config` (r·F entries, row after row):
/// per output it reads (every output with `coupled`, else the row's own), y_k, …,
/// y_{k−lags} scaled by the output scale, then the velocity (y_k − y_{k−1}) /
/// difference_scale when there is one.
fn linear_features(config: &UModelConfig, output_scale: &[f64]) -> Vec<LinearFeature> {
    let Some(linear) = &config.free_response.linear else {
        return Vec::new();
    };
    let mut features = Vec::new();
    for row in 0..config.outputs {
        let sources = if linear.coupled {
            0..config.outputs
        } else {
            row..row + 1
        };
        for source in sources {
            features.extend((0..=linear.lags).map(|lag| LinearFeature {
                source,
                lag: Some(lag),
                divisor: output_scale[source],
            }));
            if let Some(&divisor) = linear.difference_scale.get(source) {
                features.push(LinearFeature {
                    source,
                    lag: None,
                    divisor,
                });
            }
        }
    }
    features
}

/// How many past measurements the free response of `config` needs, including the newest.
fn history_depth(config: &UModelConfig) -> usize {
    let free = &config.free_response;
    let linear = free.linear.as_ref().map_or(0, |linear| {
        linear
            .lags
            .max(usize::from(!linear.difference_scale.is_empty()))
    });
    let rbf = free.rbf.as_ref().map_or(0, |rbf| rbf.lag);
    linear.max(rbf) + 1
}

/// Independent partial sums per row, in [`UModel::predictions_and_norms`] and the nLMS row
/// update: four (two took 5 % fewer instructions but 10 % more time per learner sample;
/// docs/PERFORMANCE.md).
pub(crate) const LANES: usize = 4;

/// `Σ a_i b_i`.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Checks a slice's length.
pub(crate) fn check_len(
    what: &'static str,
    slice: &[f64],
    expected: usize,
) -> Result<(), IdentError> {
    if slice.len() == expected {
        Ok(())
    } else {
        Err(IdentError::Dimension {
            what,
            expected,
            got: slice.len(),
        })
    }
}

/// Checks that every entry is finite.
pub(crate) fn check_finite(what: &'static str, slice: &[f64]) -> Result<(), IdentError> {
    if all_finite(slice) {
        Ok(())
    } else {
        Err(IdentError::NonFinite { what })
    }
}

/// Whether every entry is finite, without an early exit (no branch per entry: the loop
/// vectorises, and finite data, the usual case, is read to the end anyway).
pub(crate) fn all_finite(slice: &[f64]) -> bool {
    slice.iter().fold(true, |finite, v| finite & v.is_finite())
}
