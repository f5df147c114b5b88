//! Sliding mode controller (paper Section IV-C, Eqs. 65–70, Tables 3–4), one per channel.
//!
//! Per channel, with the tracking error e = y − y_d, a sliding variable s of the channel's
//! relative degree (Slotine and Li 1991, Eq. 7.3, s = (d/dt + γ)ⁿ⁻¹ e, and its integral
//! form), with γ > 0 the bandwidth:
//!
//! - [`SlidingSurface::ErrorRate`], the paper's: s = ė + γ e, for a channel of relative
//!   degree two (a position driven by a force);
//! - [`SlidingSurface::ErrorIntegral`]: s = e + γ ∫e dt, for a channel of relative degree one
//!   (a speed driven by a thrust), with integral action.
//!
//! The control law (Eq. 67) is the equivalent control plus a switching term whose sign
//! function (Eq. 69) is softened by the boundary layer of thickness Φ (Eq. 70):
//!
//! ```text
//! u = u_eq − K sat(s/Φ),        sat(x) = sgn(x)  for |x| ≥ 1
//!                                        x       for |x| < 1
//! ```
//!
//! so inside the layer (|s| < Φ) the switching term is linear in s, −K s/Φ, and outside it
//! is ∓K. A positive command must push y up (a force along the axis).
//!
//! The equivalent control is optional. From a nominal model of the channel
//! ([`NominalModel`]) m v̇ + d_l v + d_q |v| v = u, where v = ẏ for the rate surface and
//! v = y for the integral one, setting ṡ = 0 with the reference's derivatives taken as zero
//! (no controller sees the reference ahead of time) gives
//!
//! ```text
//! u_eq = −m γ ε + d_l v + d_q |v| v,     ε = ė (rate surface),   ε = e (integral surface)
//! ```
//!
//! and on the nominal model the closed loop obeys ṡ = −(K/m) sat(s/Φ), the constant reaching
//! law of Eq. 68 with F = K/m outside the layer. Without the nominal model u_eq = 0 and the
//! switching term does all the work.
//!
//! The integral surface's integrator takes the step h e only while the result stays
//! inside the boundary layer or moves s towards it (conditional integration, as the PID's
//! anti-windup), so a saturated reaching phase does not wind it up.
//!
//! Why two surfaces: the rate surface feeds ẏ back, and on the USV's surge channel
//! (Eq. 81, whose −28.77 s term passes the command straight into ẏ with the wrong sign)
//! that is unstable. A run of the Table 4 surge preset with the rate surface
//! (γ = 2, command ±2, 0.2 m/s reference) limit-cycles at the full switching gain, y
//! swinging between about −0.43 and 0.83 m/s with a 3 s period; for every γ from 0.5 to
//! 10, with or without a 0.5 s rate filter, the MSE over the three speed windows is
//! 0.29–0.76 (m/s)², worse than a zero command. The integral surface tracks (see
//! [`USV_BANDWIDTH`]).
//!
//! # The paper's presets (Tables 3–4) in our units
//!
//! The tables print unit-free "controller output equations": u = (K₁ s)/10 with K₁ = 10
//! (ROV x), 7 (ROV y), 4 (USV heading); u = (K₂ s − s²)/6 with K₂ = 6 (ROV z), 3 (USV surge);
//! boundary layers Φ = 0.1 (ROV) and 0.7 (USV). We read each as the switching term acting on
//! the saturated sliding variable, with a gain on a normalised command: the switching gain
//! is K = (K_i / c) · u_scale, where c is the printed divisor (10 or 6) and u_scale the
//! channel's command scale, which we take to be its command limit (e.g. 100 N for the ROV's
//! surge: K_x = 100 N, K_y = 0.7 × 70.7 N, K_z = 70.7 N). Two further decisions:
//!
//! - the sign: the printed equations add +K s; with e = y − y_d that is positive feedback,
//!   so we take the standard reaching-law sign −K sat(s/Φ);
//! - the −s² term of the z and USV-surge equations is even in s, so it would push harder one
//!   way than the other (at |s| = Φ the normalised command would be +5/6 one way and −7/6
//!   the other) and no sliding-mode argument supports it: we drop it and keep the odd,
//!   saturated part.
//!
//! The paper gives no bandwidth γ; ours are [`ROV_BANDWIDTH`] and [`USV_BANDWIDTH`], and
//! the USV's surge preset uses the integral surface (above).
//!
//! Reference: Slotine and Li (1991), *Applied Nonlinear Control*, Prentice Hall, ch. 7
//! (sliding surfaces, Sec. 7.1; the boundary layer, Sec. 7.3); Fossen (2011), *Handbook of
//! Marine Craft Hydrodynamics and Motion Control*, Wiley, ch. 12.

use num_traits::Float;
use serde::{Deserialize, Serialize};

use crate::channel::ChannelController;
use crate::rate::{DerivativeSource, RateEstimator, saturate_finite};
use crate::{ControlError, PerAxis, validate};

/// Eq. 70: the boundary-layer saturation sat(s/Φ), i.e. s/Φ clamped to
/// [−1, 1]. `boundary_layer` must be > 0; NaN in gives NaN out.
pub fn boundary_layer_saturation(s: f64, boundary_layer: f64) -> f64 {
    (s / boundary_layer).clamp(-1.0, 1.0)
}

/// Nominal model of one channel for the equivalent control:
/// m v̇ + d_l v + d_q |v| v = u in the channel's command units, with v = ẏ
/// for [`SlidingSurface::ErrorRate`] (e.g. the ROV's surge, Table 2: m = 115 kg,
/// d_l = 26.114 N·s/m, d_q = 145.76 N·s²/m²) and v = y for
/// [`SlidingSurface::ErrorIntegral`] (a speed channel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalModel {
    /// m, command per unit of v̇ (kg for a force on a position). Finite, > 0.
    pub mass: f64,
    /// d_l, command per unit of v (N·s/m). Finite, ≥ 0.
    pub linear_damping: f64,
    /// d_q, command per unit of v² (N·s²/m²). Finite, ≥ 0.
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

    /// The equivalent control u_eq = −m γ ε + d_l v + d_q |v| v (module docs).
    fn equivalent_control(&self, bandwidth: f64, epsilon: f64, v: f64) -> f64 {
        -self.mass * bandwidth * epsilon
            + self.linear_damping * v
            + self.quadratic_damping * Float::abs(v) * v
    }
}

/// The sliding variable s (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlidingSurface {
    /// s = ė + γ e (the paper's; relative degree two). s and Φ are in output
    /// units per second.
    #[default]
    ErrorRate,
    /// s = e + γ ∫e dt (relative degree one, integral action). s and Φ are in
    /// output units.
    ErrorIntegral,
}

/// Settings of one SMC channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlidingModeSettings {
    /// The sliding variable.
    pub surface: SlidingSurface,
    /// γ, the bandwidth of the sliding surface, in 1/s: on the surface the error decays as
    /// exp(−γ t). Finite, > 0.
    pub bandwidth: f64,
    /// K, the switching gain, in command units (N for a force). Finite, ≥ 0.
    pub switching_gain: f64,
    /// Φ, the boundary-layer thickness on s, in the units of s (see [`SlidingSurface`]).
    /// Finite, > 0.
    pub boundary_layer: f64,
    /// Nominal model for the equivalent control; `None`: u_eq = 0.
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
            surface: SlidingSurface::ErrorRate,
            bandwidth: 1.0,
            switching_gain: 1.0,
            boundary_layer: PAPER_ROV_BOUNDARY_LAYER,
            nominal: None,
            derivative_source: DerivativeSource::Error,
            derivative_filter_s: 0.0,
        }
    }
}

/// Table 3, ROV channels x, y, z: the printed tuning parameters K₁, K₁, K₂.
pub const PAPER_ROV_TUNING: [f64; 3] = [10.0, 7.0, 6.0];

/// Table 3: the divisors c of the printed output equations (u = (K₁ s)/10,
/// u = (K₂ s − s²)/6). The switching gain is K_i / c of the command scale.
pub const PAPER_ROV_DIVISOR: [f64; 3] = [10.0, 10.0, 6.0];

/// Table 3: the ROV's boundary layer Φ = 0.1 (m/s), all three channels.
pub const PAPER_ROV_BOUNDARY_LAYER: f64 = 0.1;

/// Table 4, USV channels heading ψ and surge speed u: the printed K₁, K₂.
pub const PAPER_USV_TUNING: [f64; 2] = [4.0, 3.0];

/// Table 4: the divisors c of the printed output equations (10 and 6).
pub const PAPER_USV_DIVISOR: [f64; 2] = [10.0, 6.0];

/// Table 4: the USV's boundary layer Φ = 0.7 (rad/s on heading, m/s² on surge speed).
pub const PAPER_USV_BOUNDARY_LAYER: f64 = 0.7;

/// Our sliding-surface bandwidth γ for the ROV's x, y, z channels, in 1/s (the paper
/// gives none). On the surge axis alone (the feasibility study of docs/DESIGN.md §9:
/// |X| ≤ 100 N, 5 m then 10 m) the Table 3 preset gives MSE 3.894 / 3.571 / 3.533 /
/// 3.529 m² (0–20 s) for γ = 0.25 / 0.5 / 1 / 2, against the time-optimal floor 3.53,
/// overshoot under 1 mm: γ = 1 is within 0.1 % of the floor and keeps the slowest surface
/// that does.
pub const ROV_BANDWIDTH: f64 = 1.0;

/// Our sliding-surface bandwidths γ for the USV's heading (rate surface) and surge-speed
/// (integral surface) channels, in 1/s (the paper gives none), from runs on the paper's
/// USV set-up (h = 0.01 s; Nomoto K = 0.25 1/s, T = 1 s, rudder ±35°, the 5° heading
/// steps every 30 s; Eq. 81 with command ±2 and 0.2 / 0.4 / 0.8 m/s over
/// 0–60 / 60–180 / 180–240 s), with the Table 4 gains:
///
/// - heading: MSE per step 1.9e-3 / 9.0e-4 / 4.3e-4 / 2.9e-4 rad² for γ = 1 / 2 / 5 / 10,
///   overshoot of a 5° step 0 / 1.1 / 10.5 % for γ = 2 / 5 / 10: γ = 5;
/// - surge: MSE per window 4.7e-3, 2.1e-3, 1.2e-2 (γ = 0.1); 4.3e-3, 1.8e-3, 9.8e-3
///   (γ = 0.3); 4.5e-3, 1.8e-3, 9.5e-3 (γ = 0.5); 1.3e-2, 4.6e-3, 1.0e-2 (γ = 0.8).
///   Inside the layer the law is a PI with k_p = K/Φ, k_i = γ K/Φ, whose
///   loop on Eq. 81 is stable only for γ < 0.84 (Routh): γ = 0.3 takes the flat optimum
///   with margin. (Best PI over a grid for comparison: 2.4e-3, 1.2e-3, 9.5e-3.)
pub const USV_BANDWIDTH: [f64; 2] = [5.0, 0.3];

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
    /// K = [`PAPER_ROV_TUNING`] / [`PAPER_ROV_DIVISOR`] × `command_scale` (the command the
    /// paper's unit output stands for, per channel: we take the channel's command limit, e.g.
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
    /// K = [`PAPER_USV_TUNING`] / [`PAPER_USV_DIVISOR`] × `command_scale` (rudder limit,
    /// thruster command limit), Φ = [`PAPER_USV_BOUNDARY_LAYER`], γ = [`USV_BANDWIDTH`], no
    /// nominal model; the heading on the rate surface, the surge speed on the integral
    /// surface (module docs: the rate surface limit-cycles on Eq. 81).
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] when a command scale is not finite and > 0.
    pub fn paper_usv(command_scale: [f64; 2]) -> Result<[Self; 2], ControlError> {
        let [heading, surge] = paper_preset(
            PAPER_USV_TUNING,
            PAPER_USV_DIVISOR,
            command_scale,
            USV_BANDWIDTH,
            PAPER_USV_BOUNDARY_LAYER,
        )?;
        Ok([
            heading,
            Self {
                surface: SlidingSurface::ErrorIntegral,
                ..surge
            },
        ])
    }
}

/// Presets with K = (K_i / c) · u_scale per channel (module docs).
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
    sample_period_s: f64,
    /// ∫e dt of the integral surface, in output units · s; always finite.
    error_integral: f64,
    rate: RateEstimator,
}

impl SlidingModeChannel {
    /// The channel's settings.
    pub fn settings(&self) -> &SlidingModeSettings {
        &self.settings
    }

    /// The integral surface's ∫e dt (0 for the rate surface).
    pub fn error_integral(&self) -> f64 {
        self.error_integral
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
            sample_period_s,
            error_integral: 0.0,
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
        // (s, ε, v) of the module docs. Finite + (possibly infinite) is never NaN, and sat
        // maps ±∞ to ±1.
        let (sliding, epsilon, v) = match s.surface {
            SlidingSurface::ErrorRate => {
                let error_rate = saturate_finite(rates.measurement - rates.reference);
                (
                    error_rate + s.bandwidth * error,
                    error_rate,
                    rates.measurement,
                )
            }
            SlidingSurface::ErrorIntegral => {
                let integral = self.error_integral + self.sample_period_s * error;
                let candidate = error + s.bandwidth * integral;
                let held = error + s.bandwidth * self.error_integral;
                // Conditional integration; NaN fails both tests and freezes the integrator.
                let integrate = Float::abs(candidate) < s.boundary_layer
                    || Float::abs(candidate) < Float::abs(held);
                if integrate && integral.is_finite() {
                    self.error_integral = integral;
                }
                (
                    error + s.bandwidth * self.error_integral,
                    error,
                    measurement,
                )
            }
        };
        let switching = -s.switching_gain * boundary_layer_saturation(sliding, s.boundary_layer);
        let equivalent = s.nominal.map_or(0.0, |nominal| {
            nominal.equivalent_control(s.bandwidth, epsilon, v)
        });
        equivalent + switching
    }

    fn reset(&mut self) {
        self.error_integral = 0.0;
        self.rate.reset();
    }

    fn restart_rates(&mut self) {
        self.rate.reset();
    }
}
