//! Thruster configuration τ = T f and thrust allocation.
//!
//! The generalised force of m thrusters with forces f ∈ Rᵐ (N) is τ = T f, T ∈ R^{6×m}
//! (Fossen 2011, Chapter 12). The paper's ROV has m = 4 and Table 2's
//!
//! ```text
//!       f₁      f₂      f₃       f₄
//! X  [  1       1       0        0      ]
//! Y  [  0       0       0.7071  −0.7071 ]
//! Z  [  0       0       0.7071   0.7071 ]
//! K  [  0       0      −0.293    0.293  ]
//! M  [ −0.016  −0.016  −0.012   −0.012  ]
//! N  [  0.31   −0.31    0.012   −0.012  ]
//! ```
//!
//! The [`Allocator`] meets a demand on a chosen set of k ≤ m DOFs (rows T_s of T) with the
//! weighted minimum-norm solution (Fossen 2011, Chapter 12)
//!
//! ```text
//! f = W⁻¹ T_sᵀ (T_s W⁻¹ T_sᵀ)⁻¹ τ_s,   minimising fᵀ W f subject to T_s f = τ_s,
//! ```
//!
//! precomputed at construction, then clips each thruster to its limits and reports the part
//! of the demand that the clipped forces do not deliver. The default selection for the
//! paper's ROV is surge, sway, heave and yaw: a square, invertible 4×4 block of T
//! (determinant −4·0.31·0.7071² = −0.62), so f = T_s⁻¹ τ_s exactly. Demanding a zero yaw
//! moment leaves roll and pitch to fall out (a sway force makes −0.414 N·m of roll per N).

use nalgebra::{DMatrix, SMatrix, SVector, Vector6};
use serde::{Deserialize, Serialize};

use crate::PlantError;
use crate::error::{check_all_finite, check_len};

/// Table 2's thruster configuration matrix T (6×4) of the paper's ROV.
#[must_use]
// Table 2 prints 0.7071, not 1/√2: keep the paper's numbers.
#[allow(clippy::approx_constant)]
pub fn paper_rov_configuration() -> SMatrix<f64, 6, 4> {
    SMatrix::<f64, 6, 4>::from_row_slice(&[
        1.0, 1.0, 0.0, 0.0, //
        0.0, 0.0, 0.7071, -0.7071, //
        0.0, 0.0, 0.7071, 0.7071, //
        0.0, 0.0, -0.293, 0.293, //
        -0.016, -0.016, -0.012, -0.012, //
        0.31, -0.31, 0.012, -0.012,
    ])
}

/// Which of the six DOFs [surge, sway, heave, roll, pitch, yaw] an allocator must meet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofSelection {
    /// Selected DOFs in the order surge, sway, heave, roll, pitch, yaw.
    pub dofs: [bool; 6],
}

impl DofSelection {
    /// Surge, sway, heave and yaw: the paper ROV's square, invertible selection.
    pub const SURGE_SWAY_HEAVE_YAW: Self = Self {
        dofs: [true, true, true, false, false, true],
    };

    /// The number of selected DOFs.
    #[must_use]
    pub fn count(&self) -> usize {
        self.dofs.iter().filter(|s| **s).count()
    }

    /// The indices (0 = surge … 5 = yaw) of the selected DOFs, in order.
    pub fn indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.dofs
            .iter()
            .enumerate()
            .filter(|(_, s)| **s)
            .map(|(i, _)| i)
    }
}

impl Default for DofSelection {
    fn default() -> Self {
        Self::SURGE_SWAY_HEAVE_YAW
    }
}

/// The result of one allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation<const M: usize> {
    /// Thruster forces f (N), within the limits.
    pub forces_n: SVector<f64, M>,
    /// The generalised force T f they produce (all six DOFs).
    pub achieved: Vector6<f64>,
    /// Demand minus achieved on the selected DOFs (zero on the others): what saturation
    /// left unmet.
    pub unmet: Vector6<f64>,
    /// Which thrusters were clipped to a limit.
    pub saturated: [bool; M],
}

impl<const M: usize> Allocation<M> {
    /// Whether the demand on the selected DOFs was met (no thruster saturated).
    #[must_use]
    pub fn is_met(&self) -> bool {
        !self.saturated.iter().any(|s| *s)
    }
}

/// Weighted pseudo-inverse thrust allocation with per-thruster limits (see module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Allocator<const M: usize = 4> {
    configuration: SMatrix<f64, 6, M>,
    /// W⁻¹T_sᵀ(T_sW⁻¹T_sᵀ)⁻¹ placed in the selected columns; zero columns elsewhere.
    pseudo_inverse: SMatrix<f64, M, 6>,
    selection: DofSelection,
    min_force_n: SVector<f64, M>,
    max_force_n: SVector<f64, M>,
}

impl Allocator<4> {
    /// The paper ROV's allocator: Table 2's T, surge/sway/heave/yaw, equal weights, each
    /// thruster limited to ±`limit_n` (`f64::INFINITY` = the paper's unlimited mode).
    ///
    /// # Errors
    /// As [`Allocator::new`].
    pub fn paper_rov(limit_n: f64) -> Result<Self, PlantError> {
        Self::new(
            &paper_rov_configuration(),
            DofSelection::SURGE_SWAY_HEAVE_YAW,
            &SVector::repeat(1.0),
            &SVector::repeat(-limit_n),
            &SVector::repeat(limit_n),
        )
    }
}

impl<const M: usize> Allocator<M> {
    /// Builds the allocator: precomputes the weighted minimum-norm pseudo-inverse of the
    /// selected rows of `configuration` (weights `weights`, each > 0: a larger weight makes a
    /// thruster work less), with thruster limits `min_force_n ≤ f ≤ max_force_n` (N; may be
    /// infinite).
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] for non-finite T or weights, or NaN limits;
    /// [`PlantError::OutOfRange`] for a non-positive weight or a limit pair with min > max;
    /// [`PlantError::Dimension`] if more DOFs are selected than there are thrusters (or
    /// none); [`PlantError::SingularAllocation`] if the selected rows are not independent.
    pub fn new(
        configuration: &SMatrix<f64, 6, M>,
        selection: DofSelection,
        weights: &SVector<f64, M>,
        min_force_n: &SVector<f64, M>,
        max_force_n: &SVector<f64, M>,
    ) -> Result<Self, PlantError> {
        check_all_finite(configuration.iter(), "thruster configuration matrix")?;
        check_all_finite(weights.iter(), "allocation weights")?;
        if let Some(&value) = weights.iter().find(|w| **w <= 0.0) {
            return Err(PlantError::OutOfRange {
                what: "allocation weight",
                value,
                min: f64::MIN_POSITIVE,
                max: f64::INFINITY,
            });
        }
        if min_force_n
            .iter()
            .chain(max_force_n.iter())
            .any(|v| v.is_nan())
        {
            return Err(PlantError::NonFinite {
                what: "thrust limits",
            });
        }
        for (lo, hi) in min_force_n.iter().zip(max_force_n.iter()) {
            if lo > hi {
                return Err(PlantError::OutOfRange {
                    what: "lower thrust limit (N)",
                    value: *lo,
                    min: f64::NEG_INFINITY,
                    max: *hi,
                });
            }
        }
        let k = selection.count();
        if k == 0 || k > M {
            return Err(PlantError::Dimension {
                what: "selected DOFs (1 ..= number of thrusters)",
                expected: M,
                got: k,
            });
        }
        // A = T_s W^{-1/2} (k × M); f = W^{-1/2} A⁺ τ_s with A⁺ = Aᵀ(AAᵀ)⁻¹ for full row rank.
        let inv_sqrt_w: Vec<f64> = weights.iter().map(|w| 1.0 / w.sqrt()).collect();
        let rows: Vec<usize> = selection.indices().collect();
        let a = DMatrix::from_fn(k, M, |i, j| configuration[(rows[i], j)] * inv_sqrt_w[j]);
        let singular_values = a.clone().svd(false, false).singular_values;
        let max_singular_value = singular_values.max();
        let min_singular_value = singular_values.min();
        if min_singular_value.is_nan() || min_singular_value <= 1e-9 * max_singular_value {
            return Err(PlantError::SingularAllocation {
                min_singular_value,
                max_singular_value,
            });
        }
        let gram = &a * a.transpose();
        let Some(gram_inv) = gram.try_inverse() else {
            return Err(PlantError::SingularAllocation {
                min_singular_value,
                max_singular_value,
            });
        };
        let a_pinv = a.transpose() * gram_inv;
        let mut pseudo_inverse = SMatrix::<f64, M, 6>::zeros();
        for (col, &dof) in rows.iter().enumerate() {
            for j in 0..M {
                pseudo_inverse[(j, dof)] = inv_sqrt_w[j] * a_pinv[(j, col)];
            }
        }
        Ok(Self {
            configuration: *configuration,
            pseudo_inverse,
            selection,
            min_force_n: *min_force_n,
            max_force_n: *max_force_n,
        })
    }

    /// Allocates a demand τ_d (N, N·m; entries of unselected DOFs are ignored): f = P τ_d,
    /// clipped to the limits, with the achieved force and the unmet demand. Allocates no heap
    /// memory.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] if the demand is not finite.
    pub fn allocate(&self, demand: &Vector6<f64>) -> Result<Allocation<M>, PlantError> {
        check_all_finite(demand.iter(), "allocation demand")?;
        let unclipped = self.pseudo_inverse * demand;
        let mut saturated = [false; M];
        let mut forces_n = unclipped;
        for (j, f) in forces_n.iter_mut().enumerate() {
            let clipped = f.clamp(self.min_force_n[j], self.max_force_n[j]);
            saturated[j] = clipped != *f;
            *f = clipped;
        }
        let achieved = self.configuration * forces_n;
        let mut unmet = Vector6::zeros();
        for i in self.selection.indices() {
            unmet[i] = demand[i] - achieved[i];
        }
        Ok(Allocation {
            forces_n,
            achieved,
            unmet,
            saturated,
        })
    }

    /// Allocates a demand given as a slice of length 6.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] for a wrong length; otherwise as [`Allocator::allocate`].
    pub fn allocate_slice(&self, demand: &[f64]) -> Result<Allocation<M>, PlantError> {
        check_len(demand.len(), 6, "allocation demand")?;
        self.allocate(&Vector6::from_column_slice(demand))
    }

    /// The precomputed allocation matrix P (m×6, zero columns for unselected DOFs).
    #[must_use]
    pub fn allocation_matrix(&self) -> &SMatrix<f64, M, 6> {
        &self.pseudo_inverse
    }

    /// The thruster configuration matrix T.
    #[must_use]
    pub fn configuration(&self) -> &SMatrix<f64, 6, M> {
        &self.configuration
    }

    /// The DOF selection.
    #[must_use]
    pub fn selection(&self) -> DofSelection {
        self.selection
    }
}
