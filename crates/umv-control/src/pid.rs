//! PID controller with a filtered derivative and anti-windup, one per channel: the
//! baseline every user expects.
//!
//! Parallel form, with e = r − y:
//!
//! ```text
//! u_k = k_p e_k + I_k + k_d D_k,        I_k = I_{k−1} + k_i h e_k
//! ```
//!
//! where D_k is the rate of the error (or, by default, of −y: derivative on the
//! measurement, so reference steps cause no kick), the backward-Euler discretisation of
//! the filtered derivative s/(T_f s + 1) of the signal x:
//!
//! ```text
//! D_k = (T_f D_{k−1} + (x_k − x_{k−1})) / (T_f + h)
//! ```
//!
//! the raw backward difference (x_k − x_{k−1})/h for T_f = 0.
//!
//! **Anti-windup by conditional integration** (integrator clamping): the integrator takes
//! the step k_i h e_k only if the resulting command lies inside the limits, or if the
//! step drives a command that is beyond a limit back towards it while |k_p e + k_d D|
//! is at most the width of the command range (beyond that no I inside the range could
//! move the clipped command, and a huge error would swing I across it in one step).
//! Otherwise I is frozen,
//! so a long saturation does not wind it up and the loop recovers without the overshoot of
//! a wound-up integrator. This needs no extra tuning constant (back-calculation needs a
//! tracking time). $I$ itself is clamped to the command limits: a larger $I$ could not move
//! the clipped command, so from anywhere it unwinds in at most
//! $(u_{max} - u_{min}) / (k_i h |e|)$ samples.
//!
//! **Bumpless reset**: [`ChannelController::reset`] clears the integrator and the
//! derivative's memory; the first sample after a reset (or construction) has D = 0, so
//! the command starts at k_p e without a derivative spike.
//!
//! # Typical gains
//!
//! For a channel with inertia m, linear damping d_l and a desired closed-loop natural
//! frequency ω (rad/s) with damping ratio ζ ≈ 0.7–1 (pole placement on
//! m ÿ + d_l ẏ = u):
//!
//! - k_p ≈ m ω² (command per output unit);
//! - k_d ≈ 2 ζ m ω − d_l (command per output unit per second), ≥ 0;
//! - k_i ≈ k_p ω / 10 or 0 (command per output unit-second): small, it only
//!   removes the steady-state offset;
//! - T_f ≈ k_d / (N k_p) with N = 5–20, and at least a few sample periods.
//!
//! For the ROV (m = 115 kg, d_l ≈ 26–59 N·s/m, |X| ≤ 100 N) ω = 0.5–2 rad/s gives
//! k_p ≈ 30–460 N/m, k_d ≈ 60–430 N·s/m, k_i ≈ 0–90 N/(m·s). The thrust limit, not the
//! gains, bounds the step response here: the ROV saturates for errors beyond
//! |X|_max / k_p. On the surge axis alone (the feasibility study of docs/DESIGN.md §9: 5 m
//! then 10 m steps, |X| ≤ 100 N) the ζ = 1 PD of this rule gives MSE
//! 4.51 / 3.59 / 3.54 / 3.53 m² over 0–20 s for ω = 0.5 / 1 / 1.5 / 2 rad/s, overshoot under
//! 1 mm, against the time-optimal floor 3.53.
//!
//! Reference: Åström and Hägglund (2006), *Advanced PID Control*, ISA, ch. 3 (filtering,
//! windup, bumpless transfer); Åström and Murray (2008), *Feedback Systems*, Sec. 10.4–10.5.

use num_traits::Float;
use serde::{Deserialize, Serialize};

use crate::channel::ChannelController;
use crate::rate::{DerivativeSource, RateEstimator, saturate_finite};
use crate::{ControlError, PerAxis, validate};

/// Settings of one PID channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidSettings {
    /// k_p, command per output unit (N/m for a position loop). Finite, ≥ 0.
    pub kp: f64,
    /// k_i, command per output unit-second (N/(m·s)). Finite, ≥ 0.
    pub ki: f64,
    /// k_d, command per output unit per second (N·s/m). Finite, ≥ 0.
    pub kd: f64,
    /// T_f, time constant of the derivative's first-order low-pass, in s (0 = raw
    /// backward difference). Finite, ≥ 0.
    pub derivative_filter_s: f64,
    /// Which signal the derivative acts on (default: the measurement).
    pub derivative_source: DerivativeSource,
}

impl Default for PidSettings {
    fn default() -> Self {
        Self {
            kp: 1.0,
            ki: 0.0,
            kd: 0.0,
            derivative_filter_s: 0.0,
            derivative_source: DerivativeSource::Measurement,
        }
    }
}

impl PidSettings {
    /// Checks every setting.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] naming the first invalid setting.
    pub fn validate(&self) -> Result<(), ControlError> {
        validate::non_negative("kp", self.kp)?;
        validate::non_negative("ki", self.ki)?;
        validate::non_negative("kd", self.kd)?;
        validate::non_negative("derivative_filter_s", self.derivative_filter_s)?;
        Ok(())
    }
}

/// One channel of the PID controller (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PidChannel {
    settings: PidSettings,
    /// ki · h, the integrator's gain per sample.
    integral_gain_per_sample: f64,
    /// I, the integrator's state, in command units; always finite.
    integral: f64,
    rate: RateEstimator,
}

impl PidChannel {
    /// The channel's settings.
    pub fn settings(&self) -> &PidSettings {
        &self.settings
    }

    /// The integrator's state I, in command units.
    pub fn integral(&self) -> f64 {
        self.integral
    }
}

/// The PID controller: one [`PidChannel`] per axis.
pub type PidController = PerAxis<PidChannel>;

impl ChannelController for PidChannel {
    type Settings = PidSettings;

    const NAME: &'static str = "pid";

    fn new(settings: &PidSettings, sample_period_s: f64) -> Result<Self, ControlError> {
        settings.validate()?;
        let rate = RateEstimator::new(
            settings.derivative_source,
            sample_period_s,
            settings.derivative_filter_s,
        )?;
        Ok(Self {
            settings: *settings,
            integral_gain_per_sample: settings.ki * sample_period_s,
            integral: 0.0,
            rate,
        })
    }

    fn step(&mut self, reference: f64, measurement: f64, lower: f64, upper: f64) -> f64 {
        let s = &self.settings;
        let error = saturate_finite(reference - measurement);
        let rates = self.rate.update(reference, measurement);
        let error_rate = saturate_finite(rates.reference - rates.measurement);
        let proportional_derivative = s.kp * error + s.kd * error_rate;
        let increment = self.integral_gain_per_sample * error;
        let integral = self.integral + increment;
        let command = proportional_derivative + integral;
        // Conditional integration; NaN fails every comparison and freezes the integrator.
        // With I inside [lower, upper], I can move the clipped command only while
        // |P + D| ≤ upper − lower: beyond that it is frozen too.
        let integrate = (lower..=upper).contains(&command)
            || (Float::abs(proportional_derivative) <= upper - lower
                && ((command > upper && increment < 0.0) || (command < lower && increment > 0.0)));
        if integrate && integral.is_finite() {
            // I alone never leaves the command range: beyond it, it could not move the
            // clipped command, only delay its return (unwinding takes bounded time).
            self.integral = integral.clamp(lower, upper);
        }
        proportional_derivative + self.integral
    }

    fn reset(&mut self) {
        self.integral = 0.0;
        self.rate.reset();
    }

    fn restart_rates(&mut self) {
        self.rate.reset();
    }
}
