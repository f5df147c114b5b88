//! What the harness tells observers: the shape of a run at its start, every sample, and
//! how it ended. Recording ([`crate::Record`]), streaming metrics and progress displays are
//! observers; the harness knows none of them (argmin's pattern: default no-op methods).

use umv_control::Diagnostics;

/// The shape of a run, given once before its first sample.
#[derive(Debug, Clone, Copy)]
pub struct RunShape {
    /// Samples the run will have if it completes.
    pub samples: usize,
    /// Tracked channels r (reference, measurement, model output, learning rate).
    pub tracked: usize,
    /// Names of the measured signals (tracked outputs first), with units.
    pub signal_names: &'static [&'static str],
    /// Names of the commands, with units.
    pub command_names: &'static [&'static str],
    /// Sample period h, s.
    pub sample_period_s: f64,
}

/// One sample of a run, after the plant has stepped with the command.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Sample index k.
    pub index: usize,
    /// t_k, s.
    pub time_s: f64,
    /// r_k (r entries).
    pub reference: &'a [f64],
    /// The plant's true signals y_k before noise and sensor faults (every measured signal).
    pub output: &'a [f64],
    /// What the controller was given (r entries; noise, bias and dropouts included).
    pub measurement: &'a [f64],
    /// u_k.
    pub command: &'a [f64],
    /// The controller's diagnostics of this step.
    pub diagnostics: &'a Diagnostics,
    /// Whether an actuator saturated (a thruster or a stop) while u_k was held.
    pub actuator_saturated: bool,
}

/// Watches a closed-loop run. Every method does nothing unless implemented.
pub trait Observer {
    /// Called once, before the first sample.
    fn observe_start(&mut self, _shape: &RunShape) {}
    /// Called after every sample.
    fn observe_sample(&mut self, _sample: &Sample<'_>) {}
    /// Called once at the end; `failure` says why the run stopped early, if it did.
    fn observe_end(&mut self, _failure: Option<&str>) {}
}

/// Observes nothing.
impl Observer for () {}

/// Both observers, in order.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn observe_start(&mut self, shape: &RunShape) {
        self.0.observe_start(shape);
        self.1.observe_start(shape);
    }

    fn observe_sample(&mut self, sample: &Sample<'_>) {
        self.0.observe_sample(sample);
        self.1.observe_sample(sample);
    }

    fn observe_end(&mut self, failure: Option<&str>) {
        self.0.observe_end(failure);
        self.1.observe_end(failure);
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn observe_start(&mut self, shape: &RunShape) {
        (**self).observe_start(shape);
    }

    fn observe_sample(&mut self, sample: &Sample<'_>) {
        (**self).observe_sample(sample);
    }

    fn observe_end(&mut self, failure: Option<&str>) {
        (**self).observe_end(failure);
    }
}

/// Progress of a study made of many runs or evaluations (a sweep, a tuning search): told
/// after each one. Shared between the threads that do the work.
pub trait Progress: Sync {
    /// `done` of `total` units are finished; `best` is the best objective so far where the
    /// study has one.
    fn advance(&self, _done: usize, _total: usize, _best: Option<f64>) {}
}

/// Reports no progress.
impl Progress for () {}
