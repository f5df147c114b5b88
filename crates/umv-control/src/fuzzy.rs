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
//! f(e_n, ė_n) = Σ_ij w_ij c_ij / Σ_ij w_ij
//! ```
//!
//! With the product AND the denominator is 1 and f is the bilinear interpolation of the
//! table between the peaks; in either case f is a convex combination of table entries,
//! so −0.75 ≤ f ≤ 0.75.
//!
//! # Two forms
//!
//! The **position form** (the paper's, the default) maps the surface to the command
//! itself, a nonlinear PD:
//!
//! ```text
//! u_k = k_u f(e_n,k, ė_n,k)
//! ```
//!
//! It holds a non-zero command only with a non-zero error, so on a plant that needs a
//! steady command (a vessel at cruising speed) it leaves an offset: on ẏ = −a y + b u with
//! a constant reference r and a steady error e inside the linear core of f (|k_e e| ≤ 2/3,
//! where f(e_n, 0) = 0.75 e_n), the offset is
//!
//! ```text
//! e_∞ = r / (1 + K),        K = 0.75 k_e k_u b / a
//! ```
//!
//! The **incremental form** (the PI-type fuzzy controller) maps the surface to the
//! command's rate of change, integrated over the sample period h and clamped to the
//! channel's command limits [u_min, u_max]:
//!
//! ```text
//! u_k = clamp(u_{k−1} + h k_u f(e_n,k, ė_n,k), u_min, u_max),        u_{−1} = 0
//! ```
//!
//! so k_u is in command units per second and the command ramps at most 0.75 k_u per
//! second whatever the sample period. Near the origin f = 0.75 (e_n + ė_n) (on the cells
//! around it, either table), so the form is a PI: u ≈ 0.75 k_u (k_ė e + k_e ∫e dt). A
//! steady command needs f(e_n, 0) = 0, and f(e_n, 0) has the sign of e_n (column Z of
//! either table is negative above Z, zero at Z, positive below), so every equilibrium has
//! zero error.
//! **Anti-windup**: the accumulated command is the clamped one, so it never winds past an
//! actuator limit, and the loop leaves a limit on the first sample its increment points back
//! inside. A reference step under [`DerivativeSource::Error`] moves the command by at most
//! 0.75 h k_u (one sample at the saturated rate), not a spike.
//!
//! # Rule tables
//!
//! [`RuleTable::Printed`] (the default) is Table 5 exactly as printed ([`RULE_TABLE`]).
//! With rows i = NL…PL and columns j = PL…NL in the printed order (both indexed 0…6), the
//! printed table is Toeplitz, as its caption says (c_ij depends on i − j only), but one
//! diagonal breaks the progression of the others: i − j = 0, 1, 2 read 0, 0.25, 0.5 and
//! i − j ≥ 4 reads 0.75, while i − j = 3 — the entries (e, ė) = (Z, PL), (PS, PM),
//! (PM, PS), (PL, Z) — reads 0.25 where the progression gives 0.75, so the surface is not
//! monotone there (the diagonal i − j = −3 reads −0.75, as the progression gives).
//! [`RuleTable::Pattern`] ([`PATTERN_TABLE`]) is the table the progression gives,
//!
//! ```text
//! c_ij = clamp(0.25 (i − j), −0.75, 0.75)
//! ```
//!
//! Toeplitz too, and non-decreasing in e and in ė.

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

/// Table 5 as the progression of its diagonals gives it (module docs):
/// c_ij = clamp(0.25 (i − j), −0.75, 0.75) in [`RULE_TABLE`]'s layout, which it matches
/// except on the diagonal i − j = 3, where the printed table reads 0.25.
pub const PATTERN_TABLE: [[f64; FUZZY_SETS]; FUZZY_SETS] = [
    // ė:  PL     PM     PS     Z      NS     NM     NL
    [0.0, -0.25, -0.5, -0.75, -0.75, -0.75, -0.75], // e = NL
    [0.25, 0.0, -0.25, -0.5, -0.75, -0.75, -0.75],  // e = NM
    [0.5, 0.25, 0.0, -0.25, -0.5, -0.75, -0.75],    // e = NS
    [0.75, 0.5, 0.25, 0.0, -0.25, -0.5, -0.75],     // e = Z
    [0.75, 0.75, 0.5, 0.25, 0.0, -0.25, -0.5],      // e = PS
    [0.75, 0.75, 0.75, 0.5, 0.25, 0.0, -0.25],      // e = PM
    [0.75, 0.75, 0.75, 0.75, 0.5, 0.25, 0.0],       // e = PL
];

/// Which rule constants c_ij the controller uses (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RuleTable {
    /// Table 5 exactly as printed ([`RULE_TABLE`]).
    #[default]
    Printed,
    /// Table 5 as the progression of its diagonals gives it ([`PATTERN_TABLE`]):
    /// monotone.
    Pattern,
}

impl RuleTable {
    /// The constants, in [`RULE_TABLE`]'s layout.
    pub fn constants(self) -> &'static [[f64; FUZZY_SETS]; FUZZY_SETS] {
        match self {
            Self::Printed => &RULE_TABLE,
            Self::Pattern => &PATTERN_TABLE,
        }
    }

    /// The smallest and largest constant: the bounds of the surface.
    fn extremes(self) -> (f64, f64) {
        match self {
            Self::Printed => PRINTED_EXTREMES,
            Self::Pattern => PATTERN_EXTREMES,
        }
    }
}

/// The smallest and largest entries of `table`.
const fn extremes(table: &[[f64; FUZZY_SETS]; FUZZY_SETS]) -> (f64, f64) {
    let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut i = 0;
    while i < FUZZY_SETS * FUZZY_SETS {
        let c = table[i / FUZZY_SETS][i % FUZZY_SETS];
        lowest = lowest.min(c);
        highest = highest.max(c);
        i += 1;
    }
    (lowest, highest)
}

const PRINTED_EXTREMES: (f64, f64) = extremes(&RULE_TABLE);
const PATTERN_EXTREMES: (f64, f64) = extremes(&PATTERN_TABLE);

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

/// What the surface drives (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FuzzyForm {
    /// The command: u_k = k_u f (the paper's; a nonlinear PD).
    #[default]
    Position,
    /// The command's rate: u_k = clamp(u_{k−1} + h k_u f, u_min, u_max) (a nonlinear PI
    /// with anti-windup).
    Incremental,
}

/// Membership degrees of the seven sets at `x`, clamped to [−1, 1] (module docs).
fn memberships(x: f64) -> [f64; FUZZY_SETS] {
    let x = x.clamp(-1.0, 1.0);
    SET_PEAKS.map(|peak| (1.0 - 3.0 * Float::abs(x - peak)).max(0.0))
}

/// The normalised Sugeno surface f(e_n, ė_n) of `table` (module docs): inputs are clamped
/// to [−1, 1]; the result lies in [−0.75, 0.75], and is NaN only for a NaN input.
pub fn fuzzy_surface(error_n: f64, error_rate_n: f64, and: AndOperator, table: RuleTable) -> f64 {
    let mu_e = memberships(error_n);
    let mu_rate = memberships(error_rate_n);
    let mut weighted = 0.0;
    let mut total = 0.0;
    for (&m_e, row) in mu_e.iter().zip(table.constants()) {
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
    let (lowest, highest) = table.extremes();
    (weighted / total).clamp(lowest, highest)
}

/// Settings of one FLC channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FuzzySettings {
    /// k_e: e_n = k_e (r − y), in 1/(output unit); the error that saturates the input is
    /// 1/k_e. Finite, > 0.
    pub error_gain: f64,
    /// k_ė: ė_n = k_ė ė, in s/(output unit). Finite, > 0.
    pub rate_gain: f64,
    /// k_u. Position form: u = k_u f, in command units; since |f| ≤ 0.75, full command
    /// needs k_u = limit / 0.75. Incremental form: u̇ = k_u f, in command units per
    /// second; the command ramps at most 0.75 k_u per second. Finite, > 0.
    pub output_gain: f64,
    /// Whether the surface gives the command or its rate (default: the command, as in the
    /// paper).
    pub form: FuzzyForm,
    /// The rule constants (default: Table 5 as printed).
    pub rule_table: RuleTable,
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
            form: FuzzyForm::Position,
            rule_table: RuleTable::Printed,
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

/// One channel of the fuzzy logic controller (module docs): e = r − y, ė by backward
/// difference, and the command k_u f(k_e e, k_ė ė) or its increment h k_u f.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzyChannel {
    settings: FuzzySettings,
    /// h k_u, the incremental form's gain per sample.
    increment_gain: f64,
    /// u_{k−1}, the incremental form's accumulated command: finite, and inside the limits
    /// after the first step.
    command: f64,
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
            increment_gain: sample_period_s * settings.output_gain,
            command: 0.0,
            rate: RateEstimator::new(
                settings.derivative_source,
                sample_period_s,
                settings.derivative_filter_s,
            )?,
        })
    }

    fn step(&mut self, reference: f64, measurement: f64, lower: f64, upper: f64) -> f64 {
        let s = &self.settings;
        let error = saturate_finite(reference - measurement);
        let rates = self.rate.update(reference, measurement);
        let error_rate = saturate_finite(rates.reference - rates.measurement);
        // Gains are finite and > 0, so the products are never NaN (±∞ clamps to ±1).
        let f = fuzzy_surface(
            s.error_gain * error,
            s.rate_gain * error_rate,
            s.and_operator,
            s.rule_table,
        );
        match s.form {
            FuzzyForm::Position => s.output_gain * f,
            FuzzyForm::Incremental => {
                // Anti-windup: the state is the clamped command. The sum of two finite
                // values may overflow to ±∞, which the clamp (or, for infinite limits,
                // the saturation) brings back to a finite value; NaN cannot arise.
                self.command =
                    saturate_finite((self.command + self.increment_gain * f).clamp(lower, upper));
                self.command
            }
        }
    }

    fn reset(&mut self) {
        self.command = 0.0;
        self.rate.reset();
    }

    fn restart_rates(&mut self) {
        self.rate.reset();
    }
}
