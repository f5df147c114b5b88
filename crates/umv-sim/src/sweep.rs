//! Monte Carlo robustness sweeps (`umv sweep`): every selected controller of a scenario, run
//! after run, on a plant whose parameters are drawn from the ranges of the scenario's
//! `[sweep]` table and with at most one fault drawn from its list; per-run metrics as CSV
//! rows, an aggregate per controller, a breakdown per fault, box plots.
//!
//! - Draws. Run i draws from ChaCha8 seeded with s_i = splitmix64(S ⊕ splitmix64(i)), S the
//!   sweep seed: its parameters and fault depend on (S, i) only, never on which thread runs
//!   it or on which other runs are in the same process, so a shard (`--shard I/M`: the runs
//!   with i ≡ I mod M) computes exactly the rows the whole sweep would. s_i also seeds the
//!   run's measurement noise.
//! - Uncertainty. Every parameter is a uniform draw from its interval: multiplicative factors
//!   on the nominal mass, inertia, each linear and quadratic damping coefficient and each
//!   thruster gain of the ROV ([`RovRanges`]); an added mass M_A,ii = (nominal) + f_i M_RB,ii
//!   per degree of freedom (the nominal M_A is zero, DESIGN.md, so a relative range on it
//!   would be void); factors on the paper USV's Nomoto K and T, Eq. 81's gain and the sway
//!   speed ([`UsvPaperRanges`], applied through [`umv_plant::UsvPaperParams`]).
//! - Controllers keep their nominal settings: each is built once against the nominal plant
//!   (a batch-initialised U-model fits its excitation run of the nominal plant with the
//!   scenario's seed, exactly as in `umv compare`), and every run starts from a copy.
//! - Faults. One uniform number picks at most one entry of the list, entry j with its
//!   probability p_j (Σ p_j ≤ 1; the rest: no fault); its start time and magnitudes are
//!   uniform in their intervals. The drawn fault is an ordinary [`EventSpec`], added to the
//!   scenario's events through [`RunOptions::extra_events`].
//! - Success (the bounded-tracking criterion of [`SuccessCriterion`]): the run completes,
//!   every recorded signal is finite, and every tracked channel's |r − y| stays at or below
//!   its bound outside the settling allowances (the first `settling_allowance_s` after t = 0
//!   and after every reference step of any channel).
//! - A run whose plant refuses a drawn value (e.g. a payload that would make M indefinite)
//!   is a failed run with its reason, not an error of the sweep.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use std::str::FromStr;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use umv_plant::{PayloadChange, RovParams, RovUncertainty, YawModel};

use crate::SimError;
use crate::compare::{RunResult, evaluate};
use crate::controllers::{self, BoxedController};
use crate::harness::{RunOptions, run_loop};
use crate::record::Record;
use crate::reference::Reference;
use crate::report::format_mse;
use crate::scenario::{ControllerSpec, EventSpec, PlantSpec, Scenario};
use crate::vehicle::Vehicle;

/// A closed interval [min, max] a value is drawn from uniformly (min = max: fixed).
pub type Interval = [f64; 2];

/// An inclusive index interval [first, last] (thrusters, channels).
pub type IndexInterval = [usize; 2];

/// The `[sweep]` table of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The controllers swept when the command line names none (empty: all).
    #[serde(default)]
    pub controllers: Vec<String>,
    /// What counts as a successful run.
    pub success: SuccessCriterion,
    /// The parameter ranges.
    #[serde(default)]
    pub uncertainty: UncertaintySpec,
    /// The faults, at most one per run.
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
}

/// The bounded-tracking criterion: a run succeeds when it completes, every recorded signal
/// is finite, and |r − y| ≤ `error_bound` on every tracked channel outside the settling
/// allowances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuccessCriterion {
    /// Time after t = 0 and after every reference step (of any channel) during which the
    /// error is not checked, s.
    pub settling_allowance_s: f64,
    /// The bound on |r − y| per tracked channel, in the channel's unit.
    pub error_bound: Vec<f64>,
}

/// Parameter uncertainty: none, or ranges for the plant of the scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum UncertaintySpec {
    /// The nominal plant in every run.
    #[default]
    None,
    /// The ROV's parameters.
    Rov(RovRanges),
    /// The paper USV's parameters.
    UsvPaper(UsvPaperRanges),
}

/// Ranges of the ROV's parameters: factors on the nominal values (default [1, 1]), and the
/// added mass as a fraction of the rigid-body mass (default [0, 0]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RovRanges {
    /// Factor on the translational block of M_RB (weight and buoyancy unchanged).
    pub mass_scale: Interval,
    /// Factor on the rotational block of M_RB.
    pub inertia_scale: Interval,
    /// Factor on each DOF's linear damping, drawn per DOF.
    pub linear_damping_scale: Interval,
    /// Factor on each DOF's quadratic damping, drawn per DOF.
    pub quadratic_damping_scale: Interval,
    /// f_i of M_A,ii = (nominal M_A,ii) + f_i M_RB,ii, drawn per DOF.
    pub added_mass_fraction: Interval,
    /// Factor on each thruster's gain, drawn per thruster.
    pub thruster_gain_scale: Interval,
}

impl Default for RovRanges {
    fn default() -> Self {
        Self {
            mass_scale: [1.0, 1.0],
            inertia_scale: [1.0, 1.0],
            linear_damping_scale: [1.0, 1.0],
            quadratic_damping_scale: [1.0, 1.0],
            added_mass_fraction: [0.0, 0.0],
            thruster_gain_scale: [1.0, 1.0],
        }
    }
}

/// Ranges of the paper USV's parameters, as factors on the nominal values (default [1, 1]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UsvPaperRanges {
    /// Factor on the Nomoto gain K.
    pub nomoto_gain_scale: Interval,
    /// Factor on the Nomoto time constant T (all of T₁, T₂, T₃ for Eq. 77).
    pub nomoto_time_constant_scale: Interval,
    /// Factor on the gain of Eq. 81 (the thruster).
    pub thruster_gain_scale: Interval,
    /// Factor on the sway-speed disturbance.
    pub sway_speed_scale: Interval,
}

impl Default for UsvPaperRanges {
    fn default() -> Self {
        Self {
            nomoto_gain_scale: [1.0, 1.0],
            nomoto_time_constant_scale: [1.0, 1.0],
            thruster_gain_scale: [1.0, 1.0],
            sway_speed_scale: [1.0, 1.0],
        }
    }
}

/// One entry of the fault list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Name in the CSV and the breakdown (default: the event's kind; unique in the list).
    #[serde(default)]
    pub label: Option<String>,
    /// Probability that a run has this fault (the list's sum ≤ 1).
    pub probability: f64,
    /// Start time interval, s.
    pub time_s: Interval,
    /// The fault and its magnitude intervals.
    pub event: FaultEvent,
}

/// A fault as intervals of an [`EventSpec`]'s fields (same kinds and units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FaultEvent {
    /// [`EventSpec::Current`].
    Current {
        /// Speed, m/s.
        speed_mps: Interval,
        /// Direction the current flows towards, rad from north.
        direction_rad: Interval,
    },
    /// [`EventSpec::Force`], each entry drawn on its own.
    Force {
        /// Force entries, N and N·m.
        force: Vec<Interval>,
    },
    /// [`EventSpec::Payload`].
    Payload {
        /// Added mass, kg.
        mass_kg: Interval,
        /// Added buoyancy, N.
        buoyancy_n: Interval,
        /// Where the payload sits, BODY, m.
        #[serde(default)]
        position_m: [f64; 3],
    },
    /// [`EventSpec::ThrusterEfficiency`].
    ThrusterEfficiency {
        /// Thruster index interval.
        thruster: IndexInterval,
        /// Fraction of thrust delivered.
        efficiency: Interval,
    },
    /// [`EventSpec::ThrusterStuck`].
    ThrusterStuck {
        /// Thruster index interval.
        thruster: IndexInterval,
        /// The stuck force, N (paper USV: its command).
        force_n: Interval,
    },
    /// [`EventSpec::SensorDropout`].
    SensorDropout {
        /// Length, s.
        duration_s: Interval,
        /// The last good sample repeated instead of NaN.
        #[serde(default)]
        frozen: bool,
    },
    /// [`EventSpec::SensorBias`].
    SensorBias {
        /// Tracked channel index interval.
        channel: IndexInterval,
        /// Bias, channel unit.
        bias: Interval,
    },
    /// [`EventSpec::SensorNoise`], each channel's standard deviation drawn on its own.
    SensorNoise {
        /// Standard deviation per tracked channel.
        std_dev: Vec<Interval>,
    },
    /// [`EventSpec::SwaySpeed`].
    SwaySpeed {
        /// New sway speed, m/s.
        sway_speed_mps: Interval,
    },
}

impl FaultSpec {
    /// The label: the configured one, or the event's kind (`sensor_dropout_frozen` for a
    /// frozen dropout).
    pub fn label(&self) -> String {
        if let Some(label) = &self.label {
            return label.clone();
        }
        match &self.event {
            FaultEvent::Current { .. } => "current",
            FaultEvent::Force { .. } => "force",
            FaultEvent::Payload { .. } => "payload",
            FaultEvent::ThrusterEfficiency { .. } => "thruster_efficiency",
            FaultEvent::ThrusterStuck { .. } => "thruster_stuck",
            FaultEvent::SensorDropout { frozen: false, .. } => "sensor_dropout",
            FaultEvent::SensorDropout { frozen: true, .. } => "sensor_dropout_frozen",
            FaultEvent::SensorBias { .. } => "sensor_bias",
            FaultEvent::SensorNoise { .. } => "sensor_noise",
            FaultEvent::SwaySpeed { .. } => "sway_speed",
        }
        .to_string()
    }

    /// The event with every interval replaced by `pick(interval)` and every index interval
    /// by `pick_index(interval)`, starting at `time_s`.
    fn event_with(
        &self,
        time_s: f64,
        pick: &mut dyn FnMut(Interval) -> f64,
        pick_index: &mut dyn FnMut(IndexInterval) -> usize,
    ) -> EventSpec {
        match &self.event {
            FaultEvent::Current {
                speed_mps,
                direction_rad,
            } => EventSpec::Current {
                time_s,
                speed_mps: pick(*speed_mps),
                direction_rad: pick(*direction_rad),
            },
            FaultEvent::Force { force } => EventSpec::Force {
                time_s,
                force: force.iter().map(|f| pick(*f)).collect(),
            },
            FaultEvent::Payload {
                mass_kg,
                buoyancy_n,
                position_m,
            } => EventSpec::Payload(PayloadChange {
                time_s,
                mass_kg: pick(*mass_kg),
                buoyancy_n: pick(*buoyancy_n),
                position_m: *position_m,
            }),
            FaultEvent::ThrusterEfficiency {
                thruster,
                efficiency,
            } => EventSpec::ThrusterEfficiency {
                time_s,
                thruster: pick_index(*thruster),
                efficiency: pick(*efficiency),
            },
            FaultEvent::ThrusterStuck { thruster, force_n } => EventSpec::ThrusterStuck {
                time_s,
                thruster: pick_index(*thruster),
                force_n: pick(*force_n),
            },
            FaultEvent::SensorDropout { duration_s, frozen } => EventSpec::SensorDropout {
                time_s,
                duration_s: pick(*duration_s),
                frozen: *frozen,
            },
            FaultEvent::SensorBias { channel, bias } => EventSpec::SensorBias {
                time_s,
                channel: pick_index(*channel),
                bias: pick(*bias),
            },
            FaultEvent::SensorNoise { std_dev } => EventSpec::SensorNoise {
                time_s,
                std_dev: std_dev.iter().map(|s| pick(*s)).collect(),
            },
            FaultEvent::SwaySpeed { sway_speed_mps } => EventSpec::SwaySpeed {
                time_s,
                sway_speed_mps: pick(*sway_speed_mps),
            },
        }
    }

    /// Every interval of the entry (start time first).
    fn intervals(&self) -> Vec<Interval> {
        let mut all = vec![self.time_s];
        let mut collect = |interval: Interval| {
            all.push(interval);
            interval[0]
        };
        let _ = self.event_with(0.0, &mut collect, &mut |index| index[0]);
        all
    }

    fn index_intervals(&self) -> Vec<IndexInterval> {
        let mut all = Vec::new();
        let mut collect = |index: IndexInterval| {
            all.push(index);
            index[0]
        };
        let _ = self.event_with(0.0, &mut |interval| interval[0], &mut collect);
        all
    }
}

impl SweepSpec {
    /// Checks the spec against its scenario (called by [`Scenario::validate`]).
    ///
    /// # Errors
    ///
    /// [`SimError::Scenario`] naming the first invalid field under `sweep`.
    pub fn validate(&self, scenario: &Scenario, file: &str) -> Result<(), SimError> {
        let bad = |field: &str, reason: &str| Err(SimError::scenario(file, field, reason));
        for (i, name) in self.controllers.iter().enumerate() {
            if scenario.controller(name).is_err() {
                return bad(
                    &format!("sweep.controllers[{i}]"),
                    "names a controller the scenario does not have",
                );
            }
        }
        let success = &self.success;
        if !(success.settling_allowance_s.is_finite() && success.settling_allowance_s >= 0.0) {
            return bad(
                "sweep.success.settling_allowance_s",
                "must be finite and ≥ 0",
            );
        }
        if success.error_bound.len() != scenario.tracked()
            || success
                .error_bound
                .iter()
                .any(|b| !(b.is_finite() && *b > 0.0))
        {
            return bad(
                "sweep.success.error_bound",
                "needs one finite, positive bound per tracked output",
            );
        }
        self.validate_uncertainty(scenario, file)?;
        let mut total = 0.0;
        let mut labels: Vec<String> = Vec::with_capacity(self.faults.len());
        for (j, fault) in self.faults.iter().enumerate() {
            let field = format!("sweep.faults[{j}]");
            if !(0.0..=1.0).contains(&fault.probability) {
                return bad(&format!("{field}.probability"), "must be in [0, 1]");
            }
            total += fault.probability;
            let label = fault.label();
            if label.is_empty() || label == NO_FAULT || labels.contains(&label) {
                return bad(
                    &format!("{field}.label"),
                    "labels must be non-empty, unique, and not \"none\"",
                );
            }
            labels.push(label);
            if let Some(reason) = fault.intervals().iter().find_map(|i| interval_error(*i)) {
                return bad(&field, reason);
            }
            if !(fault.time_s[0] >= 0.0 && fault.time_s[1] <= scenario.duration_s) {
                return bad(&format!("{field}.time_s"), "must lie in [0, duration_s]");
            }
            if fault.index_intervals().iter().any(|i| i[0] > i[1]) {
                return bad(
                    &field,
                    "index intervals must be [first, last] with first ≤ last",
                );
            }
            // Both corners of every interval must make a valid event of this scenario.
            let event_field = format!("{field}.event");
            let low = fault.event_with(fault.time_s[0], &mut |i| i[0], &mut |i| i[0]);
            scenario.validate_event(file, &event_field, &low)?;
            let high = fault.event_with(fault.time_s[1], &mut |i| i[1], &mut |i| i[1]);
            scenario.validate_event(file, &event_field, &high)?;
        }
        if total > 1.0 + 1e-9 {
            return bad("sweep.faults", "the probabilities must sum to at most 1");
        }
        Ok(())
    }

    fn validate_uncertainty(&self, scenario: &Scenario, file: &str) -> Result<(), SimError> {
        let bad = |field: &str, reason: &str| Err(SimError::scenario(file, field, reason));
        // (field, interval, smallest allowed lower end, whether that end is excluded)
        let checks: Vec<(&str, Interval, f64, bool)> = match (&self.uncertainty, &scenario.plant) {
            (UncertaintySpec::None, _) => Vec::new(),
            (UncertaintySpec::Rov(r), PlantSpec::Rov(_)) => vec![
                ("mass_scale", r.mass_scale, 0.0, true),
                ("inertia_scale", r.inertia_scale, 0.0, true),
                ("linear_damping_scale", r.linear_damping_scale, 0.0, false),
                (
                    "quadratic_damping_scale",
                    r.quadratic_damping_scale,
                    0.0,
                    false,
                ),
                ("added_mass_fraction", r.added_mass_fraction, 0.0, false),
                ("thruster_gain_scale", r.thruster_gain_scale, 0.0, false),
            ],
            (UncertaintySpec::UsvPaper(u), PlantSpec::UsvPaper(_)) => vec![
                (
                    "nomoto_gain_scale",
                    u.nomoto_gain_scale,
                    f64::NEG_INFINITY,
                    false,
                ),
                (
                    "nomoto_time_constant_scale",
                    u.nomoto_time_constant_scale,
                    0.0,
                    true,
                ),
                ("thruster_gain_scale", u.thruster_gain_scale, 0.0, false),
                (
                    "sway_speed_scale",
                    u.sway_speed_scale,
                    f64::NEG_INFINITY,
                    false,
                ),
            ],
            _ => {
                return bad(
                    "sweep.uncertainty.kind",
                    "must be `none` or match the plant (`rov`, `usv_paper`)",
                );
            }
        };
        for (name, interval, lowest, open) in checks {
            let field = format!("sweep.uncertainty.{name}");
            if let Some(reason) = interval_error(interval) {
                return bad(&field, reason);
            }
            if interval[0] < lowest || (open && interval[0] <= lowest) {
                return bad(
                    &field,
                    if open {
                        "must be positive"
                    } else {
                        "must be ≥ 0"
                    },
                );
            }
        }
        Ok(())
    }
}

/// Why an interval is invalid, if it is.
fn interval_error(interval: Interval) -> Option<&'static str> {
    let [low, high] = interval;
    if !(low.is_finite() && high.is_finite() && (high - low).is_finite()) {
        Some("intervals must be finite (and their width too)")
    } else if low > high {
        Some("intervals must be [min, max] with min ≤ max")
    } else {
        None
    }
}

/// The fault label of runs without a fault.
pub const NO_FAULT: &str = "none";

/// SplitMix64 (Steele, Lea and Flood 2014): a bijective 64-bit mixer.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of run `run` of a sweep with seed `sweep_seed`: s_i = splitmix64(S ⊕
/// splitmix64(i)).
pub fn run_seed(sweep_seed: u64, run: usize) -> u64 {
    splitmix64(sweep_seed ^ splitmix64(run as u64))
}

/// A uniform draw from `interval` (exactly `min` when min = max).
fn uniform(rng: &mut ChaCha8Rng, interval: Interval) -> f64 {
    let unit: f64 = rng.random();
    interval[0] + (interval[1] - interval[0]) * unit
}

/// A uniform draw from the inclusive index interval.
fn uniform_index(rng: &mut ChaCha8Rng, interval: IndexInterval) -> usize {
    let unit: f64 = rng.random();
    let count = (interval[1] - interval[0]) as f64 + 1.0;
    (interval[0] + (unit * count) as usize).min(interval[1])
}

/// What run `run` of a sweep draws.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// The run index i.
    pub run: usize,
    /// Its seed s_i.
    pub seed: u64,
    /// The drawn parameters, in the order of [`parameter_names`].
    pub parameters: Vec<f64>,
    /// The run's plant (the scenario's, with the drawn USV parameters or ROV added mass).
    pub plant: PlantSpec,
    /// The ROV's drawn uncertainty.
    pub uncertainty: Option<RovUncertainty>,
    /// The drawn fault: its label and event.
    pub fault: Option<(String, EventSpec)>,
}

/// The degrees of freedom, for the ROV's per-DOF parameter names.
const DOF: [&str; 6] = ["u", "v", "w", "p", "q", "r"];

/// The names of a sweep's drawn parameters, in CSV order.
pub fn parameter_names(spec: &SweepSpec) -> Vec<String> {
    match spec.uncertainty {
        UncertaintySpec::None => Vec::new(),
        UncertaintySpec::Rov(_) => {
            let mut names = vec!["mass_scale".to_string(), "inertia_scale".to_string()];
            for prefix in [
                "linear_damping_scale",
                "quadratic_damping_scale",
                "added_mass_fraction",
            ] {
                names.extend(DOF.iter().map(|dof| format!("{prefix}_{dof}")));
            }
            names.extend((1..=4).map(|i| format!("thruster_gain_scale_{i}")));
            names
        }
        UncertaintySpec::UsvPaper(_) => [
            "nomoto_gain_scale",
            "nomoto_time_constant_scale",
            "thruster_gain_scale",
            "sway_speed_scale",
        ]
        .map(String::from)
        .to_vec(),
    }
}

/// The draws of run `run`: a function of `sweep_seed` and `run` only.
pub fn draw(scenario: &Scenario, spec: &SweepSpec, sweep_seed: u64, run: usize) -> Draw {
    let seed = run_seed(sweep_seed, run);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut plant = scenario.plant.clone();
    let mut parameters = Vec::new();
    let mut uncertainty = None;
    match (&spec.uncertainty, &mut plant) {
        (UncertaintySpec::Rov(ranges), PlantSpec::Rov(rov)) => {
            let mut u = RovUncertainty {
                mass_scale: uniform(&mut rng, ranges.mass_scale),
                inertia_scale: uniform(&mut rng, ranges.inertia_scale),
                ..RovUncertainty::default()
            };
            for scale in &mut u.linear_damping_scale {
                *scale = uniform(&mut rng, ranges.linear_damping_scale);
            }
            for scale in &mut u.quadratic_damping_scale {
                *scale = uniform(&mut rng, ranges.quadratic_damping_scale);
            }
            let rigid = RovParams::paper().rigid_body_mass;
            let mut added = rov.added_mass_diagonal.unwrap_or([0.0; 6]);
            let mut fractions = [0.0; 6];
            for (i, (m, f)) in added.iter_mut().zip(&mut fractions).enumerate() {
                *f = uniform(&mut rng, ranges.added_mass_fraction);
                *m += *f * rigid[(i, i)];
            }
            rov.added_mass_diagonal = Some(added);
            u.thruster_gain_scale = (0..4)
                .map(|_| uniform(&mut rng, ranges.thruster_gain_scale))
                .collect();
            parameters.extend([u.mass_scale, u.inertia_scale]);
            parameters.extend(u.linear_damping_scale);
            parameters.extend(u.quadratic_damping_scale);
            parameters.extend(fractions);
            parameters.extend(&u.thruster_gain_scale);
            uncertainty = Some(u);
        }
        (UncertaintySpec::UsvPaper(ranges), PlantSpec::UsvPaper(usv)) => {
            let gain = uniform(&mut rng, ranges.nomoto_gain_scale);
            let time = uniform(&mut rng, ranges.nomoto_time_constant_scale);
            let thruster = uniform(&mut rng, ranges.thruster_gain_scale);
            let sway = uniform(&mut rng, ranges.sway_speed_scale);
            let params = &mut usv.params;
            match &mut params.yaw {
                YawModel::FirstOrder(n) => {
                    n.gain_per_s *= gain;
                    n.time_constant_s *= time;
                }
                YawModel::SecondOrder(n) => {
                    n.gain_per_s *= gain;
                    n.t1_s *= time;
                    n.t2_s *= time;
                    n.t3_s *= time;
                }
            }
            params.thruster_gain *= thruster;
            params.sway_speed_mps *= sway;
            parameters.extend([gain, time, thruster, sway]);
        }
        // Validation admits no other combination.
        _ => {}
    }
    let fault = pick_fault(&mut rng, &spec.faults);
    Draw {
        run,
        seed,
        parameters,
        plant,
        uncertainty,
        fault,
    }
}

/// At most one fault: entry j with probability p_j, its time and magnitudes uniform.
fn pick_fault(rng: &mut ChaCha8Rng, faults: &[FaultSpec]) -> Option<(String, EventSpec)> {
    let unit: f64 = rng.random();
    let mut cumulative = 0.0;
    let fault = faults.iter().find(|fault| {
        cumulative += fault.probability;
        unit < cumulative
    })?;
    let time_s = uniform(rng, fault.time_s);
    // One generator for both closures: they are called one at a time.
    let rng = std::cell::RefCell::new(rng);
    let event = fault.event_with(
        time_s,
        &mut |interval| uniform(&mut rng.borrow_mut(), interval),
        &mut |index| uniform_index(&mut rng.borrow_mut(), index),
    );
    Some((fault.label(), event))
}

/// Shard I of M: the runs i with i ≡ I (mod M). `0/1` is the whole sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I, in 0..M.
    pub index: usize,
    /// M ≥ 1.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl Shard {
    /// The run indices of this shard among `runs` runs.
    pub fn runs(&self, runs: usize) -> impl Iterator<Item = usize> + use<> {
        (self.index..runs).step_by(self.count.max(1))
    }

    /// The suffix of this shard's output files: empty for the whole sweep,
    /// `-shard-I-of-M` otherwise.
    pub fn suffix(&self) -> String {
        if self.count == 1 {
            String::new()
        } else {
            format!("-shard-{}-of-{}", self.index, self.count)
        }
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `I/M` with 0 ≤ I < M.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let (index, count) = text
            .split_once('/')
            .ok_or_else(|| format!("`{text}`: expected I/M, e.g. 3/10"))?;
        let parse = |part: &str| {
            part.trim()
                .parse::<usize>()
                .map_err(|err| format!("`{text}`: {err}"))
        };
        let (index, count) = (parse(index)?, parse(count)?);
        if count == 0 || index >= count {
            return Err(format!("`{text}`: needs 0 ≤ I < M"));
        }
        Ok(Self { index, count })
    }
}

/// What to sweep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepOptions {
    /// Runs in the whole sweep (N).
    pub runs: usize,
    /// The sweep seed S.
    pub seed: u64,
    /// The share of the runs this process computes.
    pub shard: Shard,
    /// The controllers (empty: the spec's list, or every controller of the scenario).
    pub controllers: Vec<String>,
    /// When set, every run's time series is written there as
    /// `run-{i}-{controller}.csv` ([`crate::output::record_csv`]): for looking into a few
    /// runs, e.g. run i alone with `runs = i + 1` and shard i/(i + 1).
    pub records: Option<std::path::PathBuf>,
}

/// One run of one controller: what the CSV holds per row.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The scenario's name.
    pub scenario: String,
    /// The sweep seed S.
    pub sweep_seed: u64,
    /// The run index i.
    pub run: usize,
    /// The run seed s_i.
    pub seed: u64,
    /// The controller.
    pub controller: String,
    /// The drawn parameters (the table's `parameter_names`).
    pub parameters: Vec<f64>,
    /// The fault's label, or [`NO_FAULT`].
    pub fault: String,
    /// Its start, s (NaN without a fault).
    pub fault_time_s: f64,
    /// The drawn event as JSON (empty without a fault).
    pub fault_event: String,
    /// The run completed and every recorded signal is finite.
    pub completed: bool,
    /// The success criterion held: completed and `bound_ratio` ≤ 1.
    pub success: bool,
    /// The largest ratio over the tracked channels of the checked error to its bound.
    pub bound_ratio: f64,
    /// The sum of every table cell of the scenario (+∞ unless completed).
    pub table_mse: f64,
    /// MSE per tracked channel over the whole run.
    pub channel_mse: Vec<f64>,
    /// Largest |r − y| per tracked channel over the whole run.
    pub max_abs_error: Vec<f64>,
    /// Largest |r − y| per tracked channel outside the settling allowances.
    pub checked_abs_error: Vec<f64>,
    /// Samples with a clipped command or a saturated actuator.
    pub saturated_samples: usize,
    /// The same, as time, s.
    pub saturation_time_s: f64,
    /// Samples at which the controller held its command over a non-finite input.
    pub held_samples: usize,
    /// Why the run failed, if it did.
    pub failure: String,
}

/// The rows of a sweep (or of a shard, or of merged shards) with their column names.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// Names of the drawn parameters.
    pub parameter_names: Vec<String>,
    /// Names of the tracked channels, with units (e.g. `x_m`).
    pub channel_names: Vec<String>,
    /// The rows, by run index, then in the order of the controllers.
    pub rows: Vec<RunRow>,
}

/// Largest |r − y| per tracked channel over the samples outside the settling allowances:
/// a sample at t is checked when t − s ≥ `allowance_s` for the latest s ≤ t among 0 and the
/// reference's step times (of every channel). NaN errors count as +∞.
pub fn checked_abs_error(record: &Record, reference: &Reference, allowance_s: f64) -> Vec<f64> {
    let mut steps: Vec<f64> = (0..reference.channels())
        .flat_map(|channel| reference.step_times(channel).iter().copied())
        .chain([0.0])
        .collect();
    steps.sort_by(f64::total_cmp);
    (0..record.tracked)
        .map(|channel| {
            let mut latest = 0;
            let mut worst = 0.0f64;
            for (&t, error) in record.time_s.iter().zip(record.error(channel)) {
                while latest + 1 < steps.len() && steps[latest + 1] <= t + 1e-9 {
                    latest += 1;
                }
                if t - steps[latest] >= allowance_s - 1e-9 {
                    worst = worst.max(if error.is_nan() {
                        f64::INFINITY
                    } else {
                        error.abs()
                    });
                }
            }
            worst
        })
        .collect()
}

/// A controller ready to be copied into every run.
enum Prototype<'a> {
    /// A U-model, built (and batch-fitted) once on the nominal plant.
    Umodel(Box<umv_control::UModelController>),
    /// A baseline, built per run (cheap, no fit).
    Spec(&'a ControllerSpec),
}

impl Prototype<'_> {
    fn instance(
        &self,
        scenario: &Scenario,
        nominal: &Vehicle,
    ) -> Result<BoxedController, SimError> {
        match self {
            Self::Umodel(controller) => Ok(Box::new(controller.as_ref().clone())),
            Self::Spec(spec) => controllers::build(scenario, spec, nominal, scenario.seed),
        }
    }
}

/// The controllers a sweep runs: `options.controllers`, else the spec's list, else every
/// controller of the scenario.
///
/// # Errors
///
/// [`SimError::UnknownController`] for a name the scenario does not have.
pub fn selected_controllers<'a>(
    scenario: &'a Scenario,
    spec: &SweepSpec,
    options: &SweepOptions,
) -> Result<Vec<&'a ControllerSpec>, SimError> {
    let names = if options.controllers.is_empty() {
        &spec.controllers
    } else {
        &options.controllers
    };
    if names.is_empty() {
        return Ok(scenario.controllers.iter().collect());
    }
    names.iter().map(|name| scenario.controller(name)).collect()
}

/// The sweep spec of a scenario.
///
/// # Errors
///
/// [`SimError::Scenario`] when the scenario has no `[sweep]` table.
pub fn spec_of(scenario: &Scenario) -> Result<&SweepSpec, SimError> {
    scenario.sweep.as_ref().ok_or_else(|| {
        SimError::scenario(
            &scenario.name,
            "sweep",
            "the scenario has no [sweep] table (see docs/ROBUSTNESS.md)",
        )
    })
}

/// Runs this shard of the sweep on every core; calls `progress` after each run of each
/// controller. Rows come back in run order, then in controller order.
///
/// # Errors
///
/// [`SimError::Io`] when a time series cannot be written (`options.records`),
/// [`SimError::Scenario`] without a `[sweep]` table, [`SimError::UnknownController`],
/// and the errors of building a controller on the nominal plant. A run that fails (its
/// plant diverges or refuses a drawn value) is a row with `completed = false`, not an error.
pub fn run(
    scenario: &Scenario,
    options: &SweepOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepTable, SimError> {
    let spec = spec_of(scenario)?;
    let selected = selected_controllers(scenario, spec, options)?;
    let nominal = Vehicle::new(&scenario.plant, None)?;
    let limits = nominal.command_limits(&scenario.plant)?;
    let prototypes = selected
        .par_iter()
        .map(|spec| {
            let prototype = match spec {
                ControllerSpec::Umodel(umodel) => {
                    Prototype::Umodel(Box::new(controllers::build_umodel(
                        scenario,
                        umodel,
                        &nominal,
                        limits.clone(),
                        scenario.seed,
                    )?))
                }
                other => Prototype::Spec(other),
            };
            // Build once here so that a settings error stops the sweep before it starts.
            prototype.instance(scenario, &nominal)?;
            Ok((spec.name(), prototype))
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let draws: Vec<Draw> = options
        .shard
        .runs(options.runs)
        .map(|run| draw(scenario, spec, options.seed, run))
        .collect();
    let items: Vec<(&Draw, &(&str, Prototype))> = draws
        .iter()
        .flat_map(|draw| prototypes.iter().map(move |p| (draw, p)))
        .collect();
    let reference = Reference::new(&scenario.reference);
    let rows = items
        .par_iter()
        .map(|(draw, (name, prototype))| {
            let controller = prototype.instance(scenario, &nominal)?;
            let (row, record) = run_draw(
                scenario,
                spec,
                &reference,
                options.seed,
                draw,
                name,
                controller,
            );
            if let (Some(folder), Some(record)) = (&options.records, record) {
                let path = folder.join(format!("run-{}-{name}.csv", draw.run));
                crate::output::write_atomic(&path, &crate::output::record_csv(&record)?)?;
            }
            progress();
            Ok(row)
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    Ok(SweepTable {
        parameter_names: parameter_names(spec),
        channel_names: nominal.signal_names()[..nominal.tracked()]
            .iter()
            .map(|s| (*s).to_string())
            .collect(),
        rows,
    })
}

/// One run of one controller under a draw: its row, and its record unless the run could
/// not start or stopped with an error.
fn run_draw(
    scenario: &Scenario,
    spec: &SweepSpec,
    reference: &Reference,
    sweep_seed: u64,
    draw: &Draw,
    name: &str,
    controller: BoxedController,
) -> (RunRow, Option<Record>) {
    let tracked = scenario.tracked();
    let (fault, fault_time_s, fault_event) = match &draw.fault {
        Some((label, event)) => (
            label.clone(),
            event.time_s(),
            serde_json::to_string(event).unwrap_or_default(),
        ),
        None => (NO_FAULT.to_string(), f64::NAN, String::new()),
    };
    let mut row = RunRow {
        scenario: scenario.name.clone(),
        sweep_seed,
        run: draw.run,
        seed: draw.seed,
        controller: name.to_string(),
        parameters: draw.parameters.clone(),
        fault,
        fault_time_s,
        fault_event,
        completed: false,
        success: false,
        bound_ratio: f64::INFINITY,
        table_mse: f64::INFINITY,
        channel_mse: vec![f64::NAN; tracked],
        max_abs_error: vec![f64::NAN; tracked],
        checked_abs_error: vec![f64::NAN; tracked],
        saturated_samples: 0,
        saturation_time_s: 0.0,
        held_samples: 0,
        failure: String::new(),
    };
    let options = RunOptions {
        uncertainty: None,
        extra_events: draw.fault.iter().map(|(_, e)| e.clone()).collect(),
        seed: Some(draw.seed),
    };
    let record = Vehicle::new(&draw.plant, draw.uncertainty.as_ref())
        .and_then(|vehicle| run_loop(scenario, vehicle, controller, &options, draw.seed));
    let record = match record {
        Ok(record) => record,
        Err(err) => {
            row.failure = err.to_string();
            return (row, None);
        }
    };
    let checked = checked_abs_error(&record, reference, spec.success.settling_allowance_s);
    let result: RunResult = evaluate(scenario, name, record);
    let summary = &result.summary;
    row.completed = summary.completed;
    row.table_mse = result.objective();
    row.channel_mse = summary.channels.iter().map(|c| c.mse).collect();
    row.max_abs_error = summary.channels.iter().map(|c| c.max_abs_error).collect();
    // NaN-free: the checked errors count NaN as +∞, and the bounds are positive.
    row.bound_ratio = checked
        .iter()
        .zip(&spec.success.error_bound)
        .map(|(error, bound)| error / bound)
        .fold(0.0, f64::max);
    row.success = summary.completed && row.bound_ratio <= 1.0;
    row.checked_abs_error = checked;
    row.saturated_samples = summary.saturated_samples;
    row.saturation_time_s = summary.saturated_samples as f64 * scenario.sample_period_s;
    row.held_samples = summary.held_samples;
    row.failure = result.record.failure.clone().unwrap_or_default();
    (row, Some(result.record))
}

/// The leading columns of a sweep CSV, before the parameters.
const LEADING: [&str; 5] = ["scenario", "sweep_seed", "run", "seed", "controller"];
/// The columns between the parameters and the per-channel metrics.
const MIDDLE: [&str; 7] = [
    "fault",
    "fault_time_s",
    "fault_event",
    "completed",
    "success",
    "bound_ratio",
    "table_mse",
];
/// The per-channel metric prefixes, in CSV order.
const PER_CHANNEL: [&str; 3] = ["mse_", "max_abs_error_", "checked_abs_error_"];
/// The trailing columns.
const TRAILING: [&str; 4] = [
    "saturated_samples",
    "saturation_time_s",
    "held_samples",
    "failure",
];

fn flag(value: bool) -> String {
    u8::from(value).to_string()
}

impl SweepTable {
    /// The CSV header.
    pub fn header(&self) -> Vec<String> {
        let mut header: Vec<String> = LEADING.map(String::from).to_vec();
        header.extend(self.parameter_names.iter().cloned());
        header.extend(MIDDLE.map(String::from));
        for prefix in PER_CHANNEL {
            header.extend(self.channel_names.iter().map(|c| format!("{prefix}{c}")));
        }
        header.extend(TRAILING.map(String::from));
        header
    }

    /// The rows as CSV (numbers in Rust's shortest round-trip form, flags as 0/1), so that
    /// reading and writing again reproduces the bytes.
    ///
    /// # Errors
    ///
    /// [`SimError::Output`] if the CSV cannot be encoded.
    pub fn to_csv(&self) -> Result<Vec<u8>, SimError> {
        let encode = |err: csv::Error| SimError::Output {
            path: "<csv>".into(),
            reason: err.to_string(),
        };
        let mut writer = csv::Writer::from_writer(Vec::new());
        writer.write_record(self.header()).map_err(encode)?;
        let mut record: Vec<String> = Vec::new();
        for row in &self.rows {
            record.clear();
            record.extend([
                row.scenario.clone(),
                row.sweep_seed.to_string(),
                row.run.to_string(),
                row.seed.to_string(),
                row.controller.clone(),
            ]);
            record.extend(row.parameters.iter().map(f64::to_string));
            record.extend([
                row.fault.clone(),
                row.fault_time_s.to_string(),
                row.fault_event.clone(),
                flag(row.completed),
                flag(row.success),
                row.bound_ratio.to_string(),
                row.table_mse.to_string(),
            ]);
            for values in [&row.channel_mse, &row.max_abs_error, &row.checked_abs_error] {
                record.extend(values.iter().map(f64::to_string));
            }
            record.extend([
                row.saturated_samples.to_string(),
                row.saturation_time_s.to_string(),
                row.held_samples.to_string(),
                row.failure.clone(),
            ]);
            writer.write_record(&record).map_err(encode)?;
        }
        writer.into_inner().map_err(|err| SimError::Output {
            path: "<csv>".into(),
            reason: err.to_string(),
        })
    }

    /// Reads a CSV written by [`SweepTable::to_csv`]; `path` names it in errors.
    ///
    /// # Errors
    ///
    /// [`SimError::Results`] for a header or a field that does not parse.
    pub fn from_csv(bytes: &[u8], path: &Path) -> Result<Self, SimError> {
        let bad = |reason: String| SimError::Results {
            path: path.to_path_buf(),
            reason,
        };
        let mut reader = csv::Reader::from_reader(bytes);
        let header: Vec<String> = reader
            .headers()
            .map_err(|err| bad(err.to_string()))?
            .iter()
            .map(String::from)
            .collect();
        let fault_column = header
            .iter()
            .position(|h| h == MIDDLE[0])
            .filter(|&i| i >= LEADING.len() && header[..LEADING.len()] == LEADING)
            .ok_or_else(|| bad("not a sweep CSV (unexpected header)".into()))?;
        let parameter_names = header[LEADING.len()..fault_column].to_vec();
        let channels_start = fault_column + MIDDLE.len();
        let channel_names: Vec<String> = header
            .get(channels_start..)
            .unwrap_or_default()
            .iter()
            .map_while(|h| h.strip_prefix(PER_CHANNEL[0]).map(String::from))
            .collect();
        let table = Self {
            parameter_names,
            channel_names,
            rows: Vec::new(),
        };
        if table.header() != header {
            return Err(bad("not a sweep CSV (unexpected header)".into()));
        }
        let (p, c) = (table.parameter_names.len(), table.channel_names.len());
        let mut rows = Vec::new();
        for (line, record) in reader.records().enumerate() {
            let record = record.map_err(|err| bad(err.to_string()))?;
            let field = |i: usize| record.get(i).unwrap_or_default();
            let at = |what: &str| format!("row {}: `{what}`", line + 1);
            let number = |i: usize| -> Result<f64, SimError> {
                field(i)
                    .parse::<f64>()
                    .map_err(|err| bad(format!("{}: {err}", at(&header[i]))))
            };
            let count = |i: usize| -> Result<u64, SimError> {
                field(i)
                    .parse::<u64>()
                    .map_err(|err| bad(format!("{}: {err}", at(&header[i]))))
            };
            let boolean = |i: usize| -> Result<bool, SimError> {
                match field(i) {
                    "0" => Ok(false),
                    "1" => Ok(true),
                    other => Err(bad(format!("{}: `{other}` is not 0 or 1", at(&header[i])))),
                }
            };
            let numbers = |start: usize, len: usize| -> Result<Vec<f64>, SimError> {
                (start..start + len).map(number).collect()
            };
            let m = fault_column;
            let per = channels_start;
            let t = per + 3 * c;
            rows.push(RunRow {
                scenario: field(0).to_string(),
                sweep_seed: count(1)?,
                run: count(2)? as usize,
                seed: count(3)?,
                controller: field(4).to_string(),
                parameters: numbers(LEADING.len(), p)?,
                fault: field(m).to_string(),
                fault_time_s: number(m + 1)?,
                fault_event: field(m + 2).to_string(),
                completed: boolean(m + 3)?,
                success: boolean(m + 4)?,
                bound_ratio: number(m + 5)?,
                table_mse: number(m + 6)?,
                channel_mse: numbers(per, c)?,
                max_abs_error: numbers(per + c, c)?,
                checked_abs_error: numbers(per + 2 * c, c)?,
                saturated_samples: count(t)? as usize,
                saturation_time_s: number(t + 1)?,
                held_samples: count(t + 2)? as usize,
                failure: field(t + 3).to_string(),
            });
        }
        Ok(Self { rows, ..table })
    }

    /// Joins shard tables into the table of the whole sweep: rows by run index (each run's
    /// controllers in their order), as the unsharded sweep writes them.
    ///
    /// # Errors
    ///
    /// [`SimError::Results`] naming the shard when the shards have different columns,
    /// scenarios or sweep seeds, when a (run, controller) pair appears twice, or when the
    /// merged runs are not 0..n with the same controllers in every run.
    pub fn merge(shards: Vec<(std::path::PathBuf, SweepTable)>) -> Result<SweepTable, SimError> {
        let mut shards = shards.into_iter();
        let (first_path, mut merged) = shards.next().ok_or_else(|| SimError::Results {
            path: "<none>".into(),
            reason: "no shard to merge".into(),
        })?;
        let bad = |path: &Path, reason: String| SimError::Results {
            path: path.to_path_buf(),
            reason,
        };
        let identity = |row: &RunRow| (row.scenario.clone(), row.sweep_seed);
        let expected = merged.rows.first().map(identity);
        for (path, shard) in shards {
            if shard.parameter_names != merged.parameter_names
                || shard.channel_names != merged.channel_names
            {
                return Err(bad(
                    &path,
                    "its columns differ from the first shard's".into(),
                ));
            }
            merged.rows.extend(shard.rows);
        }
        if let Some(row) = merged
            .rows
            .iter()
            .find(|row| Some(identity(row)) != expected)
        {
            return Err(bad(
                &first_path,
                format!(
                    "the shards come from different sweeps (scenario `{}`, seed {} against {:?})",
                    row.scenario, row.sweep_seed, expected
                ),
            ));
        }
        // Stable: each run's rows keep their shard's controller order.
        merged.rows.sort_by_key(|row| row.run);
        let mut controllers: Vec<&str> = Vec::new();
        for row in merged.rows.iter().take_while(|row| row.run == 0) {
            controllers.push(&row.controller);
        }
        let runs = merged.rows.len() / controllers.len().max(1);
        let complete = !controllers.is_empty()
            && merged.rows.len() == runs * controllers.len()
            && merged.rows.iter().enumerate().all(|(k, row)| {
                row.run == k / controllers.len()
                    && row.controller == controllers[k % controllers.len()]
            });
        if !complete {
            return Err(bad(
                &first_path,
                "the merged runs are not 0..n with the same controllers in each (a shard is \
                 missing or repeated?)"
                    .into(),
            ));
        }
        Ok(merged)
    }

    /// The controllers, in the order of their first row.
    pub fn controllers(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        for row in &self.rows {
            if !names.contains(&row.controller.as_str()) {
                names.push(&row.controller);
            }
        }
        names
    }

    /// The aggregate of every controller.
    pub fn aggregate(&self) -> Vec<Aggregate> {
        self.controllers()
            .into_iter()
            .map(|name| {
                let rows: Vec<&RunRow> =
                    self.rows.iter().filter(|r| r.controller == name).collect();
                Aggregate::of(name, &rows, self.channel_names.len())
            })
            .collect()
    }

    /// Successes per controller and fault label (`none` first, then the labels in sorted
    /// order): `[controller][label]` (runs, successes).
    pub fn fault_breakdown(&self) -> (Vec<String>, Vec<Vec<(usize, usize)>>) {
        let mut labels: Vec<String> = self
            .rows
            .iter()
            .map(|row| row.fault.clone())
            .filter(|label| label != NO_FAULT)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        labels.insert(0, NO_FAULT.to_string());
        let mut cells: BTreeMap<(&str, &str), (usize, usize)> = BTreeMap::new();
        for row in &self.rows {
            let cell = cells.entry((&row.controller, &row.fault)).or_default();
            cell.0 += 1;
            cell.1 += usize::from(row.success);
        }
        let table = self
            .controllers()
            .iter()
            .map(|controller| {
                labels
                    .iter()
                    .map(|label| {
                        cells
                            .get(&(*controller, label.as_str()))
                            .copied()
                            .unwrap_or_default()
                    })
                    .collect()
            })
            .collect();
        (labels, table)
    }
}

/// One controller's results over a sweep. Failed runs count as +∞ in the quantiles and
/// maxima of the MSE and the errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aggregate {
    /// The controller.
    pub controller: String,
    /// Runs.
    pub runs: usize,
    /// Runs that completed with finite signals.
    pub completed: usize,
    /// Runs that met the success criterion.
    pub successes: usize,
    /// Median of the summed table MSE.
    pub mse_p50: f64,
    /// 95th percentile of the summed table MSE.
    pub mse_p95: f64,
    /// Largest summed table MSE.
    pub mse_max: f64,
    /// 95th percentile per channel of the error outside the settling allowances.
    pub checked_error_p95: Vec<f64>,
    /// Largest error outside the settling allowances per channel (the worst case).
    pub checked_error_max: Vec<f64>,
    /// Mean saturation time per run, s.
    pub saturation_time_mean_s: f64,
    /// Mean number of held samples per run.
    pub held_samples_mean: f64,
}

/// The nearest-rank p-quantile of values sorted ascending (NaN when empty).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (p * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

impl Aggregate {
    fn of(controller: &str, rows: &[&RunRow], channels: usize) -> Self {
        let sorted = |value: &dyn Fn(&RunRow) -> f64| {
            let mut values: Vec<f64> = rows
                .iter()
                .map(|row| {
                    let v = value(row);
                    if row.completed && !v.is_nan() {
                        v
                    } else {
                        f64::INFINITY
                    }
                })
                .collect();
            values.sort_by(f64::total_cmp);
            values
        };
        let mse = sorted(&|row| row.table_mse);
        let errors: Vec<Vec<f64>> = (0..channels)
            .map(|c| sorted(&|row| row.checked_abs_error.get(c).copied().unwrap_or(f64::NAN)))
            .collect();
        let mean = |value: &dyn Fn(&RunRow) -> f64| {
            rows.iter().map(|row| value(row)).sum::<f64>() / rows.len().max(1) as f64
        };
        Self {
            controller: controller.to_string(),
            runs: rows.len(),
            completed: rows.iter().filter(|row| row.completed).count(),
            successes: rows.iter().filter(|row| row.success).count(),
            mse_p50: quantile(&mse, 0.5),
            mse_p95: quantile(&mse, 0.95),
            mse_max: quantile(&mse, 1.0),
            checked_error_p95: errors.iter().map(|e| quantile(e, 0.95)).collect(),
            checked_error_max: errors.iter().map(|e| quantile(e, 1.0)).collect(),
            saturation_time_mean_s: mean(&|row| row.saturation_time_s),
            held_samples_mean: mean(&|row| row.held_samples as f64),
        }
    }

    /// The success rate, %.
    pub fn success_pct(&self) -> f64 {
        100.0 * self.successes as f64 / self.runs.max(1) as f64
    }
}

/// The aggregate and the fault breakdown as Markdown tables.
pub fn markdown(table: &SweepTable) -> String {
    let mut md = String::new();
    let channels = &table.channel_names;
    let runs = table.rows.iter().map(|r| r.run).max().map_or(0, |r| r + 1);
    let _ = writeln!(
        md,
        "{runs} runs per controller; failed runs count as +∞ (shown as \"diverged\").\n"
    );
    let mut header =
        String::from("| controller | success | completed | MSE p50 | MSE p95 | MSE max |");
    let mut rule = String::from("|---|---:|---:|---:|---:|---:|");
    for c in channels {
        let _ = write!(header, " worst \\|e\\| {c} (p95 / max) |");
        rule.push_str("---:|");
    }
    header.push_str(" saturated (mean s) | held (mean samples) |");
    rule.push_str("---:|---:|");
    let _ = writeln!(md, "{header}\n{rule}");
    for a in table.aggregate() {
        let mut line = format!(
            "| {} | {:.1} % | {} / {} | {} | {} | {} |",
            a.controller,
            a.success_pct(),
            a.completed,
            a.runs,
            format_mse(a.mse_p50),
            format_mse(a.mse_p95),
            format_mse(a.mse_max),
        );
        for (p95, max) in a.checked_error_p95.iter().zip(&a.checked_error_max) {
            let _ = write!(line, " {} / {} |", format_mse(*p95), format_mse(*max));
        }
        let _ = write!(
            line,
            " {:.2} | {:.1} |",
            a.saturation_time_mean_s, a.held_samples_mean
        );
        let _ = writeln!(md, "{line}");
    }
    let (labels, cells) = table.fault_breakdown();
    let _ = writeln!(
        md,
        "\nSuccess rate per fault (runs with that fault in parentheses):\n"
    );
    let _ = writeln!(
        md,
        "| controller | {} |\n|---|{}",
        labels.join(" | "),
        "---:|".repeat(labels.len())
    );
    for (controller, row) in table.controllers().iter().zip(&cells) {
        let cells: Vec<String> = row
            .iter()
            .map(|&(runs, successes)| {
                if runs == 0 {
                    "–".to_string()
                } else {
                    format!("{:.1} % ({runs})", 100.0 * successes as f64 / runs as f64)
                }
            })
            .collect();
        let _ = writeln!(md, "| {controller} | {} |", cells.join(" | "));
    }
    md
}

/// Writes the sweep's files into `out` with `suffix` in their names (see
/// [`Shard::suffix`]): `runs{suffix}.csv` (one row per run and controller),
/// `aggregate{suffix}.json`, `aggregate{suffix}.md` (the tables of [`markdown`]), and two
/// box plots, `mse{suffix}.svg` (log₁₀ of the summed table MSE) and `bound{suffix}.svg`
/// (log₁₀ of `bound_ratio`, ratios below 10⁻⁶ drawn at −6: success needs ≤ 0). Failed runs
/// are not drawn (the plots count them under each box). Every file is written atomically.
/// Returns the paths.
///
/// # Errors
///
/// [`SimError::Io`] or [`SimError::Output`] naming the file.
pub fn write(
    table: &SweepTable,
    scenario_name: &str,
    out: &Path,
    suffix: &str,
) -> Result<Vec<std::path::PathBuf>, SimError> {
    let path = |name: &str, extension: &str| out.join(format!("{name}{suffix}.{extension}"));
    let mut written = Vec::new();
    let runs = path("runs", "csv");
    crate::output::write_atomic(&runs, &table.to_csv()?)?;
    written.push(runs);
    let aggregate = path("aggregate", "json");
    crate::output::write_atomic(&aggregate, &crate::output::json(&table.aggregate())?)?;
    written.push(aggregate);
    let md = path("aggregate", "md");
    crate::output::write_atomic(&md, markdown(table).as_bytes())?;
    written.push(md);
    let per_controller = |value: &dyn Fn(&RunRow) -> f64| -> Vec<(String, Vec<f64>)> {
        table
            .controllers()
            .into_iter()
            .map(|name| {
                let values = table
                    .rows
                    .iter()
                    .filter(|row| row.controller == name)
                    .map(|row| if row.completed { value(row) } else { f64::NAN })
                    .collect();
                (name.to_string(), values)
            })
            .collect()
    };
    let mse = path("mse", "svg");
    crate::plots::distribution(
        &format!("{scenario_name}: summed table MSE per run"),
        "log₁₀ summed table MSE",
        &per_controller(&|row| row.table_mse.log10()),
        &mse,
    )?;
    written.push(mse);
    let bound = path("bound", "svg");
    crate::plots::distribution(
        &format!("{scenario_name}: worst checked error / bound per run"),
        "log₁₀ of the largest |e| / bound over the channels (success: ≤ 0)",
        &per_controller(&|row| row.bound_ratio.max(1e-6).log10()),
        &bound,
    )?;
    written.push(bound);
    Ok(written)
}
