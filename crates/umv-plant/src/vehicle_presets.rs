//! The BlueROV2 Heavy with eight T200 thrusters, and the paper's ROV, as
//! [`VehicleDescription`]s.
//!
//! BlueROV2 Heavy: the published parameters of M. von Benzon, F. F. Sørensen, E. Uth,
//! J. Jouffroy, J. Liniger, S. Pedersen (2022), "An Open-Source Benchmark Simulator: Control
//! of a BlueROV2 Underwater Robot", *J. Mar. Sci. Eng.* 10, 1898, doi:10.3390/jmse10121898,
//! Table A1 and Section 2 (the same numbers ship as `vehicles/bluerov2_heavy.toml`):
//!
//! ```text
//! m = 13.5 kg, ∇ = 0.0134 m³, ρ = 1000 kg/m³, g = 9.82 m/s²:  W = m g, B = ρ g ∇
//! r_G = 0, r_B = (0, 0, −0.01) m, I = diag(0.26, 0.23, 0.37) kg·m²
//! M_A = diag(6.36, 7.12, 18.68, 0.189, 0.135, 0.222)
//! D_l = diag(13.7, 0, 33.0, 0, 0.8, 0),  d_q = (141, 217, 190, 1.19, 0.47, 1.5)
//! T1–T4 (horizontal): r = R_z(α)(0.156, 0.111, 0.085) m, α = (0, 5.05, 1.91, π);
//!                     d = R_z(β)(1/√2, −1/√2, 0),         β = (0, π/2, 3π/2, π)
//! T5–T8 (vertical):   r = R_z(α)(0.12, 0.218, 0) m,       α = (0, 4.15, 1.01, π); d = (0, 0, −1)
//! T200 at 16 V:       F(V) = −140.3 V⁹ + 389.9 V⁷ − 404.1 V⁵ + 176.0 V³ + 8.9 V  (N)
//! ```
//!
//! Thrust is limited to ±30 N per thruster (inside the curve's reach of ±30.6 N); the
//! source gives no thruster time constant, so there is no lag. All six DOFs are allocated:
//! the eight thrusters span them, and demanding zero roll and pitch moments keeps the
//! horizontal thrust from tilting the vehicle.

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

use nalgebra::{Rotation3, Vector3};

use crate::damping::Damping;
use crate::restoring::Restoring;
use crate::rov::RovParams;
use crate::thrusters::paper_rov_configuration;
use crate::vehicle_description::{
    DampingDescription, Dof, Matrix3Description, Matrix6Description, RigidBodyDescription,
    ThrusterDescription, VehicleDescription,
};

/// Gravity of the BlueROV2 source (m/s²), in its W = m g and B = ρ g ∇.
pub const BLUEROV2_GRAVITY_MPS2: f64 = 9.82;

/// T200 thrust curve at 16 V, coefficients c₀ … c₉ of F(V) = Σ c_k V^k (N).
pub const T200_THRUST_CURVE_N: [f64; 10] =
    [0.0, 8.9, 0.0, 176.0, 0.0, -404.1, 0.0, 389.9, 0.0, -140.3];

/// The BlueROV2 Heavy's thrust limit per thruster (N).
pub const BLUEROV2_THRUST_LIMIT_N: f64 = 30.0;

impl VehicleDescription {
    /// The BlueROV2 Heavy (see module docs).
    #[must_use]
    pub fn bluerov2_heavy() -> Self {
        let rotate = |angle: f64, v: [f64; 3]| -> [f64; 3] {
            let r = Rotation3::from_axis_angle(&Vector3::z_axis(), angle) * Vector3::from(v);
            [r.x, r.y, r.z]
        };
        let t200 = |position_m: [f64; 3], direction: [f64; 3]| ThrusterDescription {
            position_m: Some(position_m),
            direction: Some(direction),
            configuration_column: None,
            min_force_n: -BLUEROV2_THRUST_LIMIT_N,
            max_force_n: BLUEROV2_THRUST_LIMIT_N,
            allocation_weight: 1.0,
            time_constant_s: None,
            thrust_curve_n: Some(T200_THRUST_CURVE_N.to_vec()),
        };
        let horizontal = [
            (0.0, 0.0),
            (5.05, FRAC_PI_2),
            (1.91, 3.0 * FRAC_PI_2),
            (PI, PI),
        ]
        .map(|(alpha, beta)| {
            t200(
                rotate(alpha, [0.156, 0.111, 0.085]),
                rotate(beta, [FRAC_1_SQRT_2, -FRAC_1_SQRT_2, 0.0]),
            )
        });
        let vertical = [0.0, 4.15, 1.01, PI]
            .map(|alpha| t200(rotate(alpha, [0.12, 0.218, 0.0]), [0.0, 0.0, -1.0]));
        let mass_kg = 13.5;
        let displaced_volume_m3 = 0.0134;
        let water_density_kgpm3 = 1000.0;
        Self {
            name: "BlueROV2 Heavy".to_owned(),
            rigid_body: RigidBodyDescription {
                centre_of_gravity_m: [0.0; 3],
                mass_kg: Some(mass_kg),
                inertia_kgm2: Some(Matrix3Description::Diagonal([0.26, 0.23, 0.37])),
                matrix: None,
            },
            added_mass: Some(Matrix6Description::Diagonal([
                6.36, 7.12, 18.68, 0.189, 0.135, 0.222,
            ])),
            damping: DampingDescription {
                linear: Matrix6Description::Diagonal([13.7, 0.0, 33.0, 0.0, 0.8, 0.0]),
                quadratic: [141.0, 217.0, 190.0, 1.19, 0.47, 1.5],
            },
            weight_n: mass_kg * BLUEROV2_GRAVITY_MPS2,
            buoyancy_n: water_density_kgpm3 * BLUEROV2_GRAVITY_MPS2 * displaced_volume_m3,
            centre_of_buoyancy_m: [0.0, 0.0, -0.01],
            current_ned_mps: [0.0; 3],
            thrusters: horizontal.into_iter().chain(vertical).collect(),
            allocated_dofs: vec![
                Dof::Surge,
                Dof::Sway,
                Dof::Heave,
                Dof::Roll,
                Dof::Pitch,
                Dof::Yaw,
            ],
            substeps: 1,
        }
    }

    /// The paper's ROV ([`RovParams::paper`]: Table 2 with DESIGN.md's choices) as a
    /// description: M_RB given directly, T by its columns (Table 2 prints T, not the
    /// geometry), each thruster limited to ±`thrust_limit_n` (`f64::INFINITY` = the paper's
    /// unlimited mode), surge, sway, heave and yaw allocated.
    #[must_use]
    pub fn paper_rov(thrust_limit_n: f64) -> Self {
        let params = RovParams::paper();
        let m = params.rigid_body_mass;
        let restoring = Restoring::paper_rov();
        let damping = Damping::paper_rov();
        let t = paper_rov_configuration();
        let thrusters = t
            .column_iter()
            .map(|column| ThrusterDescription {
                position_m: None,
                direction: None,
                configuration_column: Some(std::array::from_fn(|i| column[i])),
                min_force_n: -thrust_limit_n,
                max_force_n: thrust_limit_n,
                allocation_weight: 1.0,
                time_constant_s: None,
                thrust_curve_n: None,
            })
            .collect();
        Self {
            name: "paper ROV (Table 2)".to_owned(),
            rigid_body: RigidBodyDescription {
                centre_of_gravity_m: restoring.centre_of_gravity_m.into(),
                mass_kg: None,
                inertia_kgm2: None,
                matrix: Some(std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))),
            },
            added_mass: None,
            damping: DampingDescription {
                linear: Matrix6Description::Diagonal(std::array::from_fn(|i| {
                    damping.linear[(i, i)]
                })),
                quadratic: damping.quadratic.into(),
            },
            weight_n: restoring.weight_n,
            buoyancy_n: restoring.buoyancy_n,
            centre_of_buoyancy_m: restoring.centre_of_buoyancy_m.into(),
            current_ned_mps: [0.0; 3],
            thrusters,
            allocated_dofs: vec![Dof::Surge, Dof::Sway, Dof::Heave, Dof::Yaw],
            substeps: params.substeps,
        }
    }
}
