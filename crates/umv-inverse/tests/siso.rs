//! The SISO inverse by all the roots of the polynomial: companion-matrix roots against the
//! closed forms for N ≤ 3, and the choice of root or residual minimiser against brute force.

use std::f64::consts::PI;

use proptest::prelude::*;
use rand::RngExt;
use umv_inverse::siso::{self, ComplexRoot, SisoChoice, polynomial_roots};
use umv_inverse::{InverseError, Limits, MAX_DEGREE, Matrix, PolynomialModel, Vector};

use crate::common::rng;

/// `G(u) = c + Σ_j b[j − 1] u^j` as a 1 × 1 model.
pub fn scalar_model(c: f64, b: &[f64]) -> PolynomialModel {
    let mut model = PolynomialModel::new(1, 1, b.len()).expect("valid degree");
    model.set_constant(&Vector::repeat(c)).expect("finite");
    for (j, &bj) in b.iter().enumerate() {
        model
            .set_coefficient(j + 1, &Matrix::repeat(bj))
            .expect("finite");
    }
    model
}

/// `c + Σ_j b_j u^j` term by term.
pub fn g(c: f64, b: &[f64], u: f64) -> f64 {
    c + b
        .iter()
        .enumerate()
        .map(|(j, bj)| bj * u.powi(j as i32 + 1))
        .sum::<f64>()
}

/// Roots of `a x² + b x + c` by the (cancellation-free) quadratic formula.
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<ComplexRoot> {
    let discriminant = b * b - 4.0 * a * c;
    if discriminant >= 0.0 {
        let q = -0.5 * (b + b.signum() * discriminant.sqrt());
        if q == 0.0 {
            return vec![ComplexRoot { re: 0.0, im: 0.0 }; 2];
        }
        vec![
            ComplexRoot { re: q / a, im: 0.0 },
            ComplexRoot { re: c / q, im: 0.0 },
        ]
    } else {
        let re = -b / (2.0 * a);
        let im = (-discriminant).sqrt() / (2.0 * a);
        vec![ComplexRoot { re, im }, ComplexRoot { re, im: -im }]
    }
}

/// Roots of `a x³ + b x² + c x + d`: the depressed cubic `t³ + p t + q` (`x = t − b/3a`),
/// solved by the trigonometric formula with three real roots and by Cardano's with one (the
/// complex pair then from the deflated quadratic).
fn cubic_roots(a: f64, b: f64, c: f64, d: f64) -> Vec<ComplexRoot> {
    let shift = b / (3.0 * a);
    let p = (3.0 * a * c - b * b) / (3.0 * a * a);
    let q = (2.0 * b.powi(3) - 9.0 * a * b * c + 27.0 * a * a * d) / (27.0 * a.powi(3));
    if 4.0 * p.powi(3) + 27.0 * q * q < 0.0 {
        // Three distinct real roots (p < 0).
        let m = 2.0 * (-p / 3.0).sqrt();
        let theta = ((3.0 * q / (2.0 * p)) * (-3.0 / p).sqrt())
            .clamp(-1.0, 1.0)
            .acos()
            / 3.0;
        (0..3)
            .map(|k| ComplexRoot {
                re: m * (theta - 2.0 * PI * k as f64 / 3.0).cos() - shift,
                im: 0.0,
            })
            .collect()
    } else {
        let s = (q * q / 4.0 + p.powi(3) / 27.0).sqrt();
        let t = (-q / 2.0 + s).cbrt() + (-q / 2.0 - s).cbrt();
        let x1 = t - shift;
        // a x³ + b x² + c x + d = (x − x1)(a x² + (b + a x1) x + (c + (b + a x1) x1)).
        let b2 = b + a * x1;
        let c2 = c + b2 * x1;
        let mut roots = quadratic_roots(a, b2, c2);
        roots.push(ComplexRoot { re: x1, im: 0.0 });
        roots
    }
}

/// Every expected root has a distinct computed root within `tol · (1 + |root|)`.
fn check_same_roots(
    computed: &[ComplexRoot],
    expected: &[ComplexRoot],
    tol: f64,
) -> Result<(), String> {
    if computed.len() != expected.len() {
        return Err(format!(
            "{} roots computed, {} expected",
            computed.len(),
            expected.len()
        ));
    }
    let mut unused: Vec<ComplexRoot> = computed.to_vec();
    for e in expected {
        let distance = |z: &ComplexRoot| (z.re - e.re).hypot(z.im - e.im);
        let (index, nearest) = unused
            .iter()
            .enumerate()
            .min_by(|(_, a), (_, b)| distance(a).total_cmp(&distance(b)))
            .ok_or("ran out of computed roots")?;
        if distance(nearest) > tol * (1.0 + e.re.hypot(e.im)) {
            return Err(format!(
                "expected root {e:?}, nearest computed {nearest:?}; all {computed:?}"
            ));
        }
        unused.swap_remove(index);
    }
    Ok(())
}

/// Uniform in `±[0.1, 1]`: a leading coefficient bounded away from zero.
fn leading(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    let magnitude = rng.random_range(0.1..=1.0);
    if rng.random_bool(0.5) {
        magnitude
    } else {
        -magnitude
    }
}

/// Real roots of `G(u) − x` in `[lo, hi]` found independently: sign changes on a fine grid,
/// refined by bisection (misses roots of even multiplicity, so it is a one-sided reference).
fn bracketed_roots(c: f64, b: &[f64], x: f64, lo: f64, hi: f64) -> Vec<f64> {
    let f = |u: f64| g(c, b, u) - x;
    let steps = 20_000;
    let mut roots = Vec::new();
    let mut left = lo;
    for k in 1..=steps {
        let right = lo + (hi - lo) * k as f64 / steps as f64;
        if f(left) == 0.0 {
            roots.push(left);
        } else if f(left).signum() != f(right).signum() && f(right) != 0.0 {
            let (mut a, mut z) = (left, right);
            for _ in 0..100 {
                let mid = 0.5 * (a + z);
                if f(a).signum() == f(mid).signum() {
                    a = mid
                } else {
                    z = mid
                }
            }
            roots.push(0.5 * (a + z));
        }
        left = right;
    }
    roots
}

/// The smallest `|G(u) − x|` on a fine grid of `[lo, hi]` (an upper bound on the minimum).
fn grid_minimum(c: f64, b: &[f64], x: f64, lo: f64, hi: f64) -> f64 {
    (0..=20_000)
        .map(|k| (g(c, b, lo + (hi - lo) * k as f64 / 20_000.0) - x).abs())
        .fold(f64::INFINITY, f64::min)
}

/// The SISO root property: `u` is inside `[lo, hi]` and `|G(u) − x| ≤ 1e-10`.
pub fn check_root(c: f64, b: &[f64], x: f64, lo: f64, hi: f64, u: f64) -> Result<(), String> {
    let residual = (g(c, b, u) - x).abs();
    if !(lo <= u && u <= hi) {
        return Err(format!("u = {u} outside [{lo}, {hi}]"));
    }
    if residual.is_nan() || residual > 1e-10 {
        return Err(format!("|G(u) − x| = {residual:e} > 1e-10 at u = {u}"));
    }
    Ok(())
}

/// No root in `[lo, hi]` found by [`bracketed_roots`] is nearer `previous` than `u`.
pub fn check_nearest_root(
    c: f64,
    b: &[f64],
    x: f64,
    lo: f64,
    hi: f64,
    previous: f64,
    u: f64,
) -> Result<(), String> {
    match bracketed_roots(c, b, x, lo, hi)
        .into_iter()
        .find(|root| (root - previous).abs() < (u - previous).abs() - 1e-7)
    {
        Some(root) => Err(format!(
            "root {root} is nearer {previous} than the chosen {u}"
        )),
        None => Ok(()),
    }
}

proptest! {
    /// Degree 1: the companion root is `−a_0 / a_1`.
    #[test]
    fn linear_root_is_exact(a0 in -10.0..10.0_f64, seed in any::<u64>()) {
        let a1 = leading(&mut rng(seed));
        let roots = polynomial_roots(&[a0, a1]).expect("finite");
        check_same_roots(&roots, &[ComplexRoot { re: -a0 / a1, im: 0.0 }], 1e-14)
            .map_err(TestCaseError::fail)?;
    }

    /// Degree 2: the companion roots are the quadratic formula's, real or complex.
    #[test]
    fn quadratic_roots_match_the_quadratic_formula(seed in any::<u64>()) {
        let mut rng = rng(seed);
        let a = leading(&mut rng);
        let (b, c) = (rng.random_range(-1.0..=1.0), rng.random_range(-1.0..=1.0));
        let roots = polynomial_roots(&[c, b, a]).expect("finite");
        check_same_roots(&roots, &quadratic_roots(a, b, c), 1e-7).map_err(TestCaseError::fail)?;
    }

    /// Degree 3: the companion roots are Cardano's / the trigonometric formula's.
    #[test]
    fn cubic_roots_match_the_closed_form(seed in any::<u64>()) {
        let mut rng = rng(seed);
        let a = leading(&mut rng);
        let (b, c, d) = (
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
        );
        let roots = polynomial_roots(&[d, c, b, a]).expect("finite");
        check_same_roots(&roots, &cubic_roots(a, b, c, d), 1e-7).map_err(TestCaseError::fail)?;
    }

    /// With an admissible real root (`x = G(u*)`, `u*` in the limits), the chosen input is a
    /// root to 1e-10, inside the limits, and no root found independently (grid + bisection)
    /// is nearer the previous control.
    #[test]
    fn chosen_root_meets_the_target_and_is_the_nearest(
        degree in 1..=MAX_DEGREE, seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let c = rng.random_range(-1.0..=1.0);
        let b: Vec<f64> = (0..degree).map(|_| rng.random_range(-2.0..=2.0)).collect();
        let (p, q): (f64, f64) = (rng.random_range(-3.0..=3.0), rng.random_range(-3.0..=3.0));
        let (lo, hi) = (p.min(q), p.max(q));
        let u_star = rng.random_range(lo..=hi);
        let x = g(c, &b, u_star);
        let previous = rng.random_range(-3.0..=3.0);
        let limits = Limits::new(&[lo], &[hi]).expect("valid");
        let solution = siso::solve(&scalar_model(c, &b), x, previous, &limits).expect("finite");
        let u = solution.input;
        prop_assert_eq!(solution.choice, SisoChoice::NearestRoot);
        check_root(c, &b, x, lo, hi, u).map_err(TestCaseError::fail)?;
        check_nearest_root(c, &b, x, lo, hi, previous, u).map_err(TestCaseError::fail)?;
        prop_assert!((solution.residual - (g(c, &b, u) - x).abs()).abs() <= 1e-12);
    }

    /// For any target the chosen input is admissible and no point of a fine grid has a
    /// smaller `|G(u) − x|` (by more than round-off): a root when one exists, otherwise the
    /// residual minimiser.
    #[test]
    fn no_admissible_point_has_a_smaller_residual(
        degree in 1..=MAX_DEGREE, seed in any::<u64>(),
    ) {
        let mut rng = rng(seed);
        let c = rng.random_range(-1.0..=1.0);
        let b: Vec<f64> = (0..degree).map(|_| rng.random_range(-2.0..=2.0)).collect();
        let (p, q): (f64, f64) = (rng.random_range(-3.0..=3.0), rng.random_range(-3.0..=3.0));
        let (lo, hi) = (p.min(q), p.max(q));
        let x = rng.random_range(-20.0..=20.0);
        let previous = rng.random_range(-3.0..=3.0);
        let limits = Limits::new(&[lo], &[hi]).expect("valid");
        let solution = siso::solve(&scalar_model(c, &b), x, previous, &limits).expect("finite");
        let u = solution.input;
        prop_assert!(lo <= u && u <= hi, "u = {u} outside [{lo}, {hi}]");
        let best_on_grid = grid_minimum(c, &b, x, lo, hi);
        prop_assert!(
            solution.residual <= best_on_grid + 1e-9,
            "residual {} at u = {u} ({:?}) but the grid reaches {best_on_grid}",
            solution.residual, solution.choice
        );
    }
}

#[test]
fn takes_the_admissible_root_nearest_the_previous_control() {
    // G(u) = u² − u, target 2: roots −1 and 2.
    let model = scalar_model(0.0, &[-1.0, 1.0]);
    let wide = Limits::new(&[-5.0], &[5.0]).expect("valid");
    let nearest = |previous: f64, limits: &Limits| {
        let solution = siso::solve(&model, 2.0, previous, limits).expect("finite");
        assert_eq!(solution.choice, SisoChoice::NearestRoot);
        solution.input
    };
    assert!((nearest(1.5, &wide) - 2.0).abs() < 1e-14);
    assert!((nearest(-0.2, &wide) + 1.0).abs() < 1e-14);
    // −1 is nearer −0.2 but inadmissible here.
    let right = Limits::new(&[-0.5], &[3.0]).expect("valid");
    assert!((nearest(-0.2, &right) - 2.0).abs() < 1e-14);
}

#[test]
fn finds_a_double_root() {
    // G(u) = (u − 1)² = u² − 2u + 1, target 0: a double root, which the eigenvalue solver
    // returns as a complex pair with an imaginary part of order √ε.
    let model = scalar_model(1.0, &[-2.0, 1.0]);
    let solution =
        siso::solve(&model, 0.0, 0.0, &Limits::unbounded(1).expect("valid")).expect("finite");
    assert_eq!(solution.choice, SisoChoice::NearestRoot);
    assert!(
        (solution.input - 1.0).abs() < 1e-7,
        "u = {}",
        solution.input
    );
    assert!(solution.residual < 1e-14);
}

#[test]
fn a_small_root_beside_a_large_one_is_polished() {
    // G(u) = (u − 10⁻⁸)(u − 10⁸) = u² − (10⁸ + 10⁻⁸) u + 1, target 0. The companion
    // matrix's eigenvalues are accurate to about ε times its norm (10⁸), about 10⁻⁸ for the
    // small root: as large as the root itself. Newton steps on the real line recover it.
    // The roots do not depend on a scale s of the whole polynomial, nor do Newton's steps
    // q/q′: with s = 10⁻²⁰ a wrong derivative (not scaled with q) would show.
    let (small, large) = (1e-8, 1e8);
    for scale in [1.0, 1e-20, 1e20] {
        let model = scalar_model(scale * small * large, &[-scale * (small + large), scale]);
        let limits = Limits::new(&[-1.0], &[1.0]).expect("valid");
        let solution = siso::solve(&model, 0.0, 0.0, &limits).expect("finite");
        assert_eq!(solution.choice, SisoChoice::NearestRoot, "s = {scale:e}");
        assert!(
            (solution.input - small).abs() <= 1e-12 * small,
            "s = {scale:e}: u = {:e}",
            solution.input
        );
    }
}

#[test]
fn without_an_admissible_root_minimises_the_residual() {
    // G(u) = u², target −1: the minimum of |G − x| is 1, at u = 0 (a critical point)...
    let square = scalar_model(0.0, &[0.0, 1.0]);
    let free = Limits::unbounded(1).expect("valid");
    let solution = siso::solve(&square, -1.0, 3.0, &free).expect("finite");
    assert_eq!(solution.choice, SisoChoice::MinimumResidual);
    assert!(solution.input.abs() < 1e-12 && (solution.residual - 1.0).abs() < 1e-12);
    // ... or at the nearer end of a box that excludes it.
    let boxed = Limits::new(&[1.0], &[2.0]).expect("valid");
    let solution = siso::solve(&square, -1.0, 3.0, &boxed).expect("finite");
    assert_eq!((solution.input, solution.residual), (1.0, 2.0));
    // G(u) = u³ − 3u on [−1.5, 1.5], target 5: the largest G there is G(−1) = 2.
    let cubic = scalar_model(0.0, &[-3.0, 0.0, 1.0]);
    let limits = Limits::new(&[-1.5], &[1.5]).expect("valid");
    let solution = siso::solve(&cubic, 5.0, 0.0, &limits).expect("finite");
    assert_eq!(solution.choice, SisoChoice::MinimumResidual);
    assert!(
        (solution.input + 1.0).abs() < 1e-10,
        "u = {}",
        solution.input
    );
    assert!((solution.residual - 3.0).abs() < 1e-12);
}

#[test]
fn constant_model_holds_the_previous_control() {
    // B_j = 0: G(u) = c for every u. A matching target makes every u a root; the previous
    // control (projected) is the nearest.
    let model = scalar_model(0.5, &[0.0, 0.0, 0.0]);
    let limits = Limits::new(&[-1.0], &[1.0]).expect("valid");
    let solution = siso::solve(&model, 0.5, 3.0, &limits).expect("finite");
    assert_eq!(
        (solution.input, solution.choice),
        (1.0, SisoChoice::NearestRoot)
    );
    let solution = siso::solve(&model, 2.0, 0.25, &limits).expect("finite");
    assert_eq!(
        (solution.input, solution.choice),
        (0.25, SisoChoice::MinimumResidual)
    );
    assert_eq!(solution.residual, 1.5);
    assert!(
        polynomial_roots(&[1.0, 0.0, 0.0])
            .expect("finite")
            .is_empty()
    );
}

#[test]
fn bad_input_is_an_error() {
    let limits = Limits::unbounded(1).expect("valid");
    let wide = PolynomialModel::new(1, 2, 3).expect("valid");
    assert!(matches!(
        siso::solve(&wide, 0.0, 0.0, &limits),
        Err(InverseError::Dimension {
            expected: 1,
            got: 2,
            ..
        })
    ));
    let model = scalar_model(0.0, &[1.0]);
    assert!(matches!(
        siso::solve(&model, f64::NAN, 0.0, &limits),
        Err(InverseError::NonFiniteVector {
            what: "target x",
            ..
        })
    ));
    assert!(matches!(
        siso::solve(&model, 0.0, f64::INFINITY, &limits),
        Err(InverseError::NonFiniteVector {
            what: "previous control",
            ..
        })
    ));
    assert!(matches!(
        polynomial_roots(&[1.0, f64::NAN]),
        Err(InverseError::NonFiniteVector { index: 1, .. })
    ));
}

/// Without an admissible root, equal residuals are broken towards the previous control:
/// G(u) = u⁴ − 2u² + 2 never reaches 0 and has its least residual 1 at u = ±1.
#[test]
fn equal_residuals_are_broken_towards_the_previous_control() {
    let model = scalar_model(2.0, &[0.0, -2.0, 0.0, 1.0]);
    let limits = Limits::symmetric(1, 3.0).expect("valid");
    for (previous, expected) in [(0.9, 1.0), (-0.9, -1.0), (2.5, 1.0), (-2.5, -1.0)] {
        let solution = siso::solve(&model, 0.0, previous, &limits).expect("finite");
        assert_eq!(solution.choice, SisoChoice::MinimumResidual);
        assert!(
            (solution.input - expected).abs() < 1e-9,
            "{previous}: {solution:?}"
        );
    }
}
