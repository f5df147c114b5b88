//! Excitation signals for identifying a plant before closed-loop control: random steps or a
//! chirp, within the command limits. A logged excitation run fitted by
//! `umv_ident::fit_batch` initialises [`crate::UModelController`]: in the feasibility study
//! such a fit reached the physical floor where online learning from the constant θ = 0.1 did
//! not, because closed-loop data without excitation do not identify the model
//! (docs/DESIGN.md, §9).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::validate::{non_negative, positive};
use crate::{CommandLimits, ControlError};

/// The shape of an excitation signal. Amplitudes are per command channel, in command units,
/// and are clipped to the command limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ExcitationSignal {
    /// Each channel holds a level drawn uniformly from [−amplitude, amplitude] for a hold
    /// time drawn uniformly from [min_hold_s, max_hold_s], independently of the others.
    RandomSteps {
        /// Amplitude per channel.
        amplitude: Vec<f64>,
        /// Shortest hold, s (> 0).
        min_hold_s: f64,
        /// Longest hold, s (≥ min_hold_s).
        max_hold_s: f64,
    },
    /// A linear chirp amplitude·sin(2π(f₀t + (f₁ − f₀)t²/(2T)) + φ_i) sweeping f₀ → f₁ over
    /// T, with channel i phase-shifted by φ_i = 2πi/n so the channels are not collinear.
    Chirp {
        /// Amplitude per channel.
        amplitude: Vec<f64>,
        /// Start frequency f₀, Hz.
        start_hz: f64,
        /// End frequency f₁, Hz.
        end_hz: f64,
        /// Sweep duration T, s.
        duration_s: f64,
    },
}

/// A seeded excitation generator; [`Excitation::next`] gives one command per sample.
#[derive(Debug, Clone)]
pub struct Excitation {
    signal: ExcitationSignal,
    limits: CommandLimits,
    sample_period_s: f64,
    rng: ChaCha8Rng,
    sample: u64,
    levels: Vec<f64>,
    remaining: Vec<u64>,
}

impl Excitation {
    /// A generator for `limits.len()` channels at sample period `sample_period_s`.
    ///
    /// # Errors
    ///
    /// [`ControlError::Dimension`] when an amplitude list does not have one entry per
    /// channel; [`ControlError::OutOfRange`] with the value for a non-finite or negative
    /// amplitude, hold time, frequency, duration or sample period;
    /// [`ControlError::Invalid`] for a longest hold shorter than the shortest.
    pub fn new(
        signal: ExcitationSignal,
        limits: CommandLimits,
        sample_period_s: f64,
        seed: u64,
    ) -> Result<Self, ControlError> {
        positive("sample_period_s", sample_period_s)?;
        let amplitude = match &signal {
            ExcitationSignal::RandomSteps {
                amplitude,
                min_hold_s,
                max_hold_s,
            } => {
                positive("excitation.min_hold_s", *min_hold_s)?;
                positive("excitation.max_hold_s", *max_hold_s)?;
                if max_hold_s < min_hold_s {
                    return Err(ControlError::Invalid {
                        what: "excitation hold times",
                        reason: "need min_hold_s ≤ max_hold_s",
                    });
                }
                amplitude
            }
            ExcitationSignal::Chirp {
                amplitude,
                start_hz,
                end_hz,
                duration_s,
            } => {
                non_negative("excitation.start_hz", *start_hz)?;
                non_negative("excitation.end_hz", *end_hz)?;
                positive("excitation.duration_s", *duration_s)?;
                amplitude
            }
        };
        if amplitude.len() != limits.len() {
            return Err(ControlError::Dimension {
                what: "excitation amplitude (one per channel)",
                expected: limits.len(),
                got: amplitude.len(),
            });
        }
        // 2a finite: the level is drawn from [−a, a], whose width must be finite.
        if let Some(&value) = amplitude
            .iter()
            .find(|a| !(a.is_finite() && **a >= 0.0 && (2.0 * **a).is_finite()))
        {
            return Err(ControlError::OutOfRange {
                what: "excitation amplitude",
                value,
                expected: "finite and ≥ 0 (at most f64::MAX / 2)",
            });
        }
        let channels = limits.len();
        Ok(Self {
            signal,
            limits,
            sample_period_s,
            rng: ChaCha8Rng::seed_from_u64(seed),
            sample: 0,
            levels: vec![0.0; channels],
            remaining: vec![0; channels],
        })
    }

    /// Writes the next command (inside the limits) and advances one sample.
    ///
    /// # Errors
    ///
    /// [`ControlError::Dimension`] when `command` does not have one entry per channel.
    pub fn next(&mut self, command: &mut [f64]) -> Result<(), ControlError> {
        crate::check_len("excitation command", command, self.limits.len())?;
        let t = self.sample as f64 * self.sample_period_s;
        match &self.signal {
            ExcitationSignal::RandomSteps {
                amplitude,
                min_hold_s,
                max_hold_s,
            } => {
                let channels = self
                    .levels
                    .iter_mut()
                    .zip(&mut self.remaining)
                    .zip(amplitude);
                for ((level, remaining), &a) in channels {
                    if *remaining == 0 {
                        *level = if a > 0.0 {
                            self.rng.random_range(-a..=a)
                        } else {
                            0.0
                        };
                        let hold = self.rng.random_range(*min_hold_s..=*max_hold_s);
                        *remaining = ((hold / self.sample_period_s).round() as u64).max(1);
                    }
                    *remaining -= 1;
                }
            }
            ExcitationSignal::Chirp {
                amplitude,
                start_hz,
                end_hz,
                duration_s,
            } => {
                let tau = t % duration_s;
                let phase = 2.0
                    * core::f64::consts::PI
                    * (start_hz * tau + (end_hz - start_hz) * tau * tau / (2.0 * duration_s));
                let channels = self.levels.len() as f64;
                for (i, (level, &a)) in self.levels.iter_mut().zip(amplitude).enumerate() {
                    let shift = 2.0 * core::f64::consts::PI * i as f64 / channels;
                    *level = a * (phase + shift).sin();
                }
            }
        }
        for (i, (out, &level)) in command.iter_mut().zip(&self.levels).enumerate() {
            *out = self.limits.clamp(i, level).0;
        }
        self.sample += 1;
        Ok(())
    }
}
