//! The radial-basis-function network that carries the free response (Eqs. 13–14).

use alloc::vec::Vec;

use num_traits::Float;

use crate::config::RbfConfig;

/// Gaussian RBF activations with scalar centres and one width.
#[derive(Debug, Clone, PartialEq)]
pub struct Rbf {
    centres: Vec<f64>,
    inv_width_sq: f64,
}

impl Rbf {
    /// The network of a validated [`RbfConfig`].
    pub fn new(config: &RbfConfig) -> Self {
        let width = config.width_or_spacing();
        Self {
            centres: config.centres.clone(),
            inv_width_sq: 1.0 / (width * width),
        }
    }

    /// Number of neurons K.
    pub fn neurons(&self) -> usize {
        self.centres.len()
    }

    /// Eq. 14: `φ_m(z) = exp(−(z − c_m)²/β²)` for m = 1..K, written into `out` (length K).
    pub fn activations(&self, z: f64, out: &mut [f64]) {
        for (phi, c) in out.iter_mut().zip(&self.centres) {
            let d = z - c;
            *phi = Float::exp(-d * d * self.inv_width_sq);
        }
    }
}
