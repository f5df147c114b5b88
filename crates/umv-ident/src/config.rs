//! The structure of a U-model: dimensions, free response, horizon and signal scales.
//!
//! A configuration is plain data (serde, unknown fields rejected) and is validated by
//! [`UModelConfig::validate`], which [`crate::UModel::new`] calls.

use alloc::vec;
use alloc::vec::Vec;

use serde::{Deserialize, Serialize};

use crate::IdentError;

/// Largest number of outputs r and inputs n.
pub const MAX_DIM: usize = 6;
/// Largest polynomial degree N of the input.
pub const MAX_DEGREE: usize = 5;
/// Largest number of RBF neurons K per output row.
pub const MAX_NEURONS: usize = 16;
/// Largest number of past outputs (lags) in the free response.
pub const MAX_LAGS: usize = 8;
/// Smallest signal scale, RBF width or velocity scale a configuration may give.
pub const MIN_SCALE: f64 = 1e-9;
/// Largest signal scale, RBF width or velocity scale, and largest magnitude of an RBF
/// centre, an initial parameter or a saved parameter: beyond these the regressor of an
/// ordinary measurement underflows or overflows.
pub const MAX_MAGNITUDE: f64 = 1e9;

/// Largest prediction horizon H, samples (100 s at the paper's 100 Hz): the learner keeps
/// the last H regressors, so H bounds its memory.
pub const MAX_HORIZON: usize = 10_000;

/// Structure of a MIMO U-model with r outputs and n inputs (Eq. 12):
///
/// ```text
/// ŷ_{k+H,ρ} = W_ρ·φ(z_{k,ρ}) + A_ρ·z_k + b_ρ + Σ_{j=1..N} B_{j,ρ}·u_k^{∘j},   ρ = 1..r
/// ```
///
/// in scaled units (`y/output_scale`, `u/input_scale`). The paper's structure is
/// [`UModelConfig::paper`]: H = 1, N = 3, K = 5 RBF neurons on the measured output, no linear
/// term or bias, every parameter 0.1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UModelConfig {
    /// Number of outputs r (1..=6).
    pub outputs: usize,
    /// Number of inputs n (1..=6).
    pub inputs: usize,
    /// Polynomial degree N in the input (1..=5); the paper uses 3.
    #[serde(default = "default_degree")]
    pub degree: usize,
    /// The free response B_0 (the part that does not depend on u_k).
    #[serde(default)]
    pub free_response: FreeResponse,
    /// Prediction horizon H ≥ 1, one for every row or one per row: row ρ predicts
    /// y_{k+H_ρ} from u_k (docs/DESIGN.md, §3 "Prediction horizon"); H = 1 is the
    /// paper's structure.
    #[serde(default)]
    pub horizon: Horizon,
    /// Per-input scale: the model sees `u_i / input_scale[i]` (empty = all 1).
    #[serde(default)]
    pub input_scale: Vec<f64>,
    /// Per-output scale: the model predicts `y_ρ / output_scale[ρ]` (empty = all 1).
    #[serde(default)]
    pub output_scale: Vec<f64>,
    /// Initial value of every parameter (the paper: 0.1).
    #[serde(default = "default_initial_parameter")]
    pub initial_parameter: f64,
}

fn default_degree() -> usize {
    3
}

fn default_initial_parameter() -> f64 {
    0.1
}

/// The prediction horizon: one for every output row (`horizon = 10` in a file), or one per
/// row (`horizon = [20, 150]`), e.g. a short one for a heading and a long one for a
/// non-minimum-phase surge channel.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Horizon {
    /// The same H for every row.
    Uniform(usize),
    /// H_ρ per row.
    PerRow(Vec<usize>),
}

impl Default for Horizon {
    /// H = 1, the paper's.
    fn default() -> Self {
        Self::Uniform(1)
    }
}

impl Horizon {
    /// The horizon of row `row`.
    pub fn of(&self, row: usize) -> usize {
        match self {
            Self::Uniform(h) => *h,
            Self::PerRow(rows) => rows.get(row).copied().unwrap_or(1),
        }
    }

    /// The longest horizon (the depth of the learner's ring).
    pub fn max(&self) -> usize {
        match self {
            Self::Uniform(h) => *h,
            Self::PerRow(rows) => rows.iter().copied().max().unwrap_or(1),
        }
    }
}

/// The free response B_0 = W φ(z) + A z + b: each part switchable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FreeResponse {
    /// The RBF network of Eqs. 13–14 (`None`: no RBF term).
    #[serde(default)]
    pub rbf: Option<RbfConfig>,
    /// A linear term A z in the measured outputs (`None`: none). With it the free
    /// response is the ARX special case of the U-model's β_0.
    #[serde(default)]
    pub linear: Option<LinearTerms>,
    /// A constant bias b per row.
    #[serde(default)]
    pub bias: bool,
}

/// The RBF network on each output row (Eqs. 13–14):
/// `φ_m(z) = exp(−(z − c_m)²/β²)`, m = 1..K, with z the row's measured output (in physical
/// units, `lag` samples ago).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RbfConfig {
    /// Scalar centres c_m (K = centres.len(), 1..=16), in the output's physical units.
    pub centres: Vec<f64>,
    /// Width β > 0 (`None`: the spacing of the first two centres, or 1 for one centre).
    #[serde(default)]
    pub width: Option<f64>,
    /// Which past output feeds the network: 0 = y_k (the default).
    #[serde(default)]
    pub lag: usize,
}

impl RbfConfig {
    /// The ROV preset: centres 0, 2.5, 5, 7.5, 10 (Section IV-D.3).
    pub fn paper_rov() -> Self {
        Self {
            centres: vec![0.0, 2.5, 5.0, 7.5, 10.0],
            width: None,
            lag: 0,
        }
    }

    /// The USV preset: centres 0, 0.5, 1, 1.5, 2 (Section IV-D.3).
    pub fn paper_usv() -> Self {
        Self {
            centres: vec![0.0, 0.5, 1.0, 1.5, 2.0],
            width: None,
            lag: 0,
        }
    }

    /// The width β in use: the configured one, or the spacing of the first two centres.
    pub fn width_or_spacing(&self) -> f64 {
        self.width.unwrap_or_else(|| match self.centres.as_slice() {
            [a, b, ..] => (b - a).abs(),
            _ => 1.0,
        })
    }
}

/// The linear part `A z` of the free response: z holds, per output, the current scaled
/// output and either `lags` past ones or a velocity (the one-sample difference, which spans
/// the same space as one lag but is better scaled for nLMS).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearTerms {
    /// Past outputs y_{k−1} … y_{k−lags} besides y_k (0..=8).
    #[serde(default)]
    pub lags: usize,
    /// Per-output scale of the velocity feature `(y_k − y_{k−1}) / difference_scale[ρ]`:
    /// the one-sample change that counts as unit velocity, in output units (e.g. 0.5 m/s ×
    /// 0.01 s = 0.005 m). Empty: no velocity feature.
    #[serde(default)]
    pub difference_scale: Vec<f64>,
    /// `true`: every row sees every output's features (a coupled A); `false`: each row sees
    /// only its own output's.
    #[serde(default)]
    pub coupled: bool,
}

impl UModelConfig {
    /// The paper's structure for `outputs × inputs` (Section IV-D.3): N = 3, the given RBF
    /// centres (K = 5), H = 1, no linear term or bias, unit scales, parameters 0.1.
    pub fn paper(outputs: usize, inputs: usize, rbf: RbfConfig) -> Self {
        Self {
            outputs,
            inputs,
            degree: 3,
            free_response: FreeResponse {
                rbf: Some(rbf),
                linear: None,
                bias: false,
            },
            horizon: Horizon::Uniform(1),
            input_scale: Vec::new(),
            output_scale: Vec::new(),
            initial_parameter: 0.1,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    ///
    /// [`IdentError::OutOfRange`] naming the first field that is one number out of range,
    /// with its value (a dimension, degree, horizon, lag count or centre count outside its
    /// bounds; a scale or RBF width outside [[`MIN_SCALE`], [`MAX_MAGNITUDE`]]; an RBF
    /// centre or the initial parameter not finite or of magnitude beyond
    /// [`MAX_MAGNITUDE`]); [`IdentError::Invalid`] naming a field whose fault is its shape
    /// (a per-row horizon or scale list of the wrong length, a velocity feature beside lags).
    pub fn validate(&self) -> Result<(), IdentError> {
        let bad = |what, reason| Err(IdentError::Invalid { what, reason });
        check_count("outputs", self.outputs, 1, MAX_DIM, "between 1 and 6")?;
        check_count("inputs", self.inputs, 1, MAX_DIM, "between 1 and 6")?;
        check_count("degree", self.degree, 1, MAX_DEGREE, "between 1 and 5")?;
        let horizon = |h| check_count("horizon", h, 1, MAX_HORIZON, "between 1 and 10000 samples");
        horizon(self.horizon.max())?;
        if let Horizon::PerRow(rows) = &self.horizon {
            if rows.len() != self.outputs {
                return bad("horizon", "a per-row horizon needs one entry per output");
            }
            rows.iter().try_for_each(|&h| horizon(h))?;
        }
        check_magnitude("initial_parameter", &[self.initial_parameter])?;
        check_scales("input_scale", &self.input_scale, self.inputs)?;
        check_scales("output_scale", &self.output_scale, self.outputs)?;
        if let Some(rbf) = &self.free_response.rbf {
            check_count(
                "free_response.rbf.centres",
                rbf.centres.len(),
                1,
                MAX_NEURONS,
                "between 1 and 16 centres",
            )?;
            check_magnitude("free_response.rbf.centres", &rbf.centres)?;
            check_range("free_response.rbf.width", rbf.width_or_spacing())?;
            check_count("free_response.rbf.lag", rbf.lag, 0, MAX_LAGS, "at most 8")?;
        }
        if let Some(linear) = &self.free_response.linear {
            check_count(
                "free_response.linear.lags",
                linear.lags,
                0,
                MAX_LAGS,
                "at most 8",
            )?;
            if !linear.difference_scale.is_empty() {
                if linear.lags > 0 {
                    return bad(
                        "free_response.linear.difference_scale",
                        "a velocity feature with lags ≥ 1 repeats y_{k−1} (collinear regressor): use one or the other",
                    );
                }
                check_scales(
                    "free_response.linear.difference_scale",
                    &linear.difference_scale,
                    self.outputs,
                )?;
            }
        }
        Ok(())
    }
}

fn check_scales(what: &'static str, scales: &[f64], len: usize) -> Result<(), IdentError> {
    if !scales.is_empty() && scales.len() != len {
        return Err(IdentError::Invalid {
            what,
            reason: "must be empty or hold one entry per channel",
        });
    }
    scales.iter().try_for_each(|&s| check_range(what, s))
}

/// Requires a count (a dimension, degree, horizon or number of lags or centres) in
/// [`min`, `max`], `expected` saying so in words.
fn check_count(
    what: &'static str,
    count: usize,
    min: usize,
    max: usize,
    expected: &'static str,
) -> Result<(), IdentError> {
    if (min..=max).contains(&count) {
        Ok(())
    } else {
        Err(IdentError::OutOfRange {
            what,
            // A count far below 2^53: exact.
            #[allow(clippy::cast_precision_loss)]
            value: count as f64,
            expected,
        })
    }
}

/// Requires a positive `value` in [[`MIN_SCALE`], [`MAX_MAGNITUDE`]] (NaN is outside).
fn check_range(what: &'static str, value: f64) -> Result<(), IdentError> {
    if (MIN_SCALE..=MAX_MAGNITUDE).contains(&value) {
        Ok(())
    } else {
        Err(IdentError::OutOfRange {
            what,
            value,
            expected: "between 1e-9 and 1e9",
        })
    }
}

/// Requires every value to be finite with magnitude at most [`MAX_MAGNITUDE`].
pub(crate) fn check_magnitude(what: &'static str, values: &[f64]) -> Result<(), IdentError> {
    match values
        .iter()
        .find(|v| !v.is_finite() || v.abs() > MAX_MAGNITUDE)
    {
        Some(&value) => Err(IdentError::OutOfRange {
            what,
            value,
            expected: "magnitude at most 1e9",
        }),
        None => Ok(()),
    }
}

/// Where each part of a row's parameter vector θ_ρ (and regressor Φ_ρ) sits, Eq. 12's
/// layout: `[W (K) | A (F) | b (0 or 1) | B_1 (n) | B_2 (n) | … | B_N (n)]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Outputs r.
    pub outputs: usize,
    /// Inputs n.
    pub inputs: usize,
    /// Degree N.
    pub degree: usize,
    /// RBF neurons K per row (0 without an RBF term).
    pub neurons: usize,
    /// Linear free-response features F per row (0 without a linear term).
    pub features: usize,
    /// Whether a bias entry is present.
    pub bias: bool,
}

impl Layout {
    /// The layout of a (validated) configuration.
    pub fn of(config: &UModelConfig) -> Self {
        let free = &config.free_response;
        let features = free.linear.as_ref().map_or(0, |linear| {
            let per_output = 1 + linear.lags + usize::from(!linear.difference_scale.is_empty());
            if linear.coupled {
                per_output * config.outputs
            } else {
                per_output
            }
        });
        Self {
            outputs: config.outputs,
            inputs: config.inputs,
            degree: config.degree,
            neurons: free.rbf.as_ref().map_or(0, |rbf| rbf.centres.len()),
            features,
            bias: free.bias,
        }
    }

    /// Entries of the free part (RBF, linear, bias) of a row.
    pub fn free_len(&self) -> usize {
        self.neurons + self.features + usize::from(self.bias)
    }

    /// Entries of one row: P = K + F + bias + N·n.
    pub fn row_len(&self) -> usize {
        self.free_len() + self.degree * self.inputs
    }

    /// Entries of all rows: r·P.
    pub fn len(&self) -> usize {
        self.outputs * self.row_len()
    }

    /// Whether the model has no parameters (never, for a validated configuration).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Offset within a row of the coefficient of `u_i^j` (j = 1..N, i = 0..n−1): the entry
    /// B_{j,ρ,i} of Eq. 12.
    pub fn input_power_index(&self, power: usize, input: usize) -> usize {
        self.free_len() + (power - 1) * self.inputs + input
    }
}
