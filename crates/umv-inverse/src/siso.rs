//! The single-input single-output inverse by all the roots of the polynomial.
//!
//! For `r = n = 1` the control law (Eq. 17) is a root of the scalar polynomial
//!
//! ```text
//! q(u) = G(u) − x = (c − x) + Σ_{j=1..N} b_j u^j,
//! ```
//!
//! and all `N` of its roots are the eigenvalues of the companion matrix of `q`. Of the real
//! roots inside `[u_min, u_max]`, the one nearest the previous control is taken (the branch
//! Newton–Raphson from a warm start would follow, without its risk of jumping branches). With
//! no admissible real root, the admissible `u` that minimises `|G(u) − x|` is taken: on an
//! interval where `q` keeps its sign, `|q|` is smallest at a critical point (a real root of
//! `q′`) or at an end.
//!
//! Eigenvalues are accurate to about machine precision times the polynomial's condition; each
//! candidate's real part is polished by a few Newton steps on the real line, and a candidate
//! counts as a root only if its backward error `|q(u)| / Σ_j |a_j| |u|^j` is at most
//! [`ROOT_BACKWARD_TOLERANCE`]. That test, not the size of an eigenvalue's imaginary part,
//! decides what is real: a double root splits into a complex pair of imaginary part
//! `~√ε` and is still found.
//!
//! This path allocates (faer's eigenvalue solver), hence the `std` feature.

use faer::Mat;

use crate::{InputModel, InverseError, Limits, MAX_DEGREE, PolynomialModel};

/// Largest backward error `|q(u)| / Σ_j |a_j| |u|^j` for a polished candidate to count as a
/// root: a few hundred ulps.
pub const ROOT_BACKWARD_TOLERANCE: f64 = 1e-13;

/// Newton steps that polish each eigenvalue's real part (each kept only if it reduces `|q|`).
const POLISH_STEPS: usize = 4;

/// A complex root `re + i·im` of a real polynomial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplexRoot {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// How [`solve`] chose its input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SisoChoice {
    /// An admissible real root of `G(u) = x`, the one nearest the previous control.
    NearestRoot,
    /// No admissible real root: the admissible `u` minimising `|G(u) − x|`.
    MinimumResidual,
}

/// The result of [`solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SisoSolution {
    /// The chosen input `u`, inside the limits.
    pub input: f64,
    /// `|G(u) − x|` at that input, in output units.
    pub residual: f64,
    /// Whether `u` is a root or a residual minimiser.
    pub choice: SisoChoice,
}

/// All complex roots of `a_0 + a_1 u + … + a_d u^d` (`coefficients[j] = a_j`) as the
/// eigenvalues of its companion matrix, after dropping zero leading coefficients (and any so
/// small that `a_j / a_d` overflows). A constant polynomial has no roots (an empty vector).
///
/// The companion matrix of the monic `u^d + Σ_{j<d} (a_j/a_d) u^j` has ones on its
/// subdiagonal and last column `−a_j / a_d` (Edelman and Murakami 1995).
///
/// # Errors
///
/// [`InverseError::NonFiniteVector`] for a non-finite coefficient;
/// [`InverseError::EigenvaluesDidNotConverge`] if faer's eigenvalue iteration fails;
/// [`InverseError::NonFiniteRoot`] if it returns a non-finite root (never a NaN or infinite
/// root without an error).
pub fn polynomial_roots(coefficients: &[f64]) -> Result<Vec<ComplexRoot>, InverseError> {
    if let Some((index, &value)) = coefficients
        .iter()
        .enumerate()
        .find(|(_, a)| !a.is_finite())
    {
        return Err(InverseError::NonFiniteVector {
            what: "polynomial coefficient",
            index,
            value,
        });
    }
    // The degree: the last coefficient that is non-zero and not so small that dividing by it
    // overflows (its extra roots would lie beyond the range of f64).
    let Some(degree) = (1..coefficients.len()).rev().find(|&d| {
        let leading = coefficients[d];
        leading != 0.0 && coefficients[..d].iter().all(|a| (a / leading).is_finite())
    }) else {
        return Ok(Vec::new());
    };
    let leading = coefficients[degree];
    let companion = Mat::<f64>::from_fn(degree, degree, |i, j| {
        if j + 1 == degree {
            -coefficients[i] / leading
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let eigenvalues = companion
        .eigenvalues()
        .map_err(|_| InverseError::EigenvaluesDidNotConverge { degree })?;
    let roots: Vec<ComplexRoot> = eigenvalues
        .into_iter()
        .map(|z| ComplexRoot { re: z.re, im: z.im })
        .collect();
    // A companion matrix whose entries span most of f64's range can overflow inside the
    // eigenvalue iteration: its roots are then not roots at all.
    match roots
        .iter()
        .find(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        Some(z) => Err(InverseError::NonFiniteRoot {
            degree,
            re: z.re,
            im: z.im,
        }),
        None => Ok(roots),
    }
}

/// Solves the SISO `G(u) = target` for a [`PolynomialModel`] with `r = n = 1`: the
/// admissible real root nearest `previous` (the previous control), or, with none, the
/// admissible `u` minimising `|G(u) − target|`.
///
/// # Errors
///
/// - [`InverseError::Dimension`] unless the model has one output and one input and
///   `limits.dim() = 1`;
/// - [`InverseError::NonFiniteVector`] for a non-finite `target` or `previous` (or a
///   constant term `c − x` that overflows);
/// - [`InverseError::EigenvaluesDidNotConverge`] or [`InverseError::NonFiniteRoot`] from
///   [`polynomial_roots`].
pub fn solve(
    model: &PolynomialModel,
    target: f64,
    previous: f64,
    limits: &Limits,
) -> Result<SisoSolution, InverseError> {
    for (what, got) in [
        ("SISO model outputs", model.output_dim()),
        ("SISO model inputs", model.input_dim()),
        ("SISO limits", limits.dim()),
    ] {
        if got != 1 {
            return Err(InverseError::Dimension {
                what,
                expected: 1,
                got,
            });
        }
    }
    for (what, value) in [("target x", target), ("previous control", previous)] {
        if !value.is_finite() {
            return Err(InverseError::NonFiniteVector {
                what,
                index: 0,
                value,
            });
        }
    }
    // q(u) = G(u) − x: a_0 = c − x, a_j = B_j[(0, 0)].
    let mut q = [0.0; MAX_DEGREE + 1];
    q[0] = model.constant()[0] - target;
    for (j, a) in q.iter_mut().enumerate().skip(1).take(model.degree()) {
        *a = model.coefficient(j).map_or(0.0, |b| b[(0, 0)]);
    }
    if !q[0].is_finite() {
        return Err(InverseError::NonFiniteVector {
            what: "constant term c − x",
            index: 0,
            value: q[0],
        });
    }
    let q = &q[..=model.degree()];
    let (lower, upper) = (limits.lower()[0], limits.upper()[0]);
    let held_previous = previous.clamp(lower, upper);

    // Admissible real roots, nearest the previous control.
    let roots = polynomial_roots(q)?;
    let root = roots
        .iter()
        .map(|z| polish(q, z.re))
        .chain([held_previous])
        .filter(|&u| lower <= u && u <= upper && is_root(q, u))
        .min_by(|a, b| (a - previous).abs().total_cmp(&(b - previous).abs()));
    if let Some(input) = root {
        return Ok(SisoSolution {
            input,
            residual: evaluate(q, input).abs(),
            choice: SisoChoice::NearestRoot,
        });
    }

    // No admissible root: minimise |q| over the critical points and the ends.
    let derivative: Vec<f64> = q
        .iter()
        .enumerate()
        .skip(1)
        .map(|(j, &a)| j as f64 * a)
        .collect();
    let critical = polynomial_roots(&derivative)?;
    let input = critical
        .iter()
        .map(|z| polish(&derivative, z.re).clamp(lower, upper))
        .chain([lower, upper])
        .chain([held_previous])
        .map(|u| (u, evaluate(q, u).abs()))
        .min_by(|(a, qa), (b, qb)| {
            qa.total_cmp(qb)
                .then((a - previous).abs().total_cmp(&(b - previous).abs()))
        })
        .map_or(held_previous, |(u, _)| u);
    Ok(SisoSolution {
        input,
        residual: evaluate(q, input).abs(),
        choice: SisoChoice::MinimumResidual,
    })
}

/// `a_0 + a_1 u + … + a_d u^d` by Horner's rule.
fn evaluate(coefficients: &[f64], u: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |p, &a| p * u + a)
}

/// The polynomial and its derivative at `u` by Horner's rule.
fn evaluate_with_derivative(coefficients: &[f64], u: f64) -> (f64, f64) {
    coefficients
        .iter()
        .rev()
        .fold((0.0, 0.0), |(p, dp), &a| (p * u + a, dp * u + p))
}

/// Whether `u` is a root to working precision: `|q(u)| ≤ tol · Σ_j |a_j| |u|^j`.
fn is_root(coefficients: &[f64], u: f64) -> bool {
    let scale = coefficients
        .iter()
        .rev()
        .fold(0.0, |s, &a| s * u.abs() + a.abs());
    evaluate(coefficients, u).abs() <= ROOT_BACKWARD_TOLERANCE * scale
}

/// Up to [`POLISH_STEPS`] Newton steps on `p(u) = 0` from `u`, each kept only if it reduces
/// `|p|`.
fn polish(coefficients: &[f64], mut u: f64) -> f64 {
    let (mut p, mut dp) = evaluate_with_derivative(coefficients, u);
    for _ in 0..POLISH_STEPS {
        if p == 0.0 || dp == 0.0 {
            break;
        }
        let next = u - p / dp;
        let (next_p, next_dp) = evaluate_with_derivative(coefficients, next);
        if next_p.is_nan() || next_p.abs() >= p.abs() {
            break;
        }
        (u, p, dp) = (next, next_p, next_dp);
    }
    u
}
