//! Bad input gives a typed error: non-finite targets, warm starts and models, mismatched
//! dimensions, invalid limits and settings.

use proptest::prelude::*;
use umv_inverse::{
    InputModel, InverseError, Limits, MAX_DIM, Matrix, PolynomialModel, Solver, SolverSettings,
    Vector,
};

use crate::siso::scalar_model;

/// A model with configurable dimensions and values, for the cases `PolynomialModel`'s own
/// validation rules out.
struct Custom {
    r: usize,
    n: usize,
    value: f64,
    jacobian: f64,
}

impl InputModel for Custom {
    fn output_dim(&self) -> usize {
        self.r
    }
    fn input_dim(&self) -> usize {
        self.n
    }
    fn value(&self, _: &Vector, value: &mut Vector) {
        value.fill(self.value);
    }
    fn value_and_jacobian(&self, u: &Vector, value: &mut Vector, jacobian: &mut Matrix) {
        self.value(u, value);
        jacobian.fill(self.jacobian);
    }
}

fn solve(
    model: &impl InputModel,
    target: &Vector,
    warm: &Vector,
    n: usize,
) -> Result<(), InverseError> {
    Solver::default()
        .solve(model, target, warm, &Limits::unbounded(n).expect("valid"))
        .map(|_| ())
}

#[test]
fn non_finite_target_or_warm_start_is_an_error() {
    let model = PolynomialModel::new(2, 2, 1).expect("valid");
    let mut target = Vector::zeros();
    target[1] = f64::NAN;
    assert!(matches!(
        solve(&model, &target, &Vector::zeros(), 2),
        Err(InverseError::NonFiniteVector {
            what: "target x",
            index: 1,
            ..
        })
    ));
    let mut warm = Vector::zeros();
    warm[0] = f64::NEG_INFINITY;
    assert!(matches!(
        solve(&model, &Vector::zeros(), &warm, 2),
        Err(InverseError::NonFiniteVector {
            what: "warm start u",
            index: 0,
            ..
        })
    ));
    // Entries beyond r and n are not read.
    let mut padded = Vector::repeat(f64::NAN);
    padded.rows_mut(0, 2).fill(0.0);
    assert!(solve(&model, &padded, &padded, 2).is_ok());
}

#[test]
fn non_finite_model_value_or_jacobian_is_an_error() {
    let nan_value = Custom {
        r: 2,
        n: 2,
        value: f64::NAN,
        jacobian: 1.0,
    };
    assert!(matches!(
        solve(&nan_value, &Vector::zeros(), &Vector::zeros(), 2),
        Err(InverseError::NonFiniteVector {
            what: "model value G(u)",
            ..
        })
    ));
    let inf_jacobian = Custom {
        r: 2,
        n: 2,
        value: 0.5,
        jacobian: f64::INFINITY,
    };
    assert!(matches!(
        solve(&inf_jacobian, &Vector::zeros(), &Vector::zeros(), 2),
        Err(InverseError::NonFiniteMatrix {
            what: "model Jacobian J(u)",
            row: 0,
            col: 0,
            ..
        })
    ));
    // A residual x − G(u) that overflows, named by its entry: G = (MAX, MAX) and
    // x = (0, −MAX) give e = (−MAX, −∞).
    let huge = Custom {
        r: 2,
        n: 2,
        value: f64::MAX,
        jacobian: 1.0,
    };
    let mut target = Vector::zeros();
    target[1] = -f64::MAX;
    let err = solve(&huge, &target, &Vector::zeros(), 2);
    assert!(
        matches!(
            err,
            Err(InverseError::NonFiniteVector {
                what: "residual x − G(u)",
                index: 1,
                value,
            }) if value == f64::NEG_INFINITY
        ),
        "{err:?}"
    );
}

/// The polynomial model's own evaluation (no padding) reports a non-finite value or
/// Jacobian at the warm start with the same errors as the generic path above, and does not
/// mistake one for the other: G(u) = 10³⁰⁸ u² at u = 0.9 is 8.1·10³⁰⁷ (finite) while
/// G′(u) = 2 · 10³⁰⁸ · 0.9 exceeds `f64::MAX`; G(u) = 10³⁰⁸ u at u = 2 overflows while
/// G′(u) = 10³⁰⁸ is finite.
#[test]
fn a_polynomial_model_reports_a_non_finite_value_or_jacobian_at_the_warm_start() {
    let steep = scalar_model(0.0, &[0.0, 1e308]);
    assert!(matches!(
        solve(&steep, &Vector::zeros(), &Vector::repeat(0.9), 1),
        Err(InverseError::NonFiniteMatrix {
            what: "model Jacobian J(u)",
            row: 0,
            col: 0,
            value,
        }) if value == f64::INFINITY
    ));
    let linear = scalar_model(0.0, &[1e308]);
    assert!(matches!(
        solve(&linear, &Vector::zeros(), &Vector::repeat(2.0), 1),
        Err(InverseError::NonFiniteVector {
            what: "model value G(u)",
            index: 0,
            value,
        }) if value == f64::INFINITY
    ));
}

#[test]
fn mismatched_or_out_of_range_dimensions_are_errors() {
    let model = PolynomialModel::new(2, 3, 2).expect("valid");
    assert_eq!(
        Solver::default().solve(
            &model,
            &Vector::zeros(),
            &Vector::zeros(),
            &Limits::unbounded(2).expect("valid")
        ),
        Err(InverseError::Dimension {
            what: "limits",
            expected: 3,
            got: 2
        })
    );
    let too_big = Custom {
        r: MAX_DIM + 1,
        n: 1,
        value: 0.0,
        jacobian: 1.0,
    };
    assert!(matches!(
        solve(&too_big, &Vector::zeros(), &Vector::zeros(), 1),
        Err(InverseError::DimensionOutOfRange { got: 7, .. })
    ));
    let no_inputs = Custom {
        r: 1,
        n: 0,
        value: 0.0,
        jacobian: 1.0,
    };
    assert!(matches!(
        Solver::default().solve(
            &no_inputs,
            &Vector::zeros(),
            &Vector::zeros(),
            &Limits::unbounded(1).expect("valid")
        ),
        Err(InverseError::DimensionOutOfRange { got: 0, .. })
    ));
}

#[test]
fn invalid_limits_are_errors() {
    assert_eq!(
        Limits::new(&[0.0, 2.0], &[1.0, 1.0]),
        Err(InverseError::InvalidLimits {
            index: 1,
            lower: 2.0,
            upper: 1.0
        })
    );
    assert!(matches!(
        Limits::new(&[f64::NAN], &[1.0]),
        Err(InverseError::InvalidLimits { index: 0, .. })
    ));
    assert_eq!(
        Limits::new(&[0.0, 0.0], &[1.0]),
        Err(InverseError::Dimension {
            what: "upper limits",
            expected: 2,
            got: 1
        })
    );
    assert!(matches!(
        Limits::new(&[], &[]),
        Err(InverseError::DimensionOutOfRange { got: 0, .. })
    ));
    assert!(matches!(
        Limits::unbounded(MAX_DIM + 1),
        Err(InverseError::DimensionOutOfRange { .. })
    ));
    assert!(matches!(
        Limits::symmetric(2, -1.0),
        Err(InverseError::InvalidLimits { .. })
    ));
    // Infinite bounds are refused (an open side is ±f64::MAX); equal bounds are valid.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            Limits::new(&[0.0, bad], &[1.0, 1.0]),
            Err(InverseError::InvalidLimits { index: 1, .. })
        ));
        assert!(matches!(
            Limits::new(&[0.0], &[bad]),
            Err(InverseError::InvalidLimits { index: 0, .. })
        ));
        assert!(Limits::symmetric(1, bad).is_err());
    }
    let limits = Limits::new(&[f64::MIN, 3.0], &[0.0, 3.0]).expect("valid");
    assert_eq!(limits.dim(), 2);
    // The unbounded box still projects every input, however large, onto a finite one.
    let open = Limits::unbounded(2).expect("valid");
    let mut u = Vector::zeros();
    (u[0], u[1]) = (f64::INFINITY, f64::NEG_INFINITY);
    open.project(&mut u);
    assert_eq!((u[0], u[1]), (f64::MAX, f64::MIN));
    assert!(open.contains(&u));
}

#[test]
fn invalid_settings_are_errors_naming_the_field() {
    let defaults = SolverSettings::default();
    assert_eq!(defaults.validate(), Ok(()));
    let cases: [(SolverSettings, &str); 9] = [
        (
            SolverSettings {
                max_iterations: 0,
                ..defaults
            },
            "max_iterations",
        ),
        (
            SolverSettings {
                residual_tolerance: -1.0,
                ..defaults
            },
            "residual_tolerance",
        ),
        (
            SolverSettings {
                step_tolerance: f64::NAN,
                ..defaults
            },
            "step_tolerance",
        ),
        (
            SolverSettings {
                gradient_tolerance: f64::INFINITY,
                ..defaults
            },
            "gradient_tolerance",
        ),
        (
            SolverSettings {
                singular_pivot_ratio: 1.0,
                ..defaults
            },
            "singular_pivot_ratio",
        ),
        (
            SolverSettings {
                damping_initial: 0.0,
                ..defaults
            },
            "damping_initial",
        ),
        (
            SolverSettings {
                damping_increase: 1.0,
                ..defaults
            },
            "damping_increase",
        ),
        (
            SolverSettings {
                damping_decrease: 1.0,
                ..defaults
            },
            "damping_decrease",
        ),
        (
            SolverSettings {
                damping_min: 1.0,
                ..defaults
            },
            "damping_min",
        ),
    ];
    for (settings, field) in cases {
        match Solver::new(settings) {
            Err(InverseError::OutOfRange { what, .. }) => assert_eq!(what, field),
            other => panic!("{field}: expected OutOfRange, got {other:?}"),
        }
    }
}

#[test]
fn settings_round_trip_through_json_with_defaults_and_no_unknown_fields() {
    let settings: SolverSettings =
        serde_json::from_str(r#"{ "max_iterations": 7 }"#).expect("partial settings parse");
    assert_eq!(
        settings,
        SolverSettings {
            max_iterations: 7,
            ..SolverSettings::default()
        }
    );
    let json = serde_json::to_string(&settings).expect("serialises");
    assert_eq!(
        serde_json::from_str::<SolverSettings>(&json).expect("parses"),
        settings
    );
    // A solver reports the settings it was built with (not the defaults).
    assert_eq!(
        Solver::new(settings).expect("valid settings").settings(),
        &settings
    );
    assert!(serde_json::from_str::<SolverSettings>(r#"{ "max_iteration": 7 }"#).is_err());
}

proptest! {
    /// `polynomial_roots` never returns a NaN or infinite root: for any finite coefficients
    /// (magnitudes spread over all of f64's range) it gives finite roots, each of which
    /// makes the polynomial small against its terms, or an error.
    #[test]
    fn polynomial_roots_are_finite_or_an_error(
        coefficients in proptest::collection::vec(
            (-1.0..1.0f64, -300i32..300).prop_map(|(m, e)| m * 10f64.powi(e)), 2..=6),
    ) {
        match umv_inverse::siso::polynomial_roots(&coefficients) {
            Ok(roots) => {
                prop_assert!(roots.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
            }
            Err(err) => {
                let expected = matches!(
                    err,
                    InverseError::NonFiniteRoot { .. }
                        | InverseError::EigenvaluesDidNotConverge { .. }
                );
                prop_assert!(expected, "unexpected error {:?}", err);
            }
        }
    }
}

/// Companion matrices spanning f64's range: faer's iteration overflows on them, and the
/// overflow is an error, never a NaN or infinite root. The last two report their lost roots
/// as real eigenvalues, −∞ + 0i and NaN + 0i (one part finite): a root is finite only when
/// both parts are.
#[test]
fn an_overflowing_companion_matrix_is_an_error() {
    for coefficients in [
        [1e300, -1e-300, 1e-300, 1.0],
        [1e-40, -1e285, 1e-293, 1e-23],
        [-4e84, 1e214, -2e-238, 8e-95],
    ] {
        match umv_inverse::siso::polynomial_roots(&coefficients) {
            Ok(roots) => assert!(
                roots.iter().all(|z| z.re.is_finite() && z.im.is_finite()),
                "{coefficients:?}: {roots:?}"
            ),
            Err(err) => assert!(
                matches!(err, InverseError::NonFiniteRoot { degree: 3, .. }),
                "{coefficients:?}: {err:?}"
            ),
        }
    }
}

proptest! {
    /// `contains` is membership of the box: exactly the points that projection leaves
    /// unchanged, checked entry by entry against the bounds.
    #[test]
    fn contains_is_the_fixed_point_set_of_projection(
        bounds in prop::collection::vec((-3.0..3.0f64, 0.0..2.0f64), 1..=MAX_DIM),
        point in prop::collection::vec(-5.0..5.0f64, MAX_DIM),
        on_bound in prop::collection::vec(0usize..3, MAX_DIM),
    ) {
        let n = bounds.len();
        let lower: Vec<f64> = bounds.iter().map(|(lo, _)| *lo).collect();
        let upper: Vec<f64> = bounds.iter().map(|(lo, width)| lo + width).collect();
        let limits = Limits::new(&lower, &upper).expect("valid");
        // Entries beyond n are arbitrary: `contains` ignores them, `project` zeroes them.
        let mut u = Vector::from_column_slice(&point);
        for i in 0..n {
            // Sometimes exactly on a bound (inside, as the closed box says).
            u[i] = match on_bound[i] {
                0 => lower[i],
                1 => upper[i],
                _ => point[i],
            };
        }
        let inside = (0..n).all(|i| lower[i] <= u[i] && u[i] <= upper[i]);
        let mut projected = u;
        limits.project(&mut projected);
        prop_assert_eq!(limits.contains(&u), inside);
        prop_assert_eq!(limits.contains(&u), (0..n).all(|i| projected[i] == u[i]));
        prop_assert!(limits.contains(&projected));
        prop_assert!((n..MAX_DIM).all(|i| projected[i] == 0.0), "{:?}", projected);
    }
}

/// A leading coefficient so small that dividing by it overflows is dropped (its root would
/// lie beyond f64's range): u·1e-300 + u + 1e300 has the one root −1e300 of its linear part.
#[test]
fn an_overflowing_leading_coefficient_lowers_the_degree() {
    let roots = umv_inverse::siso::polynomial_roots(&[1e300, 1.0, 1e-300]).expect("finite");
    assert_eq!(roots.len(), 1, "{roots:?}");
    assert_eq!((roots[0].re, roots[0].im), (-1e300, 0.0));
}

/// The open ends of the damping ranges are refused by name: `damping_min` in
/// [0, damping_initial) equal to `damping_initial`, `damping_decrease` in (0, 1) at 0; just
/// inside each, the settings are accepted.
#[test]
fn the_open_ends_of_the_damping_ranges_are_refused() {
    let defaults = SolverSettings::default();
    let cases = [
        (
            SolverSettings {
                damping_min: defaults.damping_initial,
                ..defaults
            },
            SolverSettings {
                damping_min: defaults.damping_initial * (1.0 - f64::EPSILON),
                ..defaults
            },
            "damping_min",
        ),
        (
            SolverSettings {
                damping_decrease: 0.0,
                ..defaults
            },
            SolverSettings {
                damping_decrease: f64::MIN_POSITIVE,
                ..defaults
            },
            "damping_decrease",
        ),
    ];
    for (outside, inside, field) in cases {
        match Solver::new(outside) {
            Err(InverseError::OutOfRange { what, .. }) => assert_eq!(what, field),
            other => panic!("{field}: expected OutOfRange, got {other:?}"),
        }
        assert!(Solver::new(inside).is_ok(), "{field}");
    }
}
