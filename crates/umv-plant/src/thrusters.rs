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
//! f = P τ_s,  P = W⁻¹ T_sᵀ (T_s W⁻¹ T_sᵀ)⁻¹,   minimising fᵀ W f subject to T_s f = τ_s,
//! ```
//!
//! precomputed at construction. When that f leaves a thruster's limits it redistributes:
//! it solves the bounded least-squares problem
//!
//! ```text
//! minimise ‖D (T_s f − τ_s)‖²  subject to  f_min ≤ f ≤ f_max,
//! D = diag(c_max / c_i),  c_i = Σ_j |T_ij| max(|f_min,j|, |f_max,j|)
//! ```
//!
//! in which each DOF's unmet demand counts as a fraction of what that DOF can deliver at
//! most (c_i: N for a force, N·m for a moment), so the answer does not depend on the units
//! (without D, a yaw moment in N·m weighs as much as a surge force in N, and a saturated
//! surge on the paper's ROV is paid for almost entirely in yaw: 0.31 m of lever makes a
//! newton-metre cheap). D changes nothing while the demand is feasible (the residual is
//! then zero in any metric), and c_max / c_i is capped at 10⁸.
//!
//! by a primal active set (Lawson and Hanson 1974, Chapter 23; Stark and Parker 1995):
//! saturated thrusters are held at their limit, the free ones re-solved for the rest
//! of the demand by the weighted minimum-norm least-squares map, stepping only as far as the
//! next limit, and a held thruster is released when the gradient T_sᵀ(T_s f − τ_s) pulls it
//! back inside. So a demand that some forces within the limits can produce is met, and an
//! infeasible one leaves the least unmet demand it can; what is left is reported. The
//! iteration count is bounded (4m + 6 active-set changes) and every iterate stays within the
//! limits. The free set's map is one of at most 2ᵐ; for m ≤ [`MAX_TABULATED_THRUSTERS`] all of
//! them are tabulated whenever the plan changes, so an iteration costs one 6-column product
//! instead of a 6 × 6 symmetric eigendecomposition.
//!
//! A weak or dead thruster can be declared ([`Allocator::set_thruster_efficiency`]): the
//! allocator then plans with T diag(e). Infinite limits stand for the largest force whose
//! generalised force stays representable (2⁹⁶⁰ divided by the largest row sum of |T|,
//! ≈ 10²⁸⁸ N), so the forces, T f and the unmet demand are finite for every finite demand.
//!
//! The default selection for the paper's ROV is surge, sway, heave and yaw: a square,
//! invertible 4×4 block of T (determinant −4·0.31·0.7071² = −0.62), so f = T_s⁻¹ τ_s exactly
//! while no thruster saturates. Demanding a zero yaw moment leaves roll and pitch to fall
//! out (a sway force makes −0.414 N·m of roll per N).

use nalgebra::{DMatrix, Matrix6, SMatrix, SVector, SymmetricEigen, Vector6};
use serde::{Deserialize, Serialize};

use crate::PlantError;
use crate::error::{check_all_finite, check_len};
use crate::thruster_faults::{check_efficiency, check_thruster_index};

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
    /// The generalised force T diag(e) f they produce (all six DOFs; e = the declared
    /// efficiencies).
    pub achieved: Vector6<f64>,
    /// Demand minus achieved on the selected DOFs (zero on the others): what the limits
    /// left unmet.
    pub unmet: Vector6<f64>,
    /// Which thrusters the allocator held at a limit.
    pub saturated: [bool; M],
}

impl<const M: usize> Allocation<M> {
    /// Whether the demand on the selected DOFs was met: every unmet entry is within
    /// 10⁻⁹·max(1, |demand|) of zero. Thrusters may be at a limit while the others make up
    /// for them.
    #[must_use]
    pub fn is_met(&self) -> bool {
        self.unmet
            .iter()
            .zip(self.achieved.iter())
            .all(|(u, a)| u.abs() <= MET_TOLERANCE * (a + u).abs().max(1.0))
    }
}

/// Relative tolerance of [`Allocation::is_met`].
const MET_TOLERANCE: f64 = 1e-9;

/// Smallest singular value, relative to the largest, of the weighted selected rows of T for
/// a direction to count as producible (below it the direction is treated as missing).
pub const RANK_TOLERANCE: f64 = 1e-6;

/// Demands above this magnitude (2⁵⁰⁰) are solved scaled by [`HUGE_DEMAND_SCALE`], so that
/// no intermediate product overflows.
const HUGE_DEMAND: f64 = power_of_two(500);
/// 2⁻⁶⁰⁰: a power of two, so the scaling is exact.
const HUGE_DEMAND_SCALE: f64 = power_of_two(-600);
/// 2⁹⁶⁰: with every force at most this divided by the largest row sum of |T|, every entry of
/// T f stays below 2⁹⁶⁰ and demand − T f is finite for every finite demand.
const REPRESENTABLE_GENERALISED_FORCE: f64 = power_of_two(960);

/// 2ⁿ for a normal exponent n (−1022 ≤ n ≤ 1023), exactly.
const fn power_of_two(n: i64) -> f64 {
    // The biased exponent 1023 + n lies in 1 ..= 2046 for the exponents used here.
    #[allow(clippy::cast_sign_loss)]
    f64::from_bits(((1023 + n) as u64) << 52)
}

/// Which limit an allocator holds a thruster at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Held {
    Lower,
    Upper,
}

/// Weighted pseudo-inverse thrust allocation with per-thruster limits and redistribution
/// (see module docs). Allocates no heap memory after construction.
#[derive(Debug, Clone, PartialEq)]
pub struct Allocator<const M: usize = 4> {
    configuration: SMatrix<f64, 6, M>,
    /// T diag(e): the configuration with the declared thruster efficiencies.
    effective: SMatrix<f64, 6, M>,
    /// D T diag(e) on the selected rows (D of the module docs); zero rows for the DOFs not
    /// selected.
    selected: SMatrix<f64, 6, M>,
    /// The diagonal of D: c_max / c_i on the selected DOFs (at most
    /// [`MAX_DOF_WEIGHT_RATIO`]), 0 elsewhere.
    dof_weights: Vector6<f64>,
    /// P = W⁻¹A_sᵀ(A_sW⁻¹A_sᵀ)⁺ for A_s = `selected`, all thrusters free.
    pseudo_inverse: SMatrix<f64, M, 6>,
    /// P for healthy thrusters, W⁻¹T_sᵀ(T_sW⁻¹T_sᵀ)⁻¹ by the explicit inverse of the
    /// full-rank Gram matrix, kept so that healthy allocations are exactly those of that
    /// formula.
    nominal_pseudo_inverse: SMatrix<f64, M, 6>,
    selection: DofSelection,
    inverse_weights: SVector<f64, M>,
    efficiency: SVector<f64, M>,
    /// The limits as given.
    min_force_n: SVector<f64, M>,
    max_force_n: SVector<f64, M>,
    /// The limits used: as given, but at most the representable bound in magnitude.
    lower_n: SVector<f64, M>,
    upper_n: SVector<f64, M>,
    /// The active set's solution map of every set of free thrusters,
    /// [`weighted_pseudo_inverse`] of `selected` restricted to them, indexed by the set's
    /// bits (bit j: thruster j free); tabulated when the plan changes (construction and
    /// [`Allocator::set_thruster_efficiency`]) for at most [`MAX_TABULATED_THRUSTERS`]
    /// thrusters, empty (computed per iteration) for more.
    free_set_maps: Vec<SMatrix<f64, M, 6>>,
}

/// The most thrusters for which an [`Allocator`] tabulates the solution map of every set of
/// free thrusters: 2⁸ = 256 maps of 8 × 6 entries (96 kB).
pub const MAX_TABULATED_THRUSTERS: usize = 8;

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
    /// Builds the allocator for the thruster configuration T (`configuration`), the DOFs to
    /// meet, positive weights W (a larger weight makes a thruster work less) and limits
    /// `min_force_n ≤ f ≤ max_force_n` (N; may be infinite). Precomputes the weighted
    /// minimum-norm pseudo-inverse of the selected rows.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] for non-finite T or weights, or NaN limits;
    /// [`PlantError::OutOfRange`] for a non-positive weight or a limit pair with min > max;
    /// [`PlantError::Dimension`] if more DOFs are selected than there are thrusters (or
    /// none); [`PlantError::SingularAllocation`] if the selected rows are not independent
    /// (smallest singular value of T_s W^(−1/2) at most [`RANK_TOLERANCE`] times the largest).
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
        // A = T_s W^(−1/2) (k × M); P = W^(−1/2) A⁺ with A⁺ = Aᵀ(AAᵀ)⁻¹ for full row rank.
        let inv_sqrt_w: Vec<f64> = weights.iter().map(|w| 1.0 / w.sqrt()).collect();
        let rows: Vec<usize> = selection.indices().collect();
        let a = DMatrix::from_fn(k, M, |i, j| configuration[(rows[i], j)] * inv_sqrt_w[j]);
        let (min_singular_value, max_singular_value) = singular_value_range(a.clone());
        let singular = PlantError::SingularAllocation {
            min_singular_value,
            max_singular_value,
        };
        if min_singular_value.is_nan() || min_singular_value <= RANK_TOLERANCE * max_singular_value
        {
            return Err(singular);
        }
        let Some(gram_inv) = (&a * a.transpose()).try_inverse() else {
            return Err(singular);
        };
        let a_pinv = a.transpose() * gram_inv;
        let mut nominal_pseudo_inverse = SMatrix::<f64, M, 6>::zeros();
        for (col, &dof) in rows.iter().enumerate() {
            for j in 0..M {
                nominal_pseudo_inverse[(j, dof)] = inv_sqrt_w[j] * a_pinv[(j, col)];
            }
        }
        let largest_row_sum = (0..6)
            .map(|i| configuration.row(i).abs().sum())
            .fold(0.0, f64::max);
        let bound = REPRESENTABLE_GENERALISED_FORCE / largest_row_sum.max(1.0);
        let (lower_n, upper_n) = (
            min_force_n.map(|v| v.max(-bound)),
            max_force_n.map(|v| v.min(bound)),
        );
        let dof_weights = dof_weights(configuration, selection, &lower_n, &upper_n);
        let mut allocator = Self {
            configuration: *configuration,
            effective: *configuration,
            selected: SMatrix::zeros(),
            dof_weights,
            pseudo_inverse: nominal_pseudo_inverse,
            nominal_pseudo_inverse,
            selection,
            inverse_weights: weights.map(|w| 1.0 / w),
            efficiency: SVector::repeat(1.0),
            min_force_n: *min_force_n,
            max_force_n: *max_force_n,
            lower_n,
            upper_n,
            free_set_maps: Vec::new(),
        };
        allocator.update_efficiency();
        Ok(allocator)
    }

    /// Declares thruster `thruster`'s efficiency e ∈ [0, 1] (1 = healthy, 0 = dead): the
    /// allocator then plans with T diag(e), so the other thrusters make up for a weak or
    /// dead one. Allocates no heap memory, but recomputes the plan: P and the 2ᵐ free-set
    /// maps of the active set (for m = 8, 256 small eigendecompositions, about 1.7 M
    /// instructions), so it is meant for declaring a fault, not for every sample.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] for a thruster index out of range; [`PlantError::NonFinite`]
    /// / [`PlantError::OutOfRange`] for an efficiency outside [0, 1]. On error nothing
    /// changes.
    pub fn set_thruster_efficiency(
        &mut self,
        thruster: usize,
        efficiency: f64,
    ) -> Result<(), PlantError> {
        check_thruster_index(thruster, M)?;
        check_efficiency(efficiency)?;
        self.efficiency[thruster] = efficiency;
        self.update_efficiency();
        Ok(())
    }

    /// The declared thruster efficiencies.
    #[must_use]
    pub fn thruster_efficiency(&self) -> &SVector<f64, M> {
        &self.efficiency
    }

    /// Whether no thruster is declared weak or dead: P is then the closed formula.
    fn is_healthy(&self) -> bool {
        self.efficiency.iter().all(|e| *e == 1.0)
    }

    fn update_efficiency(&mut self) {
        let mut effective = self.configuration;
        for (j, e) in self.efficiency.iter().enumerate() {
            effective.column_mut(j).scale_mut(*e);
        }
        let mut selected = SMatrix::<f64, 6, M>::zeros();
        for i in self.selection.indices() {
            selected.set_row(i, &(effective.row(i) * self.dof_weights[i]));
        }
        self.effective = effective;
        self.selected = selected;
        if M <= MAX_TABULATED_THRUSTERS {
            // Sized once (at construction); later plans overwrite the maps in place.
            self.free_set_maps.resize(1 << M, SMatrix::zeros());
            for (set, map) in self.free_set_maps.iter_mut().enumerate() {
                let free = core::array::from_fn(|j| (set >> j) & 1 == 1);
                *map = weighted_pseudo_inverse(&selected, &self.inverse_weights, &free);
            }
        }
        self.pseudo_inverse = if self.is_healthy() {
            self.nominal_pseudo_inverse
        } else {
            // The weighted minimum-norm solution map of D T_s f = D τ_s, applied to D τ_s
            // (below): the map of T_s f = τ_s, which does not depend on D.
            let mut p = weighted_pseudo_inverse(&selected, &self.inverse_weights, &[true; M]);
            for i in self.selection.indices() {
                p.column_mut(i).scale_mut(self.dof_weights[i]);
            }
            // The unselected DOFs' columns are zero up to rounding in the eigenvectors: make
            // them exactly zero, as documented.
            for i in (0..6).filter(|&i| !self.selection.dofs[i]) {
                p.column_mut(i).fill(0.0);
            }
            p
        };
    }

    /// Allocates a demand τ_d (N, N·m; entries of unselected DOFs are ignored) and reports
    /// the achieved force and the unmet demand. Allocates no heap memory; the forces are
    /// finite and within the limits for every finite demand.
    ///
    /// First f = P τ_d; if a thruster exceeds a limit, bounded least squares by an active
    /// set (see module docs): held thrusters stay at their limit while the free ones are
    /// re-solved for the rest of the demand.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] if the demand is not finite.
    pub fn allocate(&self, demand: &Vector6<f64>) -> Result<Allocation<M>, PlantError> {
        check_all_finite(demand.iter(), "allocation demand")?;
        let mut b = Vector6::zeros();
        for i in self.selection.indices() {
            b[i] = demand[i];
        }
        let scale = if b.amax() > HUGE_DEMAND {
            HUGE_DEMAND_SCALE
        } else {
            1.0
        };
        let (scaled_forces, held) = self.solve(&(b * scale), scale);
        let mut forces_n = scaled_forces / scale;
        for (j, f) in forces_n.iter_mut().enumerate() {
            *f = f.clamp(self.lower_n[j], self.upper_n[j]);
        }
        let achieved = self.effective * forces_n;
        let mut unmet = Vector6::zeros();
        for i in self.selection.indices() {
            unmet[i] = demand[i] - achieved[i];
        }
        Ok(Allocation {
            forces_n,
            achieved,
            unmet,
            saturated: held.map(|h| h.is_some()),
        })
    }

    /// Bounded least squares min ‖D (A_s f − b)‖ over lower ≤ f ≤ upper (all scaled by
    /// `scale`), by a primal active set from the clipped pseudo-inverse solution.
    fn solve(&self, b: &Vector6<f64>, scale: f64) -> (SVector<f64, M>, [Option<Held>; M]) {
        let lower = self.lower_n * scale;
        let upper = self.upper_n * scale;
        let mut f = self.pseudo_inverse * b;
        if !self.is_healthy() {
            // A faulted set's P comes from the eigen-decomposition of its Gram matrix, which
            // is accurate to about cond(A_s)²·ε: with dead thrusters A_s can be ill-conditioned
            // enough that τ − A_s P τ is far above rounding (10⁻⁷ N seen). One step of
            // iterative refinement brings it there. (The healthy P is the closed formula,
            // kept bit for bit.)
            f += self.pseudo_inverse * (b - self.effective * f);
        }
        // From here on in the metric of D: rows D A_s (`selected`) and D b.
        let b = &b.component_mul(&self.dof_weights);
        let mut held = [None; M];
        for j in 0..M {
            if f[j] > upper[j] {
                f[j] = upper[j];
                held[j] = Some(Held::Upper);
            } else if f[j] < lower[j] {
                f[j] = lower[j];
                held[j] = Some(Held::Lower);
            }
        }
        if held.iter().all(Option::is_none) {
            return (f, held);
        }
        let column_norms = SVector::<f64, M>::from_fn(|j, _| self.selected.column(j).norm());
        for _ in 0..4 * M + 6 {
            let free = held.map(|h| h.is_none());
            let mut residual = *b;
            for j in (0..M).filter(|&j| !free[j]) {
                residual -= self.selected.column(j) * f[j];
            }
            let target = self.free_set_map(&free) * residual;
            // Move the free thrusters towards their target, stopping at the first limit.
            let mut step = 1.0;
            let mut blocking = None;
            for j in (0..M).filter(|&j| free[j]) {
                let d = target[j] - f[j];
                let (bound, side) = if d > 0.0 {
                    (upper[j], Held::Upper)
                } else {
                    (lower[j], Held::Lower)
                };
                if (d > 0.0 && target[j] > bound) || (d < 0.0 && target[j] < bound) {
                    let s = (bound - f[j]) / d;
                    if s < step {
                        step = s;
                        blocking = Some((j, bound, side));
                    }
                }
            }
            for j in (0..M).filter(|&j| free[j]) {
                f[j] += step * (target[j] - f[j]);
            }
            if let Some((j, bound, side)) = blocking {
                f[j] = bound;
                held[j] = Some(side);
                continue;
            }
            // Optimal on the free set: release the held thruster whose limit hurts most
            // (the gradient Aᵀ(A f − b) points into the box), if any.
            let error = self.selected * f - b;
            let gradient = self.selected.tr_mul(&error);
            // The scale of the gradient's rounding: |b| + |A f|.
            let size = b.amax() + (error + b).amax();
            let mut release = None;
            let mut worst = 0.0;
            for j in 0..M {
                let pull = match held[j] {
                    Some(Held::Upper) => gradient[j],
                    Some(Held::Lower) => -gradient[j],
                    None => continue,
                };
                if pull > 1e-10 * column_norms[j] * size && pull > worst {
                    worst = pull;
                    release = Some(j);
                }
            }
            match release {
                Some(j) => held[j] = None,
                None => break,
            }
        }
        (f, held)
    }

    /// The weighted minimum-norm least-squares map of the `free` thrusters (zero rows for
    /// the others): from the table when there is one, otherwise computed.
    fn free_set_map(&self, free: &[bool; M]) -> SMatrix<f64, M, 6> {
        if self.free_set_maps.is_empty() {
            return weighted_pseudo_inverse(&self.selected, &self.inverse_weights, free);
        }
        let set = free
            .iter()
            .enumerate()
            .fold(0, |set, (j, &is_free)| set | (usize::from(is_free) << j));
        self.free_set_maps[set]
    }

    /// Allocates a demand given as a slice of length 6.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] for a wrong length; otherwise as [`Allocator::allocate`].
    pub fn allocate_slice(&self, demand: &[f64]) -> Result<Allocation<M>, PlantError> {
        check_len(demand.len(), 6, "allocation demand")?;
        self.allocate(&Vector6::from_column_slice(demand))
    }

    /// The precomputed allocation matrix P (m×6, zero columns for unselected DOFs), for the
    /// declared efficiencies.
    #[must_use]
    pub fn allocation_matrix(&self) -> &SMatrix<f64, M, 6> {
        &self.pseudo_inverse
    }

    /// The thruster configuration matrix T (without efficiencies).
    #[must_use]
    pub fn configuration(&self) -> &SMatrix<f64, 6, M> {
        &self.configuration
    }

    /// The DOF selection.
    #[must_use]
    pub fn selection(&self) -> DofSelection {
        self.selection
    }

    /// The thrust limits (N) as given: (lower, upper).
    #[must_use]
    pub fn limits_n(&self) -> (&SVector<f64, M>, &SVector<f64, M>) {
        (&self.min_force_n, &self.max_force_n)
    }
}

/// The largest ratio c_max / c_i of the DOF weights D (module docs).
pub const MAX_DOF_WEIGHT_RATIO: f64 = 1e8;

/// The diagonal of D (module docs): c_max / c_i on the selected DOFs, where c_i is the
/// largest |τ_i| the thrusters can make within the (representable) limits, capped at
/// [`MAX_DOF_WEIGHT_RATIO`]; zero on the others.
fn dof_weights<const M: usize>(
    configuration: &SMatrix<f64, 6, M>,
    selection: DofSelection,
    lower_n: &SVector<f64, M>,
    upper_n: &SVector<f64, M>,
) -> Vector6<f64> {
    let reach = SVector::<f64, M>::from_fn(|j, _| lower_n[j].abs().max(upper_n[j].abs()));
    let capability = Vector6::from_fn(|i, _| {
        (0..M)
            .map(|j| configuration[(i, j)].abs() * reach[j])
            .sum::<f64>()
    });
    let largest = selection
        .indices()
        .map(|i| capability[i])
        .fold(0.0, f64::max);
    let mut weights = Vector6::zeros();
    for i in selection.indices() {
        weights[i] = if capability[i] > 0.0 && largest > 0.0 {
            (largest / capability[i]).min(MAX_DOF_WEIGHT_RATIO)
        } else {
            1.0
        };
    }
    weights
}

/// The smallest and largest singular values of `a` (construction-time rank checks;
/// allocates).
pub(crate) fn singular_value_range(a: DMatrix<f64>) -> (f64, f64) {
    let singular_values = a.svd(false, false).singular_values;
    (singular_values.min(), singular_values.max())
}

/// P = W⁻¹Aᵀ(A W⁻¹Aᵀ)⁺ restricted to the `free` thrusters (zero rows for the others): the
/// weighted minimum-norm least-squares solution map of A f = b. `selected` holds the selected
/// rows of T (zero rows elsewhere), so the pseudo-inverse of the 6×6 Gram matrix drops the
/// unselected DOFs and any direction the free thrusters cannot produce (eigenvalues at most
/// [`RANK_TOLERANCE`]² times the largest). Stack only.
fn weighted_pseudo_inverse<const M: usize>(
    selected: &SMatrix<f64, 6, M>,
    inverse_weights: &SVector<f64, M>,
    free: &[bool; M],
) -> SMatrix<f64, M, 6> {
    let mut a = SMatrix::<f64, 6, M>::zeros();
    let mut a_weighted = SMatrix::<f64, 6, M>::zeros();
    for j in (0..M).filter(|&j| free[j]) {
        a.set_column(j, &selected.column(j));
        a_weighted.set_column(j, &(selected.column(j) * inverse_weights[j]));
    }
    let gram = a_weighted * a.transpose();
    let eigen = SymmetricEigen::new((gram + gram.transpose()) * 0.5);
    let largest = eigen.eigenvalues.amax();
    let mut gram_pinv = Matrix6::zeros();
    for (i, &lambda) in eigen.eigenvalues.iter().enumerate() {
        if lambda > RANK_TOLERANCE * RANK_TOLERANCE * largest {
            let v = eigen.eigenvectors.column(i);
            gram_pinv += v * v.transpose() / lambda;
        }
    }
    a_weighted.transpose() * gram_pinv
}
