//! The radial-basis-function network that carries the free response (Eqs. 13–14).
//!
//! For equally spaced centres c_m = c_0 + mΔ (the paper's presets) the K activations need
//! two `exp` calls instead of K. With the centre c_n nearest to z, d = z − c_n and
//! s = 1/β², the neighbour k steps away in either direction is
//!
//! ```text
//! φ_{n±k} = exp(−s (d ∓ kΔ)²) = φ_n · q_±ᵏ · exp(−s k² Δ²),   q_± = exp(±2 s d Δ)
//! φ_{n±(k+1)} = φ_{n±k} · q_± · g_k,                       g_k = exp(−s (2k + 1) Δ²)
//! ```
//!
//! so each step outwards multiplies by q_± g_k = exp(−s Δ (Δ(2k + 1) ∓ 2d)), which is at most
//! 1 because |d| ≤ Δ/2 (or z lies beyond the end centre, and the walk goes inwards, away
//! from z): the walk only shrinks, so nothing overflows, underflow is graceful, and the
//! rounding error grows by a few ulp per step (the property tests bound it against the
//! direct formula over the whole range, subnormal results included).

use alloc::vec::Vec;

use num_traits::Float;

use crate::config::{MAX_NEURONS, RbfConfig};

/// Gaussian RBF activations with scalar centres and one width.
#[derive(Debug, Clone, PartialEq)]
pub struct Rbf {
    centres: Vec<f64>,
    inv_width_sq: f64,
    /// The recurrence's constants, when the centres are equally spaced (to rounding).
    spacing: Option<Spacing>,
}

/// Largest Δ²/β² for the recurrence. Below it q_± ≤ exp(Δ²/β²) and g_0, g_1 are normal
/// numbers, and every later g_k that underflows belongs to an activation that underflows
/// too ((k + ½)² ≥ 2k + 1 for k ≥ 2), so the walk never turns a representable activation
/// into 0. A narrower width, whose neighbours are below e⁻⁵⁷ anyway, takes the direct
/// formula.
const MAX_STEP_SQ: f64 = 230.0;

/// Constants of the two-`exp` recurrence for centres c_m = c_0 + mΔ.
#[derive(Debug, Clone, PartialEq)]
struct Spacing {
    /// Δ (negative for descending centres).
    step: f64,
    /// 1/Δ.
    inv_step: f64,
    /// 2Δ/β².
    twice_step_over_width_sq: f64,
    /// g_k = exp(−(2k + 1)Δ²/β²), k = 0..K−2.
    gains: [f64; MAX_NEURONS],
}

impl Spacing {
    /// The constants for `centres` if they are equally spaced: c_m = c_0 + mΔ to within
    /// 2ε(|c_0| + m|Δ|), the rounding of the configured values.
    fn of(centres: &[f64], inv_width_sq: f64) -> Option<Self> {
        let (&first, &second) = (centres.first()?, centres.get(1)?);
        let step = second - first;
        let equally_spaced = centres.iter().enumerate().all(|(m, &c)| {
            let expected = first + m as f64 * step;
            Float::abs(c - expected)
                <= 2.0 * f64::EPSILON * (Float::abs(first) + m as f64 * Float::abs(step))
        });
        let step_sq = step * step * inv_width_sq;
        if !(equally_spaced && step != 0.0 && step_sq <= MAX_STEP_SQ) {
            return None;
        }
        let mut gains = [0.0; MAX_NEURONS];
        for (k, gain) in gains.iter_mut().enumerate().take(centres.len() - 1) {
            *gain = Float::exp(-((2 * k + 1) as f64) * step_sq);
        }
        Some(Self {
            step,
            inv_step: 1.0 / step,
            twice_step_over_width_sq: 2.0 * step * inv_width_sq,
            gains,
        })
    }
}

impl Rbf {
    /// The network of a validated [`RbfConfig`].
    pub fn new(config: &RbfConfig) -> Self {
        let width = config.width_or_spacing();
        let inv_width_sq = 1.0 / (width * width);
        Self {
            spacing: Spacing::of(&config.centres, inv_width_sq),
            centres: config.centres.clone(),
            inv_width_sq,
        }
    }

    /// Number of neurons K.
    pub fn neurons(&self) -> usize {
        self.centres.len()
    }

    /// Eq. 14: `φ_m(z) = exp(−(z − c_m)²/β²)` for m = 1..K, written into `out` (length K).
    /// For equally spaced centres by the two-`exp` recurrence of the module docs, otherwise
    /// term by term.
    pub fn activations(&self, z: f64, out: &mut [f64]) {
        match &self.spacing {
            Some(spacing) if z.is_finite() => self.recurrence(spacing, z, out),
            _ => self.direct(z, out),
        }
    }

    /// The activations term by term, one `exp` each.
    fn direct(&self, z: f64, out: &mut [f64]) {
        for (phi, c) in out.iter_mut().zip(&self.centres) {
            let d = z - c;
            *phi = Float::exp(-d * d * self.inv_width_sq);
        }
    }

    /// The activations from the centre nearest `z` (finite) outwards.
    fn recurrence(&self, spacing: &Spacing, z: f64, out: &mut [f64]) {
        let last = self.centres.len().min(out.len()) - 1;
        let first = self.centres[0];
        // The nearest index, rounded half up; the clamp keeps the cast in range.
        let position = ((z - first) * spacing.inv_step).clamp(0.0, last as f64);
        let nearest = ((position + 0.5) as usize).min(last);
        let d = z - (first + nearest as f64 * spacing.step);
        let centre = Float::exp(-d * d * self.inv_width_sq);
        out[nearest] = centre;
        // q_+ = exp(2dΔ/β²) is finite for an interior n (|d| ≤ |Δ|/2, Δ²/β² ≤ 230). For z
        // beyond an end centre it may be 0 or ∞, but then only the other walk has entries,
        // and its factor (1/∞ = 0, or 0 · g_k) is finite.
        let up = Float::exp(d * spacing.twice_step_over_width_sq);
        let down = 1.0 / up;
        let mut phi = centre;
        for (slot, &gain) in out[nearest + 1..=last].iter_mut().zip(&spacing.gains) {
            phi *= up * gain;
            *slot = phi;
        }
        let mut phi = centre;
        for (slot, &gain) in out[..nearest].iter_mut().rev().zip(&spacing.gains) {
            phi *= down * gain;
            *slot = phi;
        }
    }
}
