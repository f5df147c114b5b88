//! Small dense linear solves at a compile-time size `D ≤ MAX_DIM`.

use nalgebra::{SMatrix, SVector};
use num_traits::Float;

/// Solves `A x = b` by Gaussian elimination with partial pivoting.
///
/// Returns `None` when a pivot is zero or NaN, or when the smallest pivot magnitude is below
/// `min_pivot_ratio` times the largest (numerically singular).
pub(crate) fn lu_solve<const D: usize>(
    a: &SMatrix<f64, D, D>,
    b: &SVector<f64, D>,
    min_pivot_ratio: f64,
) -> Option<SVector<f64, D>> {
    // Row-major copies, so that a row swap is one array swap.
    let mut m = [[0.0; D]; D];
    let mut x = [0.0; D];
    for i in 0..D {
        for j in 0..D {
            m[i][j] = a[(i, j)];
        }
        x[i] = b[i];
    }
    let mut largest_pivot = 0.0_f64;
    let mut smallest_pivot = f64::INFINITY;
    for k in 0..D {
        let mut pivot_row = k;
        let mut pivot_abs = Float::abs(m[k][k]);
        for (i, row) in m.iter().enumerate().skip(k + 1) {
            let candidate = Float::abs(row[k]);
            if candidate > pivot_abs {
                pivot_row = i;
                pivot_abs = candidate;
            }
        }
        if pivot_abs.is_nan() || pivot_abs == 0.0 {
            return None;
        }
        m.swap(k, pivot_row);
        x.swap(k, pivot_row);
        largest_pivot = largest_pivot.max(pivot_abs);
        smallest_pivot = smallest_pivot.min(pivot_abs);
        let pivot_row = m[k];
        for i in k + 1..D {
            let factor = m[i][k] / pivot_row[k];
            for j in k + 1..D {
                m[i][j] -= factor * pivot_row[j];
            }
            x[i] -= factor * x[k];
        }
    }
    if smallest_pivot < min_pivot_ratio * largest_pivot {
        return None;
    }
    for k in (0..D).rev() {
        let mut sum = x[k];
        for j in k + 1..D {
            sum -= m[k][j] * x[j];
        }
        x[k] = sum / m[k][k];
    }
    Some(SVector::from(x))
}

/// Smallest `|det A| / (64 a³)` (`a = max |A_ij|`) for which [`cramer_solve3`] answers
/// (and `|det A| / (4 a²)` for [`cramer_solve2`]): then `κ_∞(A) ≤ 10⁴`, so Cramer's rule
/// loses at most about four digits, as LU would.
const CRAMER_MIN_DETERMINANT_RATIO: f64 = 1e-4;

/// Solves the 3 × 3 system `A x = b` by Cramer's rule, `x = adj(A) b / det A`: one division,
/// and every product independent of the others, so its latency is a fraction of
/// [`lu_solve`]'s (whose back-substitution chains three divisions).
///
/// Answers only where that is as accurate as LU and where [`lu_solve`] with the same
/// `min_pivot_ratio` would not call `A` singular: when `|det A| ≥ 64 max(min_pivot_ratio,
/// 10⁻⁴) a³`. (Partial pivoting keeps every pivot `|u_kk| ≤ 4a`, and
/// `|det A| = Π |u_kk|`, so the smallest pivot is at least `|det A| / (16 a²)` and the
/// pivot ratio at least `|det A| / (64 a³)`.) Otherwise `None`: the caller then solves by
/// LU, which decides singularity as before; likewise for entries beyond 10^±90.
pub(crate) fn cramer_solve3(
    a: &SMatrix<f64, 3, 3>,
    b: &SVector<f64, 3>,
    min_pivot_ratio: f64,
) -> Option<SVector<f64, 3>> {
    let m = |i: usize, j: usize| a[(i, j)];
    // Cofactors of the first row, then the rest of the adjugate.
    let c00 = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
    let c01 = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
    let c02 = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
    let det = m(0, 0) * c00 + m(0, 1) * c01 + m(0, 2) * c02;
    let largest = a
        .iter()
        .fold(0.0_f64, |largest, v| largest.max(Float::abs(*v)));
    let threshold = 64.0 * min_pivot_ratio.max(CRAMER_MIN_DETERMINANT_RATIO);
    // Entries far from 1 (their cubes, and the determinant, near the ends of the exponent
    // range) go to LU; the comparisons are false for NaN.
    let in_range = (1e-90..=1e90).contains(&largest);
    if !(in_range && Float::abs(det) >= threshold * (largest * largest * largest)) {
        return None;
    }
    let inv_det = 1.0 / det;
    let c10 = m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2);
    let c11 = m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0);
    let c12 = m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1);
    let c20 = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
    let c21 = m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2);
    let c22 = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    // x_i = Σ_k C_ki b_k / det (the adjugate is the transposed cofactor matrix).
    Some(SVector::from([
        (c00 * b[0] + c10 * b[1] + c20 * b[2]) * inv_det,
        (c01 * b[0] + c11 * b[1] + c21 * b[2]) * inv_det,
        (c02 * b[0] + c12 * b[1] + c22 * b[2]) * inv_det,
    ]))
}

/// [`cramer_solve3`] for 2 × 2: `x = [a₁₁ b₀ − a₀₁ b₁, a₀₀ b₁ − a₁₀ b₀] / det A`, answering
/// when `|det A| ≥ 4 max(min_pivot_ratio, 10⁻⁴) a²` (pivots `|u_kk| ≤ 2a`, so the pivot
/// ratio is at least `|det A| / (4a²)`, and `κ_∞(A) ≤ 4a²/|det A| ≤ 10⁴`).
pub(crate) fn cramer_solve2(
    a: &SMatrix<f64, 2, 2>,
    b: &SVector<f64, 2>,
    min_pivot_ratio: f64,
) -> Option<SVector<f64, 2>> {
    let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
    let largest = a
        .iter()
        .fold(0.0_f64, |largest, v| largest.max(Float::abs(*v)));
    let threshold = 4.0 * min_pivot_ratio.max(CRAMER_MIN_DETERMINANT_RATIO);
    let in_range = (1e-90..=1e90).contains(&largest);
    if !(in_range && Float::abs(det) >= threshold * (largest * largest)) {
        return None;
    }
    let inv_det = 1.0 / det;
    Some(SVector::from([
        (a[(1, 1)] * b[0] - a[(0, 1)] * b[1]) * inv_det,
        (a[(0, 0)] * b[1] - a[(1, 0)] * b[0]) * inv_det,
    ]))
}

/// Solves `A x = b` for a symmetric `A` by the Cholesky factorisation `A = L Lᵀ` (only the
/// lower triangle of `A` is read).
///
/// Returns `None` when `A` is not numerically positive definite: a non-positive (or NaN)
/// pivot `d_j = L_jj²`, or a smallest pivot below `min_pivot_ratio` times the largest. (For a
/// normal matrix `A = JᵀJ` the pivots scale as the squares of `J`'s: a rank-deficient `J`
/// leaves pivots of order `ε ‖A‖`, which this test catches for any ratio above `ε`.)
pub(crate) fn cholesky_solve<const D: usize>(
    a: &SMatrix<f64, D, D>,
    b: &SVector<f64, D>,
    min_pivot_ratio: f64,
) -> Option<SVector<f64, D>> {
    let mut l = [[0.0; D]; D];
    let mut largest = 0.0_f64;
    let mut smallest = f64::INFINITY;
    for j in 0..D {
        let row_j = l[j];
        let diagonal = a[(j, j)] - dot(&row_j[..j], &row_j[..j]);
        if diagonal.is_nan() || diagonal <= 0.0 {
            return None;
        }
        largest = largest.max(diagonal);
        smallest = smallest.min(diagonal);
        let l_jj = Float::sqrt(diagonal);
        l[j][j] = l_jj;
        for i in j + 1..D {
            l[i][j] = (a[(i, j)] - dot(&l[i][..j], &row_j[..j])) / l_jj;
        }
    }
    if smallest < min_pivot_ratio * largest {
        return None;
    }
    // L y = b, then Lᵀ x = y.
    let mut x = [0.0; D];
    for i in 0..D {
        let mut sum = b[i];
        for k in 0..i {
            sum -= l[i][k] * x[k];
        }
        x[i] = sum / l[i][i];
    }
    for i in (0..D).rev() {
        let mut sum = x[i];
        for k in i + 1..D {
            sum -= l[k][i] * x[k];
        }
        x[i] = sum / l[i][i];
    }
    Some(SVector::from(x))
}

/// `Σ_k a_k b_k`.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector, SMatrix, SVector};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::{
        CRAMER_MIN_DETERMINANT_RATIO, cholesky_solve, cramer_solve2, cramer_solve3, lu_solve,
    };

    fn random_matrix<const D: usize>(rng: &mut ChaCha8Rng) -> SMatrix<f64, D, D> {
        SMatrix::from_fn(|_, _| rng.random_range(-1.0..=1.0))
    }

    /// Both solvers agree with nalgebra's own LU and Cholesky on random systems.
    fn agree_with_nalgebra<const D: usize>() {
        let mut rng = ChaCha8Rng::seed_from_u64(D as u64);
        for _ in 0..200 {
            // Diagonally dominant, and its Gram matrix shifted by I: well-conditioned.
            let a = random_matrix::<D>(&mut rng) + SMatrix::<f64, D, D>::identity() * D as f64;
            let b = SVector::<f64, D>::from_fn(|_, _| rng.random_range(-1.0..=1.0));
            let dynamic_b = DVector::from_column_slice(b.as_slice());
            let expected = DMatrix::from_column_slice(D, D, a.as_slice())
                .lu()
                .solve(&dynamic_b)
                .expect("invertible");
            let x = lu_solve(&a, &b, 1e-12).expect("invertible");
            assert!(
                (DVector::from_column_slice(x.as_slice()) - expected).amax() < 1e-12,
                "LU, D = {D}"
            );
            let spd = a.transpose() * a + SMatrix::<f64, D, D>::identity();
            let expected = DMatrix::from_column_slice(D, D, spd.as_slice())
                .cholesky()
                .expect("positive definite")
                .solve(&dynamic_b);
            let x = cholesky_solve(&spd, &b, 1e-12).expect("positive definite");
            assert!(
                (DVector::from_column_slice(x.as_slice()) - expected).amax() < 1e-10,
                "Cholesky, D = {D}"
            );
        }
    }

    #[test]
    fn solvers_agree_with_nalgebra_at_every_size() {
        agree_with_nalgebra::<1>();
        agree_with_nalgebra::<2>();
        agree_with_nalgebra::<3>();
        agree_with_nalgebra::<4>();
        agree_with_nalgebra::<5>();
        agree_with_nalgebra::<6>();
    }

    #[test]
    fn singular_and_ill_conditioned_systems_are_refused() {
        let b = SVector::<f64, 3>::repeat(1.0);
        // Rank 2: the third row is the sum of the first two.
        let singular = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 5.0, 7.0, 9.0);
        assert!(lu_solve(&singular, &b, 1e-12).is_none());
        assert!(cholesky_solve(&(singular.transpose() * singular), &b, 1e-12).is_none());
        // Well within f64 but below the pivot ratio asked for.
        let stiff = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([1.0, 1.0, 1e-9]));
        assert!(lu_solve(&stiff, &b, 1e-6).is_none());
        assert!(lu_solve(&stiff, &b, 1e-12).is_some());
        assert!(cholesky_solve(&stiff, &b, 1e-6).is_none());
        assert!(cholesky_solve(&stiff, &b, 1e-12).is_some());
        // A smallest pivot of exactly the ratio times the largest is not below it: the
        // pivots of diag(1, 10⁻⁶) are 1 and 10⁻⁶ exactly.
        let boundary = SMatrix::<f64, 2, 2>::from_diagonal(&SVector::from([1.0, 1e-6]));
        let x = cholesky_solve(&boundary, &SVector::from([1.0, 1.0]), 1e-6).expect("at the ratio");
        assert!((x - SVector::from([1.0, 1e6])).amax() <= 1e-9);
        let x = lu_solve(&boundary, &SVector::from([1.0, 1.0]), 1e-6).expect("at the ratio");
        assert_eq!(x, SVector::from([1.0, 1e6]));
        // NaN never passes.
        let nan = SMatrix::<f64, 3, 3>::repeat(f64::NAN);
        assert!(lu_solve(&nan, &b, 0.0).is_none());
        assert!(cholesky_solve(&nan, &b, 0.0).is_none());
    }

    /// A matrix `U diag(σ) Vᵀ` with random orthogonal `U`, `V` (QR of random matrices),
    /// then its columns scaled by `scales`: any condition number, well or badly scaled.
    fn conditioned<const D: usize>(
        rng: &mut ChaCha8Rng,
        sigma: [f64; D],
        scales: [f64; D],
    ) -> SMatrix<f64, D, D> {
        let mut orthogonal = || {
            let m = random_matrix::<D>(rng);
            DMatrix::from_column_slice(D, D, m.as_slice()).qr().q()
        };
        let (u, v) = (orthogonal(), orthogonal());
        let diagonal = DMatrix::from_diagonal(&DVector::from_column_slice(&sigma));
        let a = u * diagonal * v.transpose();
        SMatrix::from_fn(|i, j| a[(i, j)] * scales[j])
    }

    type Solve<const D: usize> =
        fn(&SMatrix<f64, D, D>, &SVector<f64, D>, f64) -> Option<SVector<f64, D>>;

    /// Cramer's rule against LU over condition numbers from 1 to 10¹⁶ and column scales
    /// over twelve decades: where it answers, LU would not have called the matrix singular
    /// (for the default pivot ratio and stricter ones), and the two solutions agree to
    /// within the forward-error bound `c ε κ(A) ‖x‖` of a backward-stable solve; near
    /// singular matrices are left to LU; and well-conditioned ones do take the fast path.
    fn cramer_agrees_with_lu<const D: usize>(cramer: Solve<D>) {
        let mut rng = ChaCha8Rng::seed_from_u64(D as u64 + 10);
        let mut answered = 0;
        for case in 0..20_000 {
            let log_kappa = rng.random_range(0.0..16.0);
            let kappa = 10f64.powf(log_kappa);
            let sigma = core::array::from_fn(|i| match i {
                0 => 1.0,
                i if i == D - 1 => 1.0 / kappa,
                _ => 10f64.powf(-rng.random_range(0.0..=log_kappa)),
            });
            let scaled = case % 2 == 1;
            let scales = if scaled {
                core::array::from_fn(|_| 10f64.powf(rng.random_range(-6.0..6.0)))
            } else {
                [1.0; D]
            };
            let a = conditioned::<D>(&mut rng, sigma, scales);
            let b = SVector::<f64, D>::from_fn(|_, _| rng.random_range(-1.0..=1.0));
            for ratio in [0.0, 1e-12, 1e-6, 1e-3] {
                let Some(x) = cramer(&a, &b, ratio) else {
                    continue;
                };
                let Some(reference) = lu_solve(&a, &b, ratio) else {
                    panic!("Cramer answered where LU (ratio {ratio}) found {a} singular");
                };
                let dynamic = DMatrix::from_column_slice(D, D, a.as_slice());
                let singular = dynamic.singular_values();
                let condition = singular.max() / singular.min();
                let bound = 64.0 * f64::EPSILON * condition * reference.norm();
                assert!(
                    (x - reference).norm() <= bound,
                    "Cramer {x} vs LU {reference}, κ = {condition:e}, for {a}"
                );
                answered += 1;
            }
            if log_kappa < 1.0 && !scaled {
                assert!(cramer(&a, &b, 1e-12).is_some(), "κ < 10: {a}");
            }
            // Far beyond the threshold's condition number: always LU's decision.
            if kappa > 1e8 && !scaled {
                assert!(cramer(&a, &b, 0.0).is_none(), "κ = {kappa:e}: {a}");
            }
        }
        // About a quarter of the cases are within κ ≤ 10⁴, where it answers.
        assert!(
            answered > 2_000,
            "the fast path answered only {answered} times"
        );
    }

    #[test]
    fn cramer_agrees_with_lu_and_defers_ill_conditioned_systems() {
        cramer_agrees_with_lu::<2>(cramer_solve2);
        cramer_agrees_with_lu::<3>(cramer_solve3);
        // The threshold is the documented one.
        assert_eq!(CRAMER_MIN_DETERMINANT_RATIO, 1e-4);
    }

    #[test]
    fn cramer_refuses_singular_and_non_finite_systems() {
        let b = SVector::<f64, 3>::repeat(1.0);
        let singular = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 5.0, 7.0, 9.0);
        assert!(cramer_solve3(&singular, &b, 0.0).is_none());
        assert!(cramer_solve3(&SMatrix::zeros(), &b, 0.0).is_none());
        assert!(cramer_solve3(&SMatrix::repeat(f64::NAN), &b, 0.0).is_none());
        let mut huge = SMatrix::<f64, 3, 3>::identity() * 1e200;
        assert!(cramer_solve3(&huge, &b, 0.0).is_none(), "det overflows");
        huge[(0, 0)] = f64::INFINITY;
        assert!(cramer_solve3(&huge, &b, 0.0).is_none());
        let tiny = SMatrix::<f64, 3, 3>::identity() * 1e-110;
        assert!(cramer_solve3(&tiny, &b, 0.0).is_none(), "det underflows");
        assert!(lu_solve(&tiny, &b, 0.0).is_some());
        assert!(cramer_solve2(&SMatrix::repeat(1.0), &SVector::repeat(1.0), 0.0).is_none());
        assert!(cramer_solve2(&SMatrix::repeat(f64::NAN), &SVector::repeat(1.0), 0.0).is_none());
        let x = cramer_solve2(
            &SMatrix::<f64, 2, 2>::new(0.0, 2.0, 4.0, 0.0),
            &SVector::from([2.0, 4.0]),
            1e-12,
        );
        assert_eq!(x, Some(SVector::from([1.0, 1.0])));
        // Exact on a permuted diagonal.
        let permuted = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 0.0, 0.0, 0.0, 4.0, 8.0, 0.0, 0.0);
        let x = cramer_solve3(&permuted, &SVector::from([2.0, 4.0, 8.0]), 1e-12);
        assert_eq!(x, Some(SVector::from([1.0, 1.0, 1.0])));
    }
}
