//! The polynomial model (Eqs. 5–6, 12): value and Jacobian against term-by-term evaluation
//! and finite differences, padding, and validation of its constructor and setters.

use proptest::prelude::*;
use umv_inverse::{InputModel, InverseError, MAX_DEGREE, MAX_DIM, Matrix, PolynomialModel, Vector};

use crate::common::{naive_jacobian, naive_value, random_model, random_vector, rng};

proptest! {
    /// Horner's rule agrees with `c + Σ_j B_j u^{∘j}` and `Σ_j j B_j diag(u^{∘(j−1)})` summed
    /// term by term, zero in the unused rows, and leaves the unused Jacobian columns alone.
    #[test]
    fn value_and_jacobian_match_term_by_term_sums(
        r in 1..=MAX_DIM, n in 1..=MAX_DIM, degree in 1..=MAX_DEGREE, seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let model = random_model(&mut rng, r, n, degree, 2.0);
        let u = random_vector(&mut rng, n, 1.5);
        let mut value = Vector::repeat(f64::NAN);
        let mut jacobian = Matrix::repeat(f64::NAN);
        model.value_and_jacobian(&u, &mut value, &mut jacobian);
        let mut value_only = Vector::repeat(f64::NAN);
        model.value(&u, &mut value_only);
        let expected_value = naive_value(&model, r, n, &u);
        let expected_jacobian = naive_jacobian(&model, r, n, &u);
        // Terms are at most 2 · 1.5⁵ · 6 · 5 ≈ 460 in size: round-off is far below 1e-11.
        // `value` is zero beyond r; the first n columns of `jacobian` are written (zero
        // beyond r), the others left as they were.
        prop_assert!((value - expected_value).amax() <= 1e-11);
        prop_assert!((value_only - expected_value).amax() <= 1e-11);
        let written = jacobian.columns(0, n);
        prop_assert!((written - expected_jacobian.columns(0, n)).amax() <= 1e-11);
        prop_assert!(jacobian.columns(n, MAX_DIM - n).iter().all(|x| x.is_nan()));
    }

    /// The Jacobian is the derivative: central differences agree to O(h²).
    #[test]
    fn jacobian_matches_central_differences(
        r in 1..=MAX_DIM, n in 1..=MAX_DIM, degree in 1..=MAX_DEGREE, seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let model = random_model(&mut rng, r, n, degree, 2.0);
        let u = random_vector(&mut rng, n, 1.0);
        let mut value = Vector::zeros();
        let mut jacobian = Matrix::zeros();
        model.value_and_jacobian(&u, &mut value, &mut jacobian);
        let h = 1e-5;
        for col in 0..n {
            let (mut plus, mut minus) = (u, u);
            plus[col] += h;
            minus[col] -= h;
            let (mut g_plus, mut g_minus) = (Vector::zeros(), Vector::zeros());
            model.value(&plus, &mut g_plus);
            model.value(&minus, &mut g_minus);
            for row in 0..r {
                let difference = (g_plus[row] - g_minus[row]) / (2.0 * h);
                prop_assert!(
                    (difference - jacobian[(row, col)]).abs() <= 1e-6,
                    "J[({row}, {col})] = {} but the central difference is {difference}",
                    jacobian[(row, col)]
                );
            }
        }
    }
}

/// Eq. 12 written out: the 2-input 3-output cubic U-model,
/// `Y_ρ = B_0ρ + Σ_i (B_1ρi U_i + B_2ρi U_i² + B_3ρi U_i³)`.
#[test]
fn two_input_three_output_cubic_is_eq_12() {
    let mut model = PolynomialModel::new(3, 2, 3).expect("valid dimensions");
    let c = Vector::from_column_slice(&[0.5, -1.0, 2.0, 0.0, 0.0, 0.0]);
    model.set_constant(&c).expect("finite");
    // B_j[(ρ, i)] = j + 10 ρ + 100 i (distinct, so a transposition would show).
    for j in 1..=3 {
        let b = Matrix::from_fn(|rho, i| j as f64 + 10.0 * rho as f64 + 100.0 * i as f64);
        model.set_coefficient(j, &b).expect("finite");
    }
    let (u1, u2) = (0.3_f64, -0.7_f64);
    let u = Vector::from_column_slice(&[u1, u2, 0.0, 0.0, 0.0, 0.0]);
    let mut y = Vector::zeros();
    model.value(&u, &mut y);
    for rho in 0..3 {
        let b = |j: usize, i: usize| j as f64 + 10.0 * rho as f64 + 100.0 * i as f64;
        let expected = c[rho]
            + b(1, 0) * u1
            + b(2, 0) * u1 * u1
            + b(3, 0) * u1 * u1 * u1
            + b(1, 1) * u2
            + b(2, 1) * u2 * u2
            + b(3, 1) * u2 * u2 * u2;
        assert!(
            (y[rho] - expected).abs() < 1e-12,
            "row {rho}: {} vs {expected}",
            y[rho]
        );
    }
    assert_eq!(&y.rows(3, 3).into_owned(), &nalgebra::Vector3::zeros());
}

#[test]
fn constructor_rejects_out_of_range_dimensions_and_degree() {
    assert!(matches!(
        PolynomialModel::new(0, 2, 3),
        Err(InverseError::DimensionOutOfRange { got: 0, .. })
    ));
    assert!(matches!(
        PolynomialModel::new(2, MAX_DIM + 1, 3),
        Err(InverseError::DimensionOutOfRange {
            got: 7,
            max: MAX_DIM,
            ..
        })
    ));
    assert!(matches!(
        PolynomialModel::new(2, 2, 0),
        Err(InverseError::DegreeOutOfRange { got: 0, .. })
    ));
    assert!(matches!(
        PolynomialModel::new(2, 2, MAX_DEGREE + 1),
        Err(InverseError::DegreeOutOfRange {
            got: 6,
            max: MAX_DEGREE
        })
    ));
}

#[test]
fn setters_reject_bad_indices_and_non_finite_entries_and_leave_the_model_unchanged() {
    let mut model = PolynomialModel::new(2, 3, 2).expect("valid dimensions");
    let ones = Matrix::repeat(1.0);
    model.set_coefficient(1, &ones).expect("finite");
    let before = model.clone();
    for j in [0, 3] {
        assert_eq!(
            model.set_coefficient(j, &ones),
            Err(InverseError::CoefficientIndexOutOfRange { got: j, degree: 2 })
        );
    }
    let mut bad = ones;
    bad[(1, 2)] = f64::NAN;
    assert!(matches!(
        model.set_coefficient(2, &bad),
        Err(InverseError::NonFiniteMatrix { row: 1, col: 2, .. })
    ));
    let mut bad_constant = Vector::zeros();
    bad_constant[1] = f64::INFINITY;
    assert!(matches!(
        model.set_constant(&bad_constant),
        Err(InverseError::NonFiniteVector { index: 1, .. })
    ));
    assert_eq!(model, before);
    // Entries outside the leading r × n block are ignored, even if NaN, and stored as zero.
    let mut padded = Matrix::repeat(f64::NAN);
    padded.view_mut((0, 0), (2, 3)).fill(2.0);
    model
        .set_coefficient(2, &padded)
        .expect("only the 2 × 3 block is read");
    let stored = model.coefficient(2).expect("j = 2 exists");
    assert_eq!(stored.view((0, 0), (2, 3)).sum(), 12.0);
    assert_eq!(stored.sum(), 12.0);
    assert!(model.coefficient(0).is_none() && model.coefficient(3).is_none());
}
