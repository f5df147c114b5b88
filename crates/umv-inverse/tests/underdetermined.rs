//! Under-determined models (`r < n`): minimum-norm Newton steps.

use proptest::prelude::*;
use umv_inverse::{
    InputModel, Limits, MAX_DEGREE, MAX_DIM, Matrix, Solver, SolverSettings, Vector,
};

use crate::common::{
    check_minimum_norm_step, check_padding, naive_residual_norm, naive_value, random_vector, rng,
    well_conditioned,
};

proptest! {
    /// One iteration from `u₀` takes the minimum-norm step `Δ = J⁺(u₀) (x − G(u₀))`
    /// (compared with the QR-based pseudo-inverse solution).
    #[test]
    fn newton_step_is_the_minimum_norm_one(
        r in 1..MAX_DIM, extra in 1..MAX_DIM, degree in 1..=MAX_DEGREE, seed in any::<u64>(),
    ) {
        let n = (r + extra).min(MAX_DIM);
        let mut rng = rng(seed);
        let model = well_conditioned(&mut rng, r, n, degree);
        let u_star = random_vector(&mut rng, n, 0.8);
        let warm_start = u_star + random_vector(&mut rng, n, 0.1);
        let target = naive_value(&model, r, n, &u_star);
        let one_step = Solver::new(SolverSettings { max_iterations: 1, ..SolverSettings::default() })
            .expect("valid settings");
        let (u, report) = one_step
            .solve(&model, &target, &warm_start, &Limits::unbounded(n).expect("valid"))
            .expect("finite problem");
        prop_assert_eq!(report.iterations, 1);
        prop_assert!(u != warm_start, "the step was rejected: {report:?}");
        let mut value = Vector::zeros();
        let mut jacobian = Matrix::zeros();
        model.value_and_jacobian(&warm_start, &mut value, &mut jacobian);
        let e = Vector::from_fn(|i, _| if i < r { target[i] - value[i] } else { 0.0 });
        check_minimum_norm_step(&jacobian, &e, &(u - warm_start), r, n, 1e-10)
            .map_err(TestCaseError::fail)?;
        check_padding(&u, n).map_err(TestCaseError::fail)?;
    }

    /// The full solve meets a reachable target to 1e-10.
    #[test]
    fn reaches_a_reachable_target(
        r in 1..MAX_DIM, extra in 1..MAX_DIM, degree in 1..=MAX_DEGREE, seed in any::<u64>(),
    ) {
        let n = (r + extra).min(MAX_DIM);
        let mut rng = rng(seed);
        let model = well_conditioned(&mut rng, r, n, degree);
        let u_star = random_vector(&mut rng, n, 0.8);
        let warm_start = u_star + random_vector(&mut rng, n, 0.2);
        let target = naive_value(&model, r, n, &u_star);
        let (u, report) = Solver::default()
            .solve(&model, &target, &warm_start, &Limits::symmetric(n, 1.0).expect("valid"))
            .expect("finite problem");
        prop_assert!(report.converged, "{report:?}");
        prop_assert!(naive_residual_norm(&model, r, n, &target, &u) <= 1e-10, "{report:?}");
    }
}
