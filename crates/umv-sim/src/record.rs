//! What a run records, per sample, as struct-of-arrays preallocated for the whole run: the
//! observer that keeps everything.

use umv_control::{Diagnostics, MAX_CHANNELS, StepFlags};

use crate::observer::{Observer, RunShape, Sample};

/// The signals of one closed-loop run. Per-sample vectors are row-major: entry `k·m + i`
/// is channel i at sample k.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// Tracked channels r (reference, model output, learning rate).
    pub tracked: usize,
    /// Measured signals m (tracked outputs, then auxiliary signals).
    pub measured: usize,
    /// Command channels n.
    pub commands: usize,
    /// Names of the measured signals.
    pub signal_names: &'static [&'static str],
    /// Names of the commands.
    pub command_names: &'static [&'static str],
    /// Sample period h, s.
    pub sample_period_s: f64,
    /// t_k, s.
    pub time_s: Vec<f64>,
    /// r_k (samples × r).
    pub reference: Vec<f64>,
    /// The plant's true signals y_k before noise and sensor faults (samples × m).
    pub output: Vec<f64>,
    /// What the controller was given (samples × r; noise, bias and dropouts included).
    pub measurement: Vec<f64>,
    /// u_k (samples × n).
    pub command: Vec<f64>,
    /// The controller's model output ŷ_k (samples × r; NaN without a model).
    pub model_output: Vec<f64>,
    /// The nLMS step μ per row (samples × r; 0 without adaptation).
    pub learning_rate: Vec<f64>,
    /// ‖Φ‖² per row, the regressor's squared norm the step μ was taken with (samples × r;
    /// 0 without a model): μ‖Φ‖² < 2 is the contraction bound of Eq. 58.
    pub regressor_norm_sq: Vec<f64>,
    /// Inverse iterations per sample.
    pub solver_iterations: Vec<u32>,
    /// Inverse residual per sample.
    pub solver_residual: Vec<f64>,
    /// Controller guards and events per sample.
    pub flags: Vec<StepFlags>,
    /// Whether an actuator saturated (a thruster or a stop) per sample.
    pub actuator_saturated: Vec<bool>,
    /// Why the run stopped early, if it did (e.g. the plant diverged).
    pub failure: Option<String>,
}

impl Record {
    /// Number of samples recorded.
    pub fn samples(&self) -> usize {
        self.time_s.len()
    }

    /// Channel `i` of a per-sample vector with `width` channels.
    pub fn channel<'a>(data: &'a [f64], width: usize, i: usize) -> impl Iterator<Item = f64> + 'a {
        data.iter().skip(i).step_by(width.max(1)).copied()
    }

    /// The tracking error r − y of tracked channel `i`, per sample.
    pub fn error(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        Self::channel(&self.reference, self.tracked, i)
            .zip(Self::channel(&self.output, self.measured, i))
            .map(|(r, y)| r - y)
    }

    /// Tells `observer` of the recorded run sample by sample, as the harness told the
    /// record (the one diagnostic not recorded, the gate's count, reads as zero; so do the
    /// per-sample signals of a record built by hand without them).
    pub fn replay(&self, observer: &mut dyn Observer) {
        let (tracked, measured, commands) = (self.tracked, self.measured, self.commands);
        observer.observe_start(&RunShape {
            samples: self.samples(),
            tracked,
            signal_names: self.signal_names,
            command_names: self.command_names,
            sample_period_s: self.sample_period_s,
        });
        let zeros = [0.0; MAX_CHANNELS];
        let shown = tracked.min(MAX_CHANNELS);
        let mut diagnostics = Diagnostics {
            channels: shown,
            ..Diagnostics::default()
        };
        for (k, &time_s) in self.time_s.iter().enumerate() {
            let per_row = |data: &[f64]| {
                let mut values = zeros;
                if let Some(r) = row(data, k, tracked) {
                    values[..shown].copy_from_slice(&r[..shown]);
                }
                values
            };
            diagnostics.model_output[..shown]
                .copy_from_slice(&per_row(&self.model_output)[..shown]);
            diagnostics.learning_rate[..shown]
                .copy_from_slice(&per_row(&self.learning_rate)[..shown]);
            diagnostics.regressor_norm_sq[..shown]
                .copy_from_slice(&per_row(&self.regressor_norm_sq)[..shown]);
            diagnostics.solver_iterations = self.solver_iterations.get(k).copied().unwrap_or(0);
            diagnostics.solver_residual = self.solver_residual.get(k).copied().unwrap_or(0.0);
            diagnostics.flags = self.flags.get(k).copied().unwrap_or_default();
            let (Some(reference), Some(output), Some(measurement), Some(command)) = (
                row(&self.reference, k, tracked),
                row(&self.output, k, measured),
                row(&self.measurement, k, tracked),
                row(&self.command, k, commands),
            ) else {
                break;
            };
            observer.observe_sample(&Sample {
                index: k,
                time_s,
                reference,
                output,
                measurement,
                command,
                diagnostics: &diagnostics,
                actuator_saturated: self.actuator_saturated.get(k).copied().unwrap_or(false),
            });
        }
        observer.observe_end(self.failure.as_deref());
    }

    /// Whether every recorded signal is finite (the model output may be NaN by design for
    /// controllers without a model, and is not checked).
    pub fn all_finite(&self) -> bool {
        [
            &self.time_s,
            &self.reference,
            &self.output,
            &self.command,
            &self.learning_rate,
            &self.solver_residual,
        ]
        .iter()
        .all(|data| data.iter().all(|v| v.is_finite()))
    }
}

/// Entries `k·width .. (k + 1)·width` of a per-sample vector, if it has them.
fn row(data: &[f64], k: usize, width: usize) -> Option<&[f64]> {
    data.get(k * width..(k + 1) * width)
}

impl Observer for Record {
    /// Starts an empty record with room for the whole run.
    fn observe_start(&mut self, shape: &RunShape) {
        let (samples, tracked) = (shape.samples, shape.tracked);
        let (measured, commands) = (shape.signal_names.len(), shape.command_names.len());
        *self = Self {
            tracked,
            measured,
            commands,
            signal_names: shape.signal_names,
            command_names: shape.command_names,
            sample_period_s: shape.sample_period_s,
            time_s: Vec::with_capacity(samples),
            reference: Vec::with_capacity(samples * tracked),
            output: Vec::with_capacity(samples * measured),
            measurement: Vec::with_capacity(samples * tracked),
            command: Vec::with_capacity(samples * commands),
            model_output: Vec::with_capacity(samples * tracked),
            learning_rate: Vec::with_capacity(samples * tracked),
            regressor_norm_sq: Vec::with_capacity(samples * tracked),
            solver_iterations: Vec::with_capacity(samples),
            solver_residual: Vec::with_capacity(samples),
            flags: Vec::with_capacity(samples),
            actuator_saturated: Vec::with_capacity(samples),
            failure: None,
        };
    }

    fn observe_sample(&mut self, sample: &Sample<'_>) {
        let tracked = self.tracked;
        let diagnostics = sample.diagnostics;
        self.time_s.push(sample.time_s);
        self.reference.extend_from_slice(sample.reference);
        self.output.extend_from_slice(sample.output);
        self.measurement.extend_from_slice(sample.measurement);
        self.command.extend_from_slice(sample.command);
        self.model_output
            .extend_from_slice(&diagnostics.model_output[..tracked]);
        self.learning_rate
            .extend_from_slice(&diagnostics.learning_rate[..tracked]);
        self.regressor_norm_sq
            .extend_from_slice(&diagnostics.regressor_norm_sq[..tracked]);
        self.solver_iterations.push(diagnostics.solver_iterations);
        self.solver_residual.push(diagnostics.solver_residual);
        self.flags.push(diagnostics.flags);
        self.actuator_saturated.push(sample.actuator_saturated);
    }

    fn observe_end(&mut self, failure: Option<&str>) {
        self.failure = failure.map(String::from);
    }
}
