//! Disturbances and faults that start at a time: the scenario's events, and (with
//! intervals for values) the fault list of a sweep.

use serde::{Deserialize, Serialize};

use crate::error::short;
use crate::field::{FieldError, non_negative, positive, refuse};
use crate::plant::PlantSpec;

/// A disturbance or fault that starts at `time_s`.
///
/// `T` is the type of every value (`f64` in a scenario's events; an [`Interval`] in a
/// sweep's fault list, drawn uniformly per run) and `I` that of every index (`usize`, or
/// an [`IndexInterval`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[serde(bound(
    serialize = "T: Serialize, I: Serialize",
    deserialize = "T: Deserialize<'de>, I: Deserialize<'de>"
))]
pub enum EventSpec<T = f64, I = usize> {
    /// A constant ocean current from `time_s` on (ROV and described vehicles: NED,
    /// horizontal).
    Current {
        /// Start, s.
        time_s: T,
        /// Speed, m/s.
        speed_mps: T,
        /// Direction the current flows towards, rad from north.
        direction_rad: T,
    },
    /// An additive generalised force from `time_s` on (ROV: 6 entries, N and N·m; 3-DOF
    /// USV: 3 entries).
    Force {
        /// Start, s.
        time_s: T,
        /// The force.
        force: Vec<T>,
    },
    /// A payload change (mass and buoyancy step), ROV and described vehicles only: the
    /// paper's "payload variation" (`umv_plant::PayloadChange`).
    Payload {
        /// Start, s.
        time_s: T,
        /// Added mass, kg (negative to drop a payload).
        mass_kg: T,
        /// Added buoyancy, N (negative to lose buoyancy).
        buoyancy_n: T,
        /// Where the payload sits, BODY, m.
        #[serde(default)]
        position_m: [f64; 3],
    },
    /// Thruster `thruster` (0-based) runs at `efficiency` of its thrust from `time_s` on
    /// (0 = dead): the ROV's thrusters 0..=3, a described vehicle's (its allocator is told),
    /// or the paper USV's thruster 0 (its Eq. 81 command is scaled).
    ThrusterEfficiency {
        /// Start, s.
        time_s: T,
        /// Thruster index.
        thruster: I,
        /// Fraction of the commanded thrust delivered, 0..=1.
        efficiency: T,
    },
    /// Thruster `thruster` is stuck at `force_n` from `time_s` on: the ROV's thrusters
    /// 0..=3 or a described vehicle's (N), or the paper USV's thruster 0 (`force_n` is then
    /// its Eq. 81 command).
    ThrusterStuck {
        /// Start, s.
        time_s: T,
        /// Thruster index.
        thruster: I,
        /// The force it delivers whatever it is commanded, N.
        force_n: T,
    },
    /// The tracked measurements drop out for `duration_s` from `time_s`: NaN samples, or
    /// the last good sample repeated (`frozen`).
    SensorDropout {
        /// Start, s.
        time_s: T,
        /// Length, s.
        duration_s: T,
        /// Repeat the last sample instead of NaN.
        #[serde(default)]
        frozen: bool,
    },
    /// A constant bias on tracked channel `channel` from `time_s` on.
    SensorBias {
        /// Start, s.
        time_s: T,
        /// Tracked channel index.
        channel: I,
        /// Bias in the channel's unit.
        bias: T,
    },
    /// Zero-mean Gaussian noise with standard deviation `std_dev` (one entry per tracked
    /// channel, in its unit) is added to the tracked measurements from `time_s` on, on top
    /// of the scenario's `noise_std`.
    SensorNoise {
        /// Start, s.
        time_s: T,
        /// Standard deviation per tracked channel.
        std_dev: Vec<T>,
    },
    /// The USV's sway-speed disturbance changes to `sway_speed_mps` at `time_s`.
    SwaySpeed {
        /// Start, s.
        time_s: T,
        /// New sway speed, m/s.
        sway_speed_mps: T,
    },
}

/// A closed interval [min, max] a value is drawn from uniformly (min = max: fixed).
pub type Interval = [f64; 2];

/// An inclusive index interval [first, last] (thrusters, channels).
pub type IndexInterval = [usize; 2];

impl<T, I> EventSpec<T, I> {
    /// When the event starts.
    pub fn time(&self) -> &T {
        match self {
            Self::Current { time_s, .. }
            | Self::Force { time_s, .. }
            | Self::Payload { time_s, .. }
            | Self::ThrusterEfficiency { time_s, .. }
            | Self::ThrusterStuck { time_s, .. }
            | Self::SensorDropout { time_s, .. }
            | Self::SensorBias { time_s, .. }
            | Self::SensorNoise { time_s, .. }
            | Self::SwaySpeed { time_s, .. } => time_s,
        }
    }

    /// The event's kind as the file writes it (`sensor_dropout_frozen` for a frozen
    /// dropout).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Current { .. } => "current",
            Self::Force { .. } => "force",
            Self::Payload { .. } => "payload",
            Self::ThrusterEfficiency { .. } => "thruster_efficiency",
            Self::ThrusterStuck { .. } => "thruster_stuck",
            Self::SensorDropout { frozen: false, .. } => "sensor_dropout",
            Self::SensorDropout { frozen: true, .. } => "sensor_dropout_frozen",
            Self::SensorBias { .. } => "sensor_bias",
            Self::SensorNoise { .. } => "sensor_noise",
            Self::SwaySpeed { .. } => "sway_speed",
        }
    }

    /// The same event with every value replaced by `value(v)` and every index by
    /// `index(i)`, in the order the fields are declared (the start time first), so that a
    /// draw of a fault's intervals is reproducible.
    pub fn map<U, J>(
        &self,
        mut value: impl FnMut(&T) -> U,
        mut index: impl FnMut(&I) -> J,
    ) -> EventSpec<U, J> {
        match self {
            Self::Current {
                time_s,
                speed_mps,
                direction_rad,
            } => EventSpec::Current {
                time_s: value(time_s),
                speed_mps: value(speed_mps),
                direction_rad: value(direction_rad),
            },
            Self::Force { time_s, force } => EventSpec::Force {
                time_s: value(time_s),
                force: force.iter().map(&mut value).collect(),
            },
            Self::Payload {
                time_s,
                mass_kg,
                buoyancy_n,
                position_m,
            } => EventSpec::Payload {
                time_s: value(time_s),
                mass_kg: value(mass_kg),
                buoyancy_n: value(buoyancy_n),
                position_m: *position_m,
            },
            Self::ThrusterEfficiency {
                time_s,
                thruster,
                efficiency,
            } => EventSpec::ThrusterEfficiency {
                time_s: value(time_s),
                thruster: index(thruster),
                efficiency: value(efficiency),
            },
            Self::ThrusterStuck {
                time_s,
                thruster,
                force_n,
            } => EventSpec::ThrusterStuck {
                time_s: value(time_s),
                thruster: index(thruster),
                force_n: value(force_n),
            },
            Self::SensorDropout {
                time_s,
                duration_s,
                frozen,
            } => EventSpec::SensorDropout {
                time_s: value(time_s),
                duration_s: value(duration_s),
                frozen: *frozen,
            },
            Self::SensorBias {
                time_s,
                channel,
                bias,
            } => EventSpec::SensorBias {
                time_s: value(time_s),
                channel: index(channel),
                bias: value(bias),
            },
            Self::SensorNoise { time_s, std_dev } => EventSpec::SensorNoise {
                time_s: value(time_s),
                std_dev: std_dev.iter().map(&mut value).collect(),
            },
            Self::SwaySpeed {
                time_s,
                sway_speed_mps,
            } => EventSpec::SwaySpeed {
                time_s: value(time_s),
                sway_speed_mps: value(sway_speed_mps),
            },
        }
    }
}

impl EventSpec {
    /// When the event starts, s.
    pub fn time_s(&self) -> f64 {
        *self.time()
    }

    /// Checks the event against the plant it acts on and the run's length.
    ///
    /// # Errors
    ///
    /// The first refused field, relative to the event.
    pub fn validate(&self, plant: &PlantSpec, duration_s: f64) -> Result<(), FieldError> {
        let time_s = self.time_s();
        if !(non_negative(time_s) && time_s <= duration_s) {
            return refuse(
                "time_s",
                format!(
                    "{} must lie in [0, duration_s = {}]",
                    short(time_s),
                    short(duration_s)
                ),
            );
        }
        match self {
            Self::ThrusterEfficiency { .. } | Self::ThrusterStuck { .. } => {
                self.validate_thruster_fault(plant.thrusters())
            }
            Self::SensorDropout { .. } | Self::SensorBias { .. } | Self::SensorNoise { .. } => {
                self.validate_sensor_event(plant.tracked())
            }
            Self::Current { .. }
            | Self::Force { .. }
            | Self::Payload { .. }
            | Self::SwaySpeed { .. } => self.validate_plant_event(plant),
        }
    }

    /// [`EventSpec::validate`] of a current, force, payload or sway-speed change: the plant
    /// takes that kind of event, and its values are finite (a speed ≥ 0, one force entry
    /// per DOF the plant takes).
    fn validate_plant_event(&self, plant: &PlantSpec) -> Result<(), FieldError> {
        let rov = plant.is_underwater();
        match self {
            Self::Current {
                speed_mps,
                direction_rad,
                ..
            } => {
                if !rov {
                    return refuse(
                        "kind",
                        "currents act on the ROV and described vehicles only",
                    );
                }
                if !non_negative(*speed_mps) {
                    return refuse(
                        "speed_mps",
                        format!("{} must be finite and ≥ 0", short(*speed_mps)),
                    );
                }
                finite("direction_rad", *direction_rad)
            }
            Self::Force { force, .. } => {
                let Some(expected) = plant.force_dim() else {
                    return refuse(
                        "kind",
                        "additive forces act on the ROV and the 3-DOF USV only",
                    );
                };
                if force.len() != expected {
                    return refuse(
                        "force",
                        format!("{} entries given, {expected} needed", force.len()),
                    );
                }
                force
                    .iter()
                    .enumerate()
                    .try_for_each(|(i, f)| finite(&format!("force[{i}]"), *f))
            }
            Self::Payload {
                mass_kg,
                buoyancy_n,
                ..
            } => {
                if !rov {
                    return refuse(
                        "kind",
                        "payload changes apply to the ROV and described vehicles only",
                    );
                }
                finite("mass_kg", *mass_kg)?;
                finite("buoyancy_n", *buoyancy_n)
            }
            Self::SwaySpeed { sway_speed_mps, .. } => {
                if !matches!(plant, PlantSpec::UsvPaper(_)) {
                    return refuse("kind", "sway-speed changes apply to the paper's USV only");
                }
                finite("sway_speed_mps", *sway_speed_mps)
            }
            // Not a change of the plant: checked by the other two.
            _ => Ok(()),
        }
    }

    /// [`EventSpec::validate`] of a thruster fault on a plant with `thrusters` thrusters:
    /// the index names one of them, the efficiency lies in [0, 1], a stuck force is finite.
    fn validate_thruster_fault(&self, thrusters: usize) -> Result<(), FieldError> {
        let thruster_index = |thruster: usize| {
            if thruster < thrusters {
                Ok(())
            } else {
                refuse(
                    "thruster",
                    format!(
                        "{thruster}: this plant has {thrusters} thrusters a fault can name \
                         (0..{thrusters})"
                    ),
                )
            }
        };
        match self {
            Self::ThrusterEfficiency {
                thruster,
                efficiency,
                ..
            } => {
                thruster_index(*thruster)?;
                if !(0.0..=1.0).contains(efficiency) {
                    return refuse(
                        "efficiency",
                        format!("{} must be in [0, 1]", short(*efficiency)),
                    );
                }
                Ok(())
            }
            Self::ThrusterStuck {
                thruster, force_n, ..
            } => {
                thruster_index(*thruster)?;
                finite("force_n", *force_n)
            }
            // Not a thruster fault: checked by the other two.
            _ => Ok(()),
        }
    }

    /// [`EventSpec::validate`] of a sensor event on a plant with `tracked` tracked outputs:
    /// a positive dropout, a bias on a tracked channel, one noise level ≥ 0 per channel.
    fn validate_sensor_event(&self, tracked: usize) -> Result<(), FieldError> {
        match self {
            Self::SensorDropout { duration_s, .. } => {
                if !positive(*duration_s) {
                    return refuse(
                        "duration_s",
                        format!("{} must be finite and positive", short(*duration_s)),
                    );
                }
                Ok(())
            }
            Self::SensorBias { channel, bias, .. } => {
                if *channel >= tracked {
                    return refuse(
                        "channel",
                        format!("{channel}: the plant tracks channels 0..{tracked}"),
                    );
                }
                finite("bias", *bias)
            }
            Self::SensorNoise { std_dev, .. } => {
                if std_dev.len() != tracked {
                    return refuse(
                        "std_dev",
                        format!(
                            "{} entries given, one per tracked output ({tracked}) needed",
                            std_dev.len()
                        ),
                    );
                }
                if let Some(s) = std_dev.iter().find(|s| !non_negative(**s)) {
                    return refuse("std_dev", format!("{} must be finite and ≥ 0", short(*s)));
                }
                Ok(())
            }
            // Not a sensor event: checked by the other two.
            _ => Ok(()),
        }
    }
}

/// `Ok` for a finite `value`, else the refusal of `field`.
fn finite(field: &str, value: f64) -> Result<(), FieldError> {
    if value.is_finite() {
        Ok(())
    } else {
        refuse(field, format!("{} is not finite", short(value)))
    }
}
