//! Scenario files: the plant, the reference, the events, the metrics tables, and the
//! controllers to compare, as TOML (unknown fields rejected).
//!
//! A scenario is read with [`Scenario::from_file`] (or [`Scenario::from_toml`]) and
//! validated at once; every error names the file, the field and the reason.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use umv_control::{ExcitationSignal, FuzzySettings, ImcFilter, PidSettings, SlidingModeSettings};
use umv_ident::{Adaptation, UModelConfig};
use umv_inverse::SolverSettings;
use umv_plant::{PayloadChange, Usv3DofParams, UsvPaperParams};

use crate::SimError;
use crate::sweep::SweepSpec;

/// One study: a plant, a reference, what happens when, and the controllers compared on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, used for output folders.
    pub name: String,
    /// What the scenario reproduces or shows.
    #[serde(default)]
    pub description: String,
    /// Sample period h, s (the paper: 0.01).
    pub sample_period_s: f64,
    /// Length of a run, s.
    pub duration_s: f64,
    /// Seed of every random element (noise, excitation, uncertainty).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Reference preview in samples: every controller is given r(t + preview·h) instead of
    /// r(t). 0 (the default): no controller sees the reference ahead of time.
    #[serde(default)]
    pub preview_samples: usize,
    /// The vehicle.
    pub plant: PlantSpec,
    /// The reference of every tracked channel.
    pub reference: ReferenceSpec,
    /// Gaussian measurement noise on the tracked outputs (standard deviation per channel).
    #[serde(default)]
    pub noise_std: Vec<f64>,
    /// Disturbances and faults, with the time they start.
    #[serde(default)]
    pub events: Vec<EventSpec>,
    /// The metrics tables (the paper's Tables 6–8 and others).
    #[serde(default)]
    pub tables: Vec<TableSpec>,
    /// The controllers compared.
    pub controllers: Vec<ControllerSpec>,
    /// The Monte Carlo sweep of `umv sweep`: uncertainty, faults and the success criterion.
    #[serde(default)]
    pub sweep: Option<SweepSpec>,
}

fn default_seed() -> u64 {
    1
}

/// The vehicle and how controllers command it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantSpec {
    /// The 6-DOF ROV of Table 2 through its allocator: commands are the body-frame demand
    /// (X, Y, Z) in N, tracked outputs the NED position (x, y, z) in m; a shared auto-heading
    /// loop holds ψ = 0.
    Rov(RovSpec),
    /// The paper's USV experiment model: commands (rudder δ in rad, thruster command),
    /// tracked outputs (ψ in rad, surge speed u in m/s).
    UsvPaper(UsvPaperSpec),
    /// The 3-DOF surface vessel of Eqs. 74–76: commands (τ_r in N·m, τ_u in N), in the order
    /// of the tracked outputs they mainly drive (ψ, u).
    Usv3Dof(Usv3DofSpec),
    /// The MIMO bilinear check plant of Ali, Al-Sunni and Shafiq (2006) (DESIGN.md):
    /// discrete-time, two inputs, two outputs.
    Bilinear(BilinearSpec),
}

/// The ROV set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RovSpec {
    /// Per-thruster limit, N (`None`: unlimited, the paper's mode).
    #[serde(default)]
    pub thrust_limit_n: Option<f64>,
    /// The shared auto-heading loop.
    #[serde(default)]
    pub heading: HeadingHold,
    /// Diagonal of the added-mass matrix M_A (default zero, as DESIGN.md).
    #[serde(default)]
    pub added_mass_diagonal: Option<[f64; 6]>,
    /// Replaces Table 2's quadratic yaw damping 10.63 (for the sensitivity study).
    #[serde(default)]
    pub quadratic_yaw_damping: Option<f64>,
    /// RK4 substeps per sample.
    #[serde(default = "default_substeps")]
    pub substeps: usize,
}

fn default_substeps() -> usize {
    1
}

/// The auto-heading PD loop every ROV controller shares: N = −k_p ψ − k_d ψ̇ (ψ_ref = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HeadingHold {
    /// k_p, N·m/rad.
    pub kp: f64,
    /// k_d, N·m·s/rad.
    pub kd: f64,
}

impl Default for HeadingHold {
    /// k_p = 20 N·m/rad, k_d = 5 N·m·s/rad: with I_z = 9.59 kg·m² and Table 2's linear yaw
    /// damping 29.5 N·m·s/rad, a well-damped yaw loop of about 1.4 rad/s.
    fn default() -> Self {
        Self { kp: 20.0, kd: 5.0 }
    }
}

/// The paper's USV set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UsvPaperSpec {
    /// The model's parameters (Nomoto constants, sway speed, rudder and thruster limits).
    #[serde(default)]
    pub params: UsvPaperParams,
}

/// The 3-DOF surface-vessel set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Usv3DofSpec {
    /// The model's parameters (default CyberShip II).
    #[serde(default = "Usv3DofParams::cybership2")]
    pub params: Usv3DofParams,
    /// Limits on the commands (τ_r, τ_u), N·m and N (`None`: unlimited).
    #[serde(default)]
    pub force_limits: Option<[f64; 2]>,
}

/// The bilinear check plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BilinearSpec {
    /// |u_i| ≤ this (`None`: unlimited).
    #[serde(default)]
    pub input_limit: Option<f64>,
}

/// The reference: one schedule per tracked channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Schedules, in the order of the tracked outputs.
    pub channels: Vec<ChannelSchedule>,
}

/// A piecewise-constant (steps, waypoints) or piecewise-linear (ramps) schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSchedule {
    /// Increasing times, s; the first must be 0.
    pub times_s: Vec<f64>,
    /// Value from each time on (steps) or at each time (linear).
    pub values: Vec<f64>,
    /// How values between the times are formed.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Unit of `values` in the file (converted to SI on reading).
    #[serde(default)]
    pub unit: Unit,
}

/// Interpolation of a schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Hold each value until the next time (steps, waypoints).
    #[default]
    Steps,
    /// Linear between the points, the last value held after the last time (ramps).
    Linear,
}

/// Unit of a schedule's values in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// SI as the channel is (m, rad, m/s).
    #[default]
    Si,
    /// Degrees, converted to radians.
    Degrees,
}

/// A disturbance or fault that starts at `time_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum EventSpec {
    /// A constant ocean current from `time_s` on (ROV: NED, horizontal).
    Current {
        /// Start, s.
        time_s: f64,
        /// Speed, m/s.
        speed_mps: f64,
        /// Direction the current flows towards, rad from north.
        direction_rad: f64,
    },
    /// An additive generalised force from `time_s` on (ROV: 6 entries, N and N·m; 3-DOF
    /// USV: 3 entries).
    Force {
        /// Start, s.
        time_s: f64,
        /// The force.
        force: Vec<f64>,
    },
    /// A payload change (mass and buoyancy step), ROV only: the paper's "payload variation".
    Payload(PayloadChange),
    /// Thruster `thruster` (0-based) runs at `efficiency` of its thrust from `time_s` on
    /// (0 = dead): the ROV's thrusters 0..=3, or the paper USV's thruster 0 (its Eq. 81
    /// command is scaled).
    ThrusterEfficiency {
        /// Start, s.
        time_s: f64,
        /// Thruster index.
        thruster: usize,
        /// Fraction of the commanded thrust delivered, 0..=1.
        efficiency: f64,
    },
    /// Thruster `thruster` is stuck at `force_n` from `time_s` on: the ROV's thrusters
    /// 0..=3 (N), or the paper USV's thruster 0 (`force_n` is then its Eq. 81 command).
    ThrusterStuck {
        /// Start, s.
        time_s: f64,
        /// Thruster index.
        thruster: usize,
        /// The force it delivers whatever it is commanded, N.
        force_n: f64,
    },
    /// The tracked measurements drop out for `duration_s` from `time_s`: NaN samples, or
    /// the last good sample repeated (`frozen`).
    SensorDropout {
        /// Start, s.
        time_s: f64,
        /// Length, s.
        duration_s: f64,
        /// Repeat the last sample instead of NaN.
        #[serde(default)]
        frozen: bool,
    },
    /// A constant bias on tracked channel `channel` from `time_s` on.
    SensorBias {
        /// Start, s.
        time_s: f64,
        /// Tracked channel index.
        channel: usize,
        /// Bias in the channel's unit.
        bias: f64,
    },
    /// Zero-mean Gaussian noise with standard deviation `std_dev` (one entry per tracked
    /// channel, in its unit) is added to the tracked measurements from `time_s` on, on top
    /// of the scenario's `noise_std`.
    SensorNoise {
        /// Start, s.
        time_s: f64,
        /// Standard deviation per tracked channel.
        std_dev: Vec<f64>,
    },
    /// The USV's sway-speed disturbance changes to `sway_speed_mps` at `time_s`.
    SwaySpeed {
        /// Start, s.
        time_s: f64,
        /// New sway speed, m/s.
        sway_speed_mps: f64,
    },
}

impl EventSpec {
    /// When the event starts, s.
    pub fn time_s(&self) -> f64 {
        match self {
            Self::Current { time_s, .. }
            | Self::Force { time_s, .. }
            | Self::ThrusterEfficiency { time_s, .. }
            | Self::ThrusterStuck { time_s, .. }
            | Self::SensorDropout { time_s, .. }
            | Self::SensorBias { time_s, .. }
            | Self::SensorNoise { time_s, .. }
            | Self::SwaySpeed { time_s, .. } => *time_s,
            Self::Payload(change) => change.time_s,
        }
    }
}

/// A table of windowed MSE per channel, with the paper's printed figures where it has them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// E.g. "Table 6".
    pub name: String,
    /// What the table shows.
    #[serde(default)]
    pub title: String,
    /// Tracked channels in the table.
    pub channels: Vec<usize>,
    /// Names of those channels (e.g. "x", "ψ").
    #[serde(default)]
    pub channel_names: Vec<String>,
    /// Time windows [start, end) in s.
    pub windows_s: Vec<[f64; 2]>,
    /// The paper's figures: controller role (`u-model`, `flc`, `smc`) → `[window][channel]`
    /// MSE as printed.
    #[serde(default)]
    pub paper: BTreeMap<String, Vec<Vec<f64>>>,
    /// The paper's ranking claims about this table, checked against our runs.
    #[serde(default)]
    pub claims: Vec<ClaimSpec>,
}

impl TableSpec {
    /// The label of every cell, window after window and channel after channel within a
    /// window (the order of a run's `tables[t]` flattened): "0–20 s, x".
    pub fn cell_labels(&self) -> Vec<String> {
        self.windows_s
            .iter()
            .flat_map(|window| {
                self.channels.iter().enumerate().map(move |(c, &channel)| {
                    let name = self
                        .channel_names
                        .get(c)
                        .cloned()
                        .unwrap_or_else(|| format!("channel {channel}"));
                    format!("{}–{} s, {name}", window[0], window[1])
                })
            })
            .collect()
    }
}

/// A ranking claim of the paper: in every selected cell of a table, the controller of `role`
/// has the lowest MSE of the paper's three controllers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClaimSpec {
    /// The claim as the paper words it.
    pub text: String,
    /// The role claimed best: `u-model`, `flc` or `smc`.
    pub role: String,
    /// Indices into the table's channels (empty: all).
    #[serde(default)]
    pub channels: Vec<usize>,
    /// Indices into the table's windows (empty: all).
    #[serde(default)]
    pub windows: Vec<usize>,
}

/// A controller in the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// The U-model IMC controller.
    Umodel(Box<UModelSpec>),
    /// The fuzzy logic controller, one channel per tracked output.
    Fuzzy(BaselineSpec<FuzzySettings>),
    /// The sliding mode controller, one channel per tracked output.
    SlidingMode(BaselineSpec<SlidingModeSettings>),
    /// PID, one channel per tracked output.
    Pid(BaselineSpec<PidSettings>),
}

impl ControllerSpec {
    /// The controller's name in reports.
    pub fn name(&self) -> &str {
        match self {
            Self::Umodel(spec) => &spec.name,
            Self::Fuzzy(spec) => &spec.name,
            Self::SlidingMode(spec) => &spec.name,
            Self::Pid(spec) => &spec.name,
        }
    }

    /// How it was tuned, if it was.
    pub fn tuning(&self) -> Option<&TuningRecord> {
        match self {
            Self::Umodel(spec) => spec.tuning.as_ref(),
            Self::Fuzzy(spec) => spec.tuning.as_ref(),
            Self::SlidingMode(spec) => spec.tuning.as_ref(),
            Self::Pid(spec) => spec.tuning.as_ref(),
        }
    }
}

/// A per-axis baseline: its name and one settings entry per tracked channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselineSpec<S> {
    /// Name in reports.
    pub name: String,
    /// Settings per tracked channel.
    pub channels: Vec<S>,
    /// Where the settings came from, if `umv tune` produced them.
    #[serde(default)]
    pub tuning: Option<TuningRecord>,
}

/// The U-model controller's settings in a scenario (the sample period is the scenario's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UModelSpec {
    /// Name in reports.
    pub name: String,
    /// The model's structure.
    pub model: UModelConfig,
    /// The learning-rate rule and robust options.
    #[serde(default)]
    pub adaptation: Adaptation,
    /// Whether the model adapts online.
    #[serde(default = "default_true")]
    pub adaptive: bool,
    /// The IMC filter.
    #[serde(default)]
    pub filter: ImcFilter,
    /// The inverse's settings.
    #[serde(default)]
    pub solver: SolverSettings,
    /// Where the parameters start.
    #[serde(default)]
    pub initialisation: Initialisation,
    /// Where the settings came from, if `umv tune` produced them.
    #[serde(default)]
    pub tuning: Option<TuningRecord>,
}

fn default_true() -> bool {
    true
}

/// Where a U-model's parameters start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Initialisation {
    /// Every parameter at the model's `initial_parameter` (the paper: 0.1).
    #[default]
    Configured,
    /// A batch least-squares fit of an open-loop excitation run of the same plant (same
    /// uncertainty and events) before the closed-loop run.
    Batch {
        /// The excitation signal.
        excitation: ExcitationSignal,
        /// Length of the excitation run, s.
        duration_s: f64,
    },
}

/// The provenance of tuned settings, written by `umv tune`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningRecord {
    /// The controller the search started from.
    pub start: String,
    /// Objective evaluations the search used.
    pub evaluations: usize,
    /// The objective reached (summed MSE over the scenario's tables).
    pub objective: f64,
}

impl Scenario {
    /// Reads and validates a scenario file.
    ///
    /// # Errors
    ///
    /// [`SimError::Io`] if the file cannot be read, [`SimError::Scenario`] naming the file,
    /// the field and the reason if it cannot be parsed or fails validation.
    pub fn from_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|err| SimError::io(path, err))?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates a scenario; `file` names it in errors.
    ///
    /// # Errors
    ///
    /// [`SimError::Scenario`] naming the file, the field and the reason.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, SimError> {
        let scenario: Self = toml::from_str(text).map_err(|err| {
            let message = err.message().to_string();
            let start = err.span().map_or(0, |span| span.start);
            // An unknown field is reported where the key is, not where its table starts.
            let offset = unknown_field(&message)
                .and_then(|key| key_offset(text, start, key))
                .unwrap_or(start);
            SimError::scenario(file, field_at(text, offset), message)
        })?;
        scenario.validate(file)?;
        Ok(scenario)
    }

    /// Serialises the scenario back to TOML.
    ///
    /// # Errors
    ///
    /// [`SimError::Output`] if a value has no TOML form.
    pub fn to_toml(&self) -> Result<String, SimError> {
        toml::to_string_pretty(self).map_err(|err| SimError::Output {
            path: self.name.clone().into(),
            reason: err.to_string(),
        })
    }

    /// Number of samples in a run.
    pub fn samples(&self) -> usize {
        (self.duration_s / self.sample_period_s).round() as usize
    }

    /// Number of tracked outputs of the plant.
    pub fn tracked(&self) -> usize {
        match self.plant {
            PlantSpec::Rov(_) => 3,
            PlantSpec::UsvPaper(_) | PlantSpec::Usv3Dof(_) | PlantSpec::Bilinear(_) => 2,
        }
    }

    /// The controller called `name`.
    ///
    /// # Errors
    ///
    /// [`SimError::UnknownController`] listing the names the scenario has.
    pub fn controller(&self, name: &str) -> Result<&ControllerSpec, SimError> {
        self.controllers
            .iter()
            .find(|spec| spec.name() == name)
            .ok_or_else(|| SimError::UnknownController {
                scenario: self.name.clone(),
                name: name.to_string(),
                available: self
                    .controllers
                    .iter()
                    .map(ControllerSpec::name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Checks every field that the types alone do not.
    ///
    /// # Errors
    ///
    /// [`SimError::Scenario`] naming the first invalid field.
    pub fn validate(&self, file: &str) -> Result<(), SimError> {
        let bad = |field: &str, reason: &str| Err(SimError::scenario(file, field, reason));
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.sample_period_s) {
            return bad("sample_period_s", "must be finite and positive");
        }
        if !positive(self.duration_s) || self.duration_s < self.sample_period_s {
            return bad(
                "duration_s",
                "must be finite and at least one sample period",
            );
        }
        if self.samples() > 10_000_000 {
            return bad("duration_s", "more than 10 million samples in one run");
        }
        let tracked = self.tracked();
        self.validate_plant(file)?;
        if self.reference.channels.len() != tracked {
            return bad(
                "reference.channels",
                &format!("the plant tracks {tracked} outputs: give one schedule each"),
            );
        }
        for (i, channel) in self.reference.channels.iter().enumerate() {
            let field = format!("reference.channels[{i}]");
            if channel.times_s.is_empty() || channel.times_s.len() != channel.values.len() {
                return bad(
                    &field,
                    "times_s and values must be non-empty and equally long",
                );
            }
            if channel.times_s[0] != 0.0 {
                return bad(&format!("{field}.times_s"), "must start at 0");
            }
            if channel
                .times_s
                .windows(2)
                .any(|w| w[1].is_nan() || w[1] <= w[0])
            {
                return bad(&format!("{field}.times_s"), "must be strictly increasing");
            }
            if channel
                .values
                .iter()
                .chain(&channel.times_s)
                .any(|v| !v.is_finite())
            {
                return bad(&field, "times and values must be finite");
            }
        }
        if !self.noise_std.is_empty() && self.noise_std.len() != tracked {
            return bad(
                "noise_std",
                "must be empty or hold one entry per tracked output",
            );
        }
        if self.noise_std.iter().any(|s| !(s.is_finite() && *s >= 0.0)) {
            return bad("noise_std", "must be finite and ≥ 0");
        }
        for (i, event) in self.events.iter().enumerate() {
            self.validate_event(file, &format!("events[{i}]"), event)?;
        }
        for (i, table) in self.tables.iter().enumerate() {
            let field = format!("tables[{i}]");
            if table.channels.iter().any(|&c| c >= tracked) || table.channels.is_empty() {
                return bad(&format!("{field}.channels"), "must name tracked outputs");
            }
            if !table.channel_names.is_empty() && table.channel_names.len() != table.channels.len()
            {
                return bad(&format!("{field}.channel_names"), "one name per channel");
            }
            if table.windows_s.is_empty() {
                return bad(&format!("{field}.windows_s"), "at least one window");
            }
            for window in &table.windows_s {
                if !(window[0].is_finite()
                    && window[1] > window[0]
                    && window[1] <= self.duration_s + 1e-9)
                {
                    return bad(
                        &format!("{field}.windows_s"),
                        "each window must be [start, end) with start < end ≤ duration_s",
                    );
                }
            }
            for (j, claim) in table.claims.iter().enumerate() {
                if claim.channels.iter().any(|&c| c >= table.channels.len())
                    || claim.windows.iter().any(|&w| w >= table.windows_s.len())
                {
                    return bad(
                        &format!("{field}.claims[{j}]"),
                        "channels and windows index the table's own lists",
                    );
                }
            }
            for (controller, rows) in &table.paper {
                if rows.len() != table.windows_s.len()
                    || rows.iter().any(|row| row.len() != table.channels.len())
                {
                    return bad(
                        &format!("{field}.paper.{controller}"),
                        "must be [window][channel] like windows_s and channels",
                    );
                }
                if rows
                    .iter()
                    .flatten()
                    .any(|mse| !(mse.is_finite() && *mse >= 0.0))
                {
                    return bad(
                        &format!("{field}.paper.{controller}"),
                        "the paper's figures are MSEs: finite and ≥ 0",
                    );
                }
            }
        }
        if self.controllers.is_empty() {
            return bad("controllers", "at least one controller");
        }
        // Valid: validate_plant built it.
        let vehicle = crate::vehicle::Vehicle::new(&self.plant, None)?;
        for (i, a) in self.controllers.iter().enumerate() {
            if self.controllers[..i].iter().any(|b| b.name() == a.name()) {
                return bad(&format!("controllers[{i}].name"), "names must be unique");
            }
            self.validate_controller(file, i, a, &vehicle)?;
        }
        if let Some(sweep) = &self.sweep {
            sweep.validate(self, file)?;
        }
        Ok(())
    }

    fn validate_plant(&self, file: &str) -> Result<(), SimError> {
        let bad = |field: &str, reason: &str| Err(SimError::scenario(file, field, reason));
        let not_positive = |v: f64| v.is_nan() || v <= 0.0;
        match &self.plant {
            PlantSpec::Rov(rov) => {
                if rov.thrust_limit_n.is_some_and(not_positive) {
                    return bad(
                        "plant.thrust_limit_n",
                        "must be positive (omit it for no limit)",
                    );
                }
                let gain = |g: f64| g.is_finite() && g >= 0.0;
                if !(gain(rov.heading.kp) && gain(rov.heading.kd)) {
                    return bad("plant.heading", "gains must be finite and ≥ 0");
                }
                if rov.substeps == 0 || rov.substeps > 1000 {
                    return bad("plant.substeps", "must be between 1 and 1000");
                }
                if rov
                    .quadratic_yaw_damping
                    .is_some_and(|d| !(d.is_finite() && d >= 0.0))
                {
                    return bad("plant.quadratic_yaw_damping", "must be finite and ≥ 0");
                }
            }
            PlantSpec::Usv3Dof(usv) => {
                if usv
                    .force_limits
                    .is_some_and(|limits| limits.iter().copied().any(not_positive))
                {
                    return bad(
                        "plant.force_limits",
                        "must be positive (omit them for none)",
                    );
                }
            }
            PlantSpec::Bilinear(bilinear) => {
                if bilinear.input_limit.is_some_and(not_positive) {
                    return bad("plant.input_limit", "must be positive (omit it for none)");
                }
            }
            PlantSpec::UsvPaper(_) => {}
        }
        let substeps = match &self.plant {
            PlantSpec::UsvPaper(usv) => usv.params.substeps,
            PlantSpec::Usv3Dof(usv) => usv.params.substeps,
            _ => 1,
        };
        if substeps > 1000 {
            return bad("plant.params.substeps", "must be between 1 and 1000");
        }
        // The plant's own checks (masses, added mass, damping, Nomoto constants, limits).
        if let Err(err) = crate::vehicle::Vehicle::new(&self.plant, None) {
            let field = match self.plant {
                PlantSpec::Rov(_) => "plant",
                _ => "plant.params",
            };
            return bad(field, &err.to_string());
        }
        Ok(())
    }

    /// Checks one event; errors name `field`.
    pub(crate) fn validate_event(
        &self,
        file: &str,
        field: &str,
        event: &EventSpec,
    ) -> Result<(), SimError> {
        let bad = |reason: &str| Err(SimError::scenario(file, field, reason));
        if !(event.time_s().is_finite() && event.time_s() >= 0.0) {
            return bad("time_s must be finite and ≥ 0");
        }
        let rov = matches!(self.plant, PlantSpec::Rov(_));
        // Thrusters: the ROV's four, or the paper USV's one.
        let thrusters = match self.plant {
            PlantSpec::Rov(_) => 4,
            PlantSpec::UsvPaper(_) => 1,
            _ => 0,
        };
        match event {
            EventSpec::Current {
                speed_mps,
                direction_rad,
                ..
            } => {
                if !(speed_mps.is_finite() && direction_rad.is_finite() && *speed_mps >= 0.0) {
                    return bad("current speed and direction must be finite, speed ≥ 0");
                }
                if !rov {
                    return bad("currents act on the ROV only");
                }
            }
            EventSpec::Force { force, .. } => {
                let expected = match self.plant {
                    PlantSpec::Rov(_) => 6,
                    PlantSpec::Usv3Dof(_) => 3,
                    _ => return bad("additive forces act on the ROV and the 3-DOF USV only"),
                };
                if force.len() != expected || force.iter().any(|f| !f.is_finite()) {
                    return bad(&format!("force must hold {expected} finite entries"));
                }
            }
            EventSpec::Payload(change) => {
                if !rov {
                    return bad("payload changes apply to the ROV only");
                }
                if change.validate().is_err() {
                    return bad("payload fields must be finite");
                }
            }
            EventSpec::ThrusterEfficiency {
                thruster,
                efficiency,
                ..
            } => {
                if *thruster >= thrusters {
                    return bad(
                        "thruster faults need the ROV (thrusters 0..=3) or the paper USV (0)",
                    );
                }
                if !(0.0..=1.0).contains(efficiency) {
                    return bad("efficiency must be in [0, 1]");
                }
            }
            EventSpec::ThrusterStuck {
                thruster, force_n, ..
            } => {
                if *thruster >= thrusters || !force_n.is_finite() {
                    return bad(
                        "a stuck thruster needs the ROV (0..=3) or the paper USV (0), and a finite force",
                    );
                }
            }
            EventSpec::SensorDropout { duration_s, .. } => {
                if !(duration_s.is_finite() && *duration_s > 0.0) {
                    return bad("duration_s must be finite and positive");
                }
            }
            EventSpec::SensorBias { channel, bias, .. } => {
                if *channel >= self.tracked() || !bias.is_finite() {
                    return bad("bias needs a tracked channel and a finite value");
                }
            }
            EventSpec::SensorNoise { std_dev, .. } => {
                if std_dev.len() != self.tracked()
                    || std_dev.iter().any(|s| !(s.is_finite() && *s >= 0.0))
                {
                    return bad("std_dev needs one finite entry ≥ 0 per tracked output");
                }
            }
            EventSpec::SwaySpeed { sway_speed_mps, .. } => {
                if !matches!(self.plant, PlantSpec::UsvPaper(_)) || !sway_speed_mps.is_finite() {
                    return bad("sway-speed changes apply to the paper's USV, with a finite speed");
                }
            }
        }
        Ok(())
    }

    fn validate_controller(
        &self,
        file: &str,
        i: usize,
        spec: &ControllerSpec,
        vehicle: &crate::vehicle::Vehicle,
    ) -> Result<(), SimError> {
        let field = format!("controllers[{i}] ({})", spec.name());
        let tracked = self.tracked();
        let bad = |reason: String| Err(SimError::scenario(file, &field, reason));
        let channels = match spec {
            ControllerSpec::Umodel(spec) => {
                if spec.model.outputs != tracked || spec.model.inputs != tracked {
                    return bad(format!(
                        "model.outputs and model.inputs must both be {tracked} for this plant"
                    ));
                }
                if let Err(err) = spec.model.validate() {
                    return bad(err.to_string());
                }
                if let Err(err) = spec.adaptation.validate() {
                    return bad(err.to_string());
                }
                if let Err(err) = spec.solver.validate() {
                    return bad(err.to_string());
                }
                if spec.solver.max_iterations > 10_000 {
                    return bad("solver.max_iterations must be at most 10000 per sample".into());
                }
                if let Initialisation::Batch { duration_s, .. } = spec.initialisation {
                    if !(duration_s.is_finite() && duration_s > 0.0) {
                        return bad("initialisation.duration_s must be finite and positive".into());
                    }
                    if duration_s / self.sample_period_s > 10_000_000.0 {
                        return bad(
                            "initialisation.duration_s: more than 10 million samples".into()
                        );
                    }
                }
                tracked
            }
            ControllerSpec::Fuzzy(spec) => {
                for channel in &spec.channels {
                    if let Err(err) = channel.validate() {
                        return bad(err.to_string());
                    }
                }
                spec.channels.len()
            }
            ControllerSpec::SlidingMode(spec) => {
                for channel in &spec.channels {
                    if let Err(err) = channel.validate() {
                        return bad(err.to_string());
                    }
                }
                spec.channels.len()
            }
            ControllerSpec::Pid(spec) => {
                for channel in &spec.channels {
                    if let Err(err) = channel.validate() {
                        return bad(err.to_string());
                    }
                }
                spec.channels.len()
            }
        };
        if channels != tracked {
            return bad(format!("needs {tracked} channels, has {channels}"));
        }
        // The controller's own checks, by building it (no batch fit).
        if let Err(err) = crate::controllers::check(self, spec, vehicle) {
            return bad(err.to_string());
        }
        Ok(())
    }
}

/// The name in a serde "unknown field `name`" message.
fn unknown_field(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("unknown field `")?;
    rest.split('`').next()
}

/// The byte offset of the first line at or after `start` that assigns `key`.
fn key_offset(text: &str, start: usize, key: &str) -> Option<usize> {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let assigns = line
            .trim_start()
            .trim_start_matches(['{', ' '])
            .strip_prefix(key)
            .is_some_and(|rest| rest.trim_start().starts_with('='));
        if offset + line.len() > start && assigns {
            return Some(offset);
        }
        offset += line.len();
    }
    None
}

/// The dotted key path of the TOML key or table at byte `offset`, best effort: the last
/// `[table]` header at or before it (arrays of tables with their index, `controllers[2]`)
/// and the key on its line.
fn field_at(text: &str, offset: usize) -> String {
    let mut start = offset.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or_default();
    // Every header up to this line; each array of tables counts its entries, and an entry
    // restarts the counts of the arrays nested in it.
    let mut counts: Vec<(String, usize)> = Vec::new();
    let mut table = String::new();
    for candidate in text[..line_start + line.len()].lines() {
        let Some((path, array)) = table_header(candidate) else {
            continue;
        };
        if array {
            counts.retain(|(nested, _)| !nested.starts_with(&format!("{path}.")));
            match counts.iter_mut().find(|(p, _)| *p == path) {
                Some((_, count)) => *count += 1,
                None => counts.push((path.clone(), 0)),
            }
        }
        let mut raw = String::new();
        table.clear();
        for segment in path.split('.') {
            if !raw.is_empty() {
                raw.push('.');
                table.push('.');
            }
            raw.push_str(segment);
            table.push_str(segment);
            if let Some((_, count)) = counts.iter().find(|(p, _)| *p == raw) {
                table.push_str(&format!("[{count}]"));
            }
        }
    }
    let key = line
        .split('=')
        .next()
        .map(str::trim)
        .filter(|key| !key.is_empty() && table_header(key).is_none() && !key.starts_with('['))
        .unwrap_or_default();
    match (table.is_empty(), key.is_empty()) {
        (true, _) => key.to_string(),
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}

/// The path of a table header line (`[a.b]` gives `a.b`, `[[a]]` gives `a` and `true` for
/// an array of tables), or `None` for any other line (e.g. `[0.0, 20.0],` in an array).
fn table_header(line: &str) -> Option<(String, bool)> {
    let line = line.trim();
    let (inner, array) = match line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
        Some(inner) => (inner, true),
        None => (line.strip_prefix('[')?.strip_suffix(']')?, false),
    };
    let inner = inner.trim();
    let first = inner.chars().next()?;
    let key_like = (first.is_ascii_alphabetic() || first == '_')
        && inner
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-. ".contains(c));
    key_like.then(|| (inner.replace(' ', ""), array))
}
