//! The BlueROV2 Heavy: the shipped file agrees with the preset, and the model against closed
//! forms (steady speed from the damping law, the restoring moment at a small tilt, T from
//! the geometry).

use std::f64::consts::FRAC_1_SQRT_2;

use nalgebra::{SVector, Vector3, Vector6};
use umv_plant::{Plant, Rov, VehicleDescription};

type Rov8 = Rov<8>;

fn from_file() -> VehicleDescription {
    toml::from_str(include_str!("../../../vehicles/bluerov2_heavy.toml")).expect("valid TOML")
}

#[test]
fn the_file_and_the_preset_agree() {
    let preset = VehicleDescription::bluerov2_heavy();
    let mut file = from_file();
    assert_eq!(file.thrusters.len(), 8);
    // The file's positions and directions were computed from the source's rotations
    // independently of the preset (another libm): equal to rounding.
    for (i, (f, p)) in file.thrusters.iter_mut().zip(&preset.thrusters).enumerate() {
        for (a, b) in [
            (&mut f.position_m, &p.position_m),
            (&mut f.direction, &p.direction),
        ] {
            let (a_value, b_value) = (a.expect("given"), b.expect("given"));
            for k in 0..3 {
                assert!((a_value[k] - b_value[k]).abs() < 1e-15, "thruster {i}");
            }
            *a = *b;
        }
    }
    assert_eq!(file, preset);
    assert!((preset.weight_n - 132.57).abs() < 1e-12);
    assert!((preset.buoyancy_n - 131.588).abs() < 1e-12);
    preset.validate().expect("valid");
}

#[test]
fn configuration_columns_follow_from_the_geometry() {
    let t = VehicleDescription::bluerov2_heavy()
        .thruster_configuration()
        .expect("valid");
    // T1 at r = (0.156, 0.111, 0.085) pushing along d = (1, −1, 0)/√2:
    // r × d = (−z d_y, z d_x, x d_y − y d_x) = (0.085, 0.085, −0.156 − 0.111)/√2.
    let a = FRAC_1_SQRT_2;
    let t1 = [a, -a, 0.0, 0.085 * a, 0.085 * a, -(0.156 + 0.111) * a];
    // T5 at r = (0.12, 0.218, 0) pushing along d = (0, 0, −1): r × d = (−0.218, 0.12, 0).
    let t5 = [0.0, 0.0, -1.0, -0.218, 0.12, 0.0];
    for (column, expected) in [(0, t1), (4, t5)] {
        for (i, e) in expected.iter().enumerate() {
            assert!((t[(i, column)] - e).abs() < 1e-15, "T[{i}][{column}]");
        }
    }
    // T4 is T1 turned by π about z: the same yaw moment, force and roll/pitch reversed.
    for i in 0..6 {
        let sign = if i == 5 {
            1.0
        } else if i == 2 {
            0.0
        } else {
            -1.0
        };
        assert!((t[(i, 3)] - sign * t[(i, 0)]).abs() < 1e-15, "T[{i}][3]");
    }
}

/// Positive root u of d_l u + d_q u|u| = x (x ≥ 0).
fn steady_speed(d_l: f64, d_q: f64, x: f64) -> f64 {
    if d_l == 0.0 {
        (x / d_q).sqrt()
    } else {
        (-d_l + (d_l * d_l + 4.0 * d_q * x).sqrt()) / (2.0 * d_q)
    }
}

#[test]
fn steady_speed_under_constant_thrust_is_the_root_of_the_damping_law() {
    let description = VehicleDescription::bluerov2_heavy();
    let allocator = description.allocator::<8>().expect("valid");
    // Net weight W − B pulls the vehicle down; thrust cancels it so that the steady state
    // is pure surge (or sway) and the damping law alone balances the thrust. (With no
    // linear yaw damping the Munk moment makes straight surge slowly unstable: rounding
    // errors grow, so the run stops after 20 s, a hundred surge time constants.)
    let net_weight = description.weight_n - description.buoyancy_n;
    for (dof, demand, d_l, d_q) in [
        (0, 20.0, 13.7, 141.0),
        (0, -35.0, 13.7, 141.0),
        (1, 15.0, 0.0, 217.0),
    ] {
        let mut tau = Vector6::new(0.0, 0.0, -net_weight, 0.0, 0.0, 0.0);
        tau[dof] = demand;
        let allocation = allocator.allocate(&tau).expect("finite");
        assert!(
            allocation.is_met(),
            "{tau:?} is within the thrusters' reach"
        );
        let mut rov: Rov8 = description.rov().expect("valid");
        for _ in 0..2000 {
            rov.step(0.01, allocation.forces_n.as_slice())
                .expect("finite");
        }
        let nu = rov.velocity_body();
        let expected = demand.signum() * steady_speed(d_l, d_q, demand.abs());
        assert!(
            (nu[dof] - expected).abs() < 1e-9,
            "DOF {dof}: {} vs {expected}",
            nu[dof]
        );
        for (i, v) in nu.iter().enumerate().filter(|(i, _)| *i != dof) {
            assert!(v.abs() < 1e-7, "ν[{i}] = {v}");
        }
    }
}

#[test]
fn restoring_moment_at_a_small_tilt() {
    // Buoyancy B acts 1 cm above the centre of gravity (r_G = 0, r_B = (0, 0, −0.01)): at
    // roll φ and pitch θ, the buoyancy's moment about the origin is
    // r_B × (−B k) with k = (−sθ, cθ sφ, cθ cφ), i.e. K = −B·0.01·cθ sφ, M = −B·0.01·sθ,
    // and the net force (W − B) k. At rest, M ν̇ = −g(η) = that force and moment.
    let description = VehicleDescription::bluerov2_heavy();
    let (w, b) = (description.weight_n, description.buoyancy_n);
    for (roll, pitch) in [(0.05, 0.0), (0.0, -0.04), (0.03, 0.02)] {
        let rov: Rov8 = description
            .rov::<8>()
            .and_then(|r| {
                r.with_initial_state(
                    &Vector3::zeros(),
                    &Vector3::new(roll, pitch, 0.7),
                    &Vector6::zeros(),
                )
            })
            .expect("valid");
        let x_dot = rov.state_derivative(&SVector::zeros());
        let generalised = rov.mass_matrix() * x_dot.fixed_rows::<6>(0);
        let (s_phi, c_phi) = f64::sin_cos(roll);
        let (s_theta, c_theta) = f64::sin_cos(pitch);
        let expected = [
            -(w - b) * s_theta,
            (w - b) * c_theta * s_phi,
            (w - b) * c_theta * c_phi,
            -b * 0.01 * c_theta * s_phi,
            -b * 0.01 * s_theta,
            0.0,
        ];
        for (i, e) in expected.iter().enumerate() {
            assert!(
                (generalised[i] - e).abs() < 1e-12,
                "({roll}, {pitch}) DOF {i}: {} vs {e}",
                generalised[i]
            );
        }
        // The small-angle restoring stiffness B·BG per radian of roll.
        if pitch == 0.0 {
            assert!(
                (generalised[3] + b * 0.01 * roll).abs()
                    <= b * 0.01 * roll.abs().powi(3) / 6.0 + 1e-12
            );
        }
    }
}

#[test]
fn full_actuation_and_thrust_reach() {
    let description = VehicleDescription::bluerov2_heavy();
    let allocator = description.allocator::<8>().expect("six DOFs reachable");
    // Four horizontal thrusters at 45°: surge reach 4 · 30 N · cos 45° = 84.9 N, less a
    // little: the source's angles (5.05 and 1.91 rad) place T2 and T3 close to but not at
    // the mirror images of T1 and T4, so at full surge some thrust goes to cancelling yaw.
    let reach = 4.0 * 30.0 * FRAC_1_SQRT_2;
    let met = allocator
        .allocate(&Vector6::new(reach * (1.0 - 1e-3), 0.0, 0.0, 0.0, 0.0, 0.0))
        .expect("finite");
    assert!(met.is_met(), "{:?}", met.unmet);
    let over = allocator
        .allocate(&Vector6::new(reach * 1.05, 0.0, 0.0, 0.0, 0.0, 0.0))
        .expect("finite");
    assert!(!over.is_met());
    assert!(over.forces_n.amax() <= 30.0);
    assert!(over.unmet[0] >= 0.05 * reach && over.unmet[0] < 0.05 * reach + 1e-2);
}
