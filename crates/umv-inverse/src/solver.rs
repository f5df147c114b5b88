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
    /// A step fell below `step_tolerance · (1 + ‖u‖)`: the iterate has settled to working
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
///    it reduces the residual, `‖x − G(u')‖ < ‖e‖` (evaluated as a difference of squares).
/// 4. **Damping.** A rejected step, or a numerically singular undamped factorisation,
///    switches damping on at `μ = damping_initial · s` (`s = max_i ‖J_{:,i}‖²`, the largest
///    diagonal entry of `J_FᵀJ_F`; Madsen, Nielsen and Tingleff 2004) or multiplies it by
///    `damping_increase`; an accepted step multiplies it by `damping_decrease`, and below
///    `damping_min · s` it returns to 0.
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
        let mut scratch = Scratch::default();
        let mut first = Evaluation::default();
        let mut second = Evaluation::default();
        // Swapped (as references) when a trial is accepted: no copies.
        let (mut current, mut trial_evaluation) = (&mut first, &mut second);
        current.evaluate(model, &mut scratch, &u, target, r, n)?;
        // μ, the Levenberg–Marquardt shift in units of J², 0 for undamped steps.
        let mut damping = 0.0;
        let mut iterations = 0_u32;
        let stop = loop {
            if current.residual_norm <= settings.residual_tolerance {
                break StopReason::ResidualTolerance;
            }
            let (free, norms) = active_set(current, &u, limits, r, n);
            if norms.gradient
                <= settings.gradient_tolerance * norms.jacobian * current.residual_norm
            {
                break StopReason::Stationary;
            }
            if iterations >= settings.max_iterations {
                break StopReason::MaxIterations;
            }
            iterations += 1;

            let step = step(current, r, n, &free, damping, settings.singular_pivot_ratio);
            if let Some(step) = step {
                if step.norm() <= settings.step_tolerance * (1.0 + u.norm()) {
                    break StopReason::StepTolerance;
                }
                let mut trial = u + step;
                limits.project(&mut trial);
                let accepted = is_finite(&trial)
                    && trial_evaluation
                        .evaluate(model, &mut scratch, &trial, target, r, n)
                        .is_ok()
                    && reduces_residual(&current.residual, &trial_evaluation.residual);
                if accepted {
                    u = trial;
                    core::mem::swap(&mut current, &mut trial_evaluation);
                    damping *= settings.damping_decrease;
                    if damping < settings.damping_min * norms.max_column_sq {
                        damping = 0.0;
                    }
                    continue;
                }
            }
            // A singular undamped factorisation, or a step that did not reduce the residual.
            damping = if damping == 0.0 {
                settings.damping_initial * norms.max_column_sq
            } else {
                damping * settings.damping_increase
            };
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

impl Default for Evaluation {
    fn default() -> Self {
        Self {
            residual: Vector::zeros(),
            residual_norm: 0.0,
            jacobian: Matrix::zeros(),
        }
    }
}

/// What the model writes, including whatever it leaves outside the leading block.
struct Scratch {
    /// `G(u)`.
    value: Vector,
    /// `J(u)`.
    jacobian: Matrix,
}

impl Default for Scratch {
    fn default() -> Self {
        Self {
            value: Vector::zeros(),
            jacobian: Matrix::zeros(),
        }
    }
}

impl Evaluation {
    /// Evaluates the model at `u` (into `scratch`) and checks that everything the solver
    /// uses is finite. Only the leading `r` / `r × n` entries the model wrote are copied into
    /// `residual` / `jacobian`, whose other entries stay zero for the whole solve (`r` and
    /// `n` do not change).
    fn evaluate<M: InputModel + ?Sized>(
        &mut self,
        model: &M,
        scratch: &mut Scratch,
        u: &Vector,
        target: &Vector,
        r: usize,
        n: usize,
    ) -> Result<(), InverseError> {
        model.value_and_jacobian(u, &mut scratch.value, &mut scratch.jacobian);
        // `x · 0` is NaN exactly when `x` is not finite: one accumulation over everything
        // copied, and the search for the culprit only on failure.
        let mut poison = 0.0;
        for col in 0..n {
            for row in 0..r {
                let entry = scratch.jacobian[(row, col)];
                self.jacobian[(row, col)] = entry;
                poison += entry * 0.0;
            }
        }
        for i in 0..r {
            let e = target[i] - scratch.value[i];
            self.residual[i] = e;
            poison += e * 0.0;
        }
        if poison != 0.0 || poison.is_nan() {
            return Err(self.non_finite(scratch, r, n));
        }
        self.residual_norm = self.residual.norm();
        if !self.residual_norm.is_finite() {
            return Err(InverseError::NonFiniteVector {
                what: "residual norm ‖x − G(u)‖ (overflow)",
                index: 0,
                value: self.residual_norm,
            });
        }
        Ok(())
    }

    /// The error naming the first non-finite entry of the last evaluation.
    fn non_finite(&self, scratch: &Scratch, r: usize, n: usize) -> InverseError {
        if let Err(error) = check_finite("model value G(u)", &scratch.value, r) {
            return error;
        }
        for col in 0..n {
            for row in 0..r {
                let value = scratch.jacobian[(row, col)];
                if !value.is_finite() {
                    return InverseError::NonFiniteMatrix {
                        what: "model Jacobian J(u)",
                        row,
                        col,
                        value,
                    };
                }
            }
        }
        match check_finite("residual x − G(u)", &self.residual, r) {
            Err(error) => error,
            Ok(()) => InverseError::NonFiniteVector {
                what: "residual x − G(u)",
                index: 0,
                value: f64::NAN,
            },
        }
    }
}

/// Whether `‖e′‖² < ‖e‖²`, computed as `Σ_i (e_i − e′_i)(e_i + e′_i) > 0`: unlike comparing
/// the norms, this resolves a reduction far below `ε ‖e‖²` (a least-squares residual that is
/// large in some outputs while a step still improves others), so iterations are not cut off
/// at `√ε` accuracy.
fn reduces_residual(current: &Vector, trial: &Vector) -> bool {
    let reduction: f64 = current
        .as_slice()
        .iter()
        .zip(trial.as_slice())
        .map(|(e, t)| (e - t) * (e + t))
        .sum();
    reduction > 0.0
}

/// The free inputs — those not at a limit that the descent direction `g = Jᵀe` (of
/// `½‖e‖²`) points out of — and norms over them, in one pass over the leading `r × n` block.
fn active_set(
    current: &Evaluation,
    u: &Vector,
    limits: &Limits,
    r: usize,
    n: usize,
) -> ([bool; MAX_DIM], FreeNorms) {
    let mut free = [false; MAX_DIM];
    let mut norms = FreeNorms {
        gradient: 0.0,
        jacobian: 0.0,
        max_column_sq: 0.0,
    };
    let e = current.residual.as_slice().get(..r).unwrap_or(&[]);
    let inputs = current
        .jacobian
        .as_slice()
        .chunks_exact(MAX_DIM)
        .zip(u.as_slice())
        .zip(
            limits
                .lower()
                .as_slice()
                .iter()
                .zip(limits.upper().as_slice()),
        )
        .zip(free.iter_mut())
        .take(n);
    for (((column, &x), (&lower, &upper)), is_free) in inputs {
        let (mut g, mut column_sq) = (0.0, 0.0);
        for (&j, &e) in column.iter().zip(e) {
            g += j * e;
            column_sq += j * j;
        }
        *is_free = !((x <= lower && g <= 0.0) || (x >= upper && g >= 0.0));
        if *is_free {
            norms.gradient += g * g;
            norms.jacobian += column_sq;
            norms.max_column_sq = norms.max_column_sq.max(column_sq);
        }
    }
    norms.gradient = Float::sqrt(norms.gradient);
    norms.jacobian = Float::sqrt(norms.jacobian);
    (free, norms)
}

/// Norms over the free inputs.
struct FreeNorms {
    /// The projected gradient `‖(Jᵀe)_F‖`.
    gradient: f64,
    /// `‖J_F‖_F`.
    jacobian: f64,
    /// `max_i ‖J_{:,i}‖²` over free columns, the largest diagonal entry of `J_FᵀJ_F`: the
    /// scale of the damping `μ`.
    max_column_sq: f64,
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
        // Minimum norm: Δ = J_Fᵀ (J_F J_Fᵀ + μI)⁻¹ e (r × r).
        let mut gram = free_jacobian * free_jacobian.transpose();
        let ratio = add_damping(&mut gram, r, damping, singular_pivot_ratio);
        let multiplier = solve_symmetric_positive(r, &gram, e, ratio)?;
        free_jacobian.tr_mul(&multiplier)
    };
    let full = if m == n {
        packed_step
    } else {
        let mut full = Vector::zeros();
        for (slot, &i) in columns.iter().take(m).enumerate() {
            full[i] = packed_step[slot];
        }
        full
    };
    is_finite(&full).then_some(full)
}

/// Adds `μ I` to the leading `dim × dim` block and returns the pivot ratio the
/// factorisation must meet: the singularity test when undamped, none when damped (the shift
/// makes the matrix positive definite).
fn add_damping(matrix: &mut Matrix, dim: usize, damping: f64, singular_pivot_ratio: f64) -> f64 {
    if damping == 0.0 {
        return singular_pivot_ratio;
    }
    for i in 0..dim {
        matrix[(i, i)] += damping;
    }
    0.0
}

/// Whether every entry is finite (`x · 0` is NaN exactly when `x` is not).
fn is_finite(v: &Vector) -> bool {
    v.as_slice().iter().fold(0.0, |sum, x| sum + x * 0.0) == 0.0
}

/// Checks that the leading `len` entries are finite.
fn check_finite(what: &'static str, v: &Vector, len: usize) -> Result<(), InverseError> {
    let leading = v.as_slice().get(..len).unwrap_or(&[]);
    match leading.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((index, &value)) => Err(InverseError::NonFiniteVector { what, index, value }),
        None => Ok(()),
    }
}
