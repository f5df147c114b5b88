//! Fuzzy logic controller (paper Section IV-B, Table 5): a zero-order Sugeno controller on
//! the error and its rate, one per channel.
//!
//! Inputs, normalised and clamped: e_n = clamp(k_e e, −1, 1) and ė_n = clamp(k_ė ė, −1, 1)
//! with e = r − y.
//! Seven triangular sets NL, NM, NS, Z, PS, PM, PL on each input, with peaks
//! p_i = −1, −2/3, −1/3, 0, 1/3, 2/3, 1, each reaching zero at its neighbours' peaks:
//!
//! ```text
//! μ_i(x) = max(0, 1 − 3 |x − p_i|)
//! ```
//!
//! the end sets NL and PL being shoulders (1 beyond ±1, which the clamp realises). The sets
//! form a partition of unity, Σ_i μ_i(x) = 1. Rule (i, j) — "if e is A_i and ė is A_j then
//! u = c_ij" — fires with strength w_ij = μ_i(e_n) ∧ μ_j(ė_n) (product, or minimum), and
//! the weighted average over all 49 rules (Sugeno defuzzification) is the normalised surface
//!
//! ```text
//! f(e_n, ė_n) = Σ_ij w_ij c_ij / Σ_ij w_ij,        u = k_u f(e_n, ė_n)
//! ```
//!
//! With the product AND the denominator is 1 and f is the bilinear interpolation of the
//! table between the peaks; in either case f is a convex combination of table entries,
//! so −0.75 ≤ f ≤ 0.75.
//!
//! The constants c_ij are Table 5 exactly as printed ([`RULE_TABLE`]). The printed
//! table departs from the Toeplitz pattern its caption announces on one diagonal: the
//! entries (e, ė) = (Z, PL), (PS, PM), (PM, PS), (PL, Z) read 0.25 where the pattern gives
//! 0.75, so the surface is not monotone there. We keep the printed values.
//!
//! Reference: Takagi and Sugeno (1985), "Fuzzy identification of systems and its
//! applications to modeling and control", IEEE Trans. SMC 15(1).

use num_traits::Float;
use serde::{Deserialize, Serialize};

use crate::channel::ChannelController;
use crate::rate::{DerivativeSource, RateEstimator, saturate_finite};
use crate::{ControlError, PerAxis, validate};

/// Number of fuzzy sets on each input.
pub const FUZZY_SETS: usize = 7;

/// Peaks of the sets NL, NM, NS, Z, PS, PM, PL on a normalised input.
pub const SET_PEAKS: [f64; FUZZY_SETS] =
    [-1.0, -2.0 / 3.0, -1.0 / 3.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];

/// Table 5, exactly as printed: `RULE_TABLE[i][j]` is the output constant for e in set i
/// (rows NL, NM, NS, Z, PS, PM, PL, top to bottom) and ė in the set of column j, whose
/// columns run **PL, PM, PS, Z, NS, NM, NL** (left to right, the table's order).
pub const RULE_TABLE: [[f64; FUZZY_SETS]; FUZZY_SETS] = [
    // ė:  PL     PM     PS     Z      NS     NM     NL
    [0.0, -0.25, -0.5, -0.75, -0.75, -0.75, -0.75], // e = NL
    [0.25, 0.0, -0.25, -0.5, -0.75, -0.75, -0.75],  // e = NM
    [0.5, 0.25, 0.0, -0.25, -0.5, -0.75, -0.75],    // e = NS
    [0.25, 0.5, 0.25, 0.0, -0.25, -0.5, -0.75],     // e = Z
    [0.75, 0.25, 0.5, 0.25, 0.0, -0.25, -0.5],      // e = PS
    [0.75, 0.75, 0.25, 0.5, 0.25, 0.0, -0.25],      // e = PM
    [0.75, 0.75, 0.75, 0.25, 0.5, 0.25, 0.0],       // e = PL
];

/// The fuzzy AND combining the two inputs' membership degrees into a rule's strength.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AndOperator {
    /// w = μ_e · μ_ė (the surface is then bilinear between the peaks).
    #[default]
    Product,
    /// w = min(μ_e, μ_ė).
    Minimum,
}

impl AndOperator {
    fn combine(self, a: f64, b: f64) -> f64 {
        match self {
            Self::Product => a * b,
            Self::Minimum => a.min(b),
        }
    }
}

/// Membership degrees of the seven sets at `x`, clamped to [−1, 1] (module docs).
fn memberships(x: f64) -> [f64; FUZZY_SETS] {
    let x = x.clamp(-1.0, 1.0);
    SET_PEAKS.map(|peak| (1.0 - 3.0 * Float::abs(x - peak)).max(0.0))
}

/// The normalised Sugeno surface f(e_n, ė_n) of Table 5 (module docs): inputs are
/// clamped to [−1, 1]; the result lies in [−0.75, 0.75], and is NaN only for a NaN input.
pub fn fuzzy_surface(error_n: f64, error_rate_n: f64, and: AndOperator) -> f64 {
    let mu_e = memberships(error_n);
    let mu_rate = memberships(error_rate_n);
    let mut weighted = 0.0;
    let mut total = 0.0;
    for (&m_e, row) in mu_e.iter().zip(&RULE_TABLE) {
        // The table's columns run PL → NL: the rate's memberships in reverse order.
        for (&m_rate, &constant) in mu_rate.iter().rev().zip(row) {
            let strength = and.combine(m_e, m_rate);
            weighted += strength * constant;
            total += strength;
        }
    }
    // total ≥ 1 for inputs in [−1, 1], so the division is safe: with the memberships
    // (a, 1 − a) and (b, 1 − b) of the two active sets of each input, the product's
    // strengths sum to 1 and the minimum's to 2 − |a − b| − |a + b − 1| ≥ 1.
    // A convex combination of table entries; the clamp removes the last-ulp rounding
    // excess so that the documented bound holds exactly.
    (weighted / total).clamp(TABLE_EXTREMES.0, TABLE_EXTREMES.1)
}

/// The smallest and largest entries of [`RULE_TABLE`]: the bounds of the surface.
const TABLE_EXTREMES: (f64, f64) = {
    let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut i = 0;
    while i < FUZZY_SETS * FUZZY_SETS {
        let c = RULE_TABLE[i / FUZZY_SETS][i % FUZZY_SETS];
        lowest = lowest.min(c);
        highest = highest.max(c);
        i += 1;
    }
    (lowest, highest)
};

/// Settings of one FLC channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FuzzySettings {
    /// k_e: e_n = k_e (r − y), in 1/(output unit); the error that saturates the input is
    /// 1/k_e. Finite, > 0.
    pub error_gain: f64,
    /// k_ė: ė_n = k_ė ė, in s/(output unit). Finite, > 0.
    pub rate_gain: f64,
    /// k_u: u = k_u f, in command units. Since |f| ≤ 0.75, full command needs
    /// k_u = limit / 0.75. Finite, > 0.
    pub output_gain: f64,
    /// The fuzzy AND.
    pub and_operator: AndOperator,
    /// Which signal's rate is ė (the paper: the error's).
    pub derivative_source: DerivativeSource,
    /// Time constant of the first-order low-pass on ė, in s (0 = raw backward
    /// difference). Finite, ≥ 0.
    pub derivative_filter_s: f64,
}

impl Default for FuzzySettings {
    fn default() -> Self {
        Self {
            error_gain: 1.0,
            rate_gain: 1.0,
            output_gain: 1.0,
            and_operator: AndOperator::Product,
            derivative_source: DerivativeSource::Error,
            derivative_filter_s: 0.0,
        }
    }
}

impl FuzzySettings {
    /// Checks every setting.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] naming the first invalid setting.
    pub fn validate(&self) -> Result<(), ControlError> {
        validate::positive("error_gain", self.error_gain)?;
        validate::positive("rate_gain", self.rate_gain)?;
        validate::positive("output_gain", self.output_gain)?;
        validate::non_negative("derivative_filter_s", self.derivative_filter_s)?;
        Ok(())
    }
}

/// One channel of the fuzzy logic controller: u = k_u f(k_e e, k_ė ė) with e = r − y and ė
/// by backward difference.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzyChannel {
    settings: FuzzySettings,
    rate: RateEstimator,
}

impl FuzzyChannel {
    /// The channel's settings.
    pub fn settings(&self) -> &FuzzySettings {
        &self.settings
    }
}

/// The fuzzy logic controller: one [`FuzzyChannel`] per axis.
pub type FuzzyController = PerAxis<FuzzyChannel>;

impl ChannelController for FuzzyChannel {
    type Settings = FuzzySettings;

    const NAME: &'static str = "flc";

    fn new(settings: &FuzzySettings, sample_period_s: f64) -> Result<Self, ControlError> {
        settings.validate()?;
        Ok(Self {
            settings: *settings,
            rate: RateEstimator::new(
                settings.derivative_source,
                sample_period_s,
                settings.derivative_filter_s,
            )?,
        })
    }

    fn step(&mut self, reference: f64, measurement: f64, _lower: f64, _upper: f64) -> f64 {
        let s = &self.settings;
        let error = saturate_finite(reference - measurement);
        let rates = self.rate.update(reference, measurement);
        let error_rate = saturate_finite(rates.reference - rates.measurement);
        // Gains are finite and > 0, so the products are never NaN (±∞ clamps to ±1).
        s.output_gain
            * fuzzy_surface(
                s.error_gain * error,
                s.rate_gain * error_rate,
                s.and_operator,
            )
    }

    fn reset(&mut self) {
        self.rate.reset();
    }

    fn restart_rates(&mut self) {
        self.rate.reset();
    }
}
