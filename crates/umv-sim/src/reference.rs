//! Reference schedules: steps and waypoints (piecewise constant) or ramps (piecewise
//! linear), one per tracked channel.

use std::cmp::Ordering;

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
            *value = schedule.value(schedule.point_at(t_s), t_s);
        }
    }

    /// The same r(t) as [`Reference::at`], found from `cursor`, one schedule point index per
    /// channel (start with zeros; updated): from the point found last, walking forward or
    /// back to the last point at or before t. For a run's increasing t that is one
    /// comparison per channel instead of a binary search.
    pub fn at_cursor(&self, t_s: f64, cursor: &mut [usize], out: &mut [f64]) {
        for ((value, schedule), i) in out.iter_mut().zip(&self.channels).zip(cursor) {
            *i = schedule.point_from(*i, t_s);
            *value = schedule.value(*i, t_s);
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

    /// The last point at or before t (times start at 0 and increase; 0 if none, or for a
    /// NaN t).
    fn point_at(&self, t_s: f64) -> usize {
        self.times_s
            .partition_point(|&ti| ti <= t_s)
            .saturating_sub(1)
    }

    /// [`Schedule::point_at`] found by walking from point `i`: forward while the next point
    /// is at or before t, back while point i is not (which for a NaN t ends at 0).
    fn point_from(&self, i: usize, t_s: f64) -> usize {
        let mut i = i.min(self.times_s.len().saturating_sub(1));
        while self.times_s.get(i + 1).is_some_and(|&next| next <= t_s) {
            i += 1;
        }
        while i > 0
            && !matches!(
                self.times_s[i].partial_cmp(&t_s),
                Some(Ordering::Less | Ordering::Equal)
            )
        {
            i -= 1;
        }
        i
    }

    /// r(t) on the segment from point `i` (the last at or before t).
    fn value(&self, i: usize, t_s: f64) -> f64 {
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
