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
