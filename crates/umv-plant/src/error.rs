//! The error type of umv-plant.

use nalgebra::SVector;
use thiserror::Error;

/// What can go wrong when building, configuring or stepping a plant model.
///
/// Every variant carries the numbers that explain the failure.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlantError {
    /// A slice, vector or matrix has the wrong size.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        /// Which slice or setting.
        what: &'static str,
        /// The size the model was built for.
        expected: usize,
        /// The size it was given.
        got: usize,
    },
    /// A parameter, input or state contains NaN or an infinity where a finite number is needed.
    #[error("{what} is not finite (NaN or infinite)")]
    NonFinite {
        /// Which value.
        what: &'static str,
    },
    /// A scalar parameter lies outside its valid range.
    #[error("{what} = {value} is outside its valid range [{min}, {max}]")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The smallest valid value.
        min: f64,
        /// The largest valid value.
        max: f64,
    },
    /// A matrix that must be symmetric is not.
    #[error("{what} is not symmetric: largest |A - A^T| entry is {max_asymmetry:e}")]
    NotSymmetric {
        /// Which matrix.
        what: &'static str,
        /// The largest absolute entry of `A - A^T`.
        max_asymmetry: f64,
    },
    /// A matrix that must be symmetric positive definite is not.
    #[error("{what} is not positive definite: smallest eigenvalue {min_eigenvalue:e}")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// A damping matrix would feed energy into the vehicle (its symmetric part is indefinite).
    #[error(
        "{what} is not dissipative: smallest eigenvalue of its symmetric part {min_eigenvalue:e}"
    )]
    NotDissipative {
        /// Which damping term.
        what: &'static str,
        /// Smallest eigenvalue of `(D + D^T) / 2`.
        min_eigenvalue: f64,
    },
    /// The ZYX Euler-angle kinematics are singular at this pitch angle (|θ| → 90°).
    #[error(
        "Euler-angle kinematics are singular at pitch {pitch_rad} rad (|cos θ| = {cos_pitch:e})"
    )]
    EulerSingularity {
        /// The pitch angle θ.
        pitch_rad: f64,
        /// |cos θ|, below the singularity tolerance.
        cos_pitch: f64,
    },
    /// The selected rows of a thruster configuration matrix cannot be met independently.
    #[error(
        "thruster allocation for the selected DOFs is singular: smallest singular value {min_singular_value:e} (largest {max_singular_value:e})"
    )]
    SingularAllocation {
        /// Smallest singular value of the weighted selected configuration matrix.
        min_singular_value: f64,
        /// Largest singular value, for scale.
        max_singular_value: f64,
    },
    /// A transfer function is not proper (numerator degree above denominator degree).
    #[error(
        "transfer function is not proper: numerator degree {numerator_degree} > denominator degree {denominator_degree}"
    )]
    NotProper {
        /// Degree of the numerator polynomial.
        numerator_degree: usize,
        /// Degree of the denominator polynomial.
        denominator_degree: usize,
    },
    /// A polynomial is identically zero where a nonzero one is needed.
    #[error("{what} polynomial is zero")]
    ZeroPolynomial {
        /// Which polynomial.
        what: &'static str,
    },
    /// The DC gain does not exist: the system has a pole at s = 0 (or z = 1).
    #[error(
        "DC gain is infinite: the system has a pole at the origin (denominator at s = 0 is {denominator_at_zero:e})"
    )]
    PoleAtOrigin {
        /// The denominator at s = 0 (for a state-space model, det A).
        denominator_at_zero: f64,
    },
    /// A field of a vehicle description is invalid: the path of the field and why.
    #[error("vehicle description field `{field}`: {source}")]
    InField {
        /// The field's path, e.g. `thrusters[2].direction`.
        field: String,
        /// What is wrong with it.
        source: Box<PlantError>,
    },
    /// A description gives both of two alternatives, or neither.
    #[error("give exactly one of {alternatives}")]
    ExclusiveFields {
        /// The alternatives.
        alternatives: &'static str,
    },
    /// Two parts of a description disagree.
    #[error("{what} disagree by {mismatch:e}")]
    Inconsistent {
        /// What disagrees.
        what: &'static str,
        /// The largest absolute difference.
        mismatch: f64,
    },
    /// The thrusters cannot produce a selected DOF independently of the others.
    #[error(
        "the thrusters cannot produce {dof} independently of the DOFs selected before it: the selected rows of T have rank {rank}, not {selected}"
    )]
    UnreachableDof {
        /// The first selected DOF that adds no rank (surge, sway, heave, roll, pitch, yaw).
        dof: &'static str,
        /// The rank of the selected rows of T.
        rank: usize,
        /// The number of selected DOFs.
        selected: usize,
    },
    /// Integration produced a non-finite state; the model's state was left as before the step.
    #[error("the state became non-finite during the step (component {component}); state restored")]
    Diverged {
        /// Index of the first non-finite state component.
        component: usize,
    },
}

/// `Ok` if `value` is finite, else [`PlantError::NonFinite`] naming `what`.
pub(crate) fn check_finite(value: f64, what: &'static str) -> Result<(), PlantError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PlantError::NonFinite { what })
    }
}

/// `Ok` if `value` is finite and > 0, else a typed error naming `what`.
pub(crate) fn check_positive(value: f64, what: &'static str) -> Result<(), PlantError> {
    check_finite(value, what)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(PlantError::OutOfRange {
            what,
            value,
            min: f64::MIN_POSITIVE,
            max: f64::INFINITY,
        })
    }
}

/// `Ok` if `value` is finite and ≥ 0, else a typed error naming `what`.
pub(crate) fn check_non_negative(value: f64, what: &'static str) -> Result<(), PlantError> {
    check_finite(value, what)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(PlantError::OutOfRange {
            what,
            value,
            min: 0.0,
            max: f64::INFINITY,
        })
    }
}

/// `Ok` if every entry of `values` is finite and ≥ 0, else the error of
/// [`check_non_negative`] for the first entry that is not.
pub(crate) fn check_all_non_negative<'a>(
    values: impl IntoIterator<Item = &'a f64>,
    what: &'static str,
) -> Result<(), PlantError> {
    values
        .into_iter()
        .try_for_each(|&value| check_non_negative(value, what))
}

/// `Ok` for at least one RK4 substep per sample, else [`PlantError::OutOfRange`].
pub(crate) fn check_substeps(substeps: usize) -> Result<(), PlantError> {
    if substeps == 0 {
        Err(PlantError::OutOfRange {
            what: "RK4 substeps",
            value: 0.0,
            min: 1.0,
            max: f64::INFINITY,
        })
    } else {
        Ok(())
    }
}

/// `x` if every component is finite, else [`PlantError::Diverged`] naming the first that is
/// not (the plant then keeps its state from before the step).
pub(crate) fn check_not_diverged<const N: usize>(
    x: SVector<f64, N>,
) -> Result<SVector<f64, N>, PlantError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(component) => Err(PlantError::Diverged { component }),
        None => Ok(x),
    }
}

/// `Ok` if every entry of `values` is finite, else [`PlantError::NonFinite`] naming `what`.
pub(crate) fn check_all_finite<'a>(
    values: impl IntoIterator<Item = &'a f64>,
    what: &'static str,
) -> Result<(), PlantError> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(PlantError::NonFinite { what })
    }
}

/// `Ok` if `got == expected`, else [`PlantError::Dimension`] naming `what`.
pub(crate) fn check_len(got: usize, expected: usize, what: &'static str) -> Result<(), PlantError> {
    if got == expected {
        Ok(())
    } else {
        Err(PlantError::Dimension {
            what,
            expected,
            got,
        })
    }
}

/// Wraps an error with the path of the description field it concerns; an error that already
/// names a field inside this one gets the joined path (`thrusters[2]` + `direction` =
/// `thrusters[2].direction`).
pub(crate) fn in_field(field: impl Into<String>) -> impl FnOnce(PlantError) -> PlantError {
    let field = field.into();
    move |source| match source {
        PlantError::InField {
            field: inner,
            source,
        } => PlantError::InField {
            field: format!("{field}.{inner}"),
            source,
        },
        other => PlantError::InField {
            field,
            source: Box::new(other),
        },
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::SVector;
    use proptest::prelude::*;

    use super::{PlantError, check_not_diverged};

    /// Finite values of every size (zeros, subnormals, the largest) and the non-finite ones.
    fn entry() -> impl Strategy<Value = f64> {
        prop_oneof![
            4 => -1e3..1e3,
            1 => Just(f64::MAX),
            1 => Just(-f64::MAX),
            1 => Just(-0.0),
            1 => Just(f64::MIN_POSITIVE / 4.0),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
            1 => Just(f64::NAN),
        ]
    }

    proptest! {
        /// `Ok(x)` unchanged when every entry is finite (zeros, subnormals and the largest
        /// values included), else the first non-finite component.
        #[test]
        fn divergence_check_is_the_first_non_finite_component(
            values in proptest::collection::vec(entry(), 13)
        ) {
            let x = SVector::<f64, 13>::from_column_slice(&values);
            let first = values.iter().position(|v| !v.is_finite());
            match (check_not_diverged(x), first) {
                (Ok(y), None) => prop_assert!(y.iter().zip(&values).all(|(a, b)| a.to_bits() == b.to_bits())),
                (Err(PlantError::Diverged { component }), Some(i)) => prop_assert_eq!(component, i),
                (other, expected) => prop_assert!(false, "{other:?} for first non-finite {expected:?}"),
            }
        }
    }
}
