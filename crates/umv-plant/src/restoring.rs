//! Restoring (gravity and buoyancy) forces g(η) of a submerged vehicle.
//!
//! With weight W acting at r_G and buoyancy B at r_B (BODY, m), and k = Rᵀ e₃ the NED "down"
//! direction in BODY, the gravity and buoyancy forces are f_g = W k, f_b = −B k and
//! (Fossen 2011, Section 4.1)
//!
//! ```text
//! g(η) = −[ f_g + f_b ; r_G × f_g + r_B × f_b ] = −[ (W − B) k ; (W r_G − B r_B) × k ]
//! ```
//!
//! In ZYX Euler angles k = [−sθ, cθ sφ, cθ cφ]ᵀ, which gives the familiar expanded vector
//! (g₁ = (W − B) sθ, …). g(η) enters the paper's Eq. 63 as G_f(η₂). With B above G
//! (z_B < z_G; z points down) roll and pitch are passively stable.

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::PlantError;
use crate::error::check_non_negative;

/// Standard gravity used to turn a mass into a weight (m/s²): W = m g. With Table 2's
/// m = 115 kg it gives W = 1128.15 N, the paper's 1.1282·10³ N.
pub const GRAVITY_MPS2: f64 = 9.81;

/// Weight, buoyancy and the points where they act.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Restoring {
    /// W, weight in N (≥ 0).
    pub weight_n: f64,
    /// B, buoyancy in N (≥ 0).
    pub buoyancy_n: f64,
    /// r_G, centre of gravity in BODY (m).
    pub centre_of_gravity_m: Vector3<f64>,
    /// r_B, centre of buoyancy in BODY (m).
    pub centre_of_buoyancy_m: Vector3<f64>,
}

impl Restoring {
    /// The paper's ROV (Table 2: W = B = 1128.2 N) with our choices r_G = 0 and
    /// r_B = (0, 0, −0.05) m (docs/DESIGN.md, §8.1 "The ROV"): buoyancy 5 cm above gravity,
    /// B·BG ≈ 56 N·m/rad.
    #[must_use]
    pub fn paper_rov() -> Self {
        Self {
            weight_n: 1128.2,
            buoyancy_n: 1128.2,
            centre_of_gravity_m: Vector3::zeros(),
            centre_of_buoyancy_m: Vector3::new(0.0, 0.0, -0.05),
        }
    }

    /// No restoring forces (W = B = 0).
    #[must_use]
    pub fn zero() -> Self {
        Self {
            weight_n: 0.0,
            buoyancy_n: 0.0,
            centre_of_gravity_m: Vector3::zeros(),
            centre_of_buoyancy_m: Vector3::zeros(),
        }
    }

    /// Checks that everything is finite and W, B ≥ 0.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] or [`PlantError::OutOfRange`].
    pub fn validate(&self) -> Result<(), PlantError> {
        let finite = self.weight_n.is_finite()
            && self.buoyancy_n.is_finite()
            && self.centre_of_gravity_m.iter().all(|v| v.is_finite())
            && self.centre_of_buoyancy_m.iter().all(|v| v.is_finite());
        if !finite {
            return Err(PlantError::NonFinite {
                what: "restoring-force parameters",
            });
        }
        for (what, value) in [
            ("weight (N)", self.weight_n),
            ("buoyancy (N)", self.buoyancy_n),
        ] {
            check_non_negative(value, what)?;
        }
        Ok(())
    }

    /// g(η) from k = Rᵀ e₃, the unit NED down direction expressed in BODY (the third row of
    /// R). No trigonometry: the ROV model takes k from its quaternion's rotation matrix.
    #[inline]
    #[must_use]
    pub fn force_from_down(&self, down_body: &Vector3<f64>) -> Vector6<f64> {
        force_from_constants(self.negative_net_weight(), &self.moment_arm(), down_body)
    }

    /// −(W − B), the factor of k in the force of g(η).
    #[must_use]
    pub(crate) fn negative_net_weight(&self) -> f64 {
        -(self.weight_n - self.buoyancy_n)
    }

    /// W r_G − B r_B: the moment of g(η) is −(W r_G − B r_B) × k.
    #[must_use]
    pub(crate) fn moment_arm(&self) -> Vector3<f64> {
        self.centre_of_gravity_m * self.weight_n - self.centre_of_buoyancy_m * self.buoyancy_n
    }

    /// g(η) from the roll and pitch angles (rad), with k = [−sθ, cθ sφ, cθ cφ]ᵀ.
    #[must_use]
    pub fn force_euler(&self, roll_rad: f64, pitch_rad: f64) -> Vector6<f64> {
        let (sphi, cphi) = roll_rad.sin_cos();
        let (sth, cth) = pitch_rad.sin_cos();
        self.force_from_down(&Vector3::new(-sth, cth * sphi, cth * cphi))
    }
}

/// g(η) = [−(W − B) k; k × (W r_G − B r_B)] from k = Rᵀe₃ and the two constants
/// `negative_net_weight` = −(W − B) and `moment_arm` = W r_G − B r_B (module docs), for
/// callers that keep the constants.
#[inline]
#[must_use]
pub(crate) fn force_from_constants(
    negative_net_weight: f64,
    moment_arm: &Vector3<f64>,
    down_body: &Vector3<f64>,
) -> Vector6<f64> {
    let f = down_body * negative_net_weight;
    let m = down_body.cross(moment_arm);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}
