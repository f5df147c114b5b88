//! Per-channel (SISO) baselines and the [`PerAxis`] controller that runs r of them side
//! by side.
//!
//! The FLC, SMC and PID baselines control each tracked output with its own command,
//! ignoring the coupling between channels (that coupling is what the U-model learns):
//! channel i computes u_i = C_i(r_i, y_i), then the vector u is clipped to the
//! [`CommandLimits`].

use alloc::string::String;
use alloc::vec::Vec;

use num_traits::Float;

use crate::gate::{GateSettings, InnovationGate, Verdict};
use crate::{CommandLimits, ControlError, Controller, Diagnostics, MAX_CHANNELS, check_len};

/// A single-input single-output control law for one channel of a [`PerAxis`] controller.
///
/// [`PerAxis`] calls [`ChannelController::step`] only with finite inputs (it guards
/// non-finite ones itself) and clips the returned value to the channel's limits; an
/// implementation must keep its internal state finite whatever finite inputs it gets, and
/// may return a non-finite value on overflow (the guard replaces it by the last command).
pub trait ChannelController: Sized {
    /// The settings one channel is built from (a scenario-file struct).
    type Settings;

    /// The report name of a [`PerAxis`] controller of this channel type.
    const NAME: &'static str;

    /// Builds one channel sampled every `sample_period_s` seconds.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] or [`ControlError::Invalid`] when a setting
    /// or the sample period is invalid.
    fn new(settings: &Self::Settings, sample_period_s: f64) -> Result<Self, ControlError>;

    /// Computes the unclipped command for one sample from a finite `reference` and
    /// `measurement`. `lower ≤ upper` are the channel's command limits (possibly infinite),
    /// for laws that need them (e.g. the PID's anti-windup).
    fn step(&mut self, reference: f64, measurement: f64, lower: f64, upper: f64) -> f64;

    /// Returns the channel to its freshly built state.
    fn reset(&mut self);

    /// Forgets the rate estimator's memory (the next sample has zero rate, as after
    /// [`reset`](Self::reset)) and keeps every other state, the integrators included.
    /// [`PerAxis`] calls it when the channel's gate re-centres: the measurement jumped,
    /// and a rate taken across the jump would only kick the command.
    fn restart_rates(&mut self);
}

/// r independent [`ChannelController`]s behind the [`Controller`] trait:
/// `reference_dim = measurement_dim = command_dim = r`, channel i maps
/// `(reference[i], measurement[i])` to `command[i]`.
///
/// Guards: a channel whose reference or measurement is not finite holds its last command,
/// its state untouched, and [`crate::StepFlags::non_finite_input`] is set (the other
/// channels keep working: a dropped depth reading does not freeze surge and sway). A
/// channel whose measurement the channel's [`InnovationGate`] rejects does the same and
/// sets [`crate::StepFlags::gated`]; the innovation is the change of the measurement since
/// the channel's last accepted one, in output units (an exact repeat, a frozen sensor, is
/// not judged). So a spike never enters a derivative filter or an integrator. When the
/// gate re-centres (a jump that persisted), lets a jump through because it is still
/// warming up ([`InnovationGate::is_unjudged_jump`]), or lets through the measurement's
/// return to the level it had before the last re-centring (an innovation beyond the gate
/// of the sane data, [`InnovationGate::is_beyond_the_sane_gate`], that brings the
/// measurement nearer that level than the jump is long: an offset held past the
/// re-centring, whose own innovations made its ring wide enough to pass the return), the
/// channel's rate estimator restarts at the new level
/// ([`ChannelController::restart_rates`]), so the jump does not enter the derivative
/// either.
/// Every command passes through [`CommandLimits::apply`], so it is finite and inside the
/// limits; [`crate::StepFlags::saturated`] reports a clip.
#[derive(Debug, Clone)]
pub struct PerAxis<C> {
    name: String,
    channels: Vec<C>,
    limits: CommandLimits,
    last_command: Vec<f64>,
    candidate: Vec<f64>,
    /// One single-channel gate per channel.
    gates: Vec<InnovationGate>,
    /// Each channel's last accepted measurement (NaN before the first).
    accepted: Vec<f64>,
    /// Per channel, the measurement accepted last before the gate's last re-centring (NaN
    /// before any): the level a return after a held offset comes back to.
    before_recentring: Vec<f64>,
    diagnostics: Diagnostics,
}

impl<C: ChannelController> PerAxis<C> {
    /// One channel per entry of `settings`, all sampled every `sample_period_s` seconds,
    /// with command limits `limits` (one entry per channel). Named [`ChannelController::NAME`].
    ///
    /// # Errors
    ///
    /// [`ControlError::Dimension`] when `limits` has a different length than `settings`,
    /// [`ControlError::Invalid`] when there are no channels, and the channel
    /// constructor's errors.
    pub fn new(
        settings: &[C::Settings],
        sample_period_s: f64,
        limits: CommandLimits,
    ) -> Result<Self, ControlError> {
        if settings.is_empty() {
            return Err(ControlError::Invalid {
                what: "channel settings",
                reason: "a per-axis controller needs at least one channel",
            });
        }
        if limits.len() != settings.len() {
            return Err(ControlError::Dimension {
                what: "command limits (one per channel)",
                expected: settings.len(),
                got: limits.len(),
            });
        }
        let channels = settings
            .iter()
            .map(|s| C::new(s, sample_period_s))
            .collect::<Result<Vec<_>, _>>()?;
        let mut last_command = alloc::vec![0.0; channels.len()];
        limits.zero_command(&mut last_command);
        let candidate = last_command.clone();
        let gate = InnovationGate::new(GateSettings::default(), 1)?;
        let mut controller = Self {
            name: String::from(C::NAME),
            gates: alloc::vec![gate; channels.len()],
            accepted: alloc::vec![f64::NAN; channels.len()],
            before_recentring: alloc::vec![f64::NAN; channels.len()],
            channels,
            limits,
            last_command,
            candidate,
            diagnostics: Diagnostics::default(),
        };
        controller.diagnostics.channels = controller.channels.len().min(MAX_CHANNELS);
        Ok(controller)
    }

    /// Renames the controller (e.g. to tell two tunings apart in one comparison).
    #[must_use]
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Replaces the innovation gate of every channel (by default
    /// [`GateSettings::default`], in the channels' output units).
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] for invalid settings.
    pub fn with_gate(mut self, settings: GateSettings) -> Result<Self, ControlError> {
        let gate = InnovationGate::new(settings, 1)?;
        self.gates.fill(gate);
        Ok(self)
    }

    /// The innovation gates, one per channel.
    pub fn gates(&self) -> &[InnovationGate] {
        &self.gates
    }

    /// The channels, in order.
    pub fn channels(&self) -> &[C] {
        &self.channels
    }

    /// The command limits.
    pub fn limits(&self) -> &CommandLimits {
        &self.limits
    }
}

impl<C: ChannelController> Controller for PerAxis<C> {
    fn name(&self) -> &str {
        &self.name
    }

    fn reference_dim(&self) -> usize {
        self.channels.len()
    }

    fn measurement_dim(&self) -> usize {
        self.channels.len()
    }

    fn command_dim(&self) -> usize {
        self.channels.len()
    }

    fn step(
        &mut self,
        reference: &[f64],
        measurement: &[f64],
        command: &mut [f64],
    ) -> Result<(), ControlError> {
        let r = self.channels.len();
        check_len("reference", reference, r)?;
        check_len("measurement", measurement, r)?;
        check_len("command", command, r)?;
        let mut non_finite_input = false;
        let (mut gated, mut recentred) = (false, false);
        for i in 0..r {
            let (r_i, y_i) = (reference[i], measurement[i]);
            self.candidate[i] = self.last_command[i];
            if !(r_i.is_finite() && y_i.is_finite()) {
                non_finite_input = true;
                continue;
            }
            let accepted = self.accepted[i];
            let innovation = (accepted.is_finite() && y_i != accepted).then_some(y_i - accepted);
            let gate = &self.gates[i];
            let jump = innovation.is_some_and(|nu| {
                gate.is_unjudged_jump(0, nu)
                    || (gate.is_beyond_the_sane_gate(0, nu)
                        && Float::abs(y_i - self.before_recentring[i]) < 0.5 * Float::abs(nu))
            });
            let verdict = self.gates[i].judge(&[innovation]);
            recentred |= verdict == Verdict::Recentred;
            if !verdict.passes() {
                gated = true;
                continue;
            }
            if verdict == Verdict::Recentred {
                self.before_recentring[i] = accepted;
            }
            if verdict == Verdict::Recentred || jump {
                self.channels[i].restart_rates();
            }
            self.accepted[i] = y_i;
            let (lower, upper) = (self.limits.lower()[i], self.limits.upper()[i]);
            self.candidate[i] = self.channels[i].step(r_i, y_i, lower, upper);
        }
        let saturated = self
            .limits
            .apply(&self.candidate, &self.last_command, command);
        self.last_command.copy_from_slice(command);
        self.diagnostics.flags.non_finite_input = non_finite_input;
        self.diagnostics.flags.gated = gated;
        self.diagnostics.flags.gate_recentred = recentred;
        self.diagnostics.flags.saturated = saturated;
        self.diagnostics.rejected_samples = self.gates.iter().map(InnovationGate::rejected).sum();
        Ok(())
    }

    fn reset(&mut self) {
        for channel in &mut self.channels {
            channel.reset();
        }
        for gate in &mut self.gates {
            gate.reset();
        }
        self.accepted.fill(f64::NAN);
        self.before_recentring.fill(f64::NAN);
        self.limits.zero_command(&mut self.last_command);
        let channels = self.diagnostics.channels;
        self.diagnostics = Diagnostics {
            channels,
            ..Diagnostics::default()
        };
    }

    fn diagnostics(&self) -> Option<&Diagnostics> {
        Some(&self.diagnostics)
    }
}
