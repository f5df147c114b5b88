//! The 6-DOF ROV: closed forms, conservation, behaviour, cross-checks and bad input.

use nalgebra::{Matrix6, SVector, Vector3, Vector4, Vector6};
use proptest::prelude::*;
use umv_plant::kinematics::{euler_jacobian, rotation_zyx};
use umv_plant::{
    Allocator, Damping, GRAVITY_MPS2, PayloadChange, Plant, PlantError, ROV_STATE_DIM, Restoring,
    Rov, RovParams, RovUncertainty, Usv3Dof, UsvPaper, coriolis_force, rk4_step,
};

const H: f64 = 0.01;

/// Positive root of d_l u + d_q u|u| = X (for X ≥ 0).
fn steady_speed(d_l: f64, d_q: f64, x: f64) -> f64 {
    (-d_l + (d_l * d_l + 4.0 * d_q * x).sqrt()) / (2.0 * d_q)
}

fn outputs(rov: &Rov) -> [f64; 12] {
    let mut y = [0.0; 12];
    rov.output(&mut y);
    y
}

fn run(rov: &mut Rov, seconds: f64, forces: &[f64; 4]) {
    // Sample counts here are small integers.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = (seconds / H).round() as usize;
    for _ in 0..n {
        rov.step(H, forces).expect("finite step");
    }
}

#[test]
fn models_are_clone_and_send() {
    fn check<T: Clone + Send>() {}
    check::<Rov>();
    check::<Rov<6>>();
    check::<UsvPaper>();
    check::<Usv3Dof>();
    check::<Allocator>();
}

#[test]
fn steady_surge_speed_is_the_positive_root_of_the_damping_law() {
    // Table 2 surge: d_l = 26.114, d_q = 145.76. Thrusters 1 and 2 push equally (no yaw);
    // their small pitch moment tilts the vehicle, but in steady state ω = 0, so the surge
    // equation in BODY is exactly d_l u + d_q u² = X.
    for x in [10.0, 60.0, 100.0] {
        let mut rov = Rov::paper().expect("valid");
        run(&mut rov, 40.0, &[x / 2.0, x / 2.0, 0.0, 0.0]);
        let u = outputs(&rov)[6];
        let expected = steady_speed(26.114, 145.76, x);
        assert!(
            (u - expected).abs() < 1e-9,
            "X = {x}: u = {u}, root = {expected}"
        );
        assert!(outputs(&rov)[3..6].iter().all(|a| a.abs() < 0.1));
    }
    // Backwards: the quadratic term is u|u|, so the speed is the mirrored root.
    let mut rov = Rov::paper().expect("valid");
    run(&mut rov, 40.0, &[-30.0, -30.0, 0.0, 0.0]);
    assert!((outputs(&rov)[6] + steady_speed(26.114, 145.76, 60.0)).abs() < 1e-9);
}

#[test]
fn disturbance_force_and_uncertainty_obey_the_same_closed_form() {
    // τ_d acts like thrust.
    let mut rov = Rov::paper().expect("valid");
    rov.set_disturbance_force(&Vector6::new(50.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        .expect("finite");
    run(&mut rov, 40.0, &[0.0; 4]);
    assert!((outputs(&rov)[6] - steady_speed(26.114, 145.76, 50.0)).abs() < 1e-9);

    // Doubled surge damping, a 30 % heavier vehicle and a weak thruster 1.
    let uncertainty = RovUncertainty {
        mass_scale: 1.3,
        inertia_scale: 0.8,
        linear_damping_scale: [2.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        quadratic_damping_scale: [2.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        thruster_gain_scale: vec![0.5, 1.0, 1.0, 1.0],
        ..RovUncertainty::default()
    };
    let params = RovParams::paper()
        .with_uncertainty(&uncertainty)
        .expect("valid");
    assert!((params.rigid_body_mass[(0, 0)] - 149.5).abs() < 1e-12);
    assert!((params.rigid_body_mass[(3, 3)] - 6.1 * 0.8).abs() < 1e-12);
    assert!((params.damping.linear[(0, 0)] - 52.228).abs() < 1e-12);
    let mut rov = Rov::new(params).expect("valid");
    // Thruster 1 at half gain: 2·40 N on thruster 1 and 40 N on thruster 2 give 40 + 40 N
    // and no yaw moment.
    run(&mut rov, 60.0, &[80.0, 40.0, 0.0, 0.0]);
    let y = outputs(&rov);
    assert!((y[6] - steady_speed(52.228, 291.52, 80.0)).abs() < 1e-9);
    assert!(y[11].abs() < 1e-9, "yaw rate {}", y[11]);
}

#[test]
fn neutral_rov_with_buoyancy_above_gravity_returns_to_level() {
    let mut rov = Rov::paper()
        .and_then(|r| {
            r.with_initial_state(
                &Vector3::zeros(),
                &Vector3::new(0.3, -0.2, 0.4),
                &Vector6::zeros(),
            )
        })
        .expect("valid");
    let mut peak_late = 0.0f64;
    for k in 0..6000 {
        rov.step(H, &[0.0; 4]).expect("finite");
        let y = outputs(&rov);
        if k >= 3000 {
            peak_late = peak_late.max(y[3].abs()).max(y[4].abs());
        }
    }
    let y = outputs(&rov);
    assert!(
        y[3].abs() < 1e-4 && y[4].abs() < 1e-4,
        "roll {} pitch {}",
        y[3],
        y[4]
    );
    assert!(peak_late < 1e-3, "still oscillating: {peak_late}");
    // Neutral buoyancy: no drift in depth.
    assert!(y[2].abs() < 1e-9);

    // Control case: buoyancy *below* gravity is unstable and the vehicle rolls over.
    let unstable = RovParams::paper().with_restoring(Restoring {
        centre_of_buoyancy_m: Vector3::new(0.0, 0.0, 0.05),
        ..Restoring::paper_rov()
    });
    let mut rov = Rov::new(unstable)
        .and_then(|r| {
            r.with_initial_state(
                &Vector3::zeros(),
                &Vector3::new(0.05, 0.0, 0.0),
                &Vector6::zeros(),
            )
        })
        .expect("valid");
    run(&mut rov, 30.0, &[0.0; 4]);
    assert!(outputs(&rov)[3].abs() > 1.0, "should have capsized");
}

#[test]
fn sway_demand_rolls_the_vehicle_to_the_static_balance() {
    // Steady state of a sway demand Y: v solves d_l v + d_q v² = Y, and the roll moment
    // K = −0.414 Y of thrusters 3–4 balances the restoring moment B·BG·sin φ.
    let allocator = Allocator::paper_rov(50.0).expect("valid");
    // Table 2's sway entry of thrusters 3–4 (printed 0.7071): 50 N each reach 100·T₂₃ N.
    let full_sway = 100.0 * umv_plant::paper_rov_configuration()[(1, 2)] * (1.0 - 1e-9);
    for y_demand in [30.0, full_sway] {
        let alloc = allocator
            .allocate(&Vector6::new(0.0, y_demand, 0.0, 0.0, 0.0, 0.0))
            .expect("finite");
        assert!(alloc.is_met());
        let mut rov = Rov::paper().expect("valid");
        let f = [
            alloc.forces_n[0],
            alloc.forces_n[1],
            alloc.forces_n[2],
            alloc.forces_n[3],
        ];
        run(&mut rov, 60.0, &f);
        let y = outputs(&rov);
        let roll = (alloc.achieved[3] / (1128.2 * 0.05)).asin();
        assert!((y[3] - roll).abs() < 1e-8, "roll {} vs {roll}", y[3]);
        assert!((y[7] - steady_speed(29.996, 170.52, y_demand)).abs() < 1e-8);
        if y_demand > 70.0 {
            // docs/DESIGN.md §8.1: a full sway demand rolls the vehicle by ≈ 0.55 rad.
            assert!((roll.abs() - 0.546).abs() < 1e-3, "roll {roll}");
        }
    }
}

/// The same model written in Euler angles: η̇ = J(η)ν and Eq. 63 from the public pieces.
fn euler_form_derivative(
    params: &RovParams,
    current_ned: &Vector3<f64>,
    tau: &Vector6<f64>,
    x: &SVector<f64, 12>,
) -> SVector<f64, 12> {
    let eta = x.fixed_rows::<6>(0).into_owned();
    let nu = x.fixed_rows::<6>(6).into_owned();
    let r = rotation_zyx(eta[3], eta[4], eta[5]);
    let vc = r.transpose() * current_ned;
    let nu_r = nu - Vector6::new(vc.x, vc.y, vc.z, 0.0, 0.0, 0.0);
    let w = nu.fixed_rows::<3>(3).into_owned();
    let vc_dot = -w.cross(&vc);
    let m_a = params.added_mass;
    let rhs = tau
        - coriolis_force(&params.rigid_body_mass, &nu)
        - coriolis_force(&m_a, &nu_r)
        - params.damping.force(&nu_r)
        - params.restoring.force_euler(eta[3], eta[4])
        + m_a * Vector6::new(vc_dot.x, vc_dot.y, vc_dot.z, 0.0, 0.0, 0.0);
    let m_inv = (params.rigid_body_mass + m_a)
        .try_inverse()
        .expect("invertible");
    let eta_dot = euler_jacobian(&eta).expect("regular") * nu;
    let nu_dot = m_inv * rhs;
    let mut dx = SVector::<f64, 12>::zeros();
    dx.fixed_rows_mut::<6>(0).copy_from(&eta_dot);
    dx.fixed_rows_mut::<6>(6).copy_from(&nu_dot);
    dx
}

#[test]
fn quaternion_model_matches_the_euler_angle_model() {
    // A manoeuvring vehicle with added mass, current, disturbance force and all thrusters,
    // integrated once in quaternion coordinates (the model) and once in Euler angles
    // (η̇ = J(η)ν, here), agrees along the whole trajectory.
    let added = Matrix6::from_diagonal(&Vector6::new(20.0, 40.0, 60.0, 1.0, 1.5, 2.0));
    let params = RovParams::paper().with_added_mass(added);
    let current = Vector3::new(0.2, -0.1, 0.05);
    let tau_d = Vector6::new(3.0, -2.0, 1.0, 0.5, -0.3, 0.8);
    let eta0 = Vector6::new(1.0, -2.0, 3.0, 0.2, -0.15, 0.7);
    let nu0 = Vector6::new(0.4, -0.2, 0.1, 0.3, -0.2, 0.25);
    let mut rov = Rov::new(params.clone())
        .and_then(|r| {
            r.with_initial_state(
                &eta0.fixed_rows::<3>(0).into_owned(),
                &eta0.fixed_rows::<3>(3).into_owned(),
                &nu0,
            )
        })
        .expect("valid");
    rov.set_current_ned(&current).expect("finite");
    rov.set_disturbance_force(&tau_d).expect("finite");
    let forces = [30.0, 10.0, -20.0, 15.0];
    let tau = params.thruster_configuration * Vector4::from(forces) + tau_d;
    let mut x = SVector::<f64, 12>::zeros();
    x.fixed_rows_mut::<6>(0).copy_from(&eta0);
    x.fixed_rows_mut::<6>(6).copy_from(&nu0);
    let mut max_diff = 0.0f64;
    for _ in 0..2000 {
        rov.step(H, &forces).expect("finite");
        x = rk4_step(&x, H, 1, |s| {
            euler_form_derivative(&params, &current, &tau, s)
        });
        let y = outputs(&rov);
        for i in 0..12 {
            let mut d = y[i] - x[i];
            if (3..6).contains(&i) {
                // Angles: compare modulo 2π (the Euler-form ψ is not wrapped).
                d = (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                    - std::f64::consts::PI;
            }
            max_diff = max_diff.max(d.abs());
        }
    }
    // Both are RK4 at h = 0.01 s on the same ODE; they differ only by O(h⁴) errors.
    assert!(max_diff < 1e-8, "max difference {max_diff}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// With τ = 0 and g = 0 the kinetic energy ½νᵀMν never increases, for random symmetric
    /// positive definite M_RB, random symmetric M_A ⪰ 0 and random dissipative damping:
    /// in continuous time dE/dt = −νᵀD(ν)ν ≤ 0 (C does no work; exactly 0 without damping),
    /// and along the RK4 trajectory step by step.
    #[test]
    fn kinetic_energy_never_increases_without_forcing(
        mass_diag in prop::collection::vec(10.0..200.0f64, 6),
        mass_off in prop::collection::vec(-1.0..1.0f64, 36),
        added_off in prop::collection::vec(-1.0..1.0f64, 36),
        lin in prop::collection::vec(0.0..50.0f64, 6),
        lin_off in prop::collection::vec(-1.0..1.0f64, 36),
        quad in prop::collection::vec(0.0..100.0f64, 6),
        nu0 in prop::collection::vec(-1.0..1.0f64, 6),
        att in prop::collection::vec(-1.0..1.0f64, 3),
    ) {
        let a = Matrix6::from_column_slice(&mass_off);
        let m_rb = Matrix6::from_diagonal(&Vector6::from_column_slice(&mass_diag))
            + a * a.transpose() * 3.0;
        let b = Matrix6::from_column_slice(&added_off);
        let m_a = b * b.transpose() * 5.0;
        let l = Matrix6::from_column_slice(&lin_off);
        let damping = Damping {
            linear: Matrix6::from_diagonal(&Vector6::from_column_slice(&lin))
                + l * l.transpose() * 2.0,
            quadratic: Vector6::from_column_slice(&quad),
        };
        let params = RovParams::new(m_rb, umv_plant::paper_rov_configuration())
            .with_added_mass(m_a)
            .with_damping(damping);
        let mut rov = Rov::new(params).and_then(|r| r.with_initial_state(
            &Vector3::zeros(),
            &Vector3::from_column_slice(&att),
            &Vector6::from_column_slice(&nu0),
        )).expect("valid");
        let energy_rate = |rov: &Rov| {
            let nu = rov.velocity_body();
            let nu_dot = rov.state_derivative(&Vector4::zeros()).fixed_rows::<6>(0).into_owned();
            nu.dot(&(rov.mass_matrix() * nu_dot))
        };
        let dissipation = |rov: &Rov| {
            let nu = rov.velocity_body();
            nu.dot(&damping.force(&nu))
        };
        let e0 = rov.kinetic_energy_j();
        let mut e = e0;
        for _ in 0..200 {
            let rate = energy_rate(&rov);
            let expected = -dissipation(&rov);
            prop_assert!(expected <= 0.0);
            prop_assert!((rate - expected).abs() <= 1e-9 * (e0 + expected.abs()).max(1e-12));
            rov.step(H, &[0.0; 4]).expect("finite");
            let next = rov.kinetic_energy_j();
            prop_assert!(next <= e * (1.0 + 1e-12), "energy rose from {e} to {next}");
            e = next;
        }

        // Without damping the Coriolis forces do no work at all.
        let conservative =
            RovParams::new(m_rb, umv_plant::paper_rov_configuration()).with_added_mass(m_a);
        let rov = Rov::new(conservative).and_then(|r| r.with_initial_state(
            &Vector3::zeros(),
            &Vector3::from_column_slice(&att),
            &Vector6::from_column_slice(&nu0),
        )).expect("valid");
        prop_assert!(energy_rate(&rov).abs() <= 1e-10 * rov.kinetic_energy_j().max(1e-12));
    }
}

#[test]
fn payload_change_updates_mass_weight_and_trim() {
    // 10 kg at the CG without buoyancy: the vehicle sinks at the heave speed where
    // Z_w w + Z_|w|w w² balances the extra weight.
    let mut rov = Rov::paper().expect("valid");
    let payload = PayloadChange {
        time_s: 0.0,
        mass_kg: 10.0,
        buoyancy_n: 0.0,
        position_m: [0.0; 3],
    };
    assert!(payload.is_due(0.0));
    rov.apply_payload_change(&payload).expect("valid");
    assert!((rov.mass_matrix()[(0, 0)] - 125.0).abs() < 1e-12);
    assert!((rov.restoring().weight_n - (1128.2 + 98.1)).abs() < 1e-9);
    run(&mut rov, 30.0, &[0.0; 4]);
    let w = outputs(&rov)[8];
    assert!((w - steady_speed(59.044, 351.98, 10.0 * GRAVITY_MPS2)).abs() < 1e-9);

    // The same payload 0.1 m forward trims the bow down until W r_G − B r_B is parallel to
    // the down vector: tan θ = −(Δm g x_p)/(B · BG).
    let mut rov = Rov::paper().expect("valid");
    rov.apply_payload_change(&PayloadChange {
        position_m: [0.1, 0.0, 0.0],
        ..payload
    })
    .expect("valid");
    run(&mut rov, 120.0, &[0.0; 4]);
    let expected_pitch = -(10.0 * GRAVITY_MPS2 * 0.1 / (1128.2 * 0.05)).atan();
    assert!((outputs(&rov)[4] - expected_pitch).abs() < 1e-7);

    // Dropping more mass than the vehicle has is refused, and nothing changes.
    let mass_before = rov.mass_matrix();
    let state_before = rov.state().to_vec();
    let err = rov
        .apply_payload_change(&PayloadChange {
            mass_kg: -200.0,
            ..payload
        })
        .expect_err("indefinite mass matrix");
    assert!(matches!(
        err,
        PlantError::NotPositiveDefinite { .. } | PlantError::OutOfRange { .. }
    ));
    assert_eq!(rov.mass_matrix(), mass_before);
    assert_eq!(rov.state(), &state_before[..]);
    assert!(
        rov.apply_payload_change(&PayloadChange {
            mass_kg: f64::NAN,
            ..payload
        })
        .is_err()
    );
}

#[test]
fn constant_current_carries_the_vehicle_along() {
    // At rest relative to the water the damping vanishes: ν → [Rᵀ v_c; 0] and the NED
    // position moves with v_c (also with added mass, whose current terms vanish there).
    let params = RovParams::paper().with_added_mass(Matrix6::from_diagonal(&Vector6::new(
        10.0, 20.0, 30.0, 1.0, 1.0, 1.0,
    )));
    let mut rov = Rov::new(params)
        .and_then(|r| {
            r.with_initial_state(
                &Vector3::zeros(),
                &Vector3::new(0.0, 0.0, 0.5),
                &Vector6::zeros(),
            )
        })
        .expect("valid");
    let current = Vector3::new(0.3, 0.1, 0.0);
    rov.set_current_ned(&current).expect("finite");
    // The slowest relative-velocity transient is sway, rate Y_v/(m + Y_v̇) = 30/135 ≈ 0.22/s:
    // after 150 s it is below e⁻³³.
    run(&mut rov, 150.0, &[0.0; 4]);
    let y0 = outputs(&rov);
    let body = rotation_zyx(y0[3], y0[4], y0[5]).transpose() * current;
    assert!(
        (Vector3::new(y0[6], y0[7], y0[8]) - body).amax() < 1e-10,
        "{y0:?} {body}"
    );
    rov.step(H, &[0.0; 4]).expect("finite");
    let y1 = outputs(&rov);
    assert!(((y1[0] - y0[0]) / H - current.x).abs() < 1e-7);
    assert!(((y1[1] - y0[1]) / H - current.y).abs() < 1e-7);
}

#[test]
fn dead_thruster_changes_the_generalised_force() {
    let mut rov = Rov::paper().expect("valid");
    rov.set_thruster_efficiency(&Vector4::new(1.0, 0.0, 1.0, 1.0))
        .expect("valid");
    let f = Vector4::new(20.0, 20.0, 0.0, 0.0);
    let nu_dot = rov.state_derivative(&f).fixed_rows::<6>(0).into_owned();
    // Only thruster 1 pushes: τ = 20 · T[:, 0] = (20, 0, 0, 0, −0.32, 6.2).
    let tau = Vector6::new(20.0, 0.0, 0.0, 0.0, -0.32, 6.2);
    let m_inv = RovParams::paper()
        .rigid_body_mass
        .try_inverse()
        .expect("invertible");
    assert!((nu_dot - m_inv * tau).amax() < 1e-12);
    run(&mut rov, 5.0, &[20.0, 20.0, 0.0, 0.0]);
    assert!(
        outputs(&rov)[11] > 0.0,
        "the vehicle turns towards the dead thruster"
    );
    assert!(matches!(
        rov.set_thruster_efficiency(&Vector4::new(1.0, 1.5, 1.0, 1.0)),
        Err(PlantError::OutOfRange { value, .. }) if value == 1.5
    ));
}

#[test]
fn substeps_converge_to_the_same_trajectory() {
    let start = |substeps| {
        Rov::new(RovParams::paper().with_substeps(substeps))
            .and_then(|r| {
                r.with_initial_state(
                    &Vector3::zeros(),
                    &Vector3::new(0.2, 0.1, 0.0),
                    &Vector6::new(0.5, 0.0, 0.0, 0.3, 0.0, 0.2),
                )
            })
            .expect("valid")
    };
    let (mut one, mut many) = (start(1), start(8));
    run(&mut one, 5.0, &[20.0, 10.0, 5.0, -5.0]);
    run(&mut many, 5.0, &[20.0, 10.0, 5.0, -5.0]);
    let (a, b) = (outputs(&one), outputs(&many));
    let diff = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-8, "substep difference {diff}");
    assert!(diff > 0.0, "substeps had no effect");
}

#[test]
fn reset_returns_to_the_initial_state() {
    let mut rov = Rov::paper()
        .and_then(|r| {
            r.with_initial_state(
                &Vector3::new(1.0, 2.0, 3.0),
                &Vector3::new(0.1, 0.2, 0.3),
                &Vector6::zeros(),
            )
        })
        .expect("valid");
    let initial = rov.state().to_vec();
    let y = outputs(&rov);
    assert!((y[0] - 1.0).abs() < 1e-15 && (y[2] - 3.0).abs() < 1e-15);
    assert!((y[3] - 0.1).abs() < 1e-12 && (y[4] - 0.2).abs() < 1e-12 && (y[5] - 0.3).abs() < 1e-12);
    run(&mut rov, 1.0, &[10.0; 4]);
    assert_ne!(rov.state(), &initial[..]);
    rov.reset();
    assert_eq!(rov.state(), &initial[..]);
    assert_eq!(rov.state_dim(), ROV_STATE_DIM);
    assert_eq!((rov.input_dim(), rov.output_dim()), (4, 12));
}

#[test]
fn bad_rov_input_is_a_typed_error_and_leaves_the_state_alone() {
    let mut rov = Rov::paper().expect("valid");
    run(&mut rov, 0.5, &[10.0, 5.0, 0.0, 0.0]);
    let before = rov.state().to_vec();
    assert!(matches!(
        rov.step(H, &[f64::NAN, 0.0, 0.0, 0.0]),
        Err(PlantError::NonFinite { .. })
    ));
    assert!(matches!(
        rov.step(H, &[0.0; 3]),
        Err(PlantError::Dimension {
            expected: 4,
            got: 3,
            ..
        })
    ));
    for h in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(rov.step(h, &[0.0; 4]).is_err(), "h = {h}");
    }
    // A force so large that the state overflows: Diverged, state restored.
    assert!(matches!(
        rov.step(H, &[1e307, 1e307, 0.0, 0.0]),
        Err(PlantError::Diverged { .. })
    ));
    assert_eq!(rov.state(), &before[..]);
    assert!(matches!(
        rov.set_state(&[0.0; 12]),
        Err(PlantError::Dimension {
            expected: 13,
            got: 12,
            ..
        })
    ));
    let mut bad = before.clone();
    bad[0] = f64::INFINITY;
    assert!(matches!(
        rov.set_state(&bad),
        Err(PlantError::NonFinite { .. })
    ));
    let mut zero_q = before.clone();
    zero_q[6..10].fill(0.0);
    assert!(matches!(
        rov.set_state(&zero_q),
        Err(PlantError::OutOfRange { .. })
    ));
    assert_eq!(rov.state(), &before[..]);
    assert!(
        rov.set_current_ned(&Vector3::new(f64::NAN, 0.0, 0.0))
            .is_err()
    );
    assert!(
        rov.set_disturbance_force(&Vector6::new(0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0))
            .is_err()
    );
    // A non-unit quaternion is normalised by set_state.
    let mut scaled = before.clone();
    for v in &mut scaled[6..10] {
        *v *= 2.0;
    }
    rov.set_state(&scaled).expect("valid");
    assert!((rov.quaternion().norm() - 1.0).abs() < 1e-15);
}

#[test]
fn bad_rov_parameters_are_typed_errors() {
    let paper = RovParams::paper();
    let mut asym = paper.clone();
    asym.rigid_body_mass[(0, 1)] = 1.0;
    assert!(matches!(
        Rov::new(asym),
        Err(PlantError::NotSymmetric { max_asymmetry, .. }) if max_asymmetry == 1.0
    ));
    let mut indefinite = paper.clone();
    indefinite.rigid_body_mass[(2, 2)] = -5.0;
    match Rov::new(indefinite) {
        Err(PlantError::NotPositiveDefinite { min_eigenvalue, .. }) => {
            assert!((min_eigenvalue + 5.0).abs() < 1e-9)
        }
        other => panic!("expected NotPositiveDefinite, got {other:?}"),
    }
    let bad_added = paper
        .clone()
        .with_added_mass(Matrix6::from_diagonal(&Vector6::repeat(-200.0)));
    assert!(matches!(
        Rov::new(bad_added),
        Err(PlantError::NotPositiveDefinite { .. })
    ));
    let mut nan_mass = paper.clone();
    nan_mass.rigid_body_mass[(4, 4)] = f64::NAN;
    assert!(matches!(
        Rov::new(nan_mass),
        Err(PlantError::NonFinite { .. })
    ));
    let mut nan_damping = paper.clone();
    nan_damping.damping.quadratic[1] = f64::NAN;
    assert!(matches!(
        Rov::new(nan_damping),
        Err(PlantError::NonFinite { .. })
    ));
    // A positive hydrodynamic derivative would feed energy in.
    let mut derivs = Vector6::new(-26.114, -29.996, -59.044, -11.75, -15.0, -29.522);
    derivs[0] = 26.114;
    assert!(matches!(
        Damping::from_hydrodynamic_derivatives(&derivs, &Vector6::repeat(-1.0)),
        Err(PlantError::NotDissipative { min_eigenvalue, .. }) if min_eigenvalue < 0.0
    ));
    assert!(matches!(
        Damping::from_hydrodynamic_derivatives(&Vector6::repeat(-1.0), &Vector6::repeat(1.0)),
        Err(PlantError::OutOfRange { .. })
    ));
    let negative_weight = paper.clone().with_restoring(Restoring {
        weight_n: -1.0,
        ..Restoring::paper_rov()
    });
    assert!(matches!(
        Rov::new(negative_weight),
        Err(PlantError::OutOfRange { .. })
    ));
    let mut nan_t = paper.clone();
    nan_t.thruster_configuration[(0, 0)] = f64::NAN;
    assert!(matches!(Rov::new(nan_t), Err(PlantError::NonFinite { .. })));
    assert!(matches!(
        Rov::new(paper.clone().with_substeps(0)),
        Err(PlantError::OutOfRange { .. })
    ));
    assert!(matches!(
        Rov::new(
            paper
                .clone()
                .with_thruster_gains(Vector4::new(1.0, -1.0, 1.0, 1.0))
        ),
        Err(PlantError::OutOfRange { .. })
    ));
    // Uncertainty scales.
    let wrong_len = RovUncertainty {
        thruster_gain_scale: vec![1.0; 3],
        ..RovUncertainty::default()
    };
    assert!(matches!(
        paper.clone().with_uncertainty(&wrong_len),
        Err(PlantError::Dimension {
            expected: 4,
            got: 3,
            ..
        })
    ));
    let zero_mass = RovUncertainty {
        mass_scale: 0.0,
        ..RovUncertainty::default()
    };
    assert!(matches!(
        paper.clone().with_uncertainty(&zero_mass),
        Err(PlantError::OutOfRange { .. })
    ));
    let nan_scale = RovUncertainty {
        quadratic_damping_scale: [1.0, f64::NAN, 1.0, 1.0, 1.0, 1.0],
        ..RovUncertainty::default()
    };
    assert!(matches!(
        paper.clone().with_uncertainty(&nan_scale),
        Err(PlantError::NonFinite { .. })
    ));
    let initial = Rov::paper().and_then(|r| {
        r.with_initial_state(
            &Vector3::zeros(),
            &Vector3::new(f64::NAN, 0.0, 0.0),
            &Vector6::zeros(),
        )
    });
    assert!(matches!(initial, Err(PlantError::NonFinite { .. })));
}

#[test]
fn other_vehicles_a_six_thruster_rov_taking_tau_directly() {
    // M = 6 with T = I: the input is τ itself.
    let params = RovParams::new(
        RovParams::paper().rigid_body_mass,
        nalgebra::SMatrix::<f64, 6, 6>::identity(),
    )
    .with_damping(Damping::paper_rov())
    .with_restoring(Restoring::paper_rov());
    let mut rov: Rov<6> = Rov::new(params).expect("valid");
    assert_eq!(rov.input_dim(), 6);
    for _ in 0..4000 {
        rov.step(H, &[0.0, 0.0, 40.0, 0.0, 0.0, 0.0])
            .expect("finite");
    }
    let mut y = [0.0; 12];
    rov.output(&mut y);
    assert!((y[8] - steady_speed(59.044, 351.98, 40.0)).abs() < 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Torque-free motion (no damping, no restoring forces, no thrust) conserves the NED
    /// linear momentum P = R p₁ and the angular momentum about the NED origin
    /// L = R p₂ + p_n × R p₁, with [p₁; p₂] = (M_RB + M_A) ν (Kirchhoff's equations). This
    /// checks the sign and form of C(ν)ν in the model against physics, not against itself.
    #[test]
    fn torque_free_motion_conserves_momentum(
        mass_diag in prop::collection::vec(10.0..200.0f64, 6),
        mass_off in prop::collection::vec(-1.0..1.0f64, 36),
        nu0 in prop::collection::vec(-1.0..1.0f64, 6),
        att in prop::collection::vec(-1.0..1.0f64, 3),
        pos in prop::collection::vec(-5.0..5.0f64, 3),
    ) {
        let a = Matrix6::from_column_slice(&mass_off);
        let m = Matrix6::from_diagonal(&Vector6::from_column_slice(&mass_diag))
            + a * a.transpose() * 3.0;
        // Four RK4 substeps (Δt = 2.5 ms): strongly unequal masses make the body tumble fast,
        // and at Δt = 10 ms RK4's own drift reaches ~1e-7 relative in 10 s.
        let params = RovParams::new(m, umv_plant::paper_rov_configuration()).with_substeps(4);
        let mut rov = Rov::new(params)
            .and_then(|r| {
                r.with_initial_state(
                    &Vector3::from_column_slice(&pos),
                    &Vector3::from_column_slice(&att),
                    &Vector6::from_column_slice(&nu0),
                )
            })
            .expect("valid");
        let momenta = |rov: &Rov| {
            let p = m * rov.velocity_body();
            let r = rov.rotation();
            let linear = r * p.fixed_rows::<3>(0);
            let mut y = [0.0; 12];
            rov.output(&mut y);
            let position = Vector3::new(y[0], y[1], y[2]);
            let angular = r * p.fixed_rows::<3>(3) + position.cross(&linear);
            (linear, angular)
        };
        let (p0, l0) = momenta(&rov);
        run(&mut rov, 10.0, &[0.0; 4]);
        let (p1, l1) = momenta(&rov);
        let scale = p0.norm().max(l0.norm()).max(1e-9);
        prop_assert!((p1 - p0).amax() < 1e-9 * scale, "linear {p0} -> {p1}");
        prop_assert!((l1 - l0).amax() < 1e-9 * scale, "angular {l0} -> {l1}");
    }
}
