//! SNAME 6-DOF ROV and USV models, thruster allocation, LTI blocks and disturbances for
//! marine-vehicle control studies: the plants of the U-model paper (Section IV-A, Table 2,
//! Eqs. 59–81), fast enough to sit inside Monte Carlo sweeps.
//!
//! # The models
//!
//! **ROV** ([`Rov`], paper Eq. 63, SNAME notation of Table 1; Fossen 2011):
//!
//! ```text
//! M ν̇ + C(ν) ν + D(ν_r) ν_r + g(η) = τ + τ_d,     τ = T f,     η̇ = J(η) ν
//! ```
//!
//! with M = M_RB + M_A ([`rigid_body`]), the Coriolis–centripetal
//! C(ν)ν = C_RB(ν)ν + C_A(ν_r)ν_r from the inertia matrices ([`coriolis_force`]), damping
//! D(ν_r)ν_r = D_l ν_r + d_q ∘ |ν_r| ∘ ν_r on the velocity relative to the current
//! ([`Damping`]), restoring forces g(η) = −[(W − B) k; (W r_G − B r_B) × k] with k = Rᵀe₃
//! ([`Restoring`]), the 6×m thruster matrix T ([`thrusters`]) and the kinematics
//! J(η) = diag(R_zyx, T_Θ) ([`kinematics`]). Internally attitude is a unit quaternion (same
//! ODE, no singularity, no trigonometry per step); outputs are Euler angles.
//! [`RovParams::paper`] is Table 2 with our choices (docs/DESIGN.md, §8.1): M_A = 0, r_G = 0,
//! r_B = (0, 0, −0.05) m, W = B = 1128.2 N.
//!
//! **Paper USV** ([`UsvPaper`], Eqs. 71–73, 77–78, 81): first- (or second-) order Nomoto
//! steering, the thruster of Eq. 81 and the planar kinematics, with the sway speed
//! v = 0.01 m/s as a disturbance:
//!
//! ```text
//! T ṙ + r = K δ,   ψ̇ = r                                     (Eq. 78)
//! u(s)/c(s) = (−28.77 s + 16.28) / (s² + 45.09 s + 16.33)    (Eq. 81)
//! ẋ = u cos ψ − v sin ψ,   ẏ = u sin ψ + v cos ψ             (Eqs. 71–72, 72's sign fixed)
//! ```
//!
//! **3-DOF surface vessel** ([`Usv3Dof`], Eqs. 74–76) with CyberShip II parameters
//! (Skjetne, Smogeli and Fossen 2004).
//!
//! **Vehicles as data** ([`VehicleDescription`]): mass, r_G, inertia (or M_RB), M_A,
//! damping, W, B, r_B, current and thrusters by position and direction (T computed), each
//! with limits, an optional lag and thrust curve ([`ThrusterActuators`]); validation names
//! the offending field. Presets: [`VehicleDescription::paper_rov`] (identical to
//! [`RovParams::paper`]) and [`VehicleDescription::bluerov2_heavy`] (von Benzon et al. 2022),
//! shipped as `vehicles/*.toml`.
//!
//! **Building blocks**: an allocation-free [`Allocator`] for any thruster set (weighted
//! pseudo-inverse, redistribution by bounded least squares when thrusters saturate, declared
//! thruster faults, unmet-demand report), the thruster faults a plant keeps
//! ([`ThrusterFaults`]: a weak or dead thruster, a stuck one), [`TransferFunction`] → [`StateSpace`] →
//! exact zero-order-hold [`DiscreteStateSpace`], a fixed-size [`rk4_step`], seeded
//! disturbances ([`Current`], [`SensorNoise`], [`PayloadChange`]), and the [`Plant`] trait
//! the simulation harness drives.
//!
//! # Example
//!
//! ```
//! use umv_plant::{Allocator, Plant, Rov};
//! use nalgebra::Vector6;
//!
//! let mut rov = Rov::paper()?;
//! let allocator = Allocator::paper_rov(50.0)?;
//! // 40 N surge, zero sway, heave and yaw moment.
//! let alloc = allocator.allocate(&Vector6::new(40.0, 0.0, 0.0, 0.0, 0.0, 0.0))?;
//! for _ in 0..100 {
//!     rov.step(0.01, alloc.forces_n.as_slice())?;
//! }
//! let mut y = [0.0; 12];
//! rov.output(&mut y);
//! assert!(y[6] > 0.0); // surge speed u
//! # Ok::<(), umv_plant::PlantError>(())
//! ```
//!
//! # References
//! - T. I. Fossen (2011), *Handbook of Marine Craft Hydrodynamics and Motion Control*, Wiley;
//!   2nd ed. (2021) for Theorem 3.2, and its Python Vehicle Simulator (`otter.py`).
//! - R. Skjetne, Ø. N. Smogeli, T. I. Fossen (2004), "A nonlinear ship manoeuvering model:
//!   identification and adaptive control with experiments for a model ship", *Modeling,
//!   Identification and Control* 25(1), 3–27.
//! - K. Nomoto, T. Taguchi, K. Honda, S. Hirano (1957), "On the steering qualities of ships",
//!   *International Shipbuilding Progress* 4(35), 354–370.
//! - C. F. Van Loan (1978), "Computing integrals involving the matrix exponential", *IEEE
//!   Transactions on Automatic Control* 23(3), 395–404.
//! - G. F. Franklin, J. D. Powell, M. L. Workman (1998), *Digital Control of Dynamic
//!   Systems*, 3rd ed., Addison-Wesley.
//! - M. von Benzon, F. F. Sørensen, E. Uth, J. Jouffroy, J. Liniger, S. Pedersen (2022), "An
//!   Open-Source Benchmark Simulator: Control of a BlueROV2 Underwater Robot", *Journal of
//!   Marine Science and Engineering* 10(12), 1898.
//! - C. L. Lawson, R. J. Hanson (1974), *Solving Least Squares Problems*, Prentice-Hall.
//! - P. B. Stark, R. L. Parker (1995), "Bounded-variable least-squares: an algorithm and
//!   applications", *Computational Statistics* 10, 129–141.
//! - IMO (2002), Resolution MSC.137(76), *Standards for Ship Manoeuvrability*.
//! - W. Kutta (1901), "Beitrag zur näherungsweisen Integration totaler
//!   Differentialgleichungen", *Zeitschrift für Mathematik und Physik* 46, 435–453.
//! - E. Hairer, S. P. Nørsett, G. Wanner (1993), *Solving Ordinary Differential Equations I*,
//!   2nd ed., Springer.

#![forbid(unsafe_code)]

pub mod actuator;
mod bilinear;
pub mod damping;
pub mod disturbance;
mod error;
pub mod kinematics;
pub mod lti;
pub mod plant;
pub mod restoring;
pub mod rigid_body;
pub mod rk4;
pub mod rov;
mod thruster_faults;
pub mod thrusters;
pub mod usv3dof;
pub mod usv_paper;
pub mod vehicle_description;
pub mod vehicle_presets;

pub use actuator::{ActuatorParams, ThrustCurve, ThrusterActuators};
pub use bilinear::Bilinear;
pub use damping::Damping;
pub use disturbance::{Current, CurrentSettings, PayloadChange, SensorNoise, SensorNoiseSettings};
pub use error::PlantError;
pub use lti::{DiscreteStateSpace, StateSpace, TransferFunction};
pub use plant::Plant;
pub use restoring::{GRAVITY_MPS2, Restoring};
pub use rigid_body::{coriolis_force, coriolis_matrix, rigid_body_mass_matrix};
pub use rk4::rk4_step;
pub use rov::{
    ROV_OUTPUT_DIM, ROV_POSITION_INDEX, ROV_QUATERNION_INDEX, ROV_STATE_DIM, ROV_VELOCITY_INDEX,
    Rov, RovParams, RovStateVector, RovUncertainty,
};
pub use thruster_faults::ThrusterFaults;
pub use thrusters::{
    Allocation, Allocator, DofSelection, MAX_TABULATED_THRUSTERS, RANK_TOLERANCE,
    paper_rov_configuration,
};
pub use usv_paper::{NomotoFirstOrder, NomotoSecondOrder, UsvPaper, UsvPaperParams, YawModel};
pub use usv3dof::{Usv3Dof, Usv3DofParams};
pub use vehicle_description::{
    DampingDescription, Dof, Matrix3Description, Matrix6Description, RigidBodyDescription,
    ThrusterDescription, VehicleDescription,
};
pub use vehicle_presets::{BLUEROV2_GRAVITY_MPS2, BLUEROV2_THRUST_LIMIT_N, T200_THRUST_CURVE_N};
