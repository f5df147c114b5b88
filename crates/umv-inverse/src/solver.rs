//! The inverse `u = G⁻¹(x)` by projected Newton / Gauss–Newton / Levenberg–Marquardt steps.

use num_traits::Float;

use crate::dense::{solve_square, solve_symmetric_positive};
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
    /// An undamped step fell below `step_tolerance · (1 + ‖u‖)`: the iterate has settled to
    /// working precision. Converged.
    StepTolerance,
    /// The damping `λ` exceeded `damping_max` without a step that reduces the residual. Not
    /// converged: the best iterate found is returned.
    DampingLimit,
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
    /// the best admissible iterate is returned after [`StopReason::DampingLimit`] or
    /// [`StopReason::MaxIterations`].
    pub converged: bool,
    /// Why the iteration stopped.
    pub stop: StopReason,
}

/// Solves `G(u) = x` for the input `u` inside box limits — the U-model's control law
/// (paper Eq. 17). Holds only its settings: no heap, no scratch.
///
/// Each iteration, with residual `e = x − G(u)`, Jacobian `J = J(u)` and `λ` the current
/// relative damping:
///
/// 1. **Active set.** An input at a limit whose descent direction `(Jᵀe)_i` points out of
///    the box is held there; the step uses the other, free columns `J_F` (`r × m`).
/// 2. **Step** `Δ = J_F⁺ e`, the Newton step of Eq. 17 generalised to any shape:
///    - `λ = 0`, `r = m`: Newton, `J_F Δ = e` (LU with partial pivoting);
///    - `λ = 0`, `r > m`: Gauss–Newton least squares, `J_FᵀJ_F Δ = J_Fᵀe` (the paper's
///      2-input 3-output case, Eq. 12);
///    - `λ = 0`, `r < m`: minimum norm, `Δ = J_Fᵀ (J_F J_Fᵀ)⁻¹ e`;
///    - `λ > 0`: Levenberg–Marquardt, `Δ = (J_FᵀJ_F + λsI)⁻¹ J_Fᵀe = J_Fᵀ (J_F J_Fᵀ + λsI)⁻¹ e`
///      (Cholesky on the smaller of the two), `s = ‖J_F‖_F² / min(r, m)`.
/// 3. **Projection.** `u' = clamp(u + Δ, u_min, u_max)`; `u'` is accepted only if
///    `‖x − G(u')‖ < ‖e‖`, and `λ` shrinks (to 0 below `damping_min`); otherwise `λ` grows.
///    A singular undamped factorisation also switches damping on.
///
/// Well-conditioned problems therefore take undamped steps and converge quadratically; the
/// returned `u` is always the best admissible iterate seen.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Solver {
    settings: SolverSettings,
}

impl Solver {
    /// A solver with validated settings.
    ///
    /// # Errors
    ///
    /// [`InverseError::InvalidSetting`] from [`SolverSettings::validate`].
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
    /// - [`InverseError::DimensionMismatch`] if `limits.dim() ≠ n`;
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
        let r = model.output_dim();
        let n = model.input_dim();
        check_dim("model output dimension r", r)?;
        check_dim("model input dimension n", n)?;
        if limits.dim() != n {
            return Err(InverseError::DimensionMismatch {
                what: "limits",
                expected: n,
                got: limits.dim(),
            });
        }
        check_finite("target x", target, r)?;
        check_finite("warm start u", warm_start, n)?;

        let settings = &self.settings;
        let mut u = *warm_start;
        limits.project(&mut u);
        let mut current = evaluate(model, &u, target, r, n)?;
        let mut damping = 0.0;
        let mut iterations = 0_u32;
        let stop = loop {
            if current.residual_norm <= settings.residual_tolerance {
                break StopReason::ResidualTolerance;
            }
            let descent = current.jacobian.tr_mul(&current.residual);
            let free = free_inputs(&u, &descent, limits, n);
            let (gradient_norm, jacobian_norm) = free_norms(&descent, &current.jacobian, &free, n);
            if gradient_norm <= settings.gradient_tolerance * jacobian_norm * current.residual_norm
            {
                break StopReason::Stationary;
            }
            if iterations >= settings.max_iterations {
                break StopReason::MaxIterations;
            }
            iterations += 1;

            let step = step(
                &current,
                r,
                n,
                &free,
                damping,
                settings.singular_pivot_ratio,
            );
            if let Some(step) = step {
                if damping == 0.0 && step.norm() <= settings.step_tolerance * (1.0 + u.norm()) {
                    break StopReason::StepTolerance;
                }
                let mut trial = u + step;
                limits.project(&mut trial);
                let candidate = is_finite(&trial, n)
                    .then(|| evaluate(model, &trial, target, r, n).ok())
                    .flatten()
                    .filter(|candidate| candidate.residual_norm < current.residual_norm);
                if let Some(candidate) = candidate {
                    u = trial;
                    current = candidate;
                    damping = lower_damping(damping, settings);
                    continue;
                }
            }
            // A singular undamped factorisation, or a step that did not reduce the residual.
            damping = raise_damping(damping, settings);
            if damping > settings.damping_max {
                break StopReason::DampingLimit;
            }
        };
        Ok((
            u,
            SolveReport {
                iterations,
                residual_norm: current.residual_norm,
                converged: stop.is_converged(),
                stop,
            },
        ))
    }
}

/// The model at one admissible point.
struct Evaluation {
    /// `e = x − G(u)`, zero beyond `r`.
    residual: Vector,
    /// `‖e‖₂`.
    residual_norm: f64,
    /// `J(u)`, zero outside the leading `r × n` block.
    jacobian: Matrix,
}

/// Evaluates the model at `u` and checks that everything the solver uses is finite.
fn evaluate<M: InputModel + ?Sized>(
    model: &M,
    u: &Vector,
    target: &Vector,
    r: usize,
    n: usize,
) -> Result<Evaluation, InverseError> {
    let mut value = Vector::zeros();
    let mut jacobian = Matrix::zeros();
    model.value_and_jacobian(u, &mut value, &mut jacobian);
    check_finite("model value G(u)", &value, r)?;
    for col in 0..MAX_DIM {
        for row in 0..MAX_DIM {
            if row < r && col < n {
                let entry = jacobian[(row, col)];
                if !entry.is_finite() {
                    return Err(InverseError::NonFiniteMatrix {
                        what: "model Jacobian J(u)",
                        row,
                        col,
                        value: entry,
                    });
                }
            } else {
                jacobian[(row, col)] = 0.0;
            }
        }
    }
    let residual = Vector::from_fn(|i, _| if i < r { target[i] - value[i] } else { 0.0 });
    check_finite("residual x − G(u)", &residual, r)?;
    let residual_norm = residual.norm();
    if !residual_norm.is_finite() {
        return Err(InverseError::NonFiniteVector {
            what: "residual norm ‖x − G(u)‖ (overflow)",
            index: 0,
            value: residual_norm,
        });
    }
    Ok(Evaluation {
        residual,
        residual_norm,
        jacobian,
    })
}

/// Inputs free to move: not at a limit that the descent direction `Jᵀe` points out of.
fn free_inputs(u: &Vector, descent: &Vector, limits: &Limits, n: usize) -> [bool; MAX_DIM] {
    let (lower, upper) = (limits.lower(), limits.upper());
    core::array::from_fn(|i| {
        i < n
            && !((u[i] <= lower[i] && descent[i] <= 0.0) || (u[i] >= upper[i] && descent[i] >= 0.0))
    })
}

/// The projected gradient norm `‖(Jᵀe)_F‖` and the free columns' Frobenius norm `‖J_F‖_F`.
fn free_norms(descent: &Vector, jacobian: &Matrix, free: &[bool; MAX_DIM], n: usize) -> (f64, f64) {
    let mut gradient_sq = 0.0;
    let mut jacobian_sq = 0.0;
    for i in (0..n).filter(|&i| free[i]) {
        gradient_sq += descent[i] * descent[i];
        jacobian_sq += jacobian.column(i).norm_squared();
    }
    (Float::sqrt(gradient_sq), Float::sqrt(jacobian_sq))
}

/// The step `Δ = J_F⁺ e` on the free inputs (zero on held ones), damped when `damping > 0`;
/// `None` if the factorisation is (numerically) singular or the step is not finite.
fn step(
    current: &Evaluation,
    r: usize,
    n: usize,
    free: &[bool; MAX_DIM],
    damping: f64,
    singular_pivot_ratio: f64,
) -> Option<Vector> {
    // Pack the free columns to the left: J_F is r × m.
    let mut columns = [0_usize; MAX_DIM];
    let mut m = 0;
    for i in (0..n).filter(|&i| free[i]) {
        columns[m] = i;
        m += 1;
    }
    if m == 0 {
        return Some(Vector::zeros());
    }
    let packed;
    let free_jacobian = if m == n {
        &current.jacobian
    } else {
        let mut j_f = Matrix::zeros();
        for (slot, &i) in columns.iter().take(m).enumerate() {
            j_f.set_column(slot, &current.jacobian.column(i));
        }
        packed = j_f;
        &packed
    };
    let e = &current.residual;
    let packed_step = if damping == 0.0 && r == m {
        // Newton (Eq. 17).
        solve_square(m, free_jacobian, e, singular_pivot_ratio)?
    } else if r >= m {
        // Gauss–Newton / Levenberg–Marquardt on the normal equations (m × m).
        let mut normal = free_jacobian.tr_mul(free_jacobian);
        let ratio = add_damping(&mut normal, m, damping, singular_pivot_ratio);
        solve_symmetric_positive(m, &normal, &free_jacobian.tr_mul(e), ratio)?
    } else {
        // Minimum norm: Δ = J_Fᵀ (J_F J_Fᵀ + λsI)⁻¹ e (r × r).
        let mut gram = free_jacobian * free_jacobian.transpose();
        let ratio = add_damping(&mut gram, r, damping, singular_pivot_ratio);
        let multiplier = solve_symmetric_positive(r, &gram, e, ratio)?;
        free_jacobian.tr_mul(&multiplier)
    };
    let mut full = Vector::zeros();
    for (slot, &i) in columns.iter().take(m).enumerate() {
        full[i] = packed_step[slot];
    }
    is_finite(&full, n).then_some(full)
}

/// Adds `λ s I` to the leading `dim × dim` block (`s` its mean diagonal entry) and returns
/// the pivot ratio the factorisation must meet: the singularity test when undamped, none
/// when damped (the shift makes the matrix positive definite).
fn add_damping(matrix: &mut Matrix, dim: usize, damping: f64, singular_pivot_ratio: f64) -> f64 {
    if damping == 0.0 {
        return singular_pivot_ratio;
    }
    let scale = matrix.trace() / dim as f64;
    for i in 0..dim {
        matrix[(i, i)] += damping * scale;
    }
    0.0
}

/// `λ` after a rejected step: `damping_initial` from 0, else times `damping_increase`.
fn raise_damping(damping: f64, settings: &SolverSettings) -> f64 {
    if damping == 0.0 {
        settings.damping_initial
    } else {
        damping * settings.damping_increase
    }
}

/// `λ` after an accepted step: times `damping_decrease`, and 0 below `damping_min`.
fn lower_damping(damping: f64, settings: &SolverSettings) -> f64 {
    let lowered = damping * settings.damping_decrease;
    if lowered < settings.damping_min {
        0.0
    } else {
        lowered
    }
}

/// Whether the leading `len` entries are finite.
fn is_finite(v: &Vector, len: usize) -> bool {
    v.iter().take(len).all(|x| x.is_finite())
}

/// Checks that the leading `len` entries are finite.
fn check_finite(what: &'static str, v: &Vector, len: usize) -> Result<(), InverseError> {
    match v.iter().take(len).enumerate().find(|(_, x)| !x.is_finite()) {
        Some((index, &value)) => Err(InverseError::NonFiniteVector { what, index, value }),
        None => Ok(()),
    }
}
