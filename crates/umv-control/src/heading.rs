//! Earth-to-body rotation of the ROV's position loop for the per-axis baselines.
//!
//! The ROV's thrusters act in the body frame, so a per-axis baseline must compare the
//! reference with the position in body axes. With the heading ψ held by the shared
//! auto-heading loop (roll and pitch small), the earth-fixed (NED) position
//! pⁿ = (x, y, z) maps to body axes by the yaw rotation alone
//! (Fossen 2011, Eq. 2.18 with φ = θ = 0):
//!
//! ```text
//! pᵇ = R_z(ψ)ᵀ pⁿ,     R_z(ψ)ᵀ = [  cos ψ   sin ψ   0 ]
//!                               [ −sin ψ   cos ψ   0 ]
//!                               [    0       0     1 ]
//! ```
//!
//! applied to the reference and the measured position alike, so the inner controller's
//! errors are the body-frame errors R_z(ψ)ᵀ(rⁿ − pⁿ) and its commands the body-frame demand
//! (X, Y, Z) the thruster allocator meets.

use num_traits::Float;

use crate::{ControlError, Controller, Diagnostics, check_len};

/// Rotates an earth-frame horizontal vector (x, y) into body axes at heading `psi_rad`:
/// (x_b, y_b) = (cos ψ · x + sin ψ · y, −sin ψ · x + cos ψ · y).
pub fn earth_to_body(psi_rad: f64, x: f64, y: f64) -> (f64, f64) {
    let (sin, cos) = Float::sin_cos(psi_rad);
    (cos * x + sin * y, -sin * x + cos * y)
}

/// Wraps a 3-channel controller (e.g. a [`crate::PerAxis`] baseline on x, y, z) so that it
/// works in the ROV's body frame.
///
/// - reference: the earth-frame position reference `[x, y, z]` (m);
/// - measurement: the earth-frame position and heading `[x, y, z, ψ]` (m, m, m, rad);
/// - command: the inner controller's command, the body-frame demand `[X, Y, Z]` (N).
///
/// Reference and position are rotated by [`earth_to_body`] at the measured ψ before the
/// inner controller sees them. A non-finite ψ makes the rotated x and y non-finite, so the
/// inner controller's own guard holds those channels (and flags it); z is unaffected.
#[derive(Debug, Clone)]
pub struct HeadingFrame<C> {
    inner: C,
}

impl<C: Controller> HeadingFrame<C> {
    /// Wraps `inner`, which must take 3 references and 3 measurements.
    ///
    /// # Errors
    ///
    /// [`ControlError::Dimension`] when `inner`'s reference or measurement dimension is
    /// not 3.
    pub fn new(inner: C) -> Result<Self, ControlError> {
        for (what, got) in [
            ("inner controller reference", inner.reference_dim()),
            ("inner controller measurement", inner.measurement_dim()),
        ] {
            if got != 3 {
                return Err(ControlError::Dimension {
                    what,
                    expected: 3,
                    got,
                });
            }
        }
        Ok(Self { inner })
    }

    /// The wrapped body-frame controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// Unwraps the body-frame controller.
    pub fn into_inner(self) -> C {
        self.inner
    }
}

impl<C: Controller> Controller for HeadingFrame<C> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn reference_dim(&self) -> usize {
        3
    }

    fn measurement_dim(&self) -> usize {
        4
    }

    fn command_dim(&self) -> usize {
        self.inner.command_dim()
    }

    fn step(
        &mut self,
        reference: &[f64],
        measurement: &[f64],
        command: &mut [f64],
    ) -> Result<(), ControlError> {
        let (&[r_x, r_y, r_z], &[x, y, z, psi]) = (reference, measurement) else {
            // One of the two lengths is wrong: report which.
            check_len("reference", reference, 3)?;
            return check_len("measurement", measurement, 4);
        };
        let (r_xb, r_yb) = earth_to_body(psi, r_x, r_y);
        let (xb, yb) = earth_to_body(psi, x, y);
        self.inner.step(&[r_xb, r_yb, r_z], &[xb, yb, z], command)
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn diagnostics(&self) -> Option<&Diagnostics> {
        self.inner.diagnostics()
    }
}
