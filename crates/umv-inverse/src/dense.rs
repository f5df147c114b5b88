//! Small dense linear solves at the problem's exact size.
//!
//! The solver's vectors and matrices have the fixed capacity [`MAX_DIM`]; a step needs a
//! `D × D` solve with `D ≤ MAX_DIM` known only at run time. These functions dispatch once on
//! `D` to code monomorphised for that size (`SMatrix<f64, D, D>`, loops the compiler
//! unrolls), rather than factorising a zero-padded 6 × 6.

use nalgebra::{SMatrix, SVector};
use num_traits::Float;

use crate::{MAX_DIM, Matrix, Vector};

/// Solves `A x = b` for the leading `dim × dim` block of `a` by Gaussian elimination with
/// partial pivoting.
///
/// Returns `None` when a pivot is zero or NaN, or when the smallest pivot magnitude is below
/// `min_pivot_ratio` times the largest (numerically singular).
pub(crate) fn solve_square(
    dim: usize,
    a: &Matrix,
    b: &Vector,
    min_pivot_ratio: f64,
) -> Option<Vector> {
    match dim {
        1 => lu_solve::<1>(a, b, min_pivot_ratio),
        2 => lu_solve::<2>(a, b, min_pivot_ratio),
        3 => lu_solve::<3>(a, b, min_pivot_ratio),
        4 => lu_solve::<4>(a, b, min_pivot_ratio),
        5 => lu_solve::<5>(a, b, min_pivot_ratio),
        6 => lu_solve::<6>(a, b, min_pivot_ratio),
        _ => None,
    }
}

/// Solves `A x = b` for the leading `dim × dim` block of a symmetric `a` by Cholesky
/// factorisation `A = L Lᵀ`.
///
/// Returns `None` when `A` is not numerically positive definite: a non-positive (or NaN)
/// pivot, or a smallest diagonal entry of `L` below `min_pivot_ratio` times the largest.
pub(crate) fn solve_symmetric_positive(
    dim: usize,
    a: &Matrix,
    b: &Vector,
    min_pivot_ratio: f64,
) -> Option<Vector> {
    match dim {
        1 => cholesky_solve::<1>(a, b, min_pivot_ratio),
        2 => cholesky_solve::<2>(a, b, min_pivot_ratio),
        3 => cholesky_solve::<3>(a, b, min_pivot_ratio),
        4 => cholesky_solve::<4>(a, b, min_pivot_ratio),
        5 => cholesky_solve::<5>(a, b, min_pivot_ratio),
        6 => cholesky_solve::<6>(a, b, min_pivot_ratio),
        _ => None,
    }
}

/// [`solve_square`] at the static size `D`.
fn lu_solve<const D: usize>(a: &Matrix, b: &Vector, min_pivot_ratio: f64) -> Option<Vector> {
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
    let mut out = Vector::zeros();
    for i in 0..D {
        out[i] = x[i];
    }
    Some(out)
}

/// [`solve_symmetric_positive`] at the static size `D`.
fn cholesky_solve<const D: usize>(a: &Matrix, b: &Vector, min_pivot_ratio: f64) -> Option<Vector> {
    // Lower triangle of `l` holds L; only the lower triangle of `a` is read.
    let mut l: SMatrix<f64, D, D> = SMatrix::zeros();
    let mut largest = 0.0_f64;
    let mut smallest = f64::INFINITY;
    for j in 0..D {
        let mut diagonal = a[(j, j)];
        for k in 0..j {
            diagonal -= l[(j, k)] * l[(j, k)];
        }
        if diagonal.is_nan() || diagonal <= 0.0 {
            return None;
        }
        let l_jj = Float::sqrt(diagonal);
        l[(j, j)] = l_jj;
        largest = largest.max(l_jj);
        smallest = smallest.min(l_jj);
        for i in j + 1..D {
            let mut sum = a[(i, j)];
            for k in 0..j {
                sum -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = sum / l_jj;
        }
    }
    if smallest < min_pivot_ratio * largest {
        return None;
    }
    // L y = b, then Lᵀ x = y.
    let mut x: SVector<f64, D> = b.fixed_rows::<D>(0).into_owned();
    for i in 0..D {
        let mut sum = x[i];
        for k in 0..i {
            sum -= l[(i, k)] * x[k];
        }
        x[i] = sum / l[(i, i)];
    }
    for i in (0..D).rev() {
        let mut sum = x[i];
        for k in i + 1..D {
            sum -= l[(k, i)] * x[k];
        }
        x[i] = sum / l[(i, i)];
    }
    Some(widen(&x))
}

/// Pads a `D`-vector with zeros to the fixed capacity.
fn widen<const D: usize>(x: &SVector<f64, D>) -> Vector {
    let mut out = Vector::zeros();
    out.fixed_rows_mut::<D>(0).copy_from(x);
    out
}

// `D ≤ MAX_DIM` is what makes the fixed views above valid.
const _: () = assert!(MAX_DIM == 6, "the size dispatch above covers 1..=6");
