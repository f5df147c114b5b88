//! The innovation gate: a measurement whose innovation is an outlier against the running
//! robust scale of recent innovations is rejected before it reaches a controller's state.
//!
//! Per channel i, with the last `window` accepted innovations ν_i (a fixed-size ring):
//!
//! ```text
//! m_i   = median(ν_i)
//! s_i   = max(1.4826 · median(|ν_i − m_i|), floor)      robust scale (MAD, Gaussian-consistent)
//! reject  when  |ν_k,i − m_i| > threshold · s_i  on any channel, or ν_k,i is not finite
//! ```
//!
//! What the innovation is belongs to the controller: the U-model's one-step mismatch
//! E_k = y_k − ŷ_{k|k−H} in scaled output units, a per-axis baseline's change of the
//! measurement since its last accepted sample. While a channel's ring holds fewer than
//! [`WARM_UP`] innovations every sample passes (there is no scale yet). A persistent
//! change (a real step of the plant or the sensor) must still get through: once
//! `recentre_after` of the last [`RECENTRE_SPAN`] samples were rejected (in a row, or
//! scattered: innovations that the recorded scale does not describe, e.g. a loop whose
//! mismatch alternates between two levels), the gate re-centres (forgets its rings,
//! accepts the sample and warms up again). A rejected sample is counted; it never enters
//! the ring.
//!
//! Reference: F. R. Hampel (1974), "The influence curve and its role in robust
//! estimation", *JASA* 69(346), 383–393 (the MAD and the 1.4826 factor); P. J. Huber and
//! E. M. Ronchetti (2009), *Robust Statistics*, 2nd ed., Wiley, Sec. 5.

use num_traits::Float;
use serde::{Deserialize, Serialize};

use crate::{ControlError, MAX_CHANNELS, validate};

/// Largest ring of innovations a gate keeps per channel.
pub const MAX_GATE_WINDOW: usize = 64;

/// Accepted innovations a channel needs before it is tested (fewer: every sample passes).
pub const WARM_UP: usize = 8;

/// The samples over which rejections are counted for re-centring.
pub const RECENTRE_SPAN: u32 = 64;

/// 1/Φ⁻¹(3/4): the MAD times this estimates the standard deviation of a normal sample.
const MAD_TO_SIGMA: f64 = 1.4826;

/// Settings of an [`InnovationGate`]: plain data, every field defaulted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GateSettings {
    /// Whether the gate is on (off: every sample passes).
    pub enabled: bool,
    /// The gate's half-width in robust scales (`threshold · s_i`), finite and > 0.
    pub threshold: f64,
    /// The smallest robust scale s_i, in the innovation's units (a U-model's scaled output
    /// units; a baseline's output units), finite and > 0: a noiseless loop has a MAD near
    /// zero and would otherwise reject every small change.
    pub floor: f64,
    /// Innovations kept per channel, `WARM_UP..=MAX_GATE_WINDOW`.
    pub window: usize,
    /// Rejections among the last [`RECENTRE_SPAN`] samples at which the gate re-centres,
    /// `1..=RECENTRE_SPAN`; bursts of fewer outliers are all rejected.
    pub recentre_after: u32,
}

impl Default for GateSettings {
    /// On, 6 robust scales with a floor of 0.1, 32 innovations, re-centring at 32
    /// rejections among the last 64 samples (0.32 s of outliers in a row at 100 Hz).
    fn default() -> Self {
        Self {
            enabled: true,
            threshold: 6.0,
            floor: 0.1,
            window: 32,
            recentre_after: 32,
        }
    }
}

impl GateSettings {
    /// The gate switched off.
    pub fn disabled() -> Self {
        Self {
            enabled: false,
            ..Self::default()
        }
    }

    /// Checks every setting.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] naming the first invalid setting.
    pub fn validate(&self) -> Result<(), ControlError> {
        validate::positive("gate.threshold", self.threshold)?;
        validate::positive("gate.floor", self.floor)?;
        if !(WARM_UP..=MAX_GATE_WINDOW).contains(&self.window) {
            return Err(ControlError::OutOfRange {
                what: "gate.window",
                value: self.window as f64,
                expected: "between 8 and 64",
            });
        }
        if !(1..=RECENTRE_SPAN).contains(&self.recentre_after) {
            return Err(ControlError::OutOfRange {
                what: "gate.recentre_after",
                value: f64::from(self.recentre_after),
                expected: "between 1 and 64",
            });
        }
        Ok(())
    }
}

/// What the gate decided for one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The sample is consistent with the recent innovations (or the gate is warming up).
    Accepted,
    /// The sample is an outlier: the caller must hold, not learn from it.
    Rejected,
    /// The sample was the `recentre_after`-th outlier of the last [`RECENTRE_SPAN`]: the
    /// gate took it as a persistent change, forgot its rings and accepted it.
    Recentred,
}

impl Verdict {
    /// Whether the caller may use the sample.
    pub fn passes(self) -> bool {
        self != Self::Rejected
    }
}

/// The innovation gate on up to [`MAX_CHANNELS`] channels (module docs). Fixed-size: it
/// allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct InnovationGate {
    settings: GateSettings,
    channels: usize,
    ring: [[f64; MAX_GATE_WINDOW]; MAX_CHANNELS],
    filled: [usize; MAX_CHANNELS],
    head: [usize; MAX_CHANNELS],
    /// Bounds on each ring's innovations, `low[i] ≤ ring[i][..filled[i]] ≤ high[i]`
    /// (stale while it is empty): the common case needs only these, the medians sort a
    /// copy of the ring when they do not decide. They take every new innovation in; when
    /// the one overwritten was a bound, they may be wider than the ring (`loose`) until
    /// a judgement needs them tight.
    low: [f64; MAX_CHANNELS],
    high: [f64; MAX_CHANNELS],
    loose: [bool; MAX_CHANNELS],
    consecutive: u32,
    /// Per channel, the centre and robust scale of the ring the last re-centring forgot
    /// (centre 0 and the floor before any): the gate the channel had while it last judged
    /// sane data ([`InnovationGate::is_beyond_the_sane_gate`]).
    before_recentring: [(f64, f64); MAX_CHANNELS],
    /// Bit j set: the sample j judgements ago was rejected (the last [`RECENTRE_SPAN`]).
    recent: u64,
    rejected: u64,
    recentred: u64,
}

impl InnovationGate {
    /// A gate on `channels` channels.
    ///
    /// # Errors
    ///
    /// [`ControlError::OutOfRange`] for invalid settings, [`ControlError::Dimension`] for
    /// more than [`MAX_CHANNELS`] channels.
    pub fn new(settings: GateSettings, channels: usize) -> Result<Self, ControlError> {
        settings.validate()?;
        if channels > MAX_CHANNELS {
            return Err(ControlError::Dimension {
                what: "gate channels (at most 6)",
                expected: MAX_CHANNELS,
                got: channels,
            });
        }
        Ok(Self {
            settings,
            channels,
            ring: [[0.0; MAX_GATE_WINDOW]; MAX_CHANNELS],
            filled: [0; MAX_CHANNELS],
            head: [0; MAX_CHANNELS],
            low: [0.0; MAX_CHANNELS],
            high: [0.0; MAX_CHANNELS],
            loose: [false; MAX_CHANNELS],
            consecutive: 0,
            before_recentring: [(0.0, settings.floor); MAX_CHANNELS],
            recent: 0,
            rejected: 0,
            recentred: 0,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &GateSettings {
        &self.settings
    }

    /// Samples rejected since construction or [`reset`](Self::reset).
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Times the gate re-centred since construction or [`reset`](Self::reset).
    pub fn recentred(&self) -> u64 {
        self.recentred
    }

    /// Whether the finite innovation `nu` of channel `i` is a jump the gate cannot judge
    /// yet: the channel is warming up (fewer than [`WARM_UP`] innovations, e.g. just after
    /// a re-centring), so `nu` will pass, although it lies beyond `threshold · floor`, the
    /// narrowest gate the channel can have. Always `false` for a disabled gate.
    pub fn is_unjudged_jump(&self, i: usize, nu: f64) -> bool {
        self.settings.enabled
            && self.filled.get(i).is_some_and(|&filled| filled < WARM_UP)
            && Float::abs(nu) > self.settings.threshold * self.settings.floor
    }

    /// Whether the gate has re-centred and the finite innovation `nu` of channel `i` lies
    /// beyond the gate the channel had before its last re-centring (`threshold` robust
    /// scales of the median of the ring it forgot). After a re-centring the ring describes
    /// whatever got through: an offset held past the re-centring can have innovations of
    /// its own size, and then its return passes the ring's verdict; against the gate of
    /// the sane data before it, the return is a jump. Always `false` for a disabled gate
    /// and before any re-centring.
    pub fn is_beyond_the_sane_gate(&self, i: usize, nu: f64) -> bool {
        self.settings.enabled
            && self.recentred > 0
            && self
                .before_recentring
                .get(i)
                .is_some_and(|&(centre, scale)| {
                    Float::abs(nu - centre) > self.settings.threshold * scale
                })
    }

    /// Rejections in a row up to now.
    pub fn consecutive_rejections(&self) -> u32 {
        self.consecutive
    }

    /// Judges one sample's innovations (`None`: the channel has none at this sample and is
    /// neither tested nor recorded) and records the accepted ones.
    pub fn judge(&mut self, innovations: &[Option<f64>]) -> Verdict {
        if !self.settings.enabled {
            return Verdict::Accepted;
        }
        let channels = self.channels.min(innovations.len());
        let mut outlier = false;
        for (i, nu) in innovations[..channels].iter().enumerate() {
            if let Some(nu) = *nu
                && (!nu.is_finite() || self.is_outlier(i, nu))
            {
                outlier = true;
                break;
            }
        }
        self.recent = (self.recent << 1) | u64::from(outlier);
        let verdict = if !outlier {
            self.consecutive = 0;
            Verdict::Accepted
        } else {
            self.rejected += 1;
            self.consecutive += 1;
            if self.recent.count_ones() < self.settings.recentre_after {
                return Verdict::Rejected;
            }
            self.consecutive = 0;
            self.recent = 0;
            self.recentred += 1;
            for i in 0..channels {
                if let Some(gate) = self.centre_and_scale(i) {
                    self.before_recentring[i] = gate;
                }
            }
            self.forget_rings();
            Verdict::Recentred
        };
        for (i, nu) in innovations[..channels].iter().enumerate() {
            if let Some(nu) = nu.filter(|nu| nu.is_finite()) {
                self.push(i, nu);
            }
        }
        verdict
    }

    /// Forgets every innovation and count.
    pub fn reset(&mut self) {
        self.forget_rings();
        self.consecutive = 0;
        self.before_recentring = [(0.0, self.settings.floor); MAX_CHANNELS];
        self.recent = 0;
        self.rejected = 0;
        self.recentred = 0;
    }

    /// Whether the finite innovation `nu` of channel `i` lies beyond the gate (tightens the
    /// channel's bounds when they do not decide).
    fn is_outlier(&mut self, i: usize, nu: f64) -> bool {
        if self.filled[i] < WARM_UP {
            return false;
        }
        if self.within_narrowest(i, nu) {
            return false;
        }
        if self.loose[i] {
            (self.low[i], self.high[i]) = extremes(&self.ring[i][..self.filled[i]]);
            self.loose[i] = false;
            if self.within_narrowest(i, nu) {
                return false;
            }
        }
        let (centre, scale) = self.median_and_scale(i);
        // Finite − finite is never NaN; an overflow to ±∞ is an outlier.
        (nu - centre).abs() > self.settings.threshold * scale
    }

    /// Whether `nu` lies within `threshold · floor` of both bounds of channel `i`'s ring, so
    /// that it passes whatever the medians are: the centre lies between the bounds (and
    /// rounding is monotone, so |ν − m| is at most the larger of |ν − low| and |ν − high|)
    /// and the scale is at least the floor. The common case of a loop that tracks.
    fn within_narrowest(&self, i: usize, nu: f64) -> bool {
        let narrowest = self.settings.threshold * self.settings.floor;
        (nu - self.low[i]).abs() <= narrowest && (nu - self.high[i]).abs() <= narrowest
    }

    /// [`median_and_scale`] of channel `i`'s ring, once it holds [`WARM_UP`] innovations.
    fn centre_and_scale(&self, i: usize) -> Option<(f64, f64)> {
        (self.filled[i] >= WARM_UP).then(|| self.median_and_scale(i))
    }

    /// [`median_and_scale`] of channel `i`'s ring, from a sorted copy. Ring values are
    /// finite, so the sorted order is unique but for the order of −0 and +0, which moves
    /// neither the median's value nor any deviation's magnitude.
    fn median_and_scale(&self, i: usize) -> (f64, f64) {
        let filled = self.filled[i];
        let mut sorted = self.ring[i];
        let sorted = &mut sorted[..filled];
        sorted.sort_unstable_by(f64::total_cmp);
        median_and_scale(sorted, self.settings.floor)
    }

    /// Records an accepted innovation: until the ring is full `head == filled`, so the
    /// valid entries are always `ring[i][..filled]`. The bounds take the new innovation
    /// in; when the one it overwrites was on a bound, they stay (still bounds) but loose.
    fn push(&mut self, i: usize, nu: f64) {
        let window = self.settings.window;
        let head = self.head[i];
        let filled = self.filled[i];
        let (low, high) = (&mut self.low[i], &mut self.high[i]);
        // Ring values are finite, so `<`, `==` and `>` order them.
        if filled == 0 {
            (*low, *high) = (nu, nu);
            self.loose[i] = false;
        } else {
            let old = self.ring[i][head];
            if filled == window && (old == *low || old == *high) {
                self.loose[i] = true;
            }
            if nu < *low {
                *low = nu;
            }
            if nu > *high {
                *high = nu;
            }
        }
        self.ring[i][head] = nu;
        self.head[i] = if head + 1 == window { 0 } else { head + 1 };
        self.filled[i] = (filled + 1).min(window);
    }

    /// Empties every channel's ring.
    fn forget_rings(&mut self) {
        self.filled = [0; MAX_CHANNELS];
        self.head = [0; MAX_CHANNELS];
    }
}

/// The smallest and the largest value of a non-empty slice of finite values.
fn extremes(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((values[0], values[0]), |(low, high), &v| {
            (
                if v < low { v } else { low },
                if v > high { v } else { high },
            )
        })
}

/// The median m of an ascending, non-empty slice and its robust scale
/// s = max(1.4826 · median(|v − m|), `floor`).
fn median_and_scale(sorted: &[f64], floor: f64) -> (f64, f64) {
    let middle = sorted.len() / 2;
    let scale = (MAD_TO_SIGMA * kth_deviation(sorted, middle, middle)).max(floor);
    (sorted[middle], scale)
}

/// The `k`-th smallest (from 0) of the deviations |v − c| of an ascending slice from its
/// element c = `sorted[centre]`: the deviations below the centre grow leftwards and those
/// above it rightwards, so merging the two runs outwards from the centre yields them in
/// order. (c − v for v ≤ c is exactly |v − c|: IEEE subtraction is antisymmetric.)
fn kth_deviation(sorted: &[f64], centre: usize, k: usize) -> f64 {
    let c = sorted[centre];
    let (mut below, mut above) = (centre, centre);
    let mut deviation = 0.0;
    for _ in 0..=k {
        let left = below.checked_sub(1).map(|j| c - sorted[j]);
        let right = sorted.get(above).map(|v| v - c);
        match (left, right) {
            (Some(l), Some(r)) if l < r => {
                deviation = l;
                below -= 1;
            }
            (_, Some(r)) => {
                deviation = r;
                above += 1;
            }
            (Some(l), None) => {
                deviation = l;
                below -= 1;
            }
            (None, None) => break,
        }
    }
    deviation
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Whatever the innovations, each ring's bounds enclose it, they are its extremes
        /// unless marked loose, and a judgement that needs them leaves them its extremes.
        #[test]
        fn the_bounds_enclose_the_ring(
            values in prop::collection::vec(
                prop_oneof![-1.0..1.0f64, Just(0.0), Just(-0.0), Just(0.5)],
                1..200,
            ),
            window in WARM_UP..=MAX_GATE_WINDOW,
            probe in -5.0..5.0f64,
        ) {
            let settings = GateSettings { window, ..GateSettings::default() };
            let mut gate = InnovationGate::new(settings, 1).expect("valid");
            for &v in &values {
                gate.push(0, v);
                let ring = &gate.ring[0][..gate.filled[0]];
                let (low, high) = extremes(ring);
                prop_assert!(ring.iter().all(|&v| gate.low[0] <= v && v <= gate.high[0]));
                if !gate.loose[0] {
                    prop_assert!(gate.low[0] == low && gate.high[0] == high);
                }
            }
            let before = gate.loose[0];
            let decided_by_bounds = gate.within_narrowest(0, probe);
            let outlier = gate.is_outlier(0, probe);
            if gate.filled[0] >= WARM_UP && !decided_by_bounds {
                let ring = &gate.ring[0][..gate.filled[0]];
                let (low, high) = extremes(ring);
                prop_assert!(!gate.loose[0] && gate.low[0] == low && gate.high[0] == high);
            } else {
                prop_assert_eq!(gate.loose[0], before);
            }
            // The sorted copy's median and scale are the direct formula's.
            if gate.filled[0] >= WARM_UP {
                let mut sorted = gate.ring[0][..gate.filled[0]].to_vec();
                sorted.sort_by(f64::total_cmp);
                let centre = sorted[sorted.len() / 2];
                let mut deviations: Vec<f64> = sorted.iter().map(|v| (v - centre).abs()).collect();
                deviations.sort_by(f64::total_cmp);
                let scale = (MAD_TO_SIGMA * deviations[deviations.len() / 2]).max(settings.floor);
                let (m, s) = gate.median_and_scale(0);
                prop_assert!(m == centre && s == scale);
                prop_assert_eq!(outlier, (probe - centre).abs() > settings.threshold * scale);
            }
        }
    }
}
