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

mod window;

use window::InnovationWindow;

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
    /// Each channel's last `window` accepted innovations, with their extremes and, when a
    /// median is needed, their ascending order.
    windows: [InnovationWindow; MAX_CHANNELS],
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
            windows: core::array::from_fn(|_| InnovationWindow::new(settings.window)),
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
            && self
                .windows
                .get(i)
                .is_some_and(|window| window.len() < WARM_UP)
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
        let outlier = (0..channels)
            .any(|i| innovations[i].is_some_and(|nu| !nu.is_finite() || self.is_outlier(i, nu)));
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
        for (i, nu) in innovations.iter().enumerate().take(channels) {
            if let Some(nu) = nu.filter(|nu| nu.is_finite()) {
                self.windows[i].push(nu);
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

    /// Whether the finite innovation `nu` of channel `i` lies beyond the gate (`&mut`: when
    /// the extremes do not decide, the channel's ascending order is brought up to date for
    /// the medians).
    fn is_outlier(&mut self, i: usize, nu: f64) -> bool {
        let (threshold, floor) = (self.settings.threshold, self.settings.floor);
        let window = &mut self.windows[i];
        if window.len() < WARM_UP {
            return false;
        }
        // The centre lies between the ring's extremes and the scale is at least the floor,
        // so an innovation within `threshold · floor` of both extremes passes whatever the
        // medians are: the common case of a loop that tracks.
        let narrowest = threshold * floor;
        let (lowest, highest) = window.extremes();
        if (nu - lowest).abs() <= narrowest && (nu - highest).abs() <= narrowest {
            return false;
        }
        let (centre, scale) = median_and_scale(window.sorted(), floor);
        // Finite − finite is never NaN; an overflow to ±∞ is an outlier.
        (nu - centre).abs() > threshold * scale
    }

    /// [`median_and_scale`] of channel `i`'s ring, once it holds [`WARM_UP`] innovations.
    fn centre_and_scale(&mut self, i: usize) -> Option<(f64, f64)> {
        let floor = self.settings.floor;
        let window = &mut self.windows[i];
        (window.len() >= WARM_UP).then(|| median_and_scale(window.sorted(), floor))
    }

    /// Empties every channel's ring.
    fn forget_rings(&mut self) {
        for window in &mut self.windows {
            window.clear();
        }
    }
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
