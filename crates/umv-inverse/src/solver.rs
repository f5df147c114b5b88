//! The inverse `u = G⁻¹(x)` by projected Newton / Gauss–Newton / Levenberg–Marquardt steps.

use crate::iteration::{self, Problem};
use crate::model::check_dim;
use crate::{InputModel, InverseError, Limits, MAX_DIM, Matrix, SolverSettings, Vector};

/// Why [`Solver::solve`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StopReason {
    /// `‖G(u) − x‖ ≤ residual_tolerance`: the target is met. Converged.
    ResidualTolerance,
    /// The projected gradient of `½‖G(u) − x‖²` vanished (relative to `gradient_tolerance`):
    /// a least-squares solution (`r > n`), a point where the limits hold the solution, or a
    /// local minimum of the residual (a singular Jacobian). Converged, with a residual that
    /// may be non-zero.
    Stationary,
    /// A step fell below `step_tolerance · √(1 + ‖u‖²)`: the iterate has settled to working
    /// precision, or no step larger than that reduces the residual (the damping, which
    /// bounds the step by `‖J_Fᵀe‖ / μ`, grew until the step was that small). Converged.
    StepTolerance,
    /// `max_iterations` steps were tried. Not converged: the best iterate found is returned.
    MaxIterations,
}

impl StopReason {
    /// Whether this stop counts as converged ([`Self::ResidualTolerance`],
    /// [`Self::Stationary`], [`Self::StepTolerance`]).
    #[must_use]
    pub fn is_converged(self) -> bool {
        matches!(
            self,
            Self::ResidualTolerance | Self::Stationary | Self::StepTolerance
        )
    }
}

/// What [`Solver::solve`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// Steps tried, accepted or rejected (each is one linear solve and at most one model
    /// evaluation).
    pub iterations: u32,
    /// `‖G(u) − x‖₂` at the returned `u`, in output units.
    pub residual_norm: f64,
    /// Whether the iteration converged (see [`StopReason::is_converged`]); `false` means
    /// the best admissible iterate is returned after [`StopReason::MaxIterations`].
    pub converged: bool,
    /// Why the iteration stopped.
    pub stop: StopReason,
}

/// Solves `G(u) = x` for the input `u` inside box limits — the U-model's control law
/// (paper Eq. 17). Holds only its settings: no heap, no scratch.
///
/// Each iteration, with residual `e = x − G(u)`, Jacobian `J = J(u)` and damping `μ ≥ 0`:
///
/// 1. **Active set.** An input at a limit whose descent direction `(Jᵀe)_i` points out of
///    the box is held there (Bertsekas 1982); the step uses the other, free columns `J_F`
///    (`r × m`).
/// 2. **Step** `Δ = J_F⁺ e`, the Newton step of Eq. 17 generalised to any shape:
///    - `μ = 0`, `r = m`: Newton, `J_F Δ = e` (LU with partial pivoting);
///    - `μ = 0`, `r > m`: Gauss–Newton least squares, `J_FᵀJ_F Δ = J_Fᵀe` (the paper's
///      2-input 3-output case, Eq. 12);
///    - `μ = 0`, `r < m`: minimum norm, `Δ = J_Fᵀ (J_F J_Fᵀ)⁻¹ e`;
///    - `μ > 0`: Levenberg–Marquardt, `Δ = (J_FᵀJ_F + μI)⁻¹ J_Fᵀe = J_Fᵀ (J_F J_Fᵀ + μI)⁻¹ e`
///      (Cholesky on the smaller of the two).
/// 3. **Projection and acceptance.** `u' = clamp(u + Δ, u_min, u_max)` is accepted only if
///    it reduces the residual, `‖x − G(u')‖ < ‖e‖` (evaluated as a difference of squares),
///    or, when the change is at round-off level, if it reduces the free gradient.
/// 4. **Damping.** A rejected step, or a numerically singular undamped factorisation,
///    switches damping on at `μ = damping_initial · s` (`s = max_i ‖J_{:,i}‖²`, the largest
///    diagonal entry of `J_FᵀJ_F`; Madsen, Nielsen and Tingleff 2004) or multiplies it by
///    `damping_increase`; an accepted step multiplies it by `damping_decrease`, and below
///    `damping_min · s` it returns to 0.
///
/// Well-conditioned problems therefore take undamped steps and converge quadratically; the
/// returned `u` is always the best admissible iterate seen (to round-off). The iteration runs
/// at the problem's exact size: one dispatch on `(r, n)` picks code where every vector and
/// matrix is a fixed-size nalgebra type of that size.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Solver {
    settings: SolverSettings,
}

impl Solver {
    /// A solver with validated settings.
    ///
    /// # Errors
    ///
    /// [`InverseError::OutOfRange`] from [`SolverSettings::validate`].
    pub fn new(settings: SolverSettings) -> Result<Self, InverseError> {
        settings.validate()?;
        Ok(Self { settings })
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// Solves `G(u) = target` from `warm_start` (the previous control, as the paper), every
    /// iterate projected into `limits`.
    ///
    /// Only the leading `r` entries of `target` and `n` of `warm_start` are read; the
    /// returned `u` has zeros beyond `n`. Non-convergence is not an error: the best
    /// admissible iterate is returned with a report that says why the iteration stopped.
    ///
    /// # Errors
    ///
    /// - [`InverseError::DimensionOutOfRange`] if the model's `r` or `n` is not in
    ///   `1..=MAX_DIM`;
    /// - [`InverseError::Dimension`] if `limits.dim() ≠ n`;
    /// - [`InverseError::NonFiniteVector`] for a non-finite target or warm start entry, or a
    ///   non-finite model value `G(u₀)` at the (projected) warm start;
    /// - [`InverseError::NonFiniteMatrix`] for a non-finite Jacobian entry at the warm start.
    ///
    /// Non-finite model values at later trial points are not errors: those steps are
    /// rejected and damped.
    pub fn solve<M: InputModel + ?Sized>(
        &self,
        model: &M,
        target: &Vector,
        warm_start: &Vector,
        limits: &Limits,
    ) -> Result<(Vector, SolveReport), InverseError> {
        self.solve_within(
            model,
            target,
            warm_start,
            limits,
            self.settings.max_iterations,
        )
    }

    /// [`Solver::solve`] with at most `max_iterations` steps (and never more than the
    /// settings' `max_iterations`): for a caller sharing a per-sample budget between several
    /// solves. With `max_iterations = 0` it evaluates the warm start only, and stops there
    /// with [`StopReason::MaxIterations`] unless that already meets a tolerance.
    ///
    /// # Errors
    ///
    /// As [`Solver::solve`].
    pub fn solve_within<M: InputModel + ?Sized>(
        &self,
        model: &M,
        target: &Vector,
        warm_start: &Vector,
        limits: &Limits,
        max_iterations: u32,
    ) -> Result<(Vector, SolveReport), InverseError> {
        let r = model.output_dim();
        let n = model.input_dim();
        check_dim("model output dimension r", r)?;
        check_dim("model input dimension n", n)?;
        if limits.dim() != n {
            return Err(InverseError::Dimension {
                what: "limits",
                expected: n,
                got: limits.dim(),
            });
        }
        check_finite("target x", target, r)?;
        check_finite("warm start u", warm_start, n)?;
        let problem = Problem {
            model: &Dyn(model),
            polynomial: model.as_polynomial(),
            target,
            warm_start,
            limits,
            settings: &self.settings,
            max_iterations: max_iterations.min(self.settings.max_iterations),
        };
        match n {
            1 => solve_with_inputs::<1>(r, &problem),
            2 => solve_with_inputs::<2>(r, &problem),
            3 => solve_with_inputs::<3>(r, &problem),
            4 => solve_with_inputs::<4>(r, &problem),
            5 => solve_with_inputs::<5>(r, &problem),
            _ => solve_with_inputs::<MAX_DIM>(r, &problem),
        }
    }
}

/// The dispatch on `r` for `n = N` inputs.
fn solve_with_inputs<const N: usize>(
    r: usize,
    problem: &Problem<'_>,
) -> Result<(Vector, SolveReport), InverseError> {
    match r {
        1 => iteration::solve::<1, N>(problem),
        2 => iteration::solve::<2, N>(problem),
        3 => iteration::solve::<3, N>(problem),
        4 => iteration::solve::<4, N>(problem),
        5 => iteration::solve::<5, N>(problem),
        _ => iteration::solve::<MAX_DIM, N>(problem),
    }
}

// The dispatch above covers dimensions 1..=MAX_DIM (checked before it).
const _: () = assert!(MAX_DIM == 6);

/// `&M` for a possibly unsized model, as a sized type that coerces to `&dyn InputModel`.
struct Dyn<'a, M: ?Sized>(&'a M);

impl<M: InputModel + ?Sized> InputModel for Dyn<'_, M> {
    fn output_dim(&self) -> usize {
        self.0.output_dim()
    }

    fn input_dim(&self) -> usize {
        self.0.input_dim()
    }

    fn value(&self, u: &Vector, value: &mut Vector) {
        self.0.value(u, value);
    }

    fn value_and_jacobian(&self, u: &Vector, value: &mut Vector, jacobian: &mut Matrix) {
        self.0.value_and_jacobian(u, value, jacobian);
    }

    fn as_polynomial(&self) -> Option<&crate::PolynomialModel> {
        self.0.as_polynomial()
    }
}

/// Checks that the leading `len` entries are finite.
fn check_finite(what: &'static str, v: &Vector, len: usize) -> Result<(), InverseError> {
    let leading = v.as_slice().get(..len).unwrap_or(&[]);
    match leading.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((index, &value)) => Err(InverseError::NonFiniteVector { what, index, value }),
        None => Ok(()),
    }
}
