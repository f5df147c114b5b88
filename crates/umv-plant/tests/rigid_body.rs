//! Rigid-body mass matrix and the Coriolis–centripetal matrix.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use proptest::prelude::*;
use umv_plant::PlantError;
use umv_plant::kinematics::skew;
use umv_plant::rigid_body::{check_symmetric_positive_definite, coriolis_from_momenta};
use umv_plant::{coriolis_force, coriolis_matrix, rigid_body_mass_matrix};

fn symmetric(entries: &[f64]) -> Matrix6<f64> {
    let a = Matrix6::from_column_slice(entries);
    (a + a.transpose()) * 0.5
}

proptest! {
    /// For any symmetric M and any ν: C(ν) = −C(ν)ᵀ and νᵀC(ν)ν = 0.
    #[test]
    fn coriolis_is_skew_symmetric_and_does_no_work(
        entries in prop::collection::vec(-100.0..100.0f64, 36),
        nu in prop::collection::vec(-5.0..5.0f64, 6),
    ) {
        let m = symmetric(&entries);
        let nu = Vector6::from_column_slice(&nu);
        let c = coriolis_matrix(&m, &nu);
        prop_assert_eq!((c + c.transpose()).amax(), 0.0);
        let scale = m.amax() * nu.norm_squared() * nu.norm();
        prop_assert!(nu.dot(&(c * nu)).abs() <= 1e-13 * scale.max(1.0));
        // The fast force path is the same product.
        let f = coriolis_force(&m, &nu);
        prop_assert!((f - c * nu).amax() <= 1e-13 * scale.max(1.0));
        prop_assert!(nu.dot(&f).abs() <= 1e-13 * scale.max(1.0));
    }

    /// With the CG away from the origin, Kirchhoff's C_RB(ν)ν from M_RB(m, r_G, I_g) equals the
    /// Newton–Euler terms of the paper's Eqs. 59–60 (Fossen 2011, Chapter 3):
    /// f = m[ω × v + ω × (ω × r_G)], m_O = ω × (I_b ω) + m r_G × (ω × v), I_b = I_g − m S(r_G)².
    #[test]
    fn kirchhoff_matches_newton_euler(
        mass in 1.0..200.0f64,
        rg in prop::collection::vec(-0.3..0.3f64, 3),
        diag in prop::collection::vec(1.0..20.0f64, 3),
        off in prop::collection::vec(-0.4..0.4f64, 3),
        nu in prop::collection::vec(-2.0..2.0f64, 6),
    ) {
        let r_g = Vector3::from_column_slice(&rg);
        let i_g = Matrix3::new(
            diag[0], off[0], off[1],
            off[0], diag[1], off[2],
            off[1], off[2], diag[2],
        );
        let m_rb = rigid_body_mass_matrix(mass, &r_g, &i_g).expect("valid rigid body");
        let nu = Vector6::from_column_slice(&nu);
        let v = nu.fixed_rows::<3>(0).into_owned();
        let w = nu.fixed_rows::<3>(3).into_owned();
        let i_b = i_g - mass * skew(&r_g) * skew(&r_g);
        let force = mass * (w.cross(&v) + w.cross(&w.cross(&r_g)));
        let moment = w.cross(&(i_b * w)) + mass * r_g.cross(&w.cross(&v));
        let c = coriolis_force(&m_rb, &nu);
        let scale = mass * nu.norm_squared();
        prop_assert!((c.fixed_rows::<3>(0) - force).amax() < 1e-12 * scale);
        prop_assert!((c.fixed_rows::<3>(3) - moment).amax() < 1e-12 * scale);
    }
}

#[test]
fn mass_matrix_blocks_follow_from_mass_cg_and_inertia() {
    let i_g = Matrix3::new(
        6.1, -1.6e-4, -0.185, -1.6e-4, 5.98, 6e-4, -0.185, 6e-4, 9.59,
    );
    // r_G = 0 reproduces Table 2's block-diagonal M_RB.
    let m = rigid_body_mass_matrix(115.0, &Vector3::zeros(), &i_g).expect("valid");
    assert_eq!(m.fixed_view::<3, 3>(0, 0), Matrix3::identity() * 115.0);
    assert_eq!(m.fixed_view::<3, 3>(3, 3), i_g);
    assert_eq!(m.fixed_view::<3, 3>(0, 3).amax(), 0.0);
    // With an offset CG: the coupling blocks are ∓m S(r_G) and M_RB stays symmetric PD.
    let r_g = Vector3::new(0.02, -0.01, 0.05);
    let m = rigid_body_mass_matrix(115.0, &r_g, &i_g).expect("valid");
    assert!((m.fixed_view::<3, 3>(0, 3) + 115.0 * skew(&r_g)).amax() < 1e-12);
    assert!((m - m.transpose()).amax() < 1e-12);
    check_symmetric_positive_definite(&m, "M_RB").expect("positive definite");
}

#[test]
fn coriolis_from_momenta_is_the_cross_product_form() {
    let nu = Vector6::new(0.5, -0.2, 0.1, 0.3, -0.4, 0.2);
    let mom = Vector6::new(1.0, 2.0, -3.0, 0.5, -0.1, 0.7);
    let f = coriolis_from_momenta(&nu, &mom);
    let (v, w) = (nu.fixed_rows::<3>(0), nu.fixed_rows::<3>(3));
    let (p1, p2) = (mom.fixed_rows::<3>(0), mom.fixed_rows::<3>(3));
    assert!((f.fixed_rows::<3>(0) - w.cross(&p1)).amax() < 1e-15);
    assert!((f.fixed_rows::<3>(3) - (v.cross(&p1) + w.cross(&p2))).amax() < 1e-15);
}

#[test]
fn bad_rigid_body_inputs_are_typed_errors() {
    let i_g = Matrix3::from_diagonal(&Vector3::new(6.0, 6.0, 9.0));
    assert!(matches!(
        rigid_body_mass_matrix(0.0, &Vector3::zeros(), &i_g),
        Err(PlantError::OutOfRange { value, .. }) if value == 0.0
    ));
    assert!(matches!(
        rigid_body_mass_matrix(f64::NAN, &Vector3::zeros(), &i_g),
        Err(PlantError::NonFinite { .. })
    ));
    assert!(matches!(
        rigid_body_mass_matrix(10.0, &Vector3::new(f64::INFINITY, 0.0, 0.0), &i_g),
        Err(PlantError::NonFinite { .. })
    ));
    let mut asym = i_g;
    asym[(0, 1)] = 0.5;
    assert!(matches!(
        rigid_body_mass_matrix(10.0, &Vector3::zeros(), &asym),
        Err(PlantError::NotSymmetric { max_asymmetry, .. }) if (max_asymmetry - 0.5).abs() < 1e-15
    ));
    let indefinite = Matrix3::from_diagonal(&Vector3::new(6.0, -1.0, 9.0));
    match rigid_body_mass_matrix(10.0, &Vector3::zeros(), &indefinite) {
        Err(PlantError::NotPositiveDefinite { min_eigenvalue, .. }) => {
            assert!((min_eigenvalue + 1.0).abs() < 1e-12);
        }
        other => panic!("expected NotPositiveDefinite, got {other:?}"),
    }
}
