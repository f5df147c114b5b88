//! ZYX Euler kinematics, quaternions, and the quaternion ↔ Euler cross-check.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use umv_plant::PlantError;
use umv_plant::kinematics::{
    attitude_transform, euler_from_rotation, euler_jacobian, quaternion_from_euler,
    quaternion_rate, rotation_from_quaternion, rotation_zyx, skew,
};

fn max_abs(m: &Matrix3<f64>) -> f64 {
    m.amax()
}

proptest! {
    /// R(Θ) is orthonormal with determinant +1 for any angles.
    #[test]
    fn rotation_is_orthonormal_with_det_one(
        phi in -PI..PI, theta in -PI..PI, psi in -PI..PI,
    ) {
        let r = rotation_zyx(phi, theta, psi);
        prop_assert!(max_abs(&(r.transpose() * r - Matrix3::identity())) < 1e-14);
        prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
    }

    /// R_zyx = R_z(ψ) R_y(θ) R_x(φ), built independently from axis–angle rotations.
    #[test]
    fn rotation_is_the_zyx_product(phi in -PI..PI, theta in -PI..PI, psi in -PI..PI) {
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), psi);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), theta);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), phi);
        let product = (rz * ry * rx).into_inner();
        prop_assert!(max_abs(&(rotation_zyx(phi, theta, psi) - product)) < 1e-14);
    }

    /// The quaternion of Θ rotates like R_zyx(Θ), and Euler angles round-trip.
    #[test]
    fn quaternion_and_euler_agree(
        phi in -3.1..3.1f64, theta in -1.5..1.5f64, psi in -3.1..3.1f64,
    ) {
        let q = quaternion_from_euler(phi, theta, psi);
        prop_assert!((q.norm() - 1.0).abs() < 1e-14);
        let r = rotation_zyx(phi, theta, psi);
        prop_assert!(max_abs(&(rotation_from_quaternion(&q) - r)) < 1e-14);
        // The homogeneous form is scale-invariant: a non-unit q gives the same rotation.
        prop_assert!(max_abs(&(rotation_from_quaternion(&(q * 3.7)) - r)) < 1e-14);
        let back = euler_from_rotation(&r);
        prop_assert!((back - Vector3::new(phi, theta, psi)).amax() < 1e-9);
    }

    /// T_Θ inverts the classical construction ω = [φ̇; 0; 0] + R_x(φ)ᵀ[0; θ̇; 0]
    /// + R_x(φ)ᵀR_y(θ)ᵀ[0; 0; ψ̇]: T_Θ(Θ) ω = Θ̇.
    #[test]
    fn attitude_transform_maps_body_rates_to_euler_rates(
        phi in -3.0..3.0f64, theta in -1.5..1.5f64,
        dphi in -1.0..1.0f64, dtheta in -1.0..1.0f64, dpsi in -1.0..1.0f64,
    ) {
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), phi).into_inner();
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), theta).into_inner();
        let omega = Vector3::new(dphi, 0.0, 0.0)
            + rx.transpose() * Vector3::new(0.0, dtheta, 0.0)
            + rx.transpose() * ry.transpose() * Vector3::new(0.0, 0.0, dpsi);
        let t = attitude_transform(phi, theta).expect("away from the singularity");
        let scale = 1.0 / theta.cos().abs();
        prop_assert!((t * omega - Vector3::new(dphi, dtheta, dpsi)).amax() < 1e-12 * scale);
    }

    /// The quaternion kinematics q̇ = T_q(q) ω and the Euler kinematics Θ̇ = T_Θ(Θ) ω are the
    /// same ODE: the time derivative of the Euler angles of the quaternion solution (central
    /// difference along q + t q̇) equals T_Θ ω; and Ṙ = R S(ω) for R(q).
    #[test]
    fn quaternion_kinematics_match_euler_kinematics(
        phi in -3.0..3.0f64, theta in -1.4..1.4f64, psi in -3.0..3.0f64,
        p in -1.0..1.0f64, q in -1.0..1.0f64, r in -1.0..1.0f64,
    ) {
        let omega = Vector3::new(p, q, r);
        let quat = quaternion_from_euler(phi, theta, psi);
        let quat_rate = quaternion_rate(&quat, &omega);
        // q̇ is orthogonal to q: the unit norm is preserved.
        prop_assert!(quat.dot(&quat_rate).abs() < 1e-15);
        let dt = 1e-6;
        let euler_at =
            |t: f64| euler_from_rotation(&rotation_from_quaternion(&(quat + quat_rate * t)));
        let mut numeric = (euler_at(dt) - euler_at(-dt)) / (2.0 * dt);
        // Unwrap ±π jumps of φ and ψ across the difference.
        for k in [0, 2] {
            if numeric[k].abs() > 1.0 / dt {
                numeric[k] -= (2.0 * PI / (2.0 * dt)) * numeric[k].signum();
            }
        }
        let euler_rate = attitude_transform(phi, theta).expect("regular") * omega;
        prop_assert!((numeric - euler_rate).amax() < 1e-6, "{numeric} vs {euler_rate}");

        let rot = |t: f64| rotation_from_quaternion(&(quat + quat_rate * t));
        let r_dot = (rot(dt) - rot(-dt)) / (2.0 * dt);
        prop_assert!(max_abs(&(r_dot - rot(0.0) * skew(&omega))) < 1e-8);
    }
}

#[test]
fn skew_is_the_cross_product() {
    let a = Vector3::new(0.3, -1.2, 2.0);
    let b = Vector3::new(-0.7, 0.4, 1.1);
    assert!((skew(&a) * b - a.cross(&b)).amax() < 1e-15);
    assert!(max_abs(&(skew(&a) + skew(&a).transpose())) == 0.0);
}

#[test]
fn euler_singularity_is_an_error_not_a_blow_up() {
    for theta in [FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2 + 1e-9] {
        match attitude_transform(0.2, theta) {
            Err(PlantError::EulerSingularity {
                pitch_rad,
                cos_pitch,
            }) => {
                assert_eq!(pitch_rad, theta);
                assert!(cos_pitch < 1e-6);
            }
            other => panic!("expected EulerSingularity at θ = {theta}, got {other:?}"),
        }
        assert!(matches!(
            euler_jacobian(&nalgebra::Vector6::new(0.0, 0.0, 0.0, 0.1, theta, 0.3)),
            Err(PlantError::EulerSingularity { .. })
        ));
    }
    // 89.9° is still regular, with large but finite entries.
    let t = attitude_transform(0.2, 89.9f64.to_radians()).expect("regular at 89.9°");
    assert!(t.iter().all(|v| v.is_finite()));
    assert!(matches!(
        attitude_transform(f64::NAN, 0.0),
        Err(PlantError::NonFinite { .. })
    ));
}

#[test]
fn jacobian_is_block_diagonal_of_r_and_t() {
    let eta = nalgebra::Vector6::new(1.0, 2.0, 3.0, 0.2, -0.3, 1.1);
    let j = euler_jacobian(&eta).expect("regular");
    let r = rotation_zyx(0.2, -0.3, 1.1);
    let t = attitude_transform(0.2, -0.3).expect("regular");
    assert!(max_abs(&(j.fixed_view::<3, 3>(0, 0) - r)) == 0.0);
    assert!(max_abs(&(j.fixed_view::<3, 3>(3, 3) - t)) == 0.0);
    assert!(j.fixed_view::<3, 3>(0, 3).amax() == 0.0);
    assert!(j.fixed_view::<3, 3>(3, 0).amax() == 0.0);
}

#[test]
fn gimbal_lock_euler_angles_stay_finite() {
    let r = rotation_zyx(0.4, FRAC_PI_2, 0.1);
    let e = euler_from_rotation(&r);
    assert!(e.iter().all(|v| v.is_finite()));
    assert!((e.y - FRAC_PI_2).abs() < 1e-7);
    // The rotation is still reproduced (only φ − ψ is defined at gimbal lock).
    assert!(max_abs(&(rotation_zyx(e.x, e.y, e.z) - r)) < 1e-7);
}
