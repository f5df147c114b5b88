//! The MIMO bilinear check plant of Ali, Al-Sunni and Shafiq (2006): a first-degree
//! U-model whose coefficients depend on past outputs, for checking adaptive tracking.

use crate::PlantError;

/// The discrete-time plant
///
/// ```text
/// y1(k) = 0.21 y1(k−1) − 0.12 y2(k−2) + 0.3 y1(k−1) u2(k−1) − 1.6 u2(k−1) + 1.2 u1(k−1)
/// y2(k) = 0.25 y2(k−1) − 0.1 y1(k−2) − 0.2 y2(k−1) u1(k−1) − 2.6 u1(k−1) − 1.2 u2(k−1)
/// ```
///
/// at rest at zero; no sample period (one call of [`Bilinear::step`] is one sample).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Bilinear {
    /// y(k).
    output: [f64; 2],
    /// y(k−1).
    previous: [f64; 2],
}

impl Bilinear {
    /// Applies u(k): y(k+1) from y(k), y(k−1) and u(k).
    ///
    /// # Errors
    ///
    /// [`PlantError::NonFinite`] for a non-finite or wrongly sized input,
    /// [`PlantError::Diverged`] for a non-finite output (the state is then unchanged).
    pub fn step(&mut self, u: &[f64]) -> Result<(), PlantError> {
        if u.len() != 2 || u.iter().any(|v| !v.is_finite()) {
            return Err(PlantError::NonFinite {
                what: "bilinear plant input",
            });
        }
        let [y1, y2] = self.output;
        let [y1_previous, y2_previous] = self.previous;
        let next = [
            0.21 * y1 - 0.12 * y2_previous + 0.3 * y1 * u[1] - 1.6 * u[1] + 1.2 * u[0],
            0.25 * y2 - 0.1 * y1_previous - 0.2 * y2 * u[0] - 2.6 * u[0] - 1.2 * u[1],
        ];
        if let Some(component) = next.iter().position(|v| !v.is_finite()) {
            return Err(PlantError::Diverged { component });
        }
        self.previous = self.output;
        self.output = next;
        Ok(())
    }

    /// y(k).
    pub fn output(&self) -> [f64; 2] {
        self.output
    }
}
