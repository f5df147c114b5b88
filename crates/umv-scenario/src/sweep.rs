//! The `[sweep]` table of a scenario: parameter ranges, a fault list and the success
//! criterion of a Monte Carlo robustness sweep (run by `umv_sim::sweep`).

use serde::{Deserialize, Serialize};

use crate::error::short;
use crate::event::{EventSpec, IndexInterval, Interval};
use crate::field::{FieldError, non_negative, refuse};
use crate::plant::PlantSpec;

/// The fault label of runs without a fault.
pub const NO_FAULT: &str = "none";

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
    Rov(RovUncertaintySpec),
    /// The paper USV's parameters.
    UsvPaper(UsvPaperUncertaintySpec),
}

/// Ranges of the ROV's parameters: factors on the nominal values (default [1, 1]), and the
/// added mass as a fraction of the rigid-body mass (default [0, 0]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RovUncertaintySpec {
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

impl Default for RovUncertaintySpec {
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
pub struct UsvPaperUncertaintySpec {
    /// Factor on the Nomoto gain K.
    pub nomoto_gain_scale: Interval,
    /// Factor on the Nomoto time constant T (all of T₁, T₂, T₃ for Eq. 77).
    pub nomoto_time_constant_scale: Interval,
    /// Factor on the gain of Eq. 81 (the thruster).
    pub thruster_gain_scale: Interval,
    /// Factor on the sway-speed disturbance.
    pub sway_speed_scale: Interval,
}

impl Default for UsvPaperUncertaintySpec {
    fn default() -> Self {
        Self {
            nomoto_gain_scale: [1.0, 1.0],
            nomoto_time_constant_scale: [1.0, 1.0],
            thruster_gain_scale: [1.0, 1.0],
            sway_speed_scale: [1.0, 1.0],
        }
    }
}

/// One entry of the fault list: an event whose start time and values are intervals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Name in the CSV and the breakdown (default: the event's kind; unique in the list).
    #[serde(default)]
    pub label: Option<String>,
    /// Probability that a run has this fault (the list's sum ≤ 1).
    pub probability: f64,
    /// The fault: an event with an interval for its start time and for every value, and an
    /// index interval for every index.
    pub event: EventSpec<Interval, IndexInterval>,
}

impl FaultSpec {
    /// The label: the configured one, or the event's kind.
    pub fn label(&self) -> String {
        self.label
            .clone()
            .unwrap_or_else(|| self.event.kind().to_string())
    }

    /// The event at one corner of every interval: its lower (`upper = false`) or upper end.
    pub fn corner(&self, upper: bool) -> EventSpec {
        let end = usize::from(upper);
        self.event.map(|interval| interval[end], |index| index[end])
    }
}

/// Why an interval is invalid, if it is.
fn interval_error(interval: Interval) -> Option<String> {
    let [low, high] = interval;
    if !(low.is_finite() && high.is_finite() && (high - low).is_finite()) {
        Some(format!(
            "[{}, {}]: intervals must be finite (and their width too)",
            short(low),
            short(high)
        ))
    } else if low > high {
        Some(format!(
            "[{}, {}]: intervals must be [min, max] with min ≤ max",
            short(low),
            short(high)
        ))
    } else {
        None
    }
}

impl SweepSpec {
    /// Checks the spec against its scenario's plant, tracked outputs, controller names and
    /// run length; fields are relative to `sweep`.
    ///
    /// # Errors
    ///
    /// The first refused field.
    pub fn validate(
        &self,
        plant: &PlantSpec,
        controllers: &[&str],
        duration_s: f64,
    ) -> Result<(), FieldError> {
        for (i, name) in self.controllers.iter().enumerate() {
            if !controllers.contains(&name.as_str()) {
                return refuse(
                    format!("controllers[{i}]"),
                    format!("`{name}` is not a controller of the scenario"),
                );
            }
        }
        let success = &self.success;
        if !non_negative(success.settling_allowance_s) {
            return refuse(
                "success.settling_allowance_s",
                format!(
                    "{} must be finite and ≥ 0",
                    short(success.settling_allowance_s)
                ),
            );
        }
        let tracked = plant.tracked();
        if success.error_bound.len() != tracked {
            return refuse(
                "success.error_bound",
                format!(
                    "{} bounds given, one per tracked output ({tracked}) needed",
                    success.error_bound.len()
                ),
            );
        }
        if let Some(b) = success
            .error_bound
            .iter()
            .find(|b| !(b.is_finite() && **b > 0.0))
        {
            return refuse(
                "success.error_bound",
                format!("{} must be finite and positive", short(*b)),
            );
        }
        self.validate_uncertainty(plant)?;
        let mut total = 0.0;
        let mut labels: Vec<String> = Vec::with_capacity(self.faults.len());
        for (j, fault) in self.faults.iter().enumerate() {
            fault
                .validate(plant, duration_s, &labels)
                .map_err(|err| err.within(&format!("faults[{j}]")))?;
            total += fault.probability;
            labels.push(fault.label());
        }
        if total > 1.0 + 1e-9 {
            return refuse(
                "faults",
                format!(
                    "the probabilities sum to {}, at most 1 allowed",
                    short(total)
                ),
            );
        }
        Ok(())
    }

    fn validate_uncertainty(&self, plant: &PlantSpec) -> Result<(), FieldError> {
        // (field, interval, smallest allowed lower end, whether that end is excluded)
        let checks: Vec<(&str, Interval, f64, bool)> = match (&self.uncertainty, plant) {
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
                return refuse(
                    "uncertainty.kind",
                    "must be `none` or match the plant (`rov`, `usv_paper`)",
                );
            }
        };
        for (name, interval, lowest, open) in checks {
            let field = format!("uncertainty.{name}");
            if let Some(reason) = interval_error(interval) {
                return refuse(field, reason);
            }
            if interval[0] < lowest || (open && interval[0] <= lowest) {
                let bound = if open {
                    "must be positive"
                } else {
                    "must be ≥ 0"
                };
                return refuse(field, format!("{}: {bound}", short(interval[0])));
            }
        }
        Ok(())
    }
}

impl FaultSpec {
    /// Checks the entry; `earlier` are the labels of the entries before it.
    fn validate(
        &self,
        plant: &PlantSpec,
        duration_s: f64,
        earlier: &[String],
    ) -> Result<(), FieldError> {
        if !(0.0..=1.0).contains(&self.probability) {
            return refuse(
                "probability",
                format!("{} must be in [0, 1]", short(self.probability)),
            );
        }
        let label = self.label();
        if label.is_empty() || label == NO_FAULT || earlier.contains(&label) {
            return refuse(
                "label",
                format!("`{label}`: labels must be non-empty, unique, and not \"{NO_FAULT}\""),
            );
        }
        let mut intervals = Vec::new();
        let mut indices = Vec::new();
        let _ = self.event.map(
            |interval| intervals.push(*interval),
            |index| indices.push(*index),
        );
        if let Some(reason) = intervals.into_iter().find_map(interval_error) {
            return refuse("event", reason);
        }
        if let Some([first, last]) = indices.into_iter().find(|i| i[0] > i[1]) {
            return refuse(
                "event",
                format!(
                    "[{first}, {last}]: index intervals must be [first, last] with first ≤ last"
                ),
            );
        }
        // Both corners of every interval must make a valid event of this scenario.
        for upper in [false, true] {
            self.corner(upper)
                .validate(plant, duration_s)
                .map_err(|err| err.within("event"))?;
        }
        Ok(())
    }
}
