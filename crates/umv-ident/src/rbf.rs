//! The radial-basis-function network that carries the free response (Eqs. 13–14).
//!
//! Each activation is computed from its definition, with the branch-free exponential of
//! [`crate::exp`] (within 2 ulp of exp), so that the loop over the K neurons vectorises.

use alloc::vec::Vec;

use crate::config::RbfConfig;
use crate::exp::exp_non_positive;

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

    /// Eq. 14: `φ_m(z) = exp(−(z − c_m)²/β²)` for m = 1..K, written into `out` (length K):
    /// 0 where the activation underflows, NaN for a NaN `z`. Not inlined: inlined into
    /// [`UModel::write_free_regressor`](crate::UModel::write_free_regressor), its loop made
    /// the linear features' code there slower (+55 instructions a sample on the USV sweep's
    /// model, which has no RBF network).
    #[inline(never)]
    pub fn activations(&self, z: f64, out: &mut [f64]) {
        for (phi, &c) in out.iter_mut().zip(&self.centres) {
            let d = z - c;
            *phi = exp_non_positive(-(d * d) * self.inv_width_sq);
        }
    }
}
