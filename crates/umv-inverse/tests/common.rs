//! Test problems, independent references and the checks the property tests (and the
//! mutant tests that prove those checks can fail) share.

use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_inverse::{Limits, MAX_DIM, Matrix, PolynomialModel, Vector};

/// A seeded generator for test problems.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A vector with leading `len` entries uniform in `[-scale, scale]`, zero beyond.
pub fn random_vector(rng: &mut ChaCha8Rng, len: usize, scale: f64) -> Vector {
    Vector::from_fn(|i, _| {
        if i < len {
            rng.random_range(-scale..=scale)
        } else {
            0.0
        }
    })
}

/// A model with every coefficient uniform in `[-scale, scale]` (no conditioning promised).
pub fn random_model(
    rng: &mut ChaCha8Rng,
    r: usize,
    n: usize,
    degree: usize,
    scale: f64,
) -> PolynomialModel {
    let mut model = PolynomialModel::new(r, n, degree).expect("valid dimensions");
    model
        .set_constant(&random_vector(rng, r, scale))
        .expect("finite constant");
    for j in 1..=degree {
        let b = Matrix::from_fn(|_, _| rng.random_range(-scale..=scale));
        model.set_coefficient(j, &b).expect("finite coefficient");
    }
    model
}

/// A model whose Jacobian has a dominant, full-rank leading `min(r, n)` block on the unit box
/// `|u_i| ≤ 1`: `|B_1[(i, i)]| ∈ [1, 2]` with a random sign, every other entry of
/// `B_1..B_N` uniform in `±a`, `a = 1 / (4 N² max(r, n))`. With `Σ_j j ≤ N²`, each diagonal
/// entry of `J(u)` is at least 3/4 in magnitude and each row's (and column's) other entries
/// in the block sum to less than 1/4, so `J(u)` is strictly diagonally dominant there.
pub fn well_conditioned(
    rng: &mut ChaCha8Rng,
    r: usize,
    n: usize,
    degree: usize,
) -> PolynomialModel {
    let mut model = PolynomialModel::new(r, n, degree).expect("valid dimensions");
    model
        .set_constant(&random_vector(rng, r, 1.0))
        .expect("finite constant");
    let a = 1.0 / (4.0 * (degree * degree * r.max(n)) as f64);
    for j in 1..=degree {
        let b = Matrix::from_fn(|row, col| {
            if j == 1 && row == col {
                let magnitude = rng.random_range(1.0..=2.0);
                if rng.random_bool(0.5) {
                    magnitude
                } else {
                    -magnitude
                }
            } else {
                rng.random_range(-a..=a)
            }
        });
        model.set_coefficient(j, &b).expect("finite coefficient");
    }
    model
}

/// `G(u) = c + Σ_j B_j u^{∘j}` evaluated term by term with `powi` (independent of the
/// crate's Horner evaluation).
pub fn naive_value(model: &PolynomialModel, r: usize, n: usize, u: &Vector) -> Vector {
    let mut value = Vector::zeros();
    for row in 0..r {
        let mut sum = model.constant()[row];
        for j in 1..=model.degree() {
            let b = model.coefficient(j).expect("j in 1..=N");
            for col in 0..n {
                sum += b[(row, col)] * u[col].powi(j as i32);
            }
        }
        value[row] = sum;
    }
    value
}

/// `J(u) = Σ_j j B_j diag(u^{∘(j−1)})` term by term with `powi`.
pub fn naive_jacobian(model: &PolynomialModel, r: usize, n: usize, u: &Vector) -> Matrix {
    let mut jacobian = Matrix::zeros();
    for row in 0..r {
        for col in 0..n {
            let mut sum = 0.0;
            for j in 1..=model.degree() {
                let b = model.coefficient(j).expect("j in 1..=N");
                sum += j as f64 * b[(row, col)] * u[col].powi(j as i32 - 1);
            }
            jacobian[(row, col)] = sum;
        }
    }
    jacobian
}

/// `‖x − G(u)‖₂` by [`naive_value`].
pub fn naive_residual_norm(
    model: &PolynomialModel,
    r: usize,
    n: usize,
    target: &Vector,
    u: &Vector,
) -> f64 {
    let value = naive_value(model, r, n, u);
    (0..r)
        .map(|i| (target[i] - value[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The round-off scale of evaluating `G(u)`: `max_ρ (|c_ρ| + Σ_{j,i} |B_j[(ρ, i)]| |u_i|^j)`.
/// Two correct evaluations of `G` may differ by a few ulps of this.
pub fn evaluation_magnitude(model: &PolynomialModel, r: usize, n: usize, u: &Vector) -> f64 {
    (0..r)
        .map(|row| {
            let mut sum = model.constant()[row].abs();
            for j in 1..=model.degree() {
                let b = model.coefficient(j).expect("j in 1..=N");
                for col in 0..n {
                    sum += b[(row, col)].abs() * u[col].abs().powi(j as i32);
                }
            }
            sum
        })
        .fold(0.0, f64::max)
}

/// The leading `r × n` block as a dynamic matrix.
pub fn block(m: &Matrix, r: usize, n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, n, |i, j| m[(i, j)])
}

/// `u` is finite and inside the limits on its leading `n` entries.
pub fn check_admissible(u: &Vector, limits: &Limits) -> Result<(), String> {
    for i in 0..limits.dim() {
        let (lo, hi) = (limits.lower()[i], limits.upper()[i]);
        if !u[i].is_finite() || u[i] < lo || u[i] > hi {
            return Err(format!(
                "u[{i}] = {} is not finite or outside [{lo}, {hi}]",
                u[i]
            ));
        }
    }
    Ok(())
}

/// The square property: the returned `u` meets the target to `1e-10` (recomputed with the
/// naive evaluation) and took at most `max_iterations` steps.
pub fn check_square_solution(
    model: &PolynomialModel,
    n: usize,
    target: &Vector,
    u: &Vector,
    iterations: u32,
    max_iterations: u32,
) -> Result<(), String> {
    let residual = naive_residual_norm(model, n, n, target, u);
    if residual.is_nan() || residual > 1e-10 {
        return Err(format!("residual {residual:e} > 1e-10"));
    }
    if iterations > max_iterations {
        return Err(format!("{iterations} iterations > {max_iterations}"));
    }
    Ok(())
}

/// The first-order optimality (KKT) conditions of `min ½‖x − G(u)‖²` over the box, with the
/// naive Jacobian: `g = Jᵀ(x − G(u))` (the descent direction) has `|g_i| ≤ tol · ‖J‖_F ‖e‖`
/// for inputs strictly inside the limits, `g_i ≤ tol·…` at a lower limit and `g_i ≥ −tol·…`
/// at an upper limit (the limit holds the input against the descent).
pub fn check_least_squares_optimality(
    model: &PolynomialModel,
    r: usize,
    n: usize,
    target: &Vector,
    u: &Vector,
    limits: &Limits,
    tol: f64,
) -> Result<(), String> {
    let value = naive_value(model, r, n, u);
    let jacobian = naive_jacobian(model, r, n, u);
    let e = Vector::from_fn(|i, _| if i < r { target[i] - value[i] } else { 0.0 });
    let g = jacobian.tr_mul(&e);
    let scale = tol * block(&jacobian, r, n).norm() * e.norm() + 1e-300;
    for i in 0..n {
        let (lo, hi) = (limits.lower()[i], limits.upper()[i]);
        let ok = if u[i] <= lo && u[i] >= hi {
            true
        } else if u[i] <= lo {
            g[i] <= scale
        } else if u[i] >= hi {
            g[i] >= -scale
        } else {
            g[i].abs() <= scale
        };
        if !ok {
            return Err(format!(
                "optimality fails at input {i}: u = {}, limits [{lo}, {hi}], (Jᵀe)_i = {:e}, allowed {scale:e}",
                u[i], g[i]
            ));
        }
    }
    Ok(())
}

/// The minimum-norm property of a step `Δ` for `J Δ = e` (`J` of full row rank `r < n`):
/// `Δ` equals `J⁺ e = Q R⁻ᵀ e` from the Householder QR `Jᵀ = Q R` (nalgebra, independent of
/// the solver's Cholesky on `J Jᵀ`), to `tol · (1 + ‖J⁺e‖)`.
///
/// (nalgebra 0.35's SVD `pseudo_inverse` is not used: on these well-conditioned 5 × 6
/// problems it is off by ~1e-9, where QR and the normal equations agree to 1e-16.)
pub fn check_minimum_norm_step(
    jacobian: &Matrix,
    e: &Vector,
    step: &Vector,
    r: usize,
    n: usize,
    tol: f64,
) -> Result<(), String> {
    let reference =
        minimum_norm_solution(&block(jacobian, r, n), &DMatrix::from_fn(r, 1, |i, _| e[i]))?;
    let step = DMatrix::from_fn(n, 1, |i, _| step[i]);
    let error = (&step - &reference).norm();
    let allowed = tol * (1.0 + reference.norm());
    if error.is_nan() || error > allowed {
        return Err(format!(
            "step {:?} differs from J⁺e {:?} by {error:e} > {allowed:e}",
            step.as_slice(),
            reference.as_slice()
        ));
    }
    Ok(())
}

/// `J⁺ b` for a wide `J` of full row rank: `Jᵀ = Q R`, `Δ = Q R⁻ᵀ b`.
pub fn minimum_norm_solution(j: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
    let qr = j.transpose().qr();
    let z = qr
        .r()
        .transpose()
        .solve_lower_triangular(b)
        .ok_or("J is rank-deficient")?;
    Ok(qr.q() * z)
}

/// The least-squares solution `argmin ‖J u − b‖` for a tall `J` of full column rank:
/// `J = Q R`, `u = R⁻¹ Qᵀ b`.
pub fn least_squares_solution(j: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
    let qr = j.clone().qr();
    qr.r()
        .solve_upper_triangular(&(qr.q().transpose() * b))
        .ok_or_else(|| "J is rank-deficient".to_string())
}

/// Unused capacity must stay zero: entries beyond `n` of a returned input.
pub fn check_padding(u: &Vector, n: usize) -> Result<(), String> {
    match (n..MAX_DIM).find(|&i| u[i] != 0.0) {
        Some(i) => Err(format!("padding entry u[{i}] = {} is not zero", u[i])),
        None => Ok(()),
    }
}
