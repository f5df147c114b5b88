//! Thruster faults: a weak or dead thruster (its efficiency) and a stuck one (the input it
//! holds whatever it is commanded), as the plant models with thrusters keep them ([`Rov`],
//! [`UsvPaper`]).
//!
//! For thruster j with commanded input f_j (a force in N on the ROV, the Eq. 81 command on
//! the paper USV), efficiency e_j ∈ [0, 1] (1 = healthy, 0 = dead) and, when stuck, the held
//! input s_j, the input the thruster acts on is
//!
//! ```text
//! f̃_j = s_j   if thruster j is stuck,   f_j   otherwise          (ThrusterFaults::held)
//! ```
//!
//! and the efficiency scales it on every plant (a stuck thruster holds its input, a weak one
//! delivers part of any input): the ROV makes τ = T diag(g ∘ e) f̃ (Eq. 63 with the gains g
//! of its parameter uncertainty), the paper USV delivers e · clip(f̃).
//!
//! What the allocator is told of the faults (so that the other thrusters make up for them)
//! is separate: [`Allocator::set_thruster_efficiency`](crate::Allocator::set_thruster_efficiency).
//!
//! [`Rov`]: crate::Rov
//! [`UsvPaper`]: crate::UsvPaper

use nalgebra::SVector;

use crate::PlantError;
use crate::error::check_finite;

/// The faults of `M` thrusters: each one's efficiency and, for a stuck one, the input it
/// holds (see the module docs). Healthy by default.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterFaults<const M: usize> {
    /// e_j ∈ [0, 1].
    efficiency: SVector<f64, M>,
    /// s_j for a stuck thruster.
    stuck: [Option<f64>; M],
}

impl<const M: usize> Default for ThrusterFaults<M> {
    fn default() -> Self {
        Self::healthy()
    }
}

impl<const M: usize> ThrusterFaults<M> {
    /// Every thruster at full efficiency, none stuck.
    #[must_use]
    pub fn healthy() -> Self {
        Self {
            efficiency: SVector::repeat(1.0),
            stuck: [None; M],
        }
    }

    /// The efficiencies e_j.
    #[must_use]
    pub fn efficiency(&self) -> &SVector<f64, M> {
        &self.efficiency
    }

    /// Sets every thruster's efficiency e_j ∈ [0, 1]. On error nothing changes.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] for a NaN or infinite entry, [`PlantError::OutOfRange`]
    /// with the first entry outside [0, 1].
    pub fn set_efficiency(&mut self, efficiency: &SVector<f64, M>) -> Result<(), PlantError> {
        efficiency.iter().try_for_each(|&e| check_efficiency(e))?;
        self.efficiency = *efficiency;
        Ok(())
    }

    /// The held input of each stuck thruster (`None` for one that works).
    #[must_use]
    pub fn stuck(&self) -> &[Option<f64>; M] {
        &self.stuck
    }

    /// Thruster `thruster` holds `input` whatever it is commanded from now on, or works
    /// again (`None`). On error nothing changes.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] for a thruster index out of range (`got` is the index);
    /// [`PlantError::NonFinite`] for a non-finite input.
    pub fn set_stuck(&mut self, thruster: usize, input: Option<f64>) -> Result<(), PlantError> {
        check_thruster_index(thruster, M)?;
        if let Some(input) = input {
            check_finite(input, "stuck thruster input")?;
        }
        self.stuck[thruster] = input;
        Ok(())
    }

    /// The inputs the thrusters act on for the commanded `inputs`: each stuck thruster's
    /// entry replaced by the input it holds (f̃ of the module docs).
    #[must_use]
    pub fn held(&self, inputs: &SVector<f64, M>) -> SVector<f64, M> {
        let mut held = *inputs;
        for (input, stuck) in held.iter_mut().zip(&self.stuck) {
            if let Some(value) = stuck {
                *input = *value;
            }
        }
        held
    }
}

/// `Ok` for an efficiency e ∈ [0, 1].
///
/// # Errors
/// [`PlantError::NonFinite`] for NaN or an infinity; [`PlantError::OutOfRange`] with the
/// value outside [0, 1].
pub(crate) fn check_efficiency(efficiency: f64) -> Result<(), PlantError> {
    check_finite(efficiency, "thruster efficiency")?;
    if (0.0..=1.0).contains(&efficiency) {
        Ok(())
    } else {
        Err(PlantError::OutOfRange {
            what: "thruster efficiency",
            value: efficiency,
            min: 0.0,
            max: 1.0,
        })
    }
}

/// `Ok` for a thruster index below `count`.
///
/// # Errors
/// [`PlantError::Dimension`] with `expected` the thruster count and `got` the index.
pub(crate) fn check_thruster_index(thruster: usize, count: usize) -> Result<(), PlantError> {
    if thruster < count {
        Ok(())
    } else {
        Err(PlantError::Dimension {
            what: "thruster index (must be below the number of thrusters)",
            expected: count,
            got: thruster,
        })
    }
}
