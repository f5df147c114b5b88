//! The recent measured outputs that the free response is built from (lags and velocity).

use alloc::vec;
use alloc::vec::Vec;

/// A fixed-depth ring of the last `depth` measured output vectors, in physical units.
///
/// Before the ring has been filled, the first measurement stands in for the missing past
/// (the vehicle is taken to be at rest before the first sample).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputHistory {
    outputs: usize,
    depth: usize,
    data: Vec<f64>,
    /// Slot of the newest entry.
    newest: usize,
    empty: bool,
}

impl OutputHistory {
    /// An empty history of `depth ≥ 1` vectors of `outputs` entries.
    pub fn new(outputs: usize, depth: usize) -> Self {
        let depth = depth.max(1);
        Self {
            outputs,
            depth,
            data: vec![0.0; outputs * depth],
            newest: 0,
            empty: true,
        }
    }

    /// Number of vectors kept.
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Whether nothing has been pushed since construction or [`OutputHistory::clear`].
    pub fn is_empty(&self) -> bool {
        self.empty
    }

    /// Appends the newest measurement `y` (length `outputs`), dropping the oldest. The first
    /// push after construction fills every slot with `y`.
    pub fn push(&mut self, y: &[f64]) {
        if self.empty {
            for slot in self.data.chunks_exact_mut(self.outputs) {
                slot.copy_from_slice(y);
            }
            self.newest = 0;
            self.empty = false;
        } else {
            // The next slot, wrapping (no division on the per-sample path).
            self.newest = if self.newest + 1 == self.depth {
                0
            } else {
                self.newest + 1
            };
            let start = self.newest * self.outputs;
            self.data[start..start + self.outputs].copy_from_slice(y);
        }
    }

    /// Appends `y` after a gap of `gap` samples without a usable measurement (a dropout or
    /// a frozen sensor), whose entries were filled by repeating the last good measurement
    /// `last_good`: the entries of the gap still in the window are replaced by the straight
    /// line from `last_good` to `y`, so that differences across the gap (the velocity
    /// feature) see the average rate over it rather than one jump.
    pub fn push_bridging(&mut self, y: &[f64], last_good: &[f64], gap: usize) {
        self.push(y);
        let span = (gap + 1) as f64;
        for lag in 1..=gap.min(self.depth - 1) {
            let slot = self.slot(lag);
            let fraction = lag as f64 / span;
            let entry = &mut self.data[slot * self.outputs..(slot + 1) * self.outputs];
            for ((value, &now), &before) in entry.iter_mut().zip(y).zip(last_good) {
                *value = now + (before - now) * fraction;
            }
        }
    }

    /// The slot of the entry `lag` samples before the newest.
    fn slot(&self, lag: usize) -> usize {
        // (newest − lag) mod depth, without a division for the usual lag < depth.
        let lag = if lag < self.depth {
            lag
        } else {
            lag % self.depth
        };
        if lag <= self.newest {
            self.newest - lag
        } else {
            self.newest + self.depth - lag
        }
    }

    /// The outputs measured `lag` samples before the newest (`lag < depth`; a larger lag
    /// wraps as in [`OutputHistory::get`]).
    pub fn lagged(&self, lag: usize) -> &[f64] {
        let start = self.slot(lag) * self.outputs;
        &self.data[start..start + self.outputs]
    }

    /// Output `output` measured `lag` samples before the newest (`lag < depth`; a larger
    /// lag wraps around the ring, reading lag mod depth).
    pub fn get(&self, lag: usize, output: usize) -> f64 {
        self.data[self.slot(lag) * self.outputs + output]
    }

    /// Forgets every measurement.
    pub fn clear(&mut self) {
        self.empty = true;
        self.newest = 0;
    }
}
