//! Thruster configuration and allocation.

use nalgebra::{DMatrix, Matrix4, SMatrix, SVector, Vector4, Vector6};
use proptest::prelude::*;
use umv_plant::{Allocator, DofSelection, PlantError, paper_rov_configuration};

/// Table 2's printed 1/√2 (the paper's value, not the exact constant).
#[allow(clippy::approx_constant)]
const A: f64 = 0.7071;

#[test]
fn square_selection_has_determinant_minus_0_62() {
    // docs/DESIGN.md §8.1: the surge, sway, heave and yaw rows of T form a square,
    // invertible map with determinant −0.62 (= −4 · 0.31 · 0.7071²).
    let t = paper_rov_configuration();
    let square = Matrix4::from_rows(&[t.row(0), t.row(1), t.row(2), t.row(5)]);
    let det = square.determinant();
    assert!((det - (-4.0 * 0.31 * A * A)).abs() < 1e-12);
    assert!((det + 0.62).abs() < 5e-5);
}

proptest! {
    /// Any demand produced by forces within the limits is met exactly: the allocator returns
    /// those very forces (square selection) and reports nothing unmet.
    #[test]
    fn admissible_demand_is_met_exactly(f in prop::collection::vec(-49.9..49.9f64, 4)) {
        let allocator = Allocator::paper_rov(50.0).expect("valid");
        let f = Vector4::from_column_slice(&f);
        let tau = paper_rov_configuration() * f;
        let alloc = allocator.allocate(&tau).expect("finite");
        prop_assert!(alloc.is_met());
        prop_assert!((alloc.forces_n - f).amax() < 1e-10);
        prop_assert!(alloc.unmet.amax() < 1e-10);
        for i in DofSelection::SURGE_SWAY_HEAVE_YAW.indices() {
            prop_assert!((alloc.achieved[i] - tau[i]).abs() < 1e-10);
        }
    }

    /// With fewer selected DOFs than thrusters the weighted minimum-norm solution meets the
    /// demand and is W-orthogonal to the null space of T_s (first-order optimality of
    /// min fᵀWf subject to T_s f = τ_s).
    #[test]
    fn underdetermined_allocation_is_weighted_minimum_norm(
        x in -50.0..50.0f64, n in -5.0..5.0f64,
        w in prop::collection::vec(0.2..5.0f64, 4),
    ) {
        let selection = DofSelection { dofs: [true, false, false, false, false, true] };
        let weights = Vector4::from_column_slice(&w);
        let inf = SVector::<f64, 4>::repeat(f64::INFINITY);
        let t = paper_rov_configuration();
        let allocator = Allocator::new(&t, selection, &weights, &(-inf), &inf).expect("valid");
        let demand = Vector6::new(x, 0.0, 0.0, 0.0, 0.0, n);
        let alloc = allocator.allocate(&demand).expect("finite");
        prop_assert!(alloc.unmet.amax() < 1e-10);
        let ts = DMatrix::from_fn(2, 4, |i, j| t[([0, 5][i], j)]);
        // The null space of the rank-2 T_s: eigenvectors of T_sᵀT_s with eigenvalue 0.
        let eig = (ts.transpose() * ts.clone()).symmetric_eigen();
        let null_vectors: Vec<Vector4<f64>> = (0..4)
            .filter(|&i| eig.eigenvalues[i].abs() < 1e-12)
            .map(|i| Vector4::from_fn(|j, _| eig.eigenvectors[(j, i)]))
            .collect();
        prop_assert_eq!(null_vectors.len(), 2);
        for null in null_vectors {
            let residual = (ts.clone() * DMatrix::from_column_slice(4, 1, null.as_slice())).amax();
            prop_assert!(residual < 1e-12);
            let inner = alloc.forces_n.component_mul(&weights).dot(&null);
            prop_assert!(inner.abs() < 1e-9 * alloc.forces_n.amax().max(1.0));
        }
    }
}

#[test]
fn reachable_demands_with_50_n_thrusters() {
    // docs/DESIGN.md §8.1: |X| ≤ 100 N, |Y| ≤ 70.7 N, |Z| ≤ 70.7 N with ±50 N per thruster.
    let allocator = Allocator::paper_rov(50.0).expect("valid");
    let y_max = 100.0 * A;
    let single = |dof: usize, value: f64| {
        let mut d = Vector6::zeros();
        d[dof] = value;
        allocator.allocate(&d).expect("finite")
    };
    for (dof, limit) in [(0, 100.0), (1, y_max), (2, y_max)] {
        for sign in [1.0, -1.0] {
            let met = single(dof, sign * limit * (1.0 - 1e-9));
            assert!(met.is_met(), "DOF {dof} at its limit");
            assert!(met.unmet.amax() < 1e-9);
            let over = single(dof, sign * limit * 1.01);
            assert!(!over.is_met(), "DOF {dof} beyond its limit");
            assert!(over.forces_n.amax() <= 50.0);
            // Clipping delivers the limit at most: the unmet part is at least the excess.
            assert!(over.unmet[dof].abs() >= 0.01 * limit - 1e-9);
        }
    }
    // Thrusters 3 and 4 serve both sway and heave: jointly less.
    let joint = allocator
        .allocate(&Vector6::new(0.0, 50.0, 50.0, 0.0, 0.0, 0.0))
        .expect("finite");
    assert!(!joint.is_met());
    assert!(joint.saturated[2]);
}

#[test]
fn sway_demand_makes_a_roll_moment_of_minus_0_414_per_newton() {
    let allocator = Allocator::paper_rov(f64::INFINITY).expect("valid");
    let alloc = allocator
        .allocate(&Vector6::new(0.0, 10.0, 0.0, 0.0, 0.0, 0.0))
        .expect("finite");
    let roll_per_newton = alloc.achieved[3] / 10.0;
    assert!((roll_per_newton - (-0.293 / A)).abs() < 1e-12);
    assert!((roll_per_newton + 0.414).abs() < 5e-4);
    // The unselected roll and pitch entries are not "unmet": they were not demanded.
    assert_eq!(alloc.unmet[3], 0.0);
    assert_eq!(alloc.unmet[4], 0.0);
}

#[test]
fn unlimited_mode_meets_any_demand() {
    let allocator = Allocator::paper_rov(f64::INFINITY).expect("valid");
    let demand = Vector6::new(1e4, -3e3, 2e3, 0.0, 0.0, 50.0);
    let alloc = allocator.allocate(&demand).expect("finite");
    assert!(alloc.is_met());
    assert!(alloc.unmet.amax() < 1e-8);
}

#[test]
fn asymmetric_limits_and_slice_api() {
    let t = paper_rov_configuration();
    let allocator = Allocator::new(
        &t,
        DofSelection::default(),
        &Vector4::repeat(1.0),
        &Vector4::new(-10.0, -10.0, -50.0, -50.0),
        &Vector4::new(50.0, 50.0, 50.0, 50.0),
    )
    .expect("valid");
    let forward = allocator
        .allocate_slice(&[80.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .expect("ok");
    assert!(forward.is_met());
    let reverse = allocator
        .allocate_slice(&[-80.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .expect("ok");
    assert!(!reverse.is_met());
    assert!((reverse.achieved[0] + 20.0).abs() < 1e-12);
    assert!((reverse.unmet[0] + 60.0).abs() < 1e-12);
    assert!(matches!(
        allocator.allocate_slice(&[1.0; 5]),
        Err(PlantError::Dimension {
            expected: 6,
            got: 5,
            ..
        })
    ));
    let p: &SMatrix<f64, 4, 6> = allocator.allocation_matrix();
    assert_eq!(p.column(3).amax(), 0.0);
    assert_eq!(p.column(4).amax(), 0.0);
}

#[test]
fn bad_allocator_inputs_are_typed_errors() {
    let t = paper_rov_configuration();
    let ones = Vector4::repeat(1.0);
    let lim = Vector4::repeat(50.0);
    let all = DofSelection { dofs: [true; 6] };
    assert!(matches!(
        Allocator::new(&t, all, &ones, &(-lim), &lim),
        Err(PlantError::Dimension {
            expected: 4,
            got: 6,
            ..
        })
    ));
    let none = DofSelection { dofs: [false; 6] };
    assert!(matches!(
        Allocator::new(&t, none, &ones, &(-lim), &lim),
        Err(PlantError::Dimension { got: 0, .. })
    ));
    // Sway and roll rows are parallel (roll = −0.414 × sway on thrusters 3–4).
    let dependent = DofSelection {
        dofs: [false, true, false, true, false, false],
    };
    match Allocator::new(&t, dependent, &ones, &(-lim), &lim) {
        Err(PlantError::SingularAllocation {
            min_singular_value,
            max_singular_value,
        }) => {
            assert!(min_singular_value < 1e-9 * max_singular_value);
        }
        other => panic!("expected SingularAllocation, got {other:?}"),
    }
    let zero_weight = Vector4::new(1.0, 0.0, 1.0, 1.0);
    assert!(matches!(
        Allocator::new(&t, DofSelection::default(), &zero_weight, &(-lim), &lim),
        Err(PlantError::OutOfRange { value, .. }) if value == 0.0
    ));
    assert!(matches!(
        Allocator::new(
            &t,
            DofSelection::default(),
            &Vector4::new(1.0, f64::NAN, 1.0, 1.0),
            &(-lim),
            &lim
        ),
        Err(PlantError::NonFinite { .. })
    ));
    assert!(matches!(
        Allocator::new(&t, DofSelection::default(), &ones, &lim, &(-lim)),
        Err(PlantError::OutOfRange { .. })
    ));
    let mut t_nan = t;
    t_nan[(0, 0)] = f64::INFINITY;
    assert!(matches!(
        Allocator::new(&t_nan, DofSelection::default(), &ones, &(-lim), &lim),
        Err(PlantError::NonFinite { .. })
    ));
    let allocator = Allocator::paper_rov(50.0).expect("valid");
    assert!(matches!(
        allocator.allocate(&Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0)),
        Err(PlantError::NonFinite { .. })
    ));
}

/// A thruster set from raw numbers: thruster j at r = 0.5·(p₀, p₁, p₂) m pushing along the
/// normalised (p₃, p₄, p₅); column [d; r × d].
fn random_configuration<const M: usize>(raw: &[f64]) -> SMatrix<f64, 6, M> {
    SMatrix::from_fn(|i, j| {
        let p = &raw[6 * j..6 * j + 6];
        let r = nalgebra::Vector3::new(p[0], p[1], p[2]) * 0.5;
        let d = nalgebra::Vector3::new(p[3], p[4], p[5]);
        let d = d / d.norm().max(1e-3);
        let m = r.cross(&d);
        [d.x, d.y, d.z, m.x, m.y, m.z][i]
    })
}

/// A random allocator over eight thrusters, or None where the selection is degenerate.
fn random_allocator(
    raw: &[f64],
    lower: &[f64],
    upper: &[f64],
    weights: &[f64],
    selection: [bool; 6],
) -> Option<Allocator<8>> {
    let t = random_configuration::<8>(raw);
    Allocator::new(
        &t,
        DofSelection { dofs: selection },
        &SVector::from_column_slice(weights),
        &SVector::from_column_slice(lower),
        &SVector::from_column_slice(upper),
    )
    .ok()
}

fn selection_strategy() -> impl Strategy<Value = [bool; 6]> {
    prop::array::uniform6(any::<bool>()).prop_filter("at least one DOF", |s| s.iter().any(|b| *b))
}

/// The DOF weights of the allocator's metric, from their definition: d_i = c_max / c_i with
/// c_i = Σ_j |T_ij| max(|f_min,j|, |f_max,j|) the most DOF i can get (selected DOFs only).
fn dof_weights<const M: usize>(allocator: &Allocator<M>) -> Vector6<f64> {
    let (lo, hi) = allocator.limits_n();
    let t = allocator.configuration();
    let capability = |i: usize| {
        (0..M)
            .map(|j| t[(i, j)].abs() * lo[j].abs().max(hi[j].abs()))
            .sum::<f64>()
    };
    let largest = allocator
        .selection()
        .indices()
        .map(capability)
        .fold(0.0, f64::max);
    let mut d = Vector6::zeros();
    for i in allocator.selection().indices() {
        d[i] = largest / capability(i);
    }
    d
}

/// ‖D (τ_s − T_s f)‖, the unmet demand in the allocator's metric.
fn weighted_unmet<const M: usize>(allocator: &Allocator<M>, unmet: &Vector6<f64>) -> f64 {
    unmet.component_mul(&dof_weights(allocator)).norm()
}

/// The unmet demand ‖D (τ_s − T_s f)‖ that clipping the pseudo-inverse solution leaves:
/// bounded least squares is never worse.
fn clipped_residual(allocator: &Allocator<8>, demand: &Vector6<f64>) -> f64 {
    let (lo, hi) = allocator.limits_n();
    let f = allocator.allocation_matrix() * demand;
    let clipped = SVector::<f64, 8>::from_fn(|j, _| f[j].clamp(lo[j], hi[j]));
    let mut unmet = demand - allocator.configuration() * clipped;
    for i in (0..6).filter(|&i| !allocator.selection().dofs[i]) {
        unmet[i] = 0.0;
    }
    weighted_unmet(allocator, &unmet)
}

proptest! {
    /// A demand that forces within the limits produce is met exactly (bounded least squares
    /// reaches zero residual), the limits hold and the unmet demand is demand − T f.
    #[test]
    fn feasible_demands_are_met_by_any_thruster_set(
        raw in prop::collection::vec(-1.0..1.0f64, 48),
        lower in prop::collection::vec(-50.0..-1.0f64, 8),
        upper in prop::collection::vec(1.0..50.0f64, 8),
        weights in prop::collection::vec(0.2..5.0f64, 8),
        t in prop::collection::vec(0.0..1.0f64, 8),
        selection in selection_strategy(),
    ) {
        let Some(allocator) = random_allocator(&raw, &lower, &upper, &weights, selection) else {
            return Err(TestCaseError::reject("degenerate selection"));
        };
        let f_star = SVector::<f64, 8>::from_fn(|j, _| lower[j] + t[j] * (upper[j] - lower[j]));
        let tau = allocator.configuration() * f_star;
        let alloc = allocator.allocate(&tau).expect("finite");
        for j in 0..8 {
            prop_assert!(alloc.forces_n[j] >= lower[j] && alloc.forces_n[j] <= upper[j]);
        }
        let achieved = allocator.configuration() * alloc.forces_n;
        for i in 0..6 {
            let expected = if selection[i] { tau[i] - achieved[i] } else { 0.0 };
            prop_assert_eq!(alloc.unmet[i], expected);
            prop_assert!(alloc.unmet[i].abs() < 1e-8 * (1.0 + tau.amax()), "unmet {:?}", alloc.unmet);
        }
        prop_assert!(alloc.is_met());
    }

    /// Any finite demand, feasible or not, huge or not: finite forces within the limits,
    /// the unmet demand exactly demand − T f, and no more unmet than plain clipping leaves.
    #[test]
    fn any_demand_gives_finite_forces_within_the_limits(
        raw in prop::collection::vec(-1.0..1.0f64, 48),
        lower in prop::collection::vec(-50.0..-1.0f64, 8),
        upper in prop::collection::vec(1.0..50.0f64, 8),
        weights in prop::collection::vec(0.2..5.0f64, 8),
        demand in prop::collection::vec(-1.0..1.0f64, 6),
        exponent in 0..308i32,
        selection in selection_strategy(),
        infinite in any::<bool>(),
    ) {
        let (lower, upper) = if infinite {
            (vec![f64::NEG_INFINITY; 8], vec![f64::INFINITY; 8])
        } else {
            (lower, upper)
        };
        let Some(allocator) = random_allocator(&raw, &lower, &upper, &weights, selection) else {
            return Err(TestCaseError::reject("degenerate selection"));
        };
        let tau = Vector6::from_column_slice(&demand) * 10f64.powi(exponent);
        let alloc = allocator.allocate(&tau).expect("finite");
        prop_assert!(alloc.forces_n.iter().all(|f| f.is_finite()));
        prop_assert!(alloc.unmet.iter().chain(alloc.achieved.iter()).all(|v| v.is_finite()));
        for j in 0..8 {
            prop_assert!(alloc.forces_n[j] >= lower[j] && alloc.forces_n[j] <= upper[j]);
        }
        let achieved = allocator.configuration() * alloc.forces_n;
        prop_assert_eq!(achieved, alloc.achieved);
        for i in allocator.selection().indices() {
            prop_assert_eq!(alloc.unmet[i], tau[i] - achieved[i]);
        }
        if !infinite {
            let unmet = weighted_unmet(&allocator, &alloc.unmet);
            let clipped = clipped_residual(&allocator, &tau);
            prop_assert!(unmet <= clipped * (1.0 + 1e-9) + 1e-9, "{unmet} > clipped {clipped}");
        }
    }

    /// A declared weak or dead thruster is planned around: a demand the remaining thrust
    /// can produce is met, and a dead thruster is left off.
    #[test]
    fn declared_faults_are_allocated_around(
        raw in prop::collection::vec(-1.0..1.0f64, 48),
        t in prop::collection::vec(0.0..1.0f64, 8),
        efficiency in prop::collection::vec(prop_oneof![Just(0.0), 0.3..1.0f64], 8),
        selection in selection_strategy(),
    ) {
        let lim = vec![40.0; 8];
        let neg: Vec<f64> = lim.iter().map(|v| -v).collect();
        let Some(mut allocator) = random_allocator(&raw, &neg, &lim, &[1.0; 8], selection) else {
            return Err(TestCaseError::reject("degenerate selection"));
        };
        for (j, e) in efficiency.iter().enumerate() {
            allocator.set_thruster_efficiency(j, *e).expect("valid");
        }
        let e = SVector::<f64, 8>::from_column_slice(&efficiency);
        let f_star = SVector::<f64, 8>::from_fn(|j, _| -40.0 + 80.0 * t[j]);
        let effective = allocator.configuration() * SMatrix::<f64, 8, 8>::from_diagonal(&e);
        let tau = effective * f_star;
        let alloc = allocator.allocate(&tau).expect("finite");
        prop_assert!(alloc.unmet.amax() < 1e-8 * (1.0 + tau.amax()), "unmet {:?}", alloc.unmet);
        prop_assert!(((effective * alloc.forces_n) - alloc.achieved).amax() < 1e-12 * (1.0 + tau.amax()));
        for j in (0..8).filter(|&j| efficiency[j] == 0.0) {
            prop_assert_eq!(alloc.forces_n[j], 0.0);
        }
    }
}

proptest! {
    /// Beyond [`umv_plant::MAX_TABULATED_THRUSTERS`] the free sets' maps are computed per
    /// iteration instead of tabulated, and the optimum is the same: nine thrusters whose
    /// ninth duplicates the first leave exactly the unmet demand of the eight with the first
    /// one's limits doubled (the same reachable set and the same metric D; the optimal
    /// D T_s f of the bounded least-squares problem is unique).
    #[test]
    fn without_the_table_the_optimum_is_the_same(
        raw in prop::collection::vec(-1.0..1.0f64, 48),
        upper in prop::collection::vec(1.0..50.0f64, 8),
        weights in prop::collection::vec(0.2..5.0f64, 8),
        demand in prop::collection::vec(-200.0..200.0f64, 6),
        selection in selection_strategy(),
    ) {
        let lower: Vec<f64> = upper.iter().map(|u| -u).collect();
        let mut doubled_lower = lower.clone();
        let mut doubled_upper = upper.clone();
        doubled_lower[0] *= 2.0;
        doubled_upper[0] *= 2.0;
        let Some(eight) =
            random_allocator(&raw, &doubled_lower, &doubled_upper, &weights, selection)
        else {
            return Err(TestCaseError::reject("degenerate selection"));
        };
        let t8 = random_configuration::<8>(&raw);
        let t9 = SMatrix::<f64, 6, 9>::from_fn(|i, j| t8[(i, if j == 8 { 0 } else { j })]);
        let column = |v: &[f64]| SVector::<f64, 9>::from_fn(|j, _| v[if j == 8 { 0 } else { j }]);
        let nine = Allocator::new(
            &t9,
            DofSelection { dofs: selection },
            &column(&weights),
            &column(&lower),
            &column(&upper),
        )
        .expect("the columns of the eight, one repeated");
        let tau = Vector6::from_column_slice(&demand);
        let (a8, a9) = (eight.allocate(&tau).expect("finite"), nine.allocate(&tau).expect("finite"));
        let (u8, u9) = (weighted_unmet(&eight, &a8.unmet), weighted_unmet(&nine, &a9.unmet));
        prop_assert!((u8 - u9).abs() <= 1e-9 * (1.0 + tau.amax()), "eight {u8}, nine {u9}");
        for j in 0..9 {
            prop_assert!(a9.forces_n[j] >= -upper[j % 8] && a9.forces_n[j] <= upper[j % 8]);
        }
    }
}

#[test]
fn the_paper_square_selection_is_the_inverse_of_the_square_block() {
    let t = paper_rov_configuration();
    let square = Matrix4::from_rows(&[t.row(0), t.row(1), t.row(2), t.row(5)]);
    let inverse = square.try_inverse().expect("invertible");
    for limit in [f64::INFINITY, 50.0] {
        let allocator = Allocator::paper_rov(limit).expect("valid");
        let p = allocator.allocation_matrix();
        for (k, dof) in [0, 1, 2, 5].into_iter().enumerate() {
            for j in 0..4 {
                assert!((p[(j, dof)] - inverse[(j, k)]).abs() < 1e-12 * inverse.amax());
            }
        }
        let demand = Vector6::new(30.0, -20.0, 15.0, 0.0, 0.0, 4.0);
        let alloc = allocator.allocate(&demand).expect("finite");
        let exact = inverse * Vector4::new(30.0, -20.0, 15.0, 4.0);
        assert!((alloc.forces_n - exact).amax() < 1e-12 * exact.amax());
        assert!(alloc.saturated.iter().all(|s| !s));
    }
}

#[test]
fn saturation_leaves_the_least_unmet_demand() {
    // Surge 90 N with 5 N·m yaw: f₁ + f₂ = 90, 0.31(f₁ − f₂) = 5 needs f₁ = 53.06 > 50, so
    // the demand is infeasible. Holding f₁ = 50, the rest is the least-squares problem in
    // f₂ and d = f₃ − f₄ (f₃ + f₄ = 0 keeps heave): rows X: f₂ = 40, Y: A d = 0,
    // N: −0.31 f₂ + 0.012 d = 5 − 15.5, each row weighted by its DOF's weight in D
    // (c_X = 100 N, c_Y = 100 A N, c_N = 50 (0.62 + 0.024) N·m: weights 1, 1/A, 100/32.2),
    // solved here by its normal equations.
    let allocator = Allocator::paper_rov(50.0).expect("valid");
    let alloc = allocator
        .allocate(&Vector6::new(90.0, 0.0, 0.0, 0.0, 0.0, 5.0))
        .expect("finite");
    let (d_y, d_n) = (1.0 / A, 100.0 / 32.2);
    let rows = nalgebra::Matrix3x2::new(1.0, 0.0, 0.0, A * d_y, -0.31 * d_n, 0.012 * d_n);
    let rhs = nalgebra::Vector3::new(40.0, 0.0, -10.5 * d_n);
    let x = (rows.transpose() * rows).try_inverse().expect("full rank") * rows.transpose() * rhs;
    let expected = Vector4::new(50.0, x[0], 0.5 * x[1], -0.5 * x[1]);
    assert!(
        (alloc.forces_n - expected).amax() < 1e-9,
        "{} vs {expected}",
        alloc.forces_n
    );
    assert!(alloc.saturated[0] && !alloc.saturated[1]);
    assert!(!alloc.is_met());
    // Clipping alone (f₁ = 50, f₂ = 36.94) would leave more unmet.
    let clipped = Vector4::new(50.0, 90.0 - 53.064_516_129_032_26, 0.0, 0.0);
    let mut clipped_unmet =
        Vector6::new(90.0, 0.0, 0.0, 0.0, 0.0, 5.0) - paper_rov_configuration() * clipped;
    // Roll and pitch are not selected: not demanded, so not unmet.
    clipped_unmet[3] = 0.0;
    clipped_unmet[4] = 0.0;
    assert!(weighted_unmet(&allocator, &alloc.unmet) < weighted_unmet(&allocator, &clipped_unmet));
}

proptest! {
    /// The redistribution does not depend on units: measuring DOF i in other units (row i
    /// of T and the demand's entry i times s_i > 0, e.g. moments in N·cm) leaves the forces
    /// unchanged, feasible demand or not.
    #[test]
    fn redistribution_does_not_depend_on_the_units_of_the_dofs(
        raw in prop::collection::vec(-1.0..1.0f64, 48),
        lower in prop::collection::vec(-50.0..-1.0f64, 8),
        upper in prop::collection::vec(1.0..50.0f64, 8),
        weights in prop::collection::vec(0.2..5.0f64, 8),
        demand in prop::collection::vec(-300.0..300.0f64, 6),
        units in prop::collection::vec(0.01..100.0f64, 6),
        selection in selection_strategy(),
    ) {
        let Some(allocator) = random_allocator(&raw, &lower, &upper, &weights, selection) else {
            return Err(TestCaseError::reject("degenerate selection"));
        };
        let s = Vector6::from_column_slice(&units);
        let rescaled_t = SMatrix::<f64, 6, 8>::from_fn(|i, j| allocator.configuration()[(i, j)] * s[i]);
        let rescaled = Allocator::new(
            &rescaled_t,
            DofSelection { dofs: selection },
            &SVector::from_column_slice(&weights),
            &SVector::from_column_slice(&lower),
            &SVector::from_column_slice(&upper),
        )
        .expect("a row scaling keeps the rank");
        let tau = Vector6::from_column_slice(&demand);
        let f = allocator.allocate(&tau).expect("finite").forces_n;
        let g = rescaled.allocate(&tau.component_mul(&s)).expect("finite").forces_n;
        prop_assert!((f - g).amax() <= 1e-7 * (1.0 + f.amax()), "{f} vs {g}");
    }
}

#[test]
fn a_declared_weak_thruster_is_compensated() {
    let mut allocator = Allocator::paper_rov(50.0).expect("valid");
    allocator.set_thruster_efficiency(0, 0.5).expect("valid");
    let alloc = allocator
        .allocate(&Vector6::new(40.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        .expect("finite");
    // 0.5 f₁ + f₂ = 40 and 0.31 (0.5 f₁ − f₂) = 0: f₁ = 40, f₂ = 20.
    assert!((alloc.forces_n - Vector4::new(40.0, 20.0, 0.0, 0.0)).amax() < 1e-12);
    assert!(alloc.is_met());
    assert!((alloc.achieved[0] - 40.0).abs() < 1e-12);
    assert!(matches!(
        allocator.set_thruster_efficiency(4, 1.0),
        Err(PlantError::Dimension { got: 4, .. })
    ));
    assert!(matches!(
        allocator.set_thruster_efficiency(1, 1.5),
        Err(PlantError::OutOfRange { value, .. }) if value == 1.5
    ));
    assert!(allocator.set_thruster_efficiency(1, f64::NAN).is_err());
    assert_eq!(
        allocator.thruster_efficiency()[1],
        1.0,
        "unchanged on error"
    );
}

#[test]
fn infinite_limits_give_finite_forces_for_huge_demands() {
    let allocator = Allocator::paper_rov(f64::INFINITY).expect("valid");
    for demand in [
        Vector6::new(1e308, -1e308, 1e308, 0.0, 0.0, -1e308),
        Vector6::new(f64::MAX, 0.0, 0.0, 0.0, 0.0, f64::MAX),
        Vector6::new(1e200, 1e-200, 0.0, 0.0, 0.0, 0.0),
    ] {
        let alloc = allocator.allocate(&demand).expect("finite");
        assert!(alloc.forces_n.iter().all(|f| f.is_finite()), "{demand:?}");
        assert!(alloc.unmet.iter().all(|f| f.is_finite()), "{demand:?}");
        assert!(alloc.achieved.iter().all(|f| f.is_finite()), "{demand:?}");
    }
    // Large but representable demands are still met exactly.
    let alloc = allocator
        .allocate(&Vector6::new(1e200, 0.0, 0.0, 0.0, 0.0, 0.0))
        .expect("finite");
    assert!(alloc.is_met());
    assert!((alloc.forces_n[0] - 5e199).abs() < 1e187);
}

#[test]
fn healthy_paper_allocations_are_the_closed_formula_exactly() {
    // P = Aᵀ(AAᵀ)⁻¹ for A = T_s (unit weights), as the allocator computed it before
    // redistribution existed: the paper ROV's unsaturated allocations are unchanged, bit
    // for bit, also after a declared fault is cleared.
    let t = paper_rov_configuration();
    let rows = [0usize, 1, 2, 5];
    let a = DMatrix::from_fn(4, 4, |i, j| t[(rows[i], j)]);
    let formula = a.transpose() * (&a * a.transpose()).try_inverse().expect("invertible");
    let mut allocator = Allocator::paper_rov(50.0).expect("valid");
    let check = |allocator: &Allocator| {
        let p = allocator.allocation_matrix();
        for (k, dof) in rows.iter().enumerate() {
            for j in 0..4 {
                assert_eq!(p[(j, *dof)], formula[(j, k)]);
            }
        }
    };
    check(&allocator);
    allocator.set_thruster_efficiency(1, 0.4).expect("valid");
    assert!(allocator.allocation_matrix()[(1, 0)] != formula[(1, 0)]);
    allocator.set_thruster_efficiency(1, 1.0).expect("valid");
    check(&allocator);
}
