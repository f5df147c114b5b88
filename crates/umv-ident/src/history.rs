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

    /// Output `output` measured `lag` samples before the newest (`lag < depth`).
    pub fn get(&self, lag: usize, output: usize) -> f64 {
        // (newest − lag) mod depth, without a division for the usual lag < depth.
        let lag = if lag < self.depth {
            lag
        } else {
            lag % self.depth
        };
        let slot = if lag <= self.newest {
            self.newest - lag
        } else {
            self.newest + self.depth - lag
        };
        self.data[slot * self.outputs + output]
    }

    /// Forgets every measurement.
    pub fn clear(&mut self) {
        self.empty = true;
        self.newest = 0;
    }
}
