//! Tracking metrics: windowed MSE (the paper's Tables 6–8), the running MSE curve
//! (Figs. 6d–f, 8c–d), IAE, ISE, control effort, overshoot, settling time, saturation.

use serde::{Deserialize, Serialize};

use crate::record::Record;
use crate::reference::Reference;
use umv_scenario::{Cells, TableSpec};

/// Band of the 2 % settling time, as a fraction of the step size.
pub const SETTLING_BAND: f64 = 0.02;

/// Mean of (r − y)² of tracked channel `channel` over the samples with t in [start, end).
/// NaN when the window holds no sample (e.g. a run that ended early).
pub fn window_mse(record: &Record, channel: usize, start_s: f64, end_s: f64) -> f64 {
    let (sum, count) = record
        .time_s
        .iter()
        .zip(record.error(channel))
        .filter(|(t, _)| **t >= start_s - 1e-9 && **t < end_s - 1e-9)
        .fold((0.0, 0usize), |(sum, count), (_, e)| {
            (sum + e * e, count + 1)
        });
    if count == 0 {
        f64::NAN
    } else {
        sum / count as f64
    }
}

/// How a table cell is read from a run. The paper's captions ("convergence of MSE", "final
/// steady state square error") and its running-MSE curves (Figs. 6d–f, 8c–d) allow both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reading {
    /// The MSE over the window's samples alone.
    Windowed,
    /// The running MSE (from t = 0) read at the window's end.
    Running,
}

impl Reading {
    /// Both readings, the windowed one first.
    pub const BOTH: [Reading; 2] = [Reading::Windowed, Reading::Running];
}

/// The cells of a table for a run, `[window][channel]`, under `reading`.
pub fn table_mse(record: &Record, table: &TableSpec, reading: Reading) -> Cells {
    table
        .windows_s
        .iter()
        .map(|window| {
            let start = match reading {
                Reading::Windowed => window[0],
                Reading::Running => f64::NEG_INFINITY,
            };
            table
                .channels
                .iter()
                .map(|&channel| window_mse(record, channel, start, window[1]))
                .collect()
        })
        .collect()
}

/// The command effort of one command channel over a window: how hard a controller pushed
/// for its MSE, reported beside it so that a comparison can be read at equal effort.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Effort {
    /// Root mean square of u over the window's samples.
    pub rms: f64,
    /// Largest |u| over the window's samples.
    pub peak: f64,
    /// ∫u² dt over the window (the held command over each sample: Σ u_k² h).
    pub energy: f64,
}

/// Per window of a table, per command channel: `[window][command]`.
pub type EffortCells = Vec<Vec<Effort>>;

/// The [`Effort`] of command channel `command` over the samples with t in [start, end);
/// NaN fields when the window holds no sample.
pub fn window_effort(
    record: &Record,
    command: usize,
    (start_s, end_s): (f64, f64),
    sample_period_s: f64,
) -> Effort {
    let (sum, peak, count) = record
        .time_s
        .iter()
        .zip(Record::channel(&record.command, record.commands, command))
        .filter(|(t, _)| **t >= start_s - 1e-9 && **t < end_s - 1e-9)
        .fold((0.0, 0.0f64, 0usize), |(sum, peak, count), (_, u)| {
            (sum + u * u, peak.max(u.abs()), count + 1)
        });
    if count == 0 {
        return Effort {
            rms: f64::NAN,
            peak: f64::NAN,
            energy: f64::NAN,
        };
    }
    Effort {
        rms: (sum / count as f64).sqrt(),
        peak,
        energy: sum * sample_period_s,
    }
}

/// The [`Effort`] of command channel `command` over the whole run (what an effort budget
/// bounds).
pub fn run_effort(record: &Record, command: usize, sample_period_s: f64) -> Effort {
    window_effort(
        record,
        command,
        (f64::NEG_INFINITY, f64::INFINITY),
        sample_period_s,
    )
}

/// The effort of every command channel in every window of a table.
pub fn table_effort(record: &Record, table: &TableSpec, sample_period_s: f64) -> EffortCells {
    table
        .windows_s
        .iter()
        .map(|window| {
            (0..record.commands)
                .map(|command| {
                    window_effort(record, command, (window[0], window[1]), sample_period_s)
                })
                .collect()
        })
        .collect()
}

/// The running MSE of tracked channel `channel`: at sample k, the mean of (r − y)² over
/// samples 0..=k.
pub fn running_mse(record: &Record, channel: usize) -> Vec<f64> {
    let mut sum = 0.0;
    record
        .error(channel)
        .enumerate()
        .map(|(k, e)| {
            sum += e * e;
            sum / (k + 1) as f64
        })
        .collect()
}

/// Summary metrics of one tracked channel over a whole run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChannelSummary {
    /// MSE over the run.
    pub mse: f64,
    /// Integral of |e| dt.
    pub iae: f64,
    /// Integral of e² dt.
    pub ise: f64,
    /// Integral of u² dt of the command with the same index.
    pub effort: f64,
    /// Largest overshoot over the reference's steps, % of the step size (0 without steps).
    pub overshoot_pct: f64,
    /// Longest 2 % settling time over the reference's steps, s (NaN if a step never
    /// settles before the next one; 0 without steps).
    pub settling_time_s: f64,
    /// Largest |e|.
    pub max_abs_error: f64,
}

/// Summaries of every tracked channel, and the run-wide saturation count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Per tracked channel.
    pub channels: Vec<ChannelSummary>,
    /// Samples at which the controller clipped its command or an actuator saturated.
    pub saturated_samples: usize,
    /// Samples at which the controller held its command over a non-finite input.
    pub held_samples: usize,
    /// Whether the run completed and every recorded signal is finite.
    pub completed: bool,
}

/// Computes the summaries of a run against its reference schedule.
pub fn summarise(record: &Record, reference: &Reference, sample_period_s: f64) -> RunSummary {
    let h = sample_period_s;
    let channels = (0..record.tracked)
        .map(|i| {
            let (mut sum_sq, mut sum_abs, mut max_abs, mut n) = (0.0, 0.0, 0.0f64, 0usize);
            for e in record.error(i) {
                sum_sq += e * e;
                sum_abs += e.abs();
                max_abs = max_abs.max(e.abs());
                n += 1;
            }
            let effort: f64 = Record::channel(&record.command, record.commands, i)
                .map(|u| u * u * h)
                .sum();
            let (overshoot_pct, settling_time_s) = step_response(record, reference, i);
            ChannelSummary {
                mse: if n == 0 { f64::NAN } else { sum_sq / n as f64 },
                iae: sum_abs * h,
                ise: sum_sq * h,
                effort,
                overshoot_pct,
                settling_time_s,
                max_abs_error: max_abs,
            }
        })
        .collect();
    RunSummary {
        channels,
        saturated_samples: record
            .flags
            .iter()
            .zip(&record.actuator_saturated)
            .filter(|(flags, actuator)| flags.saturated || **actuator)
            .count(),
        held_samples: record.flags.iter().filter(|f| f.non_finite_input).count(),
        completed: record.failure.is_none() && record.all_finite(),
    }
}

/// Overshoot (% of the step) and 2 % settling time of every reference step of channel `i`,
/// the worst of each over the steps (a step at t = 0 from the initial output counts too).
fn step_response(record: &Record, reference: &Reference, i: usize) -> (f64, f64) {
    let times = &record.time_s;
    let y: Vec<f64> = Record::channel(&record.output, record.measured, i).collect();
    let r: Vec<f64> = Record::channel(&record.reference, record.tracked, i).collect();
    if y.is_empty() {
        return (0.0, 0.0);
    }
    let mut starts: Vec<usize> = vec![0];
    for &t in reference.step_times(i) {
        if let Some(k) = times.iter().position(|&tk| tk >= t - 1e-9) {
            starts.push(k);
        }
    }
    let (mut overshoot, mut settling) = (0.0f64, 0.0f64);
    for (j, &start) in starts.iter().enumerate() {
        let end = starts.get(j + 1).copied().unwrap_or(y.len());
        if end <= start {
            continue;
        }
        let before = if start == 0 { y[0] } else { r[start - 1] };
        let target = r[start];
        let size = target - before;
        if size.abs() < 1e-12 {
            continue;
        }
        let beyond = y[start..end]
            .iter()
            .map(|v| (v - target) * size.signum())
            .fold(0.0f64, f64::max);
        overshoot = overshoot.max(100.0 * beyond / size.abs());
        let band = SETTLING_BAND * size.abs();
        let last_outside = (start..end).rev().find(|&k| (y[k] - target).abs() > band);
        let settle = match last_outside {
            None => 0.0,
            Some(k) if k + 1 < end => times[k + 1] - times[start],
            Some(_) => f64::NAN,
        };
        settling = if settle.is_nan() || settling.is_nan() {
            f64::NAN
        } else {
            settling.max(settle)
        };
    }
    (overshoot, settling)
}
