//! Box limits `u_min ≤ u ≤ u_max` on the input.

use crate::model::check_dim;
use crate::{InverseError, MAX_DIM, Vector};

/// Box limits `lower ≤ u ≤ upper` on an `n`-input model, in the input's units.
///
/// Validated: every bound finite and `lower_i ≤ upper_i`, so a projected input is always
/// finite; `lower_i = upper_i` fixes an input, and an open side is ±[`f64::MAX`]
/// ([`Limits::unbounded`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    dim: usize,
    lower: Vector,
    upper: Vector,
}

impl Limits {
    /// Limits `lower[i] ≤ u_i ≤ upper[i]` for `n = lower.len()` inputs.
    ///
    /// # Errors
    ///
    /// [`InverseError::Dimension`] if the slices differ in length;
    /// [`InverseError::DimensionOutOfRange`] unless `1 ≤ n ≤ MAX_DIM`;
    /// [`InverseError::InvalidLimits`] for a bound that is not finite (NaN or ±∞) or
    /// `lower[i] > upper[i]`.
    pub fn new(lower: &[f64], upper: &[f64]) -> Result<Self, InverseError> {
        if upper.len() != lower.len() {
            return Err(InverseError::Dimension {
                what: "upper limits",
                expected: lower.len(),
                got: upper.len(),
            });
        }
        check_dim("limits dimension n", lower.len())?;
        let mut limits = Self::unbounded(lower.len())?;
        for (index, (&lo, &hi)) in lower.iter().zip(upper).enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(InverseError::InvalidLimits {
                    index,
                    lower: lo,
                    upper: hi,
                });
            }
            limits.lower[index] = lo;
            limits.upper[index] = hi;
        }
        Ok(limits)
    }

    /// The same limits `−bound ≤ u_i ≤ bound` on each of `dim` inputs.
    ///
    /// # Errors
    ///
    /// [`InverseError::DimensionOutOfRange`] unless `1 ≤ dim ≤ MAX_DIM`;
    /// [`InverseError::InvalidLimits`] if `bound` is not finite or negative.
    pub fn symmetric(dim: usize, bound: f64) -> Result<Self, InverseError> {
        check_dim("limits dimension n", dim)?;
        let bounds = [bound; MAX_DIM];
        let neg = [-bound; MAX_DIM];
        Self::new(
            neg.get(..dim).unwrap_or(&[]),
            bounds.get(..dim).unwrap_or(&[]),
        )
    }

    /// No limits on `dim` inputs: the bounds ±[`f64::MAX`], every finite input inside, and
    /// every projected input finite.
    ///
    /// # Errors
    ///
    /// [`InverseError::DimensionOutOfRange`] unless `1 ≤ dim ≤ MAX_DIM`.
    pub fn unbounded(dim: usize) -> Result<Self, InverseError> {
        check_dim("limits dimension n", dim)?;
        Ok(Self {
            dim,
            lower: Vector::repeat(f64::MIN),
            upper: Vector::repeat(f64::MAX),
        })
    }

    /// Number of inputs `n` the limits apply to.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The lower bounds (leading `n` entries).
    #[must_use]
    pub fn lower(&self) -> &Vector {
        &self.lower
    }

    /// The upper bounds (leading `n` entries).
    #[must_use]
    pub fn upper(&self) -> &Vector {
        &self.upper
    }

    /// Whether the leading `n` entries of `u` lie inside the limits.
    #[must_use]
    pub fn contains(&self, u: &Vector) -> bool {
        (0..self.dim).all(|i| self.lower[i] <= u[i] && u[i] <= self.upper[i])
    }

    /// Projects `u` onto the box, entry by entry (`clamp`); entries beyond `n` are set to
    /// zero.
    pub fn project(&self, u: &mut Vector) {
        let bounds = self.lower.as_slice().iter().zip(self.upper.as_slice());
        for (i, (x, (&lo, &hi))) in u.as_mut_slice().iter_mut().zip(bounds).enumerate() {
            *x = if i < self.dim { x.clamp(lo, hi) } else { 0.0 };
        }
    }
}
