//! Reference schedules: steps and waypoints (piecewise constant) or ramps (piecewise
//! linear), one per tracked channel.

use umv_scenario::{ChannelSchedule, Interpolation, ReferenceSpec};

/// The reference r(t) of every tracked channel, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    channels: Vec<Schedule>,
}

#[derive(Debug, Clone, PartialEq)]
struct Schedule {
    times_s: Vec<f64>,
    values: Vec<f64>,
    interpolation: Interpolation,
}

impl Reference {
    /// The reference of a (validated) scenario.
    pub fn new(spec: &ReferenceSpec) -> Self {
        Self {
            channels: spec.channels.iter().map(Schedule::new).collect(),
        }
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.channels.len()
    }

    /// Writes r(t) into `out` (one entry per channel).
    pub fn at(&self, t_s: f64, out: &mut [f64]) {
        for (value, schedule) in out.iter_mut().zip(&self.channels) {
            *value = schedule.at(t_s);
        }
    }

    /// The times at which channel `channel` steps (its schedule's times after the first),
    /// for overshoot and settling metrics.
    pub fn step_times(&self, channel: usize) -> &[f64] {
        self.channels
            .get(channel)
            .map_or(&[], |schedule| schedule.times_s.get(1..).unwrap_or(&[]))
    }
}

impl Schedule {
    fn new(spec: &ChannelSchedule) -> Self {
        let factor = spec.unit.to_si();
        Self {
            times_s: spec.times_s.clone(),
            values: spec.values.iter().map(|v| v * factor).collect(),
            interpolation: spec.interpolation,
        }
    }

    fn at(&self, t_s: f64) -> f64 {
        // The last point at or before t (times start at 0 and increase).
        let i = self
            .times_s
            .partition_point(|&ti| ti <= t_s)
            .saturating_sub(1);
        match self.interpolation {
            Interpolation::Steps => self.values[i],
            Interpolation::Linear => match (self.times_s.get(i + 1), self.values.get(i + 1)) {
                (Some(&t1), Some(&v1)) => {
                    let (t0, v0) = (self.times_s[i], self.values[i]);
                    v0 + (v1 - v0) * (t_s - t0) / (t1 - t0)
                }
                _ => self.values[i],
            },
        }
    }
}
