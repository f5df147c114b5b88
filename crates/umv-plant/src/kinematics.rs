//! Kinematics: ZYX Euler angles, the Euler-angle Jacobian J(η), and unit quaternions.
//!
//! Frames follow SNAME (paper Table 1): NED position p = [x, y, z]ᵀ, Euler angles
//! Θ = [φ, θ, ψ]ᵀ (roll, pitch, yaw), body velocities ν = [u, v, w, p, q, r]ᵀ. The
//! kinematics of the paper's Eq. 63 are η̇ = J(η) ν with (Fossen 2011, Section 2.2.1)
//!
//! ```text
//! J(η) = [ R_zyx(Θ)   0    ]      R_zyx = R_z(ψ) R_y(θ) R_x(φ),
//!        [   0      T_Θ(Θ) ]      T_Θ = [ 1  sφ tθ   cφ tθ ]
//!                                       [ 0  cφ      −sφ   ]
//!                                       [ 0  sφ/cθ   cφ/cθ ]
//! ```
//!
//! T_Θ is singular at θ = ±90°: [`attitude_transform`] and [`euler_jacobian`] return
//! [`PlantError::EulerSingularity`] there instead of a blow-up.
//!
//! The same attitude ODE written with a unit quaternion q = [η, ε₁, ε₂, ε₃]ᵀ (scalar first) is
//! q̇ = T_q(q) ω, T_q(q) = ½ [−εᵀ; η I + S(ε)], R(q) = I + 2η S(ε) + 2 S(ε)² (Fossen 2011,
//! Section 2.2.2). It has no singularity and no trigonometry, which is why the ROV model
//! integrates attitude as a quaternion and converts to Euler angles only for its outputs.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector4, Vector6};

use crate::PlantError;

/// Distance of |θ| from 90°, in rad, inside which the Euler-angle kinematics are treated as
/// singular (|cos θ| below about this value).
pub const EULER_SINGULARITY_TOLERANCE_RAD: f64 = 1e-6;

/// The skew-symmetric cross-product matrix S(a), with S(a) b = a × b (Fossen 2011, Chapter 2).
#[must_use]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The ZYX rotation matrix R_zyx(φ, θ, ψ) = R_z(ψ) R_y(θ) R_x(φ) from BODY to NED
/// (Fossen 2011, Section 2.2.1). Angles in rad.
#[must_use]
pub fn rotation_zyx(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Matrix3<f64> {
    let (sphi, cphi) = roll_rad.sin_cos();
    let (sth, cth) = pitch_rad.sin_cos();
    let (spsi, cpsi) = yaw_rad.sin_cos();
    Matrix3::new(
        cpsi * cth,
        -spsi * cphi + cpsi * sth * sphi,
        spsi * sphi + cpsi * cphi * sth,
        spsi * cth,
        cpsi * cphi + sphi * sth * spsi,
        -cpsi * sphi + sth * spsi * cphi,
        -sth,
        cth * sphi,
        cth * cphi,
    )
}

/// The Euler-angle attitude transformation T_Θ(φ, θ) with Θ̇ = T_Θ ω (Fossen 2011,
/// Section 2.2.1). Angles in rad.
///
/// # Errors
/// [`PlantError::EulerSingularity`] when |θ| is within [`EULER_SINGULARITY_TOLERANCE_RAD`] of
/// 90° (T_Θ does not exist there); [`PlantError::NonFinite`] for a non-finite angle.
pub fn attitude_transform(roll_rad: f64, pitch_rad: f64) -> Result<Matrix3<f64>, PlantError> {
    if !(roll_rad.is_finite() && pitch_rad.is_finite()) {
        return Err(PlantError::NonFinite {
            what: "Euler angles",
        });
    }
    let (sphi, cphi) = roll_rad.sin_cos();
    let (sth, cth) = pitch_rad.sin_cos();
    if cth.abs() < EULER_SINGULARITY_TOLERANCE_RAD {
        return Err(PlantError::EulerSingularity {
            pitch_rad,
            cos_pitch: cth.abs(),
        });
    }
    let tth = sth / cth;
    Ok(Matrix3::new(
        1.0,
        sphi * tth,
        cphi * tth,
        0.0,
        cphi,
        -sphi,
        0.0,
        sphi / cth,
        cphi / cth,
    ))
}

/// The 6-DOF Euler-angle Jacobian J(η) = diag(R_zyx(Θ), T_Θ(Θ)) of η̇ = J(η) ν (paper
/// Eq. 63; Fossen 2011, Section 2.2.1), for η = [x, y, z, φ, θ, ψ]ᵀ.
///
/// # Errors
/// As [`attitude_transform`]: [`PlantError::EulerSingularity`] near θ = ±90°,
/// [`PlantError::NonFinite`] for non-finite angles.
pub fn euler_jacobian(eta: &Vector6<f64>) -> Result<Matrix6<f64>, PlantError> {
    let t = attitude_transform(eta[3], eta[4])?;
    let r = rotation_zyx(eta[3], eta[4], eta[5]);
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    j.fixed_view_mut::<3, 3>(3, 3).copy_from(&t);
    Ok(j)
}

/// The unit quaternion q = [η, ε₁, ε₂, ε₃]ᵀ (scalar first) of the ZYX Euler angles
/// (Fossen 2011, Chapter 2). Angles in rad.
#[must_use]
pub fn quaternion_from_euler(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Vector4<f64> {
    let (sr, cr) = (0.5 * roll_rad).sin_cos();
    let (sp, cp) = (0.5 * pitch_rad).sin_cos();
    let (sy, cy) = (0.5 * yaw_rad).sin_cos();
    Vector4::new(
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )
}

/// The rotation matrix of the quaternion q/|q|, for any nonzero q = [η, ε₁, ε₂, ε₃]ᵀ.
///
/// This is R(q) = I + 2η S(ε) + 2 S(ε)² (Fossen 2011, Section 2.2.2) written in the
/// homogeneous form (every entry quadratic in q, divided by |q|²), so it is an exact rotation
/// matrix even for the slightly non-unit quaternions inside an RK4 step. No trigonometry.
#[inline]
#[must_use]
pub fn rotation_from_quaternion(q: &Vector4<f64>) -> Matrix3<f64> {
    let (scaled, inv_norm2) = scaled_rotation_from_quaternion(q);
    scaled * inv_norm2
}

/// |q|² R(q/|q|) (each entry a quadratic form in q) and 1/|q|², for a nonzero q.
///
/// Lets a caller form products with R first and scale them by 1/|q|² afterwards, so that the
/// division runs alongside the products (the ROV derivative does).
#[inline]
#[must_use]
pub fn scaled_rotation_from_quaternion(q: &Vector4<f64>) -> (Matrix3<f64>, f64) {
    let (a, b, c, d) = (q[0], q[1], q[2], q[3]);
    let (aa, bb, cc, dd) = (a * a, b * b, c * c, d * d);
    let (ab, ac, ad) = (a * b, a * c, a * d);
    let (bc, bd, cd) = (b * c, b * d, c * d);
    let scaled = Matrix3::new(
        aa + bb - cc - dd,
        2.0 * (bc - ad),
        2.0 * (bd + ac),
        2.0 * (bc + ad),
        aa - bb + cc - dd,
        2.0 * (cd - ab),
        2.0 * (bd - ac),
        2.0 * (cd + ab),
        aa - bb - cc + dd,
    );
    (scaled, 1.0 / (aa + bb + cc + dd))
}

/// The quaternion kinematics q̇ = T_q(q) ω, T_q(q) = ½ [−εᵀ; η I + S(ε)] (Fossen 2011,
/// Section 2.2.2), for body angular velocity ω = [p, q, r]ᵀ in rad/s.
#[inline]
#[must_use]
pub fn quaternion_rate(q: &Vector4<f64>, omega: &Vector3<f64>) -> Vector4<f64> {
    let (eta, e1, e2, e3) = (q[0], q[1], q[2], q[3]);
    let (p, qq, r) = (omega.x, omega.y, omega.z);
    0.5 * Vector4::new(
        -e1 * p - e2 * qq - e3 * r,
        eta * p - e3 * qq + e2 * r,
        e3 * p + eta * qq - e1 * r,
        -e2 * p + e1 * qq + eta * r,
    )
}

/// The ZYX Euler angles [φ, θ, ψ] (rad) of a rotation matrix (Fossen 2011, Chapter 2):
/// φ = atan2(R₃₂, R₃₃), θ = −asin(R₃₁), ψ = atan2(R₂₁, R₁₁).
///
/// θ ∈ [−π/2, π/2], φ, ψ ∈ (−π, π]. At θ = ±90° (gimbal lock) φ and ψ are not unique; the
/// result is still finite (atan2 of the rounding residue).
#[must_use]
pub fn euler_from_rotation(r: &Matrix3<f64>) -> Vector3<f64> {
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let pitch = -r[(2, 0)].clamp(-1.0, 1.0).asin();
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    Vector3::new(roll, pitch, yaw)
}
