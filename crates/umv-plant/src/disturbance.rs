//! Disturbances the harness applies between steps: ocean current, sensor noise, payload
//! change.
//!
//! * [`Current`]: a horizontal ocean current in NED, v_c = V_c [cos β_c, sin β_c, 0]ᵀ, with
//!   speed V_c and direction β_c each a first-order Gauss–Markov (Ornstein–Uhlenbeck) process
//!   about its mean (Fossen 2011, Section 8.3): V̇_c = −(V_c − V̄_c)/τ_c + w. It is sampled
//!   exactly, x_{k+1} = x̄ + a (x_k − x̄) + σ √(1 − a²) ξ_k with a = e^{−Δt/τ_c},
//!   ξ_k ~ N(0, 1), so σ is the stationary standard deviation whatever Δt. With σ = 0 it is
//!   a constant current. The speed is kept ≥ 0.
//! * [`SensorNoise`]: additive zero-mean Gaussian noise per output channel.
//! * [`PayloadChange`]: a step in mass and buoyancy at a given time (applied by
//!   [`Rov::apply_payload_change`](crate::Rov::apply_payload_change)).
//!
//! All randomness is seeded (ChaCha8): the same seed gives the same sequence on every
//! platform.

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::PlantError;
use crate::error::{
    check_all_finite, check_all_non_negative, check_finite, check_len, check_non_negative,
    check_positive,
};

/// Settings of an ocean current (see module docs). Defaults: no current.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurrentSettings {
    /// Mean speed V̄_c (m/s, ≥ 0).
    pub speed_mps: f64,
    /// Mean direction β_c (rad): the NED heading towards which the water flows (0 = north).
    pub direction_rad: f64,
    /// Stationary standard deviation of the speed (m/s, ≥ 0; 0 = constant speed).
    pub speed_std_mps: f64,
    /// Stationary standard deviation of the direction (rad, ≥ 0; 0 = constant direction).
    pub direction_std_rad: f64,
    /// Correlation time τ_c (s, > 0) of both processes: how slowly the current varies.
    pub time_constant_s: f64,
    /// Seed of the random generator.
    pub seed: u64,
}

impl Default for CurrentSettings {
    fn default() -> Self {
        Self {
            speed_mps: 0.0,
            direction_rad: 0.0,
            speed_std_mps: 0.0,
            direction_std_rad: 0.0,
            time_constant_s: 60.0,
            seed: 0,
        }
    }
}

/// A constant or slowly varying horizontal ocean current in NED (see module docs).
#[derive(Debug, Clone)]
pub struct Current {
    settings: CurrentSettings,
    speed_mps: f64,
    direction_rad: f64,
    rng: ChaCha8Rng,
}

impl Current {
    /// A current starting at its mean speed and direction.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] / [`PlantError::OutOfRange`] for non-finite values, negative
    /// speeds or standard deviations, or a non-positive time constant.
    pub fn new(settings: &CurrentSettings) -> Result<Self, PlantError> {
        check_finite(settings.direction_rad, "current direction")?;
        check_positive(settings.time_constant_s, "current time constant (s)")?;
        for (what, value) in [
            ("current speed (m/s)", settings.speed_mps),
            (
                "current speed standard deviation (m/s)",
                settings.speed_std_mps,
            ),
            (
                "current direction standard deviation (rad)",
                settings.direction_std_rad,
            ),
        ] {
            check_non_negative(value, what)?;
        }
        Ok(Self {
            settings: *settings,
            speed_mps: settings.speed_mps,
            direction_rad: settings.direction_rad,
            rng: ChaCha8Rng::seed_from_u64(settings.seed),
        })
    }

    /// A constant current of `speed_mps` towards `direction_rad`.
    ///
    /// # Errors
    /// As [`Current::new`].
    pub fn constant(speed_mps: f64, direction_rad: f64) -> Result<Self, PlantError> {
        Self::new(&CurrentSettings {
            speed_mps,
            direction_rad,
            ..CurrentSettings::default()
        })
    }

    /// The current velocity v_c in NED (m/s).
    #[must_use]
    pub fn velocity_ned(&self) -> Vector3<f64> {
        let (s, c) = self.direction_rad.sin_cos();
        Vector3::new(self.speed_mps * c, self.speed_mps * s, 0.0)
    }

    /// Present speed (m/s) and direction (rad).
    #[must_use]
    pub fn speed_and_direction(&self) -> (f64, f64) {
        (self.speed_mps, self.direction_rad)
    }

    /// Advances the processes by `dt_s` seconds (exact Ornstein–Uhlenbeck transition) and
    /// returns the new velocity in NED. Allocates nothing.
    ///
    /// # Errors
    /// [`PlantError::OutOfRange`] unless `dt_s` is finite and positive.
    pub fn advance(&mut self, dt_s: f64) -> Result<Vector3<f64>, PlantError> {
        check_positive(dt_s, "current time step (s)")?;
        let a = (-dt_s / self.settings.time_constant_s).exp();
        let spread = (1.0 - a * a).sqrt();
        let xi_speed: f64 = StandardNormal.sample(&mut self.rng);
        let xi_direction: f64 = StandardNormal.sample(&mut self.rng);
        let s = &self.settings;
        self.speed_mps = (s.speed_mps
            + a * (self.speed_mps - s.speed_mps)
            + s.speed_std_mps * spread * xi_speed)
            .max(0.0);
        self.direction_rad = s.direction_rad
            + a * (self.direction_rad - s.direction_rad)
            + s.direction_std_rad * spread * xi_direction;
        Ok(self.velocity_ned())
    }
}

/// Settings of additive Gaussian sensor noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct SensorNoiseSettings {
    /// Standard deviation per output channel, in the channel's unit (≥ 0).
    pub std_dev: Vec<f64>,
    /// Seed of the random generator.
    pub seed: u64,
}

/// Additive zero-mean Gaussian measurement noise, one standard deviation per channel.
#[derive(Debug, Clone)]
pub struct SensorNoise {
    std_dev: Vec<f64>,
    rng: ChaCha8Rng,
}

impl SensorNoise {
    /// Noise with the given per-channel standard deviations and seed.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] / [`PlantError::OutOfRange`] for a non-finite or negative
    /// standard deviation.
    pub fn new(settings: &SensorNoiseSettings) -> Result<Self, PlantError> {
        check_all_finite(settings.std_dev.iter(), "sensor noise standard deviation")?;
        check_all_non_negative(settings.std_dev.iter(), "sensor noise standard deviation")?;
        Ok(Self {
            std_dev: settings.std_dev.clone(),
            rng: ChaCha8Rng::seed_from_u64(settings.seed),
        })
    }

    /// Number of channels.
    #[must_use]
    pub fn channels(&self) -> usize {
        self.std_dev.len()
    }

    /// Adds noise to `measurement` in place. Allocates nothing.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] unless `measurement` has one entry per channel.
    pub fn apply(&mut self, measurement: &mut [f64]) -> Result<(), PlantError> {
        check_len(measurement.len(), self.std_dev.len(), "noisy measurement")?;
        for (y, s) in measurement.iter_mut().zip(&self.std_dev) {
            let xi: f64 = StandardNormal.sample(&mut self.rng);
            *y += s * xi;
        }
        Ok(())
    }
}

/// A payload change: at `time_s` the vehicle gains `mass_kg` (negative: drops it) as a point
/// mass at `position_m` (BODY), and `buoyancy_n` of buoyancy acting at the same point.
///
/// The harness applies it once, at the first sample with t ≥ `time_s`
/// ([`PayloadChange::is_due`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PayloadChange {
    /// When the change happens (s).
    pub time_s: f64,
    /// Added mass (kg); negative to drop a payload.
    pub mass_kg: f64,
    /// Added buoyancy (N); negative to lose buoyancy.
    pub buoyancy_n: f64,
    /// Where the payload sits, in BODY (m).
    pub position_m: [f64; 3],
}

impl PayloadChange {
    /// Whether the change is due at time `t_s` (t ≥ `time_s`).
    #[must_use]
    pub fn is_due(&self, t_s: f64) -> bool {
        t_s >= self.time_s
    }

    /// Checks that every field is finite.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`].
    pub fn validate(&self) -> Result<(), PlantError> {
        check_all_finite(
            [self.time_s, self.mass_kg, self.buoyancy_n]
                .iter()
                .chain(self.position_m.iter()),
            "payload change",
        )
    }
}
