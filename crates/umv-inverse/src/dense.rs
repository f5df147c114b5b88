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

    use super::{cholesky_solve, lu_solve};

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
        // NaN never passes.
        let nan = SMatrix::<f64, 3, 3>::repeat(f64::NAN);
        assert!(lu_solve(&nan, &b, 0.0).is_none());
        assert!(cholesky_solve(&nan, &b, 0.0).is_none());
    }
}
