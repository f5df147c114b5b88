//! The polynomial model (Eqs. 5–6, 12): value and Jacobian against term-by-term evaluation
//! and finite differences, padding, and validation of its constructor and setters.

use proptest::prelude::*;
use umv_inverse::{
    InputModel, InverseError, Limits, MAX_DEGREE, MAX_DIM, Matrix, PolynomialModel, Solver, Vector,
};

use crate::common::{naive_jacobian, naive_value, random_model, random_vector, rng};

/// A polynomial that hides what it is ([`InputModel::as_polynomial`] is `None`), so the
/// solver evaluates it through the padded, dynamic path.
struct Opaque<'a>(&'a PolynomialModel);

impl InputModel for Opaque<'_> {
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
}

proptest! {
    /// The solver's exact-size evaluation of a polynomial gives the same solves as the padded
    /// one, bit for bit, whatever the shape, degree and limits (undamped, damped, limited).
    #[test]
    fn exact_size_evaluation_solves_bit_for_bit_as_the_padded_one(
        r in 1..=MAX_DIM, n in 1..=MAX_DIM, degree in 1..=MAX_DEGREE, bound in 0.1..2.0_f64,
        seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let model = random_model(&mut rng, r, n, degree, 1.0);
        let target = random_vector(&mut rng, r, 2.0);
        let warm_start = random_vector(&mut rng, n, 1.0);
        let limits = Limits::symmetric(n, bound).expect("valid");
        let solver = Solver::default();
        let (u, report) = solver.solve(&model, &target, &warm_start, &limits).expect("finite");
        let (u_padded, report_padded) = solver
            .solve(&Opaque(&model), &target, &warm_start, &limits)
            .expect("finite");
        let bits = |v: &Vector| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(bits(&u), bits(&u_padded));
        prop_assert_eq!(report.iterations, report_padded.iterations);
        prop_assert_eq!(report.stop, report_padded.stop);
        prop_assert_eq!(report.residual_norm.to_bits(), report_padded.residual_norm.to_bits());
    }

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
/// The padding is zero whatever `u` is: an infinite or NaN input makes the used rows
/// non-finite, never the rows beyond r of `value` or of the written Jacobian columns.
#[test]
fn padding_stays_zero_for_non_finite_inputs() {
    let mut rng = rng(7);
    for r in 1..MAX_DIM {
        for degree in 1..=MAX_DEGREE {
            let n = 2;
            let model = random_model(&mut rng, r, n, degree, 2.0);
            for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                let mut u = Vector::zeros();
                u[1] = bad;
                let mut value = Vector::repeat(f64::NAN);
                let mut jacobian = Matrix::repeat(f64::NAN);
                model.value_and_jacobian(&u, &mut value, &mut jacobian);
                assert!(
                    value.rows(r, MAX_DIM - r).iter().all(|&x| x == 0.0),
                    "r = {r}, degree {degree}, u = {bad}: {value}"
                );
                assert!(
                    jacobian
                        .view((r, 0), (MAX_DIM - r, n))
                        .iter()
                        .all(|&x| x == 0.0),
                    "r = {r}, degree {degree}, u = {bad}: {jacobian}"
                );
            }
        }
    }
}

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

/// Loading row by row gives the same model as loading matrix by matrix.
#[test]
fn set_row_matches_the_matrix_setters() {
    let (r, n, degree) = (3, 2, 3);
    let b = |j: usize, row: usize, col: usize| (j * 100 + row * 10 + col) as f64 - 7.5;
    let c = [0.5, -1.0, 2.0];
    let mut by_matrix = PolynomialModel::new(r, n, degree).expect("valid dimensions");
    by_matrix
        .set_constant(&Vector::from_fn(|i, _| c.get(i).copied().unwrap_or(0.0)))
        .expect("finite");
    for j in 1..=degree {
        by_matrix
            .set_coefficient(j, &Matrix::from_fn(|row, col| b(j, row, col)))
            .expect("finite");
    }
    let mut by_row = PolynomialModel::new(r, n, degree).expect("valid dimensions");
    for (row, &c_row) in c.iter().enumerate() {
        let coefficients: Vec<f64> = (1..=degree)
            .flat_map(|j| (0..n).map(move |col| b(j, row, col)))
            .collect();
        by_row.set_row(row, c_row, &coefficients).expect("finite");
    }
    assert_eq!(by_row, by_matrix);
}

#[test]
fn set_row_rejects_bad_rows_lengths_and_non_finite_entries_and_leaves_the_model_unchanged() {
    let mut model = PolynomialModel::new(2, 3, 2).expect("valid dimensions");
    model.set_row(0, 1.0, &[1.0; 6]).expect("finite");
    let before = model.clone();
    assert_eq!(
        model.set_row(2, 0.0, &[0.0; 6]),
        Err(InverseError::RowIndexOutOfRange { got: 2, rows: 2 })
    );
    assert_eq!(
        model.set_row(1, 0.0, &[0.0; 5]),
        Err(InverseError::Dimension {
            what: "row coefficients (N·n)",
            expected: 6,
            got: 5
        })
    );
    assert!(matches!(
        model.set_row(1, f64::NAN, &[0.0; 6]),
        Err(InverseError::NonFiniteVector { index: 1, .. })
    ));
    // Entry 4 is B_2[(1, 1)].
    let mut bad = [0.0; 6];
    bad[4] = f64::INFINITY;
    assert!(matches!(
        model.set_row(1, 0.0, &bad),
        Err(InverseError::NonFiniteMatrix { row: 1, col: 1, .. })
    ));
    // Every entry names its input: entry j·n + i is B_{j+1}[(1, i)].
    for power in 0..2 {
        for input in 0..3 {
            let mut bad = [0.0; 6];
            bad[power * 3 + input] = f64::NAN;
            assert!(
                matches!(
                    model.set_row(1, 0.0, &bad),
                    Err(InverseError::NonFiniteMatrix { row: 1, col, .. }) if col == input
                ),
                "B_{}, input {input}",
                power + 1
            );
        }
    }
    assert_eq!(model, before);
}
