//! Tracking metrics: windowed MSE (the paper's Tables 6–8), the running MSE curve
//! (Figs. 6d–f, 8c–d), IAE, ISE, control effort, overshoot, settling time, saturation.
//!
//! Every metric of a run is computed as the run goes by one observer, [`Scorer`], so that its
//! memory does not grow with the run's length: a sweep or a tuning search keeps no time
//! series unless asked. A recorded run is scored by replaying its record
//! ([`Record::replay`]) through the same observer, so each metric has one definition.

use serde::{Deserialize, Serialize};

use crate::observer::{Observer, RunShape, Sample};
use crate::record::Record;
use crate::reference::Reference;
use umv_scenario::{Cells, Scenario, TableSpec};

/// Half-open window membership tolerance: a sample at t is in [start, end) when
/// t ≥ start − ε and t < end − ε (sample times are k·h, rounded).
const WINDOW_EPS_S: f64 = 1e-9;

/// Band of the 2 % settling time, as a fraction of the step size.
pub const SETTLING_BAND: f64 = 0.02;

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

/// `peak` ← max(`peak`, |x|) for a `peak` ≥ +0 (as `f64::max`, which a NaN x leaves it at,
/// without its NaN handling: |x| is never −0, so equal values are the same bits).
fn raise_peak(peak: &mut f64, x: f64) {
    let magnitude = x.abs();
    if magnitude > *peak {
        *peak = magnitude;
    }
}

/// Σx², max |x| and the count of the samples of one signal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Moments {
    sum_sq: f64,
    peak: f64,
    count: usize,
}

impl Moments {
    fn add(&mut self, x: f64) {
        self.sum_sq += x * x;
        raise_peak(&mut self.peak, x);
        self.count += 1;
    }

    /// Mean of x²; NaN for a window with no sample (e.g. of a run that ended early).
    fn mean_square(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            self.sum_sq / self.count as f64
        }
    }

    fn effort(&self, sample_period_s: f64) -> Effort {
        if self.count == 0 {
            return Effort {
                rms: f64::NAN,
                peak: f64::NAN,
                energy: f64::NAN,
            };
        }
        Effort {
            rms: self.mean_square().sqrt(),
            peak: self.peak,
            energy: self.sum_sq * sample_period_s,
        }
    }
}

/// The overshoot and settling of one tracked channel's current reference step, and the
/// worst of each over the steps closed so far.
#[derive(Debug, Clone, Copy, Default)]
struct StepWatch {
    /// Whether the run has had a sample.
    started: bool,
    /// Index of the next reference step time of this channel.
    next_step: usize,
    /// t at the current step's first sample.
    start_s: f64,
    /// The step's target r and size (target − the previous sample's reference, or − y₀
    /// for the step the run starts with).
    target: f64,
    size: f64,
    /// sign(size), and the 2 % band's half-width |size|·[`SETTLING_BAND`].
    direction: f64,
    band: f64,
    /// Largest (y − target)·sign(size) in the step, ≥ 0.
    beyond: f64,
    /// Whether the latest sample was outside the 2 % band.
    outside: bool,
    /// t − start at the first sample back inside the band after the latest one outside
    /// (0 while no sample has been outside).
    settled_after_s: f64,
    /// The previous sample's reference.
    previous_reference: f64,
    overshoot_pct: f64,
    settling_time_s: f64,
}

impl StepWatch {
    /// Sample at `t` with reference `r` and output `y`; `steps` are the channel's step
    /// times, sorted. A step's first sample is the first with t ≥ its time; the run's first
    /// sample starts a step from the initial output.
    fn add(&mut self, steps: &[f64], t: f64, r: f64, y: f64) {
        let mut starts = !self.started;
        while steps
            .get(self.next_step)
            .is_some_and(|&step| t >= step - WINDOW_EPS_S)
        {
            self.next_step += 1;
            starts = true;
        }
        if starts {
            if self.started {
                self.close();
            }
            let before = if self.started {
                self.previous_reference
            } else {
                y
            };
            self.started = true;
            self.start_s = t;
            self.target = r;
            self.size = r - before;
            self.direction = self.size.signum();
            self.band = SETTLING_BAND * self.size.abs();
            self.beyond = 0.0;
            self.outside = false;
            self.settled_after_s = 0.0;
        }
        self.beyond = self.beyond.max((y - self.target) * self.direction);
        if (y - self.target).abs() > self.band {
            self.outside = true;
        } else if self.outside {
            self.outside = false;
            self.settled_after_s = t - self.start_s;
        }
        self.previous_reference = r;
    }

    /// Ends the current step (which has at least one sample): folds its overshoot and
    /// settling time into the worst ones (a step smaller than 1e-12 counts for neither;
    /// one still outside the band at its last sample never settled: NaN).
    fn close(&mut self) {
        if self.size.abs() < 1e-12 {
            return;
        }
        self.overshoot_pct = self
            .overshoot_pct
            .max(100.0 * self.beyond / self.size.abs());
        let settle = if self.outside {
            f64::NAN
        } else {
            self.settled_after_s
        };
        self.settling_time_s = if settle.is_nan() || self.settling_time_s.is_nan() {
            f64::NAN
        } else {
            self.settling_time_s.max(settle)
        };
    }

    /// The worst overshoot and settling time with the current step closed.
    fn worst(mut self) -> (f64, f64) {
        if self.started {
            self.close();
        }
        (self.overshoot_pct, self.settling_time_s)
    }
}

/// The running sums of one tracked channel over the whole run: its errors' moments (also
/// every table's running reading of the channel: the same sums from t = 0), Σ|e| and its
/// steps.
#[derive(Debug, Clone, Copy, Default)]
struct ChannelSums {
    moments: Moments,
    sum_abs: f64,
    steps: StepWatch,
}

/// Everything a run is scored by: its summary, the scenario's tables under both readings
/// and the command effort per table window and over the whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scores {
    /// Whole-run metrics.
    pub summary: RunSummary,
    /// The scenario's tables for this run: `[table][window][channel]` windowed MSE.
    pub tables: Vec<Cells>,
    /// The same cells read as the running MSE at each window's end ([`Reading::Running`]).
    pub running_tables: Vec<Cells>,
    /// The command effort in each table's windows: `[table][window][command]`.
    pub effort: Vec<EffortCells>,
    /// The command effort of each command channel over the whole run (what an effort
    /// budget bounds).
    pub run_effort: Vec<Effort>,
    /// Why the run stopped early, if it did (e.g. the plant diverged).
    pub failure: Option<String>,
}

impl Scores {
    /// The tuning objective: the sum of every table cell (NaN-free runs only; a run that
    /// failed or left a window empty scores +∞).
    pub fn objective(&self) -> f64 {
        let total: f64 = self.tables.iter().flatten().flatten().sum();
        if total.is_finite() && self.summary.completed {
            total
        } else {
            f64::INFINITY
        }
    }

    /// The run's tables under `reading`.
    pub fn cells(&self, reading: Reading) -> &[Cells] {
        match reading {
            Reading::Windowed => &self.tables,
            Reading::Running => &self.running_tables,
        }
    }
}

/// One window of a table: its bounds and the moments of the table's errors and of every
/// command over its samples, and of the errors from t = 0 to its end (running reading).
#[derive(Debug, Clone)]
struct WindowScore {
    /// t ≥ `low` and t < `high` is inside (the window's bounds less [`WINDOW_EPS_S`]).
    low: f64,
    high: f64,
    errors: Vec<Moments>,
    commands: Vec<Moments>,
    running: Vec<Moments>,
}

/// One table: its windows; the errors' moments from t = 0 (the whole run's, [`ChannelSums`])
/// are copied into each window's running reading when the run reaches the window's end.
///
/// A sample is added to the windows that contain it without testing every window: whether
/// t is inside [`WindowScore::low`, `high`) changes only where t crosses one of the
/// windows' bounds, so the windows containing t are found once per interval between
/// consecutive bounds (`active`, valid for t in [`active_from`, `active_until`)) and kept
/// until a sample leaves that interval.
#[derive(Debug, Clone)]
struct TableScore {
    channels: Vec<usize>,
    windows: Vec<WindowScore>,
    /// Window indices by increasing end, and the first whose end is not reached yet.
    by_end: Vec<usize>,
    next_end: usize,
    /// Every window's `low` and `high` (but NaN), sorted.
    bounds: Vec<f64>,
    /// The windows that contain every t in [`active_from`, `active_until`), in table order
    /// (capacity: every window, so that finding them never allocates).
    active: Vec<usize>,
    active_from: f64,
    active_until: f64,
}

impl TableScore {
    fn new(table: &TableSpec, commands: usize) -> Self {
        let channels = table.channels.len();
        let windows: Vec<WindowScore> = table
            .windows_s
            .iter()
            .map(|window| WindowScore {
                low: window[0] - WINDOW_EPS_S,
                high: window[1] - WINDOW_EPS_S,
                errors: vec![Moments::default(); channels],
                commands: vec![Moments::default(); commands],
                running: vec![Moments::default(); channels],
            })
            .collect();
        let mut by_end: Vec<usize> = (0..windows.len()).collect();
        by_end.sort_by(|&a, &b| windows[a].high.total_cmp(&windows[b].high));
        // A NaN bound makes its window's test false at every t: it never changes membership.
        let mut bounds: Vec<f64> = windows
            .iter()
            .flat_map(|w| [w.low, w.high])
            .filter(|b| !b.is_nan())
            .collect();
        bounds.sort_by(f64::total_cmp);
        Self {
            channels: table.channels.clone(),
            active: Vec::with_capacity(windows.len()),
            windows,
            by_end,
            next_end: 0,
            bounds,
            // An empty interval: the first sample finds its windows.
            active_from: f64::INFINITY,
            active_until: f64::NEG_INFINITY,
        }
    }

    /// Finds the windows that contain `t` (t ≥ low and t < high) and the interval between
    /// consecutive bounds, [largest bound ≤ t, smallest bound > t), over which they are
    /// the same: no bound lies strictly inside it, so for every window both tests give
    /// the same answer for every t there. A NaN t is in no window and in no interval (it
    /// is looked up again at the next sample).
    fn find_active(&mut self, t: f64) {
        self.active.clear();
        for (w, window) in self.windows.iter().enumerate() {
            if t >= window.low && t < window.high {
                self.active.push(w);
            }
        }
        let above = self.bounds.partition_point(|&b| b <= t);
        self.active_from = above
            .checked_sub(1)
            .map_or(f64::NEG_INFINITY, |i| self.bounds[i]);
        self.active_until = self.bounds.get(above).copied().unwrap_or(f64::INFINITY);
    }

    /// Before the sample at `t` enters `whole_run`: every window whose end it has reached
    /// reads the running sums without it.
    fn close_ended(&mut self, t: f64, whole_run: &[ChannelSums]) {
        while let Some(&w) = self.by_end.get(self.next_end) {
            if t < self.windows[w].high {
                break;
            }
            for (moments, &channel) in self.windows[w].running.iter_mut().zip(&self.channels) {
                *moments = whole_run[channel].moments;
            }
            self.next_end += 1;
        }
    }

    fn add(&mut self, t: f64, errors: &[f64], command: &[f64]) {
        // Also true for the first sample and for a NaN t (the interval starts empty).
        if !(t >= self.active_from && t < self.active_until) {
            self.find_active(t);
        }
        for &w in &self.active {
            let window = &mut self.windows[w];
            for (moments, &channel) in window.errors.iter_mut().zip(&self.channels) {
                moments.add(errors[channel]);
            }
            for (moments, &u) in window.commands.iter_mut().zip(command) {
                moments.add(u);
            }
        }
    }

    /// The running reading of window `w`: its copy if the run reached its end, else every
    /// sample so far (`whole_run`).
    fn running(&self, w: usize, whole_run: &[ChannelSums]) -> Vec<Moments> {
        if self.by_end[..self.next_end].contains(&w) {
            self.windows[w].running.clone()
        } else {
            self.channels
                .iter()
                .map(|&channel| whole_run[channel].moments)
                .collect()
        }
    }
}

/// Scores a run as it goes (an [`Observer`]): memory set by the tables and the channel
/// counts, not by the run's length.
///
/// - Table cells: the mean of (r − y)² over the samples with t in [start, end) of each
///   window (windowed reading) and over t < end (running reading, from t = 0).
/// - Per tracked channel: MSE, IAE = Σ|e| h, ISE = Σe² h, max |e|, the effort ∫u² dt of the
///   command with the same index, and over the reference's steps (a step at t = 0 from the
///   initial output counts too) the largest overshoot (% of the step) and the longest 2 %
///   settling time (NaN if a step never settles before the next one).
/// - Saturated samples (the controller clipped or an actuator saturated), held samples (a
///   non-finite input), and completion (no failure, every recorded signal finite).
#[derive(Debug, Clone)]
pub struct Scorer {
    tables: Vec<TableSpec>,
    step_times: Vec<Vec<f64>>,
    sample_period_s: f64,
    scores: Vec<TableScore>,
    run_effort: Vec<Moments>,
    channels: Vec<ChannelSums>,
    /// This sample's errors r − y per tracked channel.
    errors: Vec<f64>,
    saturated_samples: usize,
    held_samples: usize,
    all_finite: bool,
    failure: Option<String>,
}

impl Scorer {
    /// Scores against `tables` and the steps of `reference`, at sample period h.
    pub fn new(tables: &[TableSpec], reference: &Reference, sample_period_s: f64) -> Self {
        let step_times = (0..reference.channels())
            .map(|channel| {
                let mut times = reference.step_times(channel).to_vec();
                times.sort_by(f64::total_cmp);
                times
            })
            .collect();
        Self {
            tables: tables.to_vec(),
            step_times,
            sample_period_s,
            scores: Vec::new(),
            run_effort: Vec::new(),
            channels: Vec::new(),
            errors: Vec::new(),
            saturated_samples: 0,
            held_samples: 0,
            all_finite: true,
            failure: None,
        }
    }

    /// Scores against a scenario's tables and reference.
    pub fn for_scenario(scenario: &Scenario) -> Self {
        Self::new(
            &scenario.tables,
            &Reference::new(&scenario.reference),
            scenario.sample_period_s,
        )
    }

    /// The scores of the run observed (call after its end).
    pub fn finish(&self) -> Scores {
        let h = self.sample_period_s;
        let cells = |read: &dyn Fn(&TableScore, usize) -> Vec<f64>| -> Vec<Cells> {
            self.scores
                .iter()
                .map(|table| (0..table.windows.len()).map(|w| read(table, w)).collect())
                .collect()
        };
        let mean_squares = |moments: &[Moments]| moments.iter().map(Moments::mean_square).collect();
        let channels = self
            .channels
            .iter()
            .enumerate()
            .map(|(i, sums)| {
                let (overshoot_pct, settling_time_s) = sums.steps.worst();
                ChannelSummary {
                    mse: sums.moments.mean_square(),
                    iae: sums.sum_abs * h,
                    ise: sums.moments.sum_sq * h,
                    effort: self.run_effort.get(i).map_or(0.0, |m| m.sum_sq * h),
                    overshoot_pct,
                    settling_time_s,
                    max_abs_error: sums.moments.peak,
                }
            })
            .collect();
        Scores {
            summary: RunSummary {
                channels,
                saturated_samples: self.saturated_samples,
                held_samples: self.held_samples,
                completed: self.failure.is_none() && self.all_finite,
            },
            tables: cells(&|table, w| mean_squares(&table.windows[w].errors)),
            running_tables: cells(&|table, w| mean_squares(&table.running(w, &self.channels))),
            effort: self
                .scores
                .iter()
                .map(|table| {
                    table
                        .windows
                        .iter()
                        .map(|window| window.commands.iter().map(|m| m.effort(h)).collect())
                        .collect()
                })
                .collect(),
            run_effort: self.run_effort.iter().map(|m| m.effort(h)).collect(),
            failure: self.failure.clone(),
        }
    }
}

impl Observer for Scorer {
    fn observe_start(&mut self, shape: &RunShape) {
        let commands = shape.command_names.len();
        self.scores = self
            .tables
            .iter()
            .map(|table| TableScore::new(table, commands))
            .collect();
        self.run_effort = vec![Moments::default(); commands];
        self.channels = vec![ChannelSums::default(); shape.tracked];
        self.errors = vec![0.0; shape.tracked];
        self.saturated_samples = 0;
        self.held_samples = 0;
        self.all_finite = true;
        self.failure = None;
    }

    fn observe_sample(&mut self, sample: &Sample<'_>) {
        let t = sample.time_s;
        for table in &mut self.scores {
            table.close_ended(t, &self.channels);
        }
        for (i, (sums, error)) in self.channels.iter_mut().zip(&mut self.errors).enumerate() {
            let e = sample.reference[i] - sample.output[i];
            *error = e;
            sums.moments.add(e);
            sums.sum_abs += e.abs();
            let steps = self.step_times.get(i).map_or(&[][..], Vec::as_slice);
            sums.steps
                .add(steps, t, sample.reference[i], sample.output[i]);
        }
        for table in &mut self.scores {
            table.add(t, &self.errors, sample.command);
        }
        for (moments, &u) in self.run_effort.iter_mut().zip(sample.command) {
            moments.add(u);
        }
        let diagnostics = sample.diagnostics;
        let flags = diagnostics.flags;
        self.saturated_samples += usize::from(flags.saturated || sample.actuator_saturated);
        self.held_samples += usize::from(flags.non_finite_input);
        let tracked = sample.reference.len();
        self.all_finite &= t.is_finite()
            && [sample.reference, sample.output, sample.command]
                .iter()
                .all(|data| data.iter().all(|v| v.is_finite()))
            && diagnostics.learning_rate[..tracked]
                .iter()
                .all(|v| v.is_finite())
            && diagnostics.solver_residual.is_finite();
    }

    fn observe_end(&mut self, failure: Option<&str>) {
        self.failure = failure.map(String::from);
    }
}
