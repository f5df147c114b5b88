//! One channel's window of recent accepted innovations: a ring, its extremes, and an
//! ascending copy that is brought up to date only when a median is asked for.
//!
//! A gate that tracks decides almost every sample from the extremes alone (an innovation
//! within the narrowest gate of both passes whatever the medians are), so the ascending
//! copy is not kept in step with every push: the pushes since it was last brought up to
//! date are remembered (how many, and what they overwrote) and applied when a median is
//! needed, entry by entry, or by sorting the ring after more than [`MAX_PENDING`] of them.
//! The extremes are kept by the classical monotone queues of a sliding window (each push
//! costs O(1) amortised, whatever the order of the innovations: a steady drift, where the
//! innovation leaving is the extreme at every sample, costs no more than noise).

use super::{MAX_GATE_WINDOW, WARM_UP};

/// Pushes the ascending copy may fall behind by and still be updated entry by entry
/// (each update moves up to a window of entries; beyond this many, sorting the ring is
/// as cheap). At most [`WARM_UP`], the smallest window, so that no innovation pushed
/// since the copy was last up to date has been overwritten yet.
const MAX_PENDING: usize = 8;

const _: () = assert!(MAX_PENDING <= WARM_UP);

/// The last `capacity` accepted (finite) innovations of one channel. Fixed-size.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct InnovationWindow {
    /// Innovations kept, `WARM_UP..=MAX_GATE_WINDOW` (validated by the gate's settings).
    capacity: usize,
    /// The ring: until it is full `head == filled`, so the valid entries are always
    /// `ring[..filled]`.
    ring: [f64; MAX_GATE_WINDOW],
    head: usize,
    filled: usize,
    /// Pushes since the window was last empty, and the smallest of `ring[..filled]` and
    /// of its negation (the largest, negated).
    pushes: u64,
    lowest: SlidingMinimum,
    highest_negated: SlidingMinimum,
    /// `ring[..sorted_len]` as it was `pending` pushes ago, in ascending order.
    sorted: [f64; MAX_GATE_WINDOW],
    sorted_len: usize,
    /// Pushes since the ascending copy was last brought up to date (at most
    /// [`MAX_PENDING`]; `stale` once there were more), and the innovations they
    /// overwrote, oldest first.
    pending: usize,
    overwritten: [f64; MAX_PENDING],
    overwritten_len: usize,
    stale: bool,
}

impl InnovationWindow {
    /// An empty window of `capacity` innovations.
    pub(super) fn new(capacity: usize) -> Self {
        Self {
            capacity,
            ring: [0.0; MAX_GATE_WINDOW],
            head: 0,
            filled: 0,
            pushes: 0,
            lowest: SlidingMinimum::EMPTY,
            highest_negated: SlidingMinimum::EMPTY,
            sorted: [0.0; MAX_GATE_WINDOW],
            sorted_len: 0,
            pending: 0,
            overwritten: [0.0; MAX_PENDING],
            overwritten_len: 0,
            stale: false,
        }
    }

    /// Innovations held.
    pub(super) fn len(&self) -> usize {
        self.filled
    }

    /// Forgets every innovation (the stored values stay, unread).
    pub(super) fn clear(&mut self) {
        self.head = 0;
        self.filled = 0;
        self.pushes = 0;
        self.lowest.len = 0;
        self.highest_negated.len = 0;
        self.sorted_len = 0;
        self.pending = 0;
        self.overwritten_len = 0;
        self.stale = false;
    }

    /// The smallest and largest innovation held (the window must not be empty).
    pub(super) fn extremes(&self) -> (f64, f64) {
        debug_assert!(self.filled > 0);
        (self.lowest.minimum(), -self.highest_negated.minimum())
    }

    /// Records the finite innovation `nu`, overwriting the oldest once the window is full.
    pub(super) fn push(&mut self, nu: f64) {
        let overwritten = (self.filled == self.capacity).then(|| self.ring[self.head]);
        self.ring[self.head] = nu;
        self.head = if self.head + 1 == self.capacity {
            0
        } else {
            self.head + 1
        };
        self.filled = (self.filled + 1).min(self.capacity);
        let (number, span) = (self.pushes, self.capacity as u64);
        self.pushes += 1;
        self.lowest.push(nu, number, span);
        // Negation is exact: the largest is −min(−ν).
        self.highest_negated.push(-nu, number, span);
        if self.stale {
            return;
        }
        if self.pending == MAX_PENDING {
            self.stale = true;
            return;
        }
        self.pending += 1;
        if let Some(old) = overwritten {
            self.overwritten[self.overwritten_len] = old;
            self.overwritten_len += 1;
        }
    }

    /// The innovations held, in ascending order: the copy is brought up to date first,
    /// push by push, or, after more than [`MAX_PENDING`] pushes, by sorting the ring.
    pub(super) fn sorted(&mut self) -> &[f64] {
        let filled = self.filled;
        if self.stale {
            self.sorted[..filled].copy_from_slice(&self.ring[..filled]);
            self.sorted[..filled].sort_unstable_by(f64::total_cmp);
        } else {
            // The pending pushes wrote the `pending` slots before `head`, in order: first
            // those that filled the ring, then those that overwrote (the last
            // `overwritten_len`).
            let inserts = self.pending - self.overwritten_len;
            for m in 0..self.pending {
                // head < capacity and m < pending ≤ capacity: one wrap at most.
                let slot = self.head + self.capacity - self.pending + m;
                let nu = self.ring[if slot >= self.capacity {
                    slot - self.capacity
                } else {
                    slot
                }];
                let len = self.sorted_len;
                let sorted = &mut self.sorted;
                // Ring values are finite, so `<` orders them; each innovation takes its rank
                // (found by bisection), and only the entries between it and the slot it
                // frees (the overwritten innovation's) move by one.
                let below = sorted[..len].partition_point(|&v| v < nu);
                if m < inserts {
                    sorted.copy_within(below..len, below + 1);
                    sorted[below] = nu;
                    self.sorted_len += 1;
                    continue;
                }
                let old = self.overwritten[m - inserts];
                let freed = sorted[..len].partition_point(|&v| v < old);
                if freed < below {
                    sorted.copy_within(freed + 1..below, freed);
                    sorted[below - 1] = nu;
                } else {
                    sorted.copy_within(below..freed, below + 1);
                    sorted[below] = nu;
                }
            }
            debug_assert_eq!(self.sorted_len, filled);
        }
        self.sorted_len = filled;
        self.pending = 0;
        self.overwritten_len = 0;
        self.stale = false;
        &self.sorted[..filled]
    }
}

/// The minimum of the last `span` values pushed: a queue of the values that can still
/// become the minimum (each smaller than every later one in the queue, and pushed later),
/// oldest first, in a ring of [`MAX_GATE_WINDOW`] slots (`span` is at most that).
#[derive(Debug, Clone, PartialEq)]
struct SlidingMinimum {
    values: [f64; MAX_GATE_WINDOW],
    /// The push number of each value.
    numbers: [u64; MAX_GATE_WINDOW],
    front: usize,
    len: usize,
}

/// `MAX_GATE_WINDOW` is a power of two: ring positions wrap by a mask.
const SLOT_MASK: usize = MAX_GATE_WINDOW - 1;

const _: () = assert!(MAX_GATE_WINDOW.is_power_of_two());

impl SlidingMinimum {
    const EMPTY: Self = Self {
        values: [0.0; MAX_GATE_WINDOW],
        numbers: [0; MAX_GATE_WINDOW],
        front: 0,
        len: 0,
    };

    /// The minimum of the values in the window (at least one was pushed).
    fn minimum(&self) -> f64 {
        self.values[self.front]
    }

    /// Pushes the finite `value` as push number `number` (one more than the last) of a
    /// window of the last `span` pushes.
    fn push(&mut self, value: f64, number: u64, span: u64) {
        // The value pushed `span` pushes ago leaves the window (if still queued, it is at
        // the front: numbers ascend along the queue); no other can have left since the last
        // push.
        if self.len > 0 && self.numbers[self.front] + span <= number {
            self.front = (self.front + 1) & SLOT_MASK;
            self.len -= 1;
        }
        // Values not below the new one can never be the minimum again.
        while self.len > 0 && self.values[(self.front + self.len - 1) & SLOT_MASK] >= value {
            self.len -= 1;
        }
        let slot = (self.front + self.len) & SLOT_MASK;
        self.values[slot] = value;
        self.numbers[slot] = number;
        self.len += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The copy falls behind by at most MAX_PENDING pushes before it is rebuilt by sorting
    /// (the bound on what bringing it up to date costs).
    #[test]
    fn the_copy_is_rebuilt_only_after_more_than_max_pending_pushes() {
        let mut window = InnovationWindow::new(WARM_UP);
        for k in 0..3 * WARM_UP {
            window.push(k as f64);
        }
        window.sorted();
        for k in 0..MAX_PENDING {
            window.push(-(k as f64));
            assert!(!window.stale, "stale after {} pushes", k + 1);
        }
        window.push(100.0);
        assert!(window.stale);
        assert_eq!(window.sorted().len(), WARM_UP);
        assert!(!window.stale);
    }

    proptest! {
        /// Whatever the pushes and however often the copy is asked for, the extremes are
        /// the ring's and the ascending copy is the ring sorted.
        #[test]
        fn extremes_and_order_are_the_rings(
            capacity in WARM_UP..=MAX_GATE_WINDOW,
            pushes in prop::collection::vec((-3i32..=3, 0u8..4), 1..300),
            drift in -1i32..=1,
        ) {
            let mut window = InnovationWindow::new(capacity);
            let mut held = Vec::new();
            for (k, &(value, ask)) in pushes.iter().enumerate() {
                // Few distinct values (ties, and extremes that leave while a tie stays),
                // on a steady drift or none (the extreme leaves at every push).
                let nu = f64::from(value) * 0.25 + f64::from(drift) * k as f64;
                window.push(nu);
                held.push(nu);
                if held.len() > capacity {
                    held.remove(0);
                }
                let mut expected = held.clone();
                expected.sort_by(f64::total_cmp);
                prop_assert_eq!(window.len(), held.len());
                prop_assert_eq!(window.extremes(), (expected[0], expected[held.len() - 1]), "push {}", k);
                // Asked for after one push or after many (a quarter of the pushes ask):
                // entry by entry, and by sorting after more than MAX_PENDING.
                if ask == 0 {
                    prop_assert_eq!(window.sorted(), &expected[..], "push {}", k);
                }
            }
            window.clear();
            prop_assert_eq!(window.len(), 0);
            prop_assert_eq!(window.sorted(), &[] as &[f64]);
        }
    }
}
