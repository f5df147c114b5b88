//! Hydrodynamic damping D(ν_r) ν_r: linear plus diagonal quadratic.
//!
//! The damping force (Fossen 2011, Chapter 6), acting on the velocity relative to the
//! water ν_r = ν − ν_c (so an ocean current enters here), is
//!
//! ```text
//! D(ν_r) ν_r = D_l ν_r + diag(d_q) (|ν_r| ∘ ν_r)
//! ```
//!
//! and the equation of motion carries it with a minus sign (it opposes motion). Table 2 of the
//! paper prints the hydrodynamic derivatives, which are negative (X_u = −26.114, X_|u|u =
//! −145.76, …); the coefficients here are their negatives, D_l = −diag(X_u, Y_v, …) ≥ 0 and
//! d_q = −(X_|u|u, Y_|v|v, …) ≥ 0. A general (non-diagonal) D_l is allowed as long as its
//! symmetric part is positive semidefinite, so that νᵀD(ν)ν ≥ 0: damping never adds energy.

use nalgebra::{Matrix6, Vector6};
use serde::{Deserialize, Serialize};

use crate::PlantError;
use crate::error::check_all_non_negative;
use crate::rigid_body::min_symmetric_eigenvalue;

/// Linear and diagonal quadratic damping coefficients (positive numbers; see module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// D_l, linear damping coefficients (N·s/m, N·m·s/rad), symmetric part ≥ 0.
    pub linear: Matrix6<f64>,
    /// d_q, diagonal quadratic damping coefficients (N·s²/m², N·m·s²/rad²), each ≥ 0.
    pub quadratic: Vector6<f64>,
}

impl Damping {
    /// Table 2 of the paper: the linear and quadratic hydrodynamic derivatives of the ROV,
    /// sign-flipped to coefficients.
    #[must_use]
    pub fn paper_rov() -> Self {
        // Table 2, D_linear = diag(X_u, Y_v, Z_w, K_p, M_q, N_r), D_quadratic likewise.
        let linear_derivatives = Vector6::new(-26.114, -29.996, -59.044, -11.75, -15.0, -29.522);
        let quadratic_derivatives = Vector6::new(-145.76, -170.52, -351.98, -65.59, -85.26, -10.63);
        Self {
            linear: Matrix6::from_diagonal(&(-linear_derivatives)),
            quadratic: -quadratic_derivatives,
        }
    }

    /// Diagonal damping from the hydrodynamic derivatives as printed (negative numbers:
    /// X_u, Y_v, … and X_|u|u, Y_|v|v, …).
    ///
    /// # Errors
    /// As [`Damping::validate`]: a positive derivative would be an energy source.
    pub fn from_hydrodynamic_derivatives(
        linear_derivatives: &Vector6<f64>,
        quadratic_derivatives: &Vector6<f64>,
    ) -> Result<Self, PlantError> {
        let d = Self {
            linear: Matrix6::from_diagonal(&(-linear_derivatives)),
            quadratic: -quadratic_derivatives,
        };
        d.validate()?;
        Ok(d)
    }

    /// No damping at all (for conservation tests).
    #[must_use]
    pub fn zero() -> Self {
        Self {
            linear: Matrix6::zeros(),
            quadratic: Vector6::zeros(),
        }
    }

    /// Checks that every coefficient is finite, d_q ≥ 0 and ½(D_l + D_lᵀ) ⪰ 0.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`], [`PlantError::OutOfRange`] for a negative quadratic
    /// coefficient, [`PlantError::NotDissipative`] for an indefinite linear part.
    pub fn validate(&self) -> Result<(), PlantError> {
        if !self.linear.iter().all(|v| v.is_finite()) {
            return Err(PlantError::NonFinite {
                what: "linear damping",
            });
        }
        if !self.quadratic.iter().all(|v| v.is_finite()) {
            return Err(PlantError::NonFinite {
                what: "quadratic damping",
            });
        }
        check_all_non_negative(self.quadratic.iter(), "quadratic damping coefficient")?;
        let min_eigenvalue = min_symmetric_eigenvalue(&self.linear);
        if min_eigenvalue < -1e-12 * self.linear.amax() {
            return Err(PlantError::NotDissipative {
                what: "linear damping",
                min_eigenvalue,
            });
        }
        Ok(())
    }

    /// Scales each DOF's linear (row) and quadratic coefficient, e.g. for parameter
    /// uncertainty: row i of D_l by `linear_scale[i]`, d_q,i by `quadratic_scale[i]`.
    #[must_use]
    pub fn scaled(&self, linear_scale: &Vector6<f64>, quadratic_scale: &Vector6<f64>) -> Self {
        let mut linear = self.linear;
        for (i, s) in linear_scale.iter().enumerate() {
            linear.row_mut(i).scale_mut(*s);
        }
        Self {
            linear,
            quadratic: self.quadratic.component_mul(quadratic_scale),
        }
    }

    /// The damping force D(ν_r) ν_r = D_l ν_r + d_q ∘ |ν_r| ∘ ν_r (enters Eq. 63 with a minus
    /// sign).
    #[inline]
    #[must_use]
    pub fn force(&self, nu_r: &Vector6<f64>) -> Vector6<f64> {
        self.linear * nu_r + self.quadratic.component_mul(&nu_r.map(|v| v.abs() * v))
    }
}
