//! The ROV's state derivative (the fast one of the plant, with its zero patterns, precomputed
//! constants and homogeneous rotation) against the SNAME equations written out directly.
//!
//! The direct formula here builds every matrix of M ν̇ + C_RB(ν)ν + C_A(ν_r)ν_r + D(ν_r)ν_r +
//! g(η) = τ + M_A ν̇_c (Fossen 2011, Eqs. 6.1–6.2 and 8.1 with ν_r = ν − ν_c) explicitly:
//! C(ν) as the skew-symmetric matrix of Fossen 2021, Theorem 3.2, multiplied by ν; D(ν_r) as
//! D_l + diag(d_q ∘ |ν_r|); g(η) in Fossen's expanded trigonometric form from the roll and
//! pitch of the quaternion; R from R(q) = I + 2η S(ε) + 2 S(ε)²; and M ν̇ = rhs solved by LU.

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_plant::{Damping, Plant, ROV_STATE_DIM, Restoring, Rov, RovParams, rigid_body_mass_matrix};

/// S(a), a × b = S(a) b.
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// C(ν) of a symmetric inertia matrix (Fossen 2021, Theorem 3.2), as a matrix.
fn coriolis_matrix_direct(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let nu1 = nu.fixed_rows::<3>(0).into_owned();
    let nu2 = nu.fixed_rows::<3>(3).into_owned();
    let m11 = m.fixed_view::<3, 3>(0, 0).into_owned();
    let m12 = m.fixed_view::<3, 3>(0, 3).into_owned();
    let m21 = m.fixed_view::<3, 3>(3, 0).into_owned();
    let m22 = m.fixed_view::<3, 3>(3, 3).into_owned();
    let s1 = skew(&(m11 * nu1 + m12 * nu2));
    let s2 = skew(&(m21 * nu1 + m22 * nu2));
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-s2));
    c
}

/// A random symmetric positive definite 3 × 3 matrix with eigenvalues in about
/// [`floor`, `floor` + 3 `spread`²].
fn spd3(rng: &mut ChaCha8Rng, floor: f64, spread: f64) -> Matrix3<f64> {
    let b = Matrix3::from_fn(|_, _| rng.random_range(-spread..spread));
    b * b.transpose() + Matrix3::identity() * floor
}

/// Everything the derivative depends on, drawn from one seed: which zero patterns the vehicle
/// has (so that every fast path and the full products are exercised), its parameters, the
/// state, the current, the disturbance and the generalised force.
struct Case {
    params: RovParams<6>,
    state: [f64; ROV_STATE_DIM],
    current: Vector3<f64>,
    disturbance: Vector6<f64>,
    tau: Vector6<f64>,
}

fn case(seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mass = rng.random_range(20.0..300.0);
    // r_G = 0 half of the time (block-diagonal M_RB).
    let centre_of_gravity = if rng.random_bool(0.5) {
        Vector3::zeros()
    } else {
        Vector3::from_fn(|_, _| rng.random_range(-0.1..0.1))
    };
    let inertia = spd3(&mut rng, 2.0, 2.0);
    let rigid_body_mass =
        rigid_body_mass_matrix(mass, &centre_of_gravity, &inertia).expect("valid inertia");
    // Added mass: none, diagonal, block diagonal with a full translational block, or full.
    let added_mass = match rng.random_range(0..4) {
        0 => Matrix6::zeros(),
        1 => Matrix6::from_fn(|i, j| {
            if i == j {
                rng.random_range(0.0..50.0)
            } else {
                0.0
            }
        }),
        kind => {
            let mut a = Matrix6::zeros();
            a.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&spd3(&mut rng, 5.0, 3.0));
            a.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&spd3(&mut rng, 0.5, 1.0));
            if kind == 3 {
                let coupling = Matrix3::from_fn(|_, _| rng.random_range(-0.5..0.5));
                a.fixed_view_mut::<3, 3>(0, 3).copy_from(&coupling);
                a.fixed_view_mut::<3, 3>(3, 0)
                    .copy_from(&coupling.transpose());
            }
            a
        }
    };
    // Linear damping diagonal or full (positive definite symmetric part), quadratic ≥ 0.
    let linear = if rng.random_bool(0.5) {
        Matrix6::from_fn(|i, j| {
            if i == j {
                rng.random_range(5.0..80.0)
            } else {
                0.0
            }
        })
    } else {
        let b = Matrix6::from_fn(|_, _| rng.random_range(-3.0..3.0));
        b * b.transpose() + Matrix6::identity() * 5.0
    };
    let quadratic = Vector6::from_fn(|_, _| rng.random_range(0.0..300.0));
    let weight = mass * 9.81;
    let restoring = Restoring {
        weight_n: weight,
        buoyancy_n: weight * rng.random_range(0.9..1.1),
        centre_of_gravity_m: centre_of_gravity,
        centre_of_buoyancy_m: Vector3::new(
            rng.random_range(-0.05..0.05),
            rng.random_range(-0.05..0.05),
            rng.random_range(-0.1..0.0),
        ),
    };
    let params = RovParams::new(rigid_body_mass, SMatrix::<f64, 6, 6>::identity())
        .with_added_mass(added_mass)
        .with_damping(Damping { linear, quadratic })
        .with_restoring(restoring);
    let mut state = [0.0; ROV_STATE_DIM];
    for (i, x) in state.iter_mut().enumerate() {
        *x = match i {
            0..3 => rng.random_range(-2.0..2.0),
            3..6 => rng.random_range(-1.5..1.5),
            // Any nonzero quaternion: the plant normalises it in `set_state`.
            6..10 => rng.random_range(-1.0..1.0),
            _ => rng.random_range(-50.0..50.0),
        };
    }
    state[6] += 0.1_f64.copysign(state[6]);
    let current = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
    let disturbance = Vector6::from_fn(|_, _| rng.random_range(-20.0..20.0));
    let tau = Vector6::from_fn(|_, _| rng.random_range(-200.0..200.0));
    Case {
        params,
        state,
        current,
        disturbance,
        tau,
    }
}

/// ν̇, q̇ and ṗ by the direct formula (module docs), and for ν̇ the scale
/// |M⁻¹| (|τ| + |C_RB ν| + |C_A ν_r| + |D ν_r| + |g| + |M_A ν̇_c|) its rounding is relative to.
fn direct(c: &Case, state: &[f64]) -> (SVector<f64, ROV_STATE_DIM>, Vector6<f64>) {
    let nu = Vector6::from_column_slice(&state[0..6]);
    let (eta, e) = (state[6], Vector3::new(state[7], state[8], state[9]));
    let r = Matrix3::identity() + 2.0 * eta * skew(&e) + 2.0 * skew(&e) * skew(&e);
    let v = nu.fixed_rows::<3>(0).into_owned();
    let omega = nu.fixed_rows::<3>(3).into_owned();
    let current_body = r.transpose() * c.current;
    let mut nu_c = Vector6::zeros();
    nu_c.fixed_rows_mut::<3>(0).copy_from(&current_body);
    let nu_r = nu - nu_c;
    let mut nu_c_dot = Vector6::zeros();
    nu_c_dot
        .fixed_rows_mut::<3>(0)
        .copy_from(&(-omega.cross(&current_body)));

    let p = &c.params;
    let damping_matrix =
        p.damping.linear + Matrix6::from_diagonal(&p.damping.quadratic.component_mul(&nu_r.abs()));
    // g(η), Fossen 2011, Eq. 4.6, with φ, θ of the unit quaternion (Fossen 2011, Eq. 2.84).
    let roll = (2.0 * (eta * e.x + e.y * e.z)).atan2(1.0 - 2.0 * (e.x * e.x + e.y * e.y));
    let pitch = (2.0 * (eta * e.y - e.z * e.x)).clamp(-1.0, 1.0).asin();
    let (sphi, cphi) = roll.sin_cos();
    let (sth, cth) = pitch.sin_cos();
    let rs = &p.restoring;
    let (w, b) = (rs.weight_n, rs.buoyancy_n);
    let (g_, b_) = (rs.centre_of_gravity_m, rs.centre_of_buoyancy_m);
    let g = Vector6::new(
        (w - b) * sth,
        -(w - b) * cth * sphi,
        -(w - b) * cth * cphi,
        -(g_.y * w - b_.y * b) * cth * cphi + (g_.z * w - b_.z * b) * cth * sphi,
        (g_.z * w - b_.z * b) * sth + (g_.x * w - b_.x * b) * cth * cphi,
        -(g_.x * w - b_.x * b) * cth * sphi - (g_.y * w - b_.y * b) * sth,
    );
    let tau = c.tau + c.disturbance;
    let terms = [
        tau,
        coriolis_matrix_direct(&p.rigid_body_mass, &nu) * nu,
        coriolis_matrix_direct(&p.added_mass, &nu_r) * nu_r,
        damping_matrix * nu_r,
        g,
        p.added_mass * nu_c_dot,
    ];
    let rhs = terms[0] - terms[1] - terms[2] - terms[3] - terms[4] + terms[5];
    let mass = p.rigid_body_mass + p.added_mass;
    let nu_dot = mass.lu().solve(&rhs).expect("regular mass matrix");
    let magnitude = terms.iter().fold(Vector6::zeros(), |s, t| s + t.abs());
    let scale = mass.try_inverse().expect("regular").abs() * magnitude;

    let q_dot = 0.5
        * nalgebra::Vector4::new(
            -e.dot(&omega),
            (eta * omega + e.cross(&omega)).x,
            (eta * omega + e.cross(&omega)).y,
            (eta * omega + e.cross(&omega)).z,
        );
    let p_dot = r * v;
    let mut x_dot = SVector::<f64, ROV_STATE_DIM>::zeros();
    x_dot.fixed_rows_mut::<6>(0).copy_from(&nu_dot);
    x_dot.fixed_rows_mut::<4>(6).copy_from(&q_dot);
    x_dot.fixed_rows_mut::<3>(10).copy_from(&p_dot);
    (x_dot, scale)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Over random vehicles (every zero pattern of M_RB, M_A, M⁻¹ and D_l), states, currents
    /// and forces, the plant's derivative is the direct formula's to 10⁻¹² relative (ν̇ to
    /// its scale of summed term magnitudes through |M⁻¹|; q̇ to ‖ω‖, ṗ to ‖v‖): the fast
    /// path only reorders sums and leaves out exact zeros.
    #[test]
    fn derivative_matches_the_sname_equations_written_out(seed in any::<u64>()) {
        let c = case(seed);
        let mut rov = Rov::new(c.params.clone()).expect("valid vehicle");
        rov.set_state(&c.state).expect("valid state");
        rov.set_current_ned(&c.current).expect("finite");
        rov.set_disturbance_force(&c.disturbance).expect("finite");
        let fast = rov.state_derivative(&c.tau);
        let state = rov.state().to_vec();
        let (direct, scale) = direct(&c, &state);
        let tolerance = 1e-12;
        let nu_scale = scale.amax();
        for i in 0..6 {
            prop_assert!(
                (fast[i] - direct[i]).abs() <= tolerance * nu_scale,
                "ν̇[{i}]: {} vs {} (scale {nu_scale})", fast[i], direct[i]
            );
        }
        let omega = Vector3::from_column_slice(&state[3..6]).norm();
        for i in 6..10 {
            prop_assert!(
                (fast[i] - direct[i]).abs() <= tolerance * omega,
                "q̇[{}]: {} vs {}", i - 6, fast[i], direct[i]
            );
        }
        let speed = Vector3::from_column_slice(&state[0..3]).norm();
        for i in 10..13 {
            prop_assert!(
                (fast[i] - direct[i]).abs() <= tolerance * speed,
                "ṗ[{}]: {} vs {}", i - 10, fast[i], direct[i]
            );
        }
    }
}
