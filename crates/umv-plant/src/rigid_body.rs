//! Rigid-body and added-mass inertia, and the Coriolis–centripetal matrix C(ν).
//!
//! The rigid-body mass matrix about the body origin CO, with the centre of gravity at r_G
//! and inertia I_g about CG, is (Fossen 2011, Chapter 3)
//!
//! ```text
//! M_RB = [ m I₃        −m S(r_G)            ]
//!        [ m S(r_G)    I_g − m S(r_G)²      ]
//! ```
//!
//! (paper Eqs. 59–62 with r_G = 0 give the block-diagonal M_RB of Table 2). For any symmetric
//! 6×6 inertia matrix M = [M₁₁ M₁₂; M₂₁ M₂₂] the Coriolis–centripetal matrix of Kirchhoff's
//! equations is (Fossen 2021, Theorem 3.2)
//!
//! ```text
//! C(ν) = [ 0            −S(M₁₁ν₁ + M₁₂ν₂) ]
//!        [ −S(M₁₁ν₁ + M₁₂ν₂)  −S(M₂₁ν₁ + M₂₂ν₂) ]
//! ```
//!
//! It is skew-symmetric for every ν, so νᵀC(ν)ν = 0: C does no work. The same function gives
//! C_RB(ν) from M_RB and C_A(ν_r) from the added-mass matrix M_A.

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};

use crate::PlantError;
use crate::kinematics::skew;

/// Relative tolerance (to the largest entry) on |M − Mᵀ| for a matrix to count as symmetric.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// The rigid-body mass matrix M_RB about CO from mass `mass_kg`, the centre of gravity
/// `centre_of_gravity_m` (r_G in BODY, m) and the inertia `inertia_cg_kgm2` about CG
/// (Fossen 2011, Chapter 3).
///
/// # Errors
/// [`PlantError::NonFinite`] for non-finite inputs, [`PlantError::OutOfRange`] for a
/// non-positive mass, [`PlantError::NotSymmetric`] / [`PlantError::NotPositiveDefinite`] if
/// I_g is not symmetric positive definite.
pub fn rigid_body_mass_matrix(
    mass_kg: f64,
    centre_of_gravity_m: &Vector3<f64>,
    inertia_cg_kgm2: &Matrix3<f64>,
) -> Result<Matrix6<f64>, PlantError> {
    if !mass_kg.is_finite() {
        return Err(PlantError::NonFinite { what: "mass" });
    }
    if mass_kg <= 0.0 {
        return Err(PlantError::OutOfRange {
            what: "mass (kg)",
            value: mass_kg,
            min: f64::MIN_POSITIVE,
            max: f64::INFINITY,
        });
    }
    if !centre_of_gravity_m.iter().all(|v| v.is_finite()) {
        return Err(PlantError::NonFinite {
            what: "centre of gravity",
        });
    }
    check_symmetric_positive_definite(inertia_cg_kgm2, "inertia about CG")?;
    let s = skew(centre_of_gravity_m);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * mass_kg));
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mass_kg * s));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(mass_kg * s));
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(inertia_cg_kgm2 - mass_kg * s * s));
    Ok(m)
}

/// Checks that a square matrix is finite and symmetric (within [`SYMMETRY_TOLERANCE`]
/// relative to its largest entry).
///
/// # Errors
/// [`PlantError::NonFinite`] or [`PlantError::NotSymmetric`], naming the matrix `what`.
pub fn check_symmetric<const N: usize>(
    m: &nalgebra::SMatrix<f64, N, N>,
    what: &'static str,
) -> Result<(), PlantError> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(PlantError::NonFinite { what });
    }
    let scale = m.amax().max(f64::MIN_POSITIVE);
    let asym = (m - m.transpose()).amax();
    if asym > SYMMETRY_TOLERANCE * scale {
        return Err(PlantError::NotSymmetric {
            what,
            max_asymmetry: asym,
        });
    }
    Ok(())
}

/// The smallest eigenvalue of the symmetric part ½(M + Mᵀ) of a square matrix (NaN if M is
/// not finite). For validation at construction: it allocates.
#[must_use]
pub fn min_symmetric_eigenvalue<const N: usize>(m: &nalgebra::SMatrix<f64, N, N>) -> f64 {
    if !m.iter().all(|v| v.is_finite()) {
        return f64::NAN;
    }
    let sym = (m + m.transpose()) * 0.5;
    let dynamic = DMatrix::from_column_slice(N, N, sym.as_slice());
    dynamic.symmetric_eigenvalues().min()
}

/// Checks that a square matrix is finite, symmetric and positive definite (smallest
/// eigenvalue above 10⁻¹² times the largest entry).
///
/// # Errors
/// [`PlantError::NonFinite`], [`PlantError::NotSymmetric`] or
/// [`PlantError::NotPositiveDefinite`] (with the smallest eigenvalue), naming `what`.
pub fn check_symmetric_positive_definite<const N: usize>(
    m: &nalgebra::SMatrix<f64, N, N>,
    what: &'static str,
) -> Result<(), PlantError> {
    check_symmetric(m, what)?;
    let min_eigenvalue = min_symmetric_eigenvalue(m);
    if min_eigenvalue.is_nan() || min_eigenvalue <= 1e-12 * m.amax() {
        return Err(PlantError::NotPositiveDefinite {
            what,
            min_eigenvalue,
        });
    }
    Ok(())
}

/// The Coriolis–centripetal matrix C(ν) of the symmetric inertia matrix `m`
/// (Fossen 2021, Theorem 3.2; see the module docs), with [p₁; p₂] = M ν. Skew-symmetric for
/// every ν.
#[must_use]
pub fn coriolis_matrix(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let mom = m * nu;
    let s1 = skew(&mom.fixed_rows::<3>(0).into_owned());
    let s2 = skew(&mom.fixed_rows::<3>(3).into_owned());
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-s2));
    c
}

/// The Coriolis–centripetal force C(ν) ν without forming C: exactly
/// [`coriolis_matrix`]`(m, ν) * ν`, computed as [`coriolis_from_momenta`]`(ν, M ν)`.
#[inline]
#[must_use]
pub fn coriolis_force(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    coriolis_from_momenta(nu, &(m * nu))
}

/// C(ν)ν from the velocity ν = [ν₁; ν₂] (ν₁ = [u, v, w]ᵀ, ν₂ = [p, q, r]ᵀ) and the momenta
/// [p₁; p₂] = M ν: C(ν)ν = [ν₂ × p₁; ν₁ × p₁ + ν₂ × p₂] (Kirchhoff's equations).
#[inline]
#[must_use]
pub fn coriolis_from_momenta(nu: &Vector6<f64>, momenta: &Vector6<f64>) -> Vector6<f64> {
    let (u, v, w, p, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]);
    let (a, b, c, d, e, f) = (
        momenta[0], momenta[1], momenta[2], momenta[3], momenta[4], momenta[5],
    );
    Vector6::new(
        q * c - r * b,
        r * a - p * c,
        p * b - q * a,
        v * c - w * b + q * f - r * e,
        w * a - u * c + r * d - p * f,
        u * b - v * a + p * e - q * d,
    )
}
