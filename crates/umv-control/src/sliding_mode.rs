//! Sliding mode controller (paper Section IV-C, Eqs. 65–70, Tables 3–4), one per channel.
//!
//! Per channel, with the tracking error $e = y - y_d$ and the sliding variable
//!
//! $$ s = \dot e + \gamma e, \qquad \gamma > 0 \text{ (the bandwidth)}, $$
//!
//! the control law (Eq. 67) is the equivalent control plus a switching term whose sign
//! function (Eq. 69) is softened by the boundary layer of thickness Φ (Eq. 70):
//!
//! $$ u = u_{eq} - K\, \mathrm{sat}(s / \Phi), \qquad
//!    \mathrm{sat}(x) = \begin{cases} \mathrm{sgn}(x) & |x| \ge 1 \\ x & |x| < 1 \end{cases} $$
//!
//! so inside the layer ($|s| < \Phi$) the switching term is linear in s, $-K s / \Phi$,
//! and outside it is $\mp K$. A positive command must push y up (a force along the axis).
//!
//! The equivalent control is optional. From a nominal second-order model of the channel,
//! $m \ddot y + d_l \dot y + d_q |\dot y| \dot y = u$ ([`NominalModel`]), setting
//! $\dot s = \ddot y - \ddot y_d + \gamma \dot e = 0$ with $\ddot y_d = 0$ (no controller
//! sees the reference ahead of time) gives
//!
//! $$ u_{eq} = -m \gamma \dot e + d_l \dot y + d_q |\dot y| \dot y, $$
//!
//! and on the nominal model the closed loop obeys $\dot s = -(K/m)\,\mathrm{sat}(s/\Phi)$,
//! the constant reaching law of Eq. 68 with $F = K/m$ outside the layer. Without the
//! nominal model $u_{eq} = 0$ and the switching term does all the work.
//!
//! # The paper's presets (Tables 3–4) in our units
//!
//! The tables print unit-free "controller output equations": $u = (K_1 s)/10$ with
//! $K_1 = 10$ (ROV x), 7 (ROV y), 4 (USV heading); $u = (K_2 s - s^2)/6$ with $K_2 = 6$
//! (ROV z), 3 (USV surge); boundary layers Φ = 0.1 (ROV) and 0.7 (USV). We read each as
//! the switching term acting on the saturated sliding variable, with a gain on a
//! normalised command: the switching gain is $K = (K_i / c) \cdot u_{\text{scale}}$, where
//! $c$ is the printed divisor (10 or 6) and $u_{\text{scale}}$ the channel's command scale,
//! which we take to be its command limit (e.g. 100 N for the ROV's surge: $K_x$ = 100 N,
//! $K_y$ = 0.7 × 70.7 N, $K_z$ = 70.7 N). Two further decisions:
//!
//! - the sign: the printed equations add $+K s$; with $e = y - y_d$ that is positive
//!   feedback, so we take the standard reaching-law sign $-K\,\mathrm{sat}(s/\Phi)$;
//! - the $-s^2$ term of the z and USV-surge equations is even in s, so it would push
//!   harder one way than the other (at $|s| = \Phi$ the normalised command would be
//!   $-7/6$ one way and $+5/6$ the other) and no sliding-mode argument supports it: we
//!   drop it and keep the odd, saturated part.
//!
//! The paper gives no bandwidth γ; ours are [`ROV_BANDWIDTH`] and [`USV_BANDWIDTH`].
//!
//! Reference: Slotine and Li (1991), *Applied Nonlinear Control*, ch. 7 (boundary layer,
//! Sec. 7.3); Fossen (2011), *Handbook of Marine Craft Hydrodynamics and Motion Control*,
//! Sec. 12.3.

use num_traits::Float;
use serde::{Deserialize, Serialize};

use crate::channel::ChannelController;
use crate::rate::{DerivativeSource, RateEstimator, saturate_finite};
use crate::{ControlError, PerAxis, validate};

/// Eq. 70: the boundary-layer saturation $\mathrm{sat}(s/\Phi)$, i.e. $s/\Phi$ clamped to
/// [−1, 1]. `boundary_layer` must be > 0; NaN in gives NaN out.
pub fn boundary_layer_saturation(s: f64, boundary_layer: f64) -> f64 {
    (s / boundary_layer).clamp(-1.0, 1.0)
}

/// Nominal model of one channel for the equivalent control:
/// $m \ddot y + d_l \dot y + d_q |\dot y| \dot y = u$, in the channel's command units
/// (e.g. the ROV's surge, Table 2: m = 115 kg, $d_l$ = 26.114 N·s/m, $d_q$ = 145.76 N·s²/m²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalModel {
    /// m, command per output acceleration (kg for a force on a position). Finite, > 0.
    pub mass: f64,
    /// $d_l$, command per output rate (N·s/m). Finite, ≥ 0.
    pub linear_damping: f64,
    /// $d_q$, command per squared output rate (N·s²/m²). Finite, ≥ 0.
    pub quadratic_damping: f64,
}

impl NominalModel {
    /// Checks every parameter.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] naming the first invalid parameter.
    pub fn validate(&self) -> Result<(), ControlError> {
        validate::positive("nominal.mass", self.mass)?;
        validate::non_negative("nominal.linear_damping", self.linear_damping)?;
        validate::non_negative("nominal.quadratic_damping", self.quadratic_damping)?;
        Ok(())
    }

    /// The equivalent control $u_{eq} = -m\gamma\dot e + d_l \dot y + d_q|\dot y|\dot y$
    /// (module docs).
    fn equivalent_control(&self, bandwidth: f64, error_rate: f64, output_rate: f64) -> f64 {
        -self.mass * bandwidth * error_rate
            + self.linear_damping * output_rate
            + self.quadratic_damping * Float::abs(output_rate) * output_rate
    }
}

/// Settings of one SMC channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlidingModeSettings {
    /// γ, the bandwidth of the sliding surface $s = \dot e + \gamma e$, in 1/s: on the
    /// surface the error decays as $e^{-\gamma t}$. Finite, > 0.
    pub bandwidth: f64,
    /// K, the switching gain, in command units (N for a force). Finite, ≥ 0.
    pub switching_gain: f64,
    /// Φ, the boundary-layer thickness on s, in output units per second. Finite, > 0.
    pub boundary_layer: f64,
    /// Nominal model for the equivalent control; `None`: $u_{eq} = 0$.
    pub nominal: Option<NominalModel>,
    /// Which signal's rate is ė (the paper: the error's).
    pub derivative_source: DerivativeSource,
    /// Time constant of the first-order low-pass on the rates, in s (0 = raw backward
    /// difference). Finite, ≥ 0.
    pub derivative_filter_s: f64,
}

impl Default for SlidingModeSettings {
    fn default() -> Self {
        Self {
            bandwidth: 1.0,
            switching_gain: 1.0,
            boundary_layer: PAPER_ROV_BOUNDARY_LAYER,
            nominal: None,
            derivative_source: DerivativeSource::Error,
            derivative_filter_s: 0.0,
        }
    }
}

/// Table 3, ROV channels x, y, z: the printed tuning parameters $K_1, K_1, K_2$.
pub const PAPER_ROV_TUNING: [f64; 3] = [10.0, 7.0, 6.0];

/// Table 3: the divisors c of the printed output equations ($u = (K_1 s)/10$,
/// $u = (K_2 s - s^2)/6$). The switching gain is $K_i / c$ of the command scale.
pub const PAPER_ROV_DIVISOR: [f64; 3] = [10.0, 10.0, 6.0];

/// Table 3: the ROV's boundary layer Φ = 0.1 (m/s), all three channels.
pub const PAPER_ROV_BOUNDARY_LAYER: f64 = 0.1;

/// Table 4, USV channels heading ψ and surge speed u: the printed $K_1, K_2$.
pub const PAPER_USV_TUNING: [f64; 2] = [4.0, 3.0];

/// Table 4: the divisors c of the printed output equations (10 and 6).
pub const PAPER_USV_DIVISOR: [f64; 2] = [10.0, 6.0];

/// Table 4: the USV's boundary layer Φ = 0.7 (rad/s on heading, m/s² on surge speed).
pub const PAPER_USV_BOUNDARY_LAYER: f64 = 0.7;

/// Our sliding-surface bandwidth γ for the ROV's x, y, z channels, in 1/s (the paper
/// gives none). On the surface the approach speed is γ|e|, so γ must be small enough
/// that the thrusters can brake from the top speed the demand allows: with 100 N on
/// 115 kg the ROV tops out near 0.75 m/s and brakes at about 1.5 m/s².
pub const ROV_BANDWIDTH: f64 = 1.0;

/// Our sliding-surface bandwidth γ for the USV's heading and surge-speed channels, in 1/s
/// (the paper gives none).
pub const USV_BANDWIDTH: [f64; 2] = [1.0, 1.0];

impl SlidingModeSettings {
    /// Checks every setting.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] naming the first invalid setting.
    pub fn validate(&self) -> Result<(), ControlError> {
        validate::positive("bandwidth", self.bandwidth)?;
        validate::non_negative("switching_gain", self.switching_gain)?;
        validate::positive("boundary_layer", self.boundary_layer)?;
        validate::non_negative("derivative_filter_s", self.derivative_filter_s)?;
        if let Some(nominal) = &self.nominal {
            nominal.validate()?;
        }
        Ok(())
    }

    /// Table 3's ROV presets for the x, y, z channels:
    /// $K = $ [`PAPER_ROV_TUNING`] / [`PAPER_ROV_DIVISOR`] × `command_scale` (the command the paper's unit
    /// output stands for, per channel: we take the channel's command limit, e.g.
    /// `[100.0, 70.7, 70.7]` N), Φ = [`PAPER_ROV_BOUNDARY_LAYER`], γ = [`ROV_BANDWIDTH`],
    /// no nominal model.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] when a command scale is not finite and > 0.
    pub fn paper_rov(command_scale: [f64; 3]) -> Result<[Self; 3], ControlError> {
        paper_preset(
            PAPER_ROV_TUNING,
            PAPER_ROV_DIVISOR,
            command_scale,
            [ROV_BANDWIDTH; 3],
            PAPER_ROV_BOUNDARY_LAYER,
        )
    }

    /// Table 4's USV presets for the heading and surge-speed channels:
    /// $K = $ [`PAPER_USV_TUNING`] / [`PAPER_USV_DIVISOR`] × `command_scale` (rudder limit, thruster command
    /// limit), Φ = [`PAPER_USV_BOUNDARY_LAYER`], γ = [`USV_BANDWIDTH`], no nominal model.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] when a command scale is not finite and > 0.
    pub fn paper_usv(command_scale: [f64; 2]) -> Result<[Self; 2], ControlError> {
        paper_preset(
            PAPER_USV_TUNING,
            PAPER_USV_DIVISOR,
            command_scale,
            USV_BANDWIDTH,
            PAPER_USV_BOUNDARY_LAYER,
        )
    }
}

/// Presets with $K = (K_i / c)\, u_{\text{scale}}$ per channel (module docs).
fn paper_preset<const N: usize>(
    tuning: [f64; N],
    divisor: [f64; N],
    command_scale: [f64; N],
    bandwidth: [f64; N],
    boundary_layer: f64,
) -> Result<[SlidingModeSettings; N], ControlError> {
    let mut presets = [SlidingModeSettings::default(); N];
    for (i, preset) in presets.iter_mut().enumerate() {
        let scale = validate::positive("command_scale", command_scale[i])?;
        *preset = SlidingModeSettings {
            bandwidth: bandwidth[i],
            switching_gain: tuning[i] / divisor[i] * scale,
            boundary_layer,
            ..SlidingModeSettings::default()
        };
    }
    Ok(presets)
}

/// One channel of the sliding mode controller (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SlidingModeChannel {
    settings: SlidingModeSettings,
    rate: RateEstimator,
}

impl SlidingModeChannel {
    /// The channel's settings.
    pub fn settings(&self) -> &SlidingModeSettings {
        &self.settings
    }
}

/// The sliding mode controller: one [`SlidingModeChannel`] per axis.
pub type SlidingModeController = PerAxis<SlidingModeChannel>;

impl ChannelController for SlidingModeChannel {
    type Settings = SlidingModeSettings;

    const NAME: &'static str = "smc";

    fn new(settings: &SlidingModeSettings, sample_period_s: f64) -> Result<Self, ControlError> {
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
        let error = saturate_finite(measurement - reference);
        let rates = self.rate.update(reference, measurement);
        let error_rate = saturate_finite(rates.measurement - rates.reference);
        // Finite + (possibly infinite) is never NaN; sat maps ±∞ to ±1.
        let sliding = error_rate + s.bandwidth * error;
        let switching = -s.switching_gain * boundary_layer_saturation(sliding, s.boundary_layer);
        let equivalent = s.nominal.map_or(0.0, |nominal| {
            nominal.equivalent_control(s.bandwidth, error_rate, rates.measurement)
        });
        equivalent + switching
    }

    fn reset(&mut self) {
        self.rate.reset();
    }
}
