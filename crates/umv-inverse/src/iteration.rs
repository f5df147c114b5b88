//! The iteration of [`crate::Solver`] at the problem's exact size.
//!
//! [`crate::Solver::solve`] dispatches once on the run-time dimensions `(r, n)` to
//! [`solve`]`::<R, N>`, where every vector and matrix is an exact-size nalgebra type and
//! every loop has a compile-time bound (unrolled, no padding, no bounds checks). The model
//! is called through `&dyn InputModel`, so the 36 instantiations are compiled once, here,
//! not once per model type.

use nalgebra::{SMatrix, SVector};
use num_traits::Float;

use crate::dense::{cholesky_solve, cramer_solve2, cramer_solve3, lu_solve};
use crate::{
    InputModel, InverseError, Limits, Matrix, PolynomialModel, SolveReport, SolverSettings,
    StopReason, Vector,
};

/// What a solve works on.
pub(crate) struct Problem<'a> {
    /// The model `G`.
    pub model: &'a dyn InputModel,
    /// `G` as a polynomial, when it is one ([`InputModel::as_polynomial`]): evaluated at the
    /// exact size.
    pub polynomial: Option<&'a PolynomialModel>,
    /// The target `x` (leading `r` entries).
    pub target: &'a Vector,
    /// The warm start (leading `n` entries), finite.
    pub warm_start: &'a Vector,
    /// The box, of dimension `n`.
    pub limits: &'a Limits,
    /// Validated settings.
    pub settings: &'a SolverSettings,
    /// The most steps this solve may take (at most `settings.max_iterations`).
    pub max_iterations: u32,
}

/// The model at one admissible point.
struct Evaluation<const R: usize, const N: usize> {
    /// `e = x − G(u)`.
    residual: SVector<f64, R>,
    /// `‖e‖₂²`.
    residual_norm_sq: f64,
    /// `J(u)`.
    jacobian: SMatrix<f64, R, N>,
}

/// The model's fixed-capacity output buffers (it may write anything outside the leading
/// block; only that block is read).
struct Scratch {
    value: Vector,
    jacobian: Matrix,
}

impl<const R: usize, const N: usize> Evaluation<R, N> {
    /// All zero, to be filled by [`Self::evaluate`].
    fn zeros() -> Self {
        Self {
            residual: SVector::zeros(),
            residual_norm_sq: 0.0,
            jacobian: SMatrix::zeros(),
        }
    }

    /// Evaluates the model at `u` into `self` and checks that the residual and Jacobian are
    /// finite (on error, `self` holds the non-finite values).
    fn evaluate(&mut self, problem: &Problem<'_>, u: &SVector<f64, N>) -> Result<(), InverseError> {
        if let Some(polynomial) = problem.polynomial {
            polynomial.residual_and_jacobian(
                u,
                problem.target,
                &mut self.residual,
                &mut self.jacobian,
            );
            let finite = is_finite(self.jacobian.as_slice()) & is_finite(self.residual.as_slice());
            if finite {
                return self.finish();
            }
            // The padded evaluation below names the culprit (the same values, bit for bit).
        }
        let mut padded = Vector::zeros();
        padded.fixed_rows_mut::<N>(0).copy_from(u);
        // Zeroed here, not once per solve: a polynomial's evaluation never needs them.
        let mut scratch = Scratch {
            value: Vector::zeros(),
            jacobian: Matrix::zeros(),
        };
        problem
            .model
            .value_and_jacobian(&padded, &mut scratch.value, &mut scratch.jacobian);
        // Branch-free finiteness test (`&`, not `&&`), and the search for the culprit only
        // on failure.
        let mut finite = true;
        for col in 0..N {
            for row in 0..R {
                let entry = scratch.jacobian[(row, col)];
                self.jacobian[(row, col)] = entry;
                finite &= entry.is_finite();
            }
        }
        for i in 0..R {
            let e = problem.target[i] - scratch.value[i];
            self.residual[i] = e;
            finite &= e.is_finite();
        }
        if !finite {
            return Err(non_finite::<R, N>(&scratch, &self.residual));
        }
        self.finish()
    }

    /// `‖e‖²` of the finite residual, checked for overflow.
    fn finish(&mut self) -> Result<(), InverseError> {
        self.residual_norm_sq = self.residual.norm_squared();
        if !self.residual_norm_sq.is_finite() {
            return Err(InverseError::NonFiniteVector {
                what: "residual norm ‖x − G(u)‖ (overflow)",
                index: 0,
                value: self.residual_norm_sq,
            });
        }
        Ok(())
    }
}

/// The error naming the first non-finite value, Jacobian entry or residual entry.
fn non_finite<const R: usize, const N: usize>(
    scratch: &Scratch,
    residual: &SVector<f64, R>,
) -> InverseError {
    if let Some(index) = (0..R).find(|&i| !scratch.value[i].is_finite()) {
        return InverseError::NonFiniteVector {
            what: "model value G(u)",
            index,
            value: scratch.value[index],
        };
    }
    for col in 0..N {
        for row in 0..R {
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
    let index = (0..R).find(|&i| !residual[i].is_finite()).unwrap_or(0);
    InverseError::NonFiniteVector {
        what: "residual x − G(u)",
        index,
        value: residual[index],
    }
}

/// The free inputs and norms over them.
struct ActiveSet<const N: usize> {
    /// Inputs free to move: not at a limit that the descent direction `g = Jᵀe` (of
    /// `½‖e‖²`) points out of.
    free: [bool; N],
    /// Number of free inputs `m`.
    count: usize,
    /// `‖g_F‖²`.
    gradient_sq: f64,
    /// `‖J_F‖_F²`.
    jacobian_sq: f64,
    /// `s = max_i ‖J_{:,i}‖²` over the free columns (the largest diagonal entry of
    /// `J_FᵀJ_F`): the scale of the damping.
    max_column_sq: f64,
}

impl<const N: usize> ActiveSet<N> {
    fn new<const R: usize>(
        current: &Evaluation<R, N>,
        u: &SVector<f64, N>,
        lower: &SVector<f64, N>,
        upper: &SVector<f64, N>,
    ) -> Self {
        let mut set = Self {
            free: [false; N],
            count: 0,
            gradient_sq: 0.0,
            jacobian_sq: 0.0,
            max_column_sq: 0.0,
        };
        for i in 0..N {
            let (mut g, mut column_sq) = (0.0, 0.0);
            for k in 0..R {
                let j = current.jacobian[(k, i)];
                g += j * current.residual[k];
                column_sq += j * j;
            }
            let held = (u[i] <= lower[i] && g <= 0.0) || (u[i] >= upper[i] && g >= 0.0);
            set.free[i] = !held;
            if !held {
                set.count += 1;
                set.gradient_sq += g * g;
                set.jacobian_sq += column_sq;
                set.max_column_sq = set.max_column_sq.max(column_sq);
            }
        }
        set
    }
}

/// The step `Δ = J_F⁺ e` on the free inputs (zero on held ones), damped by `μ = damping`;
/// `None` if the factorisation is (numerically) singular or the step is not finite.
fn step<const R: usize, const N: usize>(
    current: &Evaluation<R, N>,
    set: &ActiveSet<N>,
    damping: f64,
    singular_pivot_ratio: f64,
) -> Option<SVector<f64, N>> {
    let (j, e, free) = (&current.jacobian, &current.residual, &set.free);
    let ratio = if damping == 0.0 {
        singular_pivot_ratio
    } else {
        0.0
    };
    let step = if damping == 0.0 && R == N && set.count == N {
        // Newton (Eq. 17): J Δ = e, by Cramer's rule for a well-conditioned 2 × 2 or 3 × 3 J
        // (the size tests are compile-time constants), by LU otherwise.
        let square = SMatrix::<f64, N, N>::from_fn(|i, k| if i < R { j[(i, k)] } else { 0.0 });
        let rhs = SVector::<f64, N>::from_fn(|i, _| if i < R { e[i] } else { 0.0 });
        let cramer = match N {
            2 => cramer_solve2(
                &SMatrix::from_fn(|i, k| square[(i, k)]),
                &SVector::from_fn(|i, _| rhs[i]),
                ratio,
            )
            .map(|x| SVector::<f64, N>::from_fn(|i, _| x[i])),
            3 => cramer_solve3(
                &SMatrix::from_fn(|i, k| square[(i, k)]),
                &SVector::from_fn(|i, _| rhs[i]),
                ratio,
            )
            .map(|x| SVector::<f64, N>::from_fn(|i, _| x[i])),
            _ => None,
        };
        match cramer {
            Some(x) => x,
            None => lu_solve(&square, &rhs, ratio)?,
        }
    } else if R >= set.count {
        // Gauss–Newton / Levenberg–Marquardt: (J_FᵀJ_F + μI) Δ = J_Fᵀe, with the held inputs'
        // rows and columns replaced by s (so their Δ is 0 and the pivot scale is kept).
        let held_diagonal = if set.max_column_sq > 0.0 {
            set.max_column_sq
        } else {
            1.0
        };
        let mut normal = SMatrix::<f64, N, N>::zeros();
        let mut rhs = SVector::<f64, N>::zeros();
        for a in 0..N {
            if !free[a] {
                normal[(a, a)] = held_diagonal + damping;
                continue;
            }
            for b in 0..N {
                if free[b] {
                    normal[(a, b)] = (0..R).map(|k| j[(k, a)] * j[(k, b)]).sum::<f64>();
                }
            }
            normal[(a, a)] += damping;
            rhs[a] = (0..R).map(|k| j[(k, a)] * e[k]).sum::<f64>();
        }
        cholesky_solve(&normal, &rhs, ratio)?
    } else {
        // Minimum norm: Δ = J_Fᵀ (J_F J_Fᵀ + μI)⁻¹ e, J_F with the held columns zeroed.
        let mut gram = SMatrix::<f64, R, R>::zeros();
        for a in 0..R {
            for b in 0..R {
                gram[(a, b)] = (0..N)
                    .filter(|&c| free[c])
                    .map(|c| j[(a, c)] * j[(b, c)])
                    .sum::<f64>();
            }
            gram[(a, a)] += damping;
        }
        let multiplier = cholesky_solve(&gram, e, ratio)?;
        SVector::<f64, N>::from_fn(|c, _| {
            if free[c] {
                (0..R).map(|k| j[(k, c)] * multiplier[k]).sum::<f64>()
            } else {
                0.0
            }
        })
    };
    is_finite(step.as_slice()).then_some(step)
}

/// Whether to accept the trial: it reduces `‖e‖²`, computed as
/// `Σ_i (e_i − e′_i)(e_i + e′_i) > 0` (unlike comparing the norms, this resolves reductions
/// far below `ε ‖e‖²`). Near a least-squares minimum with a non-zero residual, `‖e‖²` is flat
/// to round-off within `√ε` of the minimiser, so a step whose change of `‖e‖²` is at
/// round-off level is also accepted if it reduces the free gradient `‖(Jᵀe)_F‖`, a
/// first-order quantity still well resolved there; otherwise the iteration would stall at
/// `√ε` accuracy.
fn accepts<const R: usize, const N: usize>(
    current: &Evaluation<R, N>,
    trial: &Evaluation<R, N>,
    set: &ActiveSet<N>,
) -> bool {
    let mut reduction = 0.0;
    for i in 0..R {
        let (e, t) = (current.residual[i], trial.residual[i]);
        reduction += (e - t) * (e + t);
    }
    if reduction > 0.0 {
        return true;
    }
    let round_off = 8.0 * f64::EPSILON * (current.residual_norm_sq + trial.residual_norm_sq);
    if reduction < -round_off {
        return false;
    }
    let mut trial_gradient_sq = 0.0;
    for i in (0..N).filter(|&i| set.free[i]) {
        let g: f64 = (0..R)
            .map(|k| trial.jacobian[(k, i)] * trial.residual[k])
            .sum();
        trial_gradient_sq += g * g;
    }
    trial_gradient_sq < set.gradient_sq
}

/// Whether every entry is finite (branch-free).
fn is_finite(values: &[f64]) -> bool {
    values.iter().fold(true, |finite, x| finite & x.is_finite())
}

/// Clamps `u` into `[lower, upper]`.
fn project<const N: usize>(
    u: &mut SVector<f64, N>,
    lower: &SVector<f64, N>,
    upper: &SVector<f64, N>,
) {
    for i in 0..N {
        u[i] = u[i].clamp(lower[i], upper[i]);
    }
}

/// The iteration of [`crate::Solver::solve`] for `r = R` outputs and `n = N` inputs (see
/// there for the method). Dimensions are checked by the caller.
pub(crate) fn solve<const R: usize, const N: usize>(
    problem: &Problem<'_>,
) -> Result<(Vector, SolveReport), InverseError> {
    let settings = problem.settings;
    // Squared tolerances: the tests compare squared norms (no square roots).
    let residual_tolerance_sq = settings.residual_tolerance * settings.residual_tolerance;
    let gradient_tolerance_sq = settings.gradient_tolerance * settings.gradient_tolerance;
    let step_tolerance_sq = settings.step_tolerance * settings.step_tolerance;
    let lower = SVector::<f64, N>::from_fn(|i, _| problem.limits.lower()[i]);
    let upper = SVector::<f64, N>::from_fn(|i, _| problem.limits.upper()[i]);
    let mut u = SVector::<f64, N>::from_fn(|i, _| problem.warm_start[i]);
    project(&mut u, &lower, &upper);

    let (mut first, mut second) = (Evaluation::<R, N>::zeros(), Evaluation::<R, N>::zeros());
    // Swapped (as references) when a trial is accepted: no copies.
    let (mut current, mut candidate) = (&mut first, &mut second);
    current.evaluate(problem, &u)?;
    // μ, the Levenberg–Marquardt shift in units of J², 0 for undamped steps.
    let mut damping = 0.0;
    let mut iterations = 0_u32;
    let stop = loop {
        if current.residual_norm_sq <= residual_tolerance_sq {
            break StopReason::ResidualTolerance;
        }
        let set = ActiveSet::new(current, &u, &lower, &upper);
        if set.gradient_sq <= gradient_tolerance_sq * set.jacobian_sq * current.residual_norm_sq {
            break StopReason::Stationary;
        }
        if iterations >= problem.max_iterations {
            break StopReason::MaxIterations;
        }
        iterations += 1;

        if let Some(step) = step(current, &set, damping, settings.singular_pivot_ratio) {
            if step.norm_squared() <= step_tolerance_sq * (1.0 + u.norm_squared()) {
                break StopReason::StepTolerance;
            }
            let mut trial = u + step;
            project(&mut trial, &lower, &upper);
            let accepted = is_finite(trial.as_slice())
                && candidate.evaluate(problem, &trial).is_ok()
                && accepts(current, candidate, &set);
            if accepted {
                u = trial;
                core::mem::swap(&mut current, &mut candidate);
                damping *= settings.damping_decrease;
                if damping < settings.damping_min * set.max_column_sq {
                    damping = 0.0;
                }
                continue;
            }
        }
        // A singular undamped factorisation, or a step that did not reduce the residual.
        damping = if damping == 0.0 {
            settings.damping_initial * set.max_column_sq
        } else {
            damping * settings.damping_increase
        };
    };
    let mut solution = Vector::zeros();
    solution.fixed_rows_mut::<N>(0).copy_from(&u);
    Ok((
        solution,
        SolveReport {
            iterations,
            residual_norm: Float::sqrt(current.residual_norm_sq),
            converged: stop.is_converged(),
            stop,
        },
    ))
}

#[cfg(test)]
mod tests {
    use nalgebra::{SMatrix, SVector};

    use super::{ActiveSet, Evaluation, accepts};

    /// An evaluation of one output and one input: residual `e`, Jacobian `j`.
    fn evaluation(e: f64, j: f64) -> Evaluation<1, 1> {
        Evaluation {
            residual: SVector::from([e]),
            residual_norm_sq: e * e,
            jacobian: SMatrix::from([[j]]),
        }
    }

    /// The acceptance test as [`accepts`] documents it: a trial that reduces ‖e‖² beyond
    /// round-off is accepted and one that increases it beyond round-off is refused, whatever
    /// the gradients; within the round-off band 8ε(‖e‖² + ‖e′‖²) the trial is accepted
    /// exactly when its free gradient is smaller, ‖(J′ᵀe′)_F‖² < ‖(Jᵀe)_F‖².
    #[test]
    fn within_the_round_off_band_the_free_gradient_decides() {
        // At the current point g = Jᵀe = 0.5, so ‖g_F‖² = 0.25 (the input is free).
        let current = evaluation(1.0, 0.5);
        let (u, lower, upper) = (
            SVector::from([0.0]),
            SVector::from([-1.0]),
            SVector::from([1.0]),
        );
        let set = ActiveSet::new(&current, &u, &lower, &upper);
        assert_eq!(set.gradient_sq, 0.25);
        // Trials in the band: the same residual (no change), and one larger by 2ε (a change
        // of about −4ε against a band of about 16ε).
        for e in [1.0, 1.0 + 2.0 * f64::EPSILON] {
            // g′ = 0.2: g′² = 0.04 < 0.25, accepted (a positive g′ with 2g′ > 0.25, so a sum
            // of 2g′ in place of g′² would refuse it).
            assert!(
                accepts(&current, &evaluation(e, 0.2), &set),
                "e′ = {e}, g′ = 0.2"
            );
            // g′ = −0.6: g′² = 0.36 > 0.25, refused (a negative g′: a sum of 2g′ would accept).
            assert!(
                !accepts(&current, &evaluation(e, -0.6), &set),
                "e′ = {e}, g′ = −0.6"
            );
            // Equal gradients are no reduction.
            assert!(
                !accepts(&current, &evaluation(e, 0.5), &set),
                "e′ = {e}, g′ = 0.5"
            );
        }
        // Beyond the band the residual decides alone.
        assert!(accepts(&current, &evaluation(0.9, 10.0), &set));
        assert!(!accepts(&current, &evaluation(1.0 + 1e-12, 0.0), &set));
    }
}
