//! The 6-DOF ROV of the paper (Eq. 63, Table 2) and any vehicle of the same form.
//!
//! Equations of motion (paper Eq. 63 with an ocean current through the relative velocity,
//! Fossen 2011, Chapters 6 and 8):
//!
//! ```text
//! M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) = τ + τ_d,   τ = T diag(g∘e) f
//! ν_r = ν − ν_c,  ν_c = [Rᵀ v_c; 0],  ν̇_c = [−ω × Rᵀ v_c; 0]   (v_c constant in NED)
//! η̇ = J(η) ν
//! ```
//!
//! with C_RB, C_A from [`coriolis_force`](crate::coriolis_force), D from [`Damping`], g from
//! [`Restoring`], thruster forces f (N), per-thruster gains g (parameter uncertainty) and
//! efficiencies e (faults); a stuck thruster's force is its held one
//! ([`ThrusterFaults`]).
//!
//! # Attitude as a quaternion
//! The state integrates attitude as a unit quaternion q instead of Euler angles:
//! [u, v, w, p, q, r, q₀, q₁, q₂, q₃, x, y, z] (13 entries, [`ROV_STATE_DIM`]). Velocities come
//! first, as in Fossen's MSS models; each group starts at an even index so that the pairwise
//! loads of the derivative line up with the pairwise stores of the RK4 update (measurably
//! faster than a position-first layout). This is the same ODE as η̇ = J(η) ν in other
//! coordinates: ṗ = R(q) v is η̇₁ = R_zyx(Θ) v because R(q) = R_zyx(Θ) for the Θ of q, and
//! q̇ = T_q(q) ω maps to Θ̇ = T_Θ(Θ) ω (Fossen 2011, Section 2.2); the tests check both against
//! the Euler form, pointwise and along a whole trajectory. It has no singularity at θ = ±90°
//! and needs no trigonometry in the derivative (R and the down vector of g(η) are quadratic
//! in q). The quaternion is renormalised after every RK4 step; R(q) is computed in
//! homogeneous form so the stages inside a step see an exact rotation. Euler angles are
//! computed only in [`Plant::output`].
//!
//! # Outputs and inputs
//! Input: the m thruster forces f (N). Output (12): [x, y, z, φ, θ, ψ, u, v, w, p, q, r]
//! (NED position in m, ZYX Euler angles in rad, body velocities in m/s and rad/s).

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector4, Vector6};
use serde::{Deserialize, Serialize};

use crate::PlantError;
use crate::damping::Damping;
use crate::disturbance::PayloadChange;
use crate::error::{
    check_all_finite, check_all_non_negative, check_len, check_non_negative, check_not_diverged,
    check_positive, check_substeps,
};
use crate::kinematics::{
    euler_from_rotation, quaternion_from_euler, quaternion_rate, rotation_from_quaternion,
    scaled_rotation_from_quaternion, skew,
};
use crate::plant::Plant;
use crate::restoring::{GRAVITY_MPS2, Restoring, force_from_constants};
use crate::rigid_body::{
    check_symmetric, check_symmetric_positive_definite, coriolis_from_momenta,
};
use crate::rk4::{rk4_step, substeps_for_rate};
use crate::thruster_faults::ThrusterFaults;
use crate::thrusters::paper_rov_configuration;

/// Length of the ROV state vector [u, v, w, p, q, r, q₀, q₁, q₂, q₃, x, y, z].
pub const ROV_STATE_DIM: usize = 13;
/// Index of ν = [u, v, w, p, q, r] in the ROV state vector.
pub const ROV_VELOCITY_INDEX: usize = 0;
/// Index of the quaternion [q₀, q₁, q₂, q₃] in the ROV state vector.
pub const ROV_QUATERNION_INDEX: usize = 6;
/// Index of the NED position [x, y, z] in the ROV state vector.
pub const ROV_POSITION_INDEX: usize = 10;
/// Number of ROV outputs [x, y, z, φ, θ, ψ, u, v, w, p, q, r].
pub const ROV_OUTPUT_DIM: usize = 12;

/// The ROV state vector type.
pub type RovStateVector = SVector<f64, ROV_STATE_DIM>;

/// Parameters of a 6-DOF vehicle with `M` thrusters (paper Eq. 63).
///
/// Validated by [`Rov::new`] (or [`RovParams::validate`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RovParams<const M: usize = 4> {
    /// M_RB (kg, kg·m, kg·m²), symmetric positive definite.
    pub rigid_body_mass: Matrix6<f64>,
    /// M_A, symmetric (zero by default).
    pub added_mass: Matrix6<f64>,
    /// Linear and quadratic damping.
    pub damping: Damping,
    /// Weight, buoyancy and where they act.
    pub restoring: Restoring,
    /// T, the 6×M thruster configuration matrix.
    pub thruster_configuration: SMatrix<f64, 6, M>,
    /// Per-thruster gain (1 = nominal; for parameter uncertainty), ≥ 0.
    pub thruster_gains: SVector<f64, M>,
    /// RK4 substeps per sample at rest (≥ 1), multiplied when the state's fastest rate needs
    /// more ([`substeps_for_rate`]).
    pub substeps: usize,
}

impl RovParams<4> {
    /// The paper's ROV: Table 2 (M_RB, T, D_linear, D_quadratic, W = B = 1128.2 N) with
    /// our choices for what Table 2 leaves open (docs/DESIGN.md, §8.1 "The ROV"): M_A = 0,
    /// r_G = 0, r_B = (0, 0, −0.05) m; unit thruster gains; one RK4 step per sample.
    #[must_use]
    pub fn paper() -> Self {
        #[rustfmt::skip]
        let rigid_body_mass = Matrix6::new(
            115.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 115.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 115.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 6.1, -1.6e-4, -0.185,
            0.0, 0.0, 0.0, -1.6e-4, 5.98, 6e-4,
            0.0, 0.0, 0.0, -0.185, 6e-4, 9.59,
        );
        Self {
            rigid_body_mass,
            added_mass: Matrix6::zeros(),
            damping: Damping::paper_rov(),
            restoring: Restoring::paper_rov(),
            thruster_configuration: paper_rov_configuration(),
            thruster_gains: SVector::repeat(1.0),
            substeps: 1,
        }
    }
}

impl<const M: usize> RovParams<M> {
    /// A vehicle with the given M_RB and thruster configuration, no added mass, no damping,
    /// no restoring forces, unit gains, one substep; complete it with the `with_*` methods.
    #[must_use]
    pub fn new(rigid_body_mass: Matrix6<f64>, thruster_configuration: SMatrix<f64, 6, M>) -> Self {
        Self {
            rigid_body_mass,
            added_mass: Matrix6::zeros(),
            damping: Damping::zero(),
            restoring: Restoring::zero(),
            thruster_configuration,
            thruster_gains: SVector::repeat(1.0),
            substeps: 1,
        }
    }

    /// Replaces M_A.
    #[must_use]
    pub fn with_added_mass(mut self, added_mass: Matrix6<f64>) -> Self {
        self.added_mass = added_mass;
        self
    }

    /// Replaces the damping.
    #[must_use]
    pub fn with_damping(mut self, damping: Damping) -> Self {
        self.damping = damping;
        self
    }

    /// Replaces the restoring-force parameters.
    #[must_use]
    pub fn with_restoring(mut self, restoring: Restoring) -> Self {
        self.restoring = restoring;
        self
    }

    /// Replaces the per-thruster gains.
    #[must_use]
    pub fn with_thruster_gains(mut self, gains: SVector<f64, M>) -> Self {
        self.thruster_gains = gains;
        self
    }

    /// Sets the number of RK4 substeps per sample.
    #[must_use]
    pub fn with_substeps(mut self, substeps: usize) -> Self {
        self.substeps = substeps;
        self
    }

    /// Applies parameter uncertainty (see [`RovUncertainty`]) to these parameters.
    ///
    /// # Errors
    /// [`RovUncertainty::validate`]'s errors, and [`PlantError::Dimension`] if a non-empty
    /// `thruster_gain_scale` does not have one entry per thruster.
    pub fn with_uncertainty(mut self, uncertainty: &RovUncertainty) -> Result<Self, PlantError> {
        uncertainty.validate()?;
        let u = uncertainty;
        for i in 0..6 {
            for j in 0..6 {
                let s = match (i < 3, j < 3) {
                    (true, true) => u.mass_scale,
                    (false, false) => u.inertia_scale,
                    // The m S(r_G) coupling blocks scale with the mass.
                    _ => u.mass_scale,
                };
                self.rigid_body_mass[(i, j)] *= s;
            }
        }
        self.added_mass *= u.added_mass_scale;
        self.damping = self.damping.scaled(
            &Vector6::from(u.linear_damping_scale),
            &Vector6::from(u.quadratic_damping_scale),
        );
        if !u.thruster_gain_scale.is_empty() {
            check_len(u.thruster_gain_scale.len(), M, "thruster gain scales")?;
            for (g, s) in self.thruster_gains.iter_mut().zip(&u.thruster_gain_scale) {
                *g *= s;
            }
        }
        Ok(self)
    }

    /// Checks the parameters: M_RB symmetric positive definite, M_A symmetric,
    /// M = M_RB + M_A symmetric positive definite, damping dissipative, restoring forces valid,
    /// T and gains finite, gains ≥ 0, substeps ≥ 1.
    ///
    /// # Errors
    /// The first violated condition, as a typed error.
    pub fn validate(&self) -> Result<(), PlantError> {
        check_symmetric_positive_definite(&self.rigid_body_mass, "rigid-body mass matrix M_RB")?;
        check_symmetric(&self.added_mass, "added-mass matrix M_A")?;
        check_symmetric_positive_definite(
            &(self.rigid_body_mass + self.added_mass),
            "mass matrix M = M_RB + M_A",
        )?;
        self.damping.validate()?;
        self.restoring.validate()?;
        check_all_finite(
            self.thruster_configuration.iter(),
            "thruster configuration matrix",
        )?;
        check_all_finite(self.thruster_gains.iter(), "thruster gains")?;
        check_all_non_negative(self.thruster_gains.iter(), "thruster gain")?;
        check_substeps(self.substeps)
    }
}

/// Multiplicative parameter uncertainty for a plant that differs from the nominal model.
/// Every scale defaults to 1 (no change).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RovUncertainty {
    /// Scales the translational block of M_RB (and its m S(r_G) coupling blocks), > 0.
    /// Weight and buoyancy are not changed: this is inertia uncertainty, not a payload.
    pub mass_scale: f64,
    /// Scales the rotational (inertia) block of M_RB, > 0.
    pub inertia_scale: f64,
    /// Scales M_A, ≥ 0.
    pub added_mass_scale: f64,
    /// Scales each DOF's linear damping row, ≥ 0.
    pub linear_damping_scale: [f64; 6],
    /// Scales each DOF's quadratic damping coefficient, ≥ 0.
    pub quadratic_damping_scale: [f64; 6],
    /// Scales each thruster's gain, ≥ 0 (empty = all 1).
    pub thruster_gain_scale: Vec<f64>,
}

impl Default for RovUncertainty {
    fn default() -> Self {
        Self {
            mass_scale: 1.0,
            inertia_scale: 1.0,
            added_mass_scale: 1.0,
            linear_damping_scale: [1.0; 6],
            quadratic_damping_scale: [1.0; 6],
            thruster_gain_scale: Vec::new(),
        }
    }
}

impl RovUncertainty {
    /// Checks that all scales are finite, mass and inertia scales > 0, the others ≥ 0.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] or [`PlantError::OutOfRange`].
    pub fn validate(&self) -> Result<(), PlantError> {
        check_positive(self.mass_scale, "mass scale")?;
        check_positive(self.inertia_scale, "inertia scale")?;
        let rest = std::iter::once(&self.added_mass_scale)
            .chain(&self.linear_damping_scale)
            .chain(&self.quadratic_damping_scale)
            .chain(&self.thruster_gain_scale);
        check_all_non_negative(rest, "uncertainty scale")
    }
}

/// A 6-DOF ROV (paper Eq. 63) with `M` thrusters; see the module docs for the model, the
/// state layout and the outputs.
#[derive(Debug, Clone)]
pub struct Rov<const M: usize = 4> {
    params: RovParams<M>,
    /// M_RB after payload changes.
    rigid_body_mass: Matrix6<f64>,
    /// (M_RB + M_A)⁻¹.
    mass_inverse: Matrix6<f64>,
    has_added_mass: bool,
    /// What the derivative and the substep rate need of M_RB, M⁻¹, D and the restoring
    /// forces, found once (at construction and after a payload change).
    derived: Derived,
    /// Restoring parameters after payload changes.
    restoring: Restoring,
    /// T diag(gains ∘ efficiency).
    thrust_map: SMatrix<f64, 6, M>,
    /// The thrusters' efficiencies and stuck inputs.
    faults: ThrusterFaults<M>,
    current_ned_mps: Vector3<f64>,
    /// ‖v_c‖ for the translational DOF, 0 for the rotational ones: the current's share of
    /// the relative speed bound of the substep rate.
    current_speed: [f64; 6],
    disturbance_force: Vector6<f64>,
    state: RovStateVector,
    initial_state: RovStateVector,
}

impl Rov<4> {
    /// The paper's ROV ([`RovParams::paper`]) at rest at the origin, level, heading north.
    ///
    /// # Errors
    /// None in practice (the preset is valid); kept fallible like [`Rov::new`].
    pub fn paper() -> Result<Self, PlantError> {
        Self::new(RovParams::paper())
    }
}

impl<const M: usize> Rov<M> {
    /// A vehicle at rest at the origin, level, heading north.
    ///
    /// # Errors
    /// [`RovParams::validate`]'s errors.
    pub fn new(params: RovParams<M>) -> Result<Self, PlantError> {
        params.validate()?;
        let mass = params.rigid_body_mass + params.added_mass;
        let mass_inverse = invert_mass(&mass)?;
        let mut state = RovStateVector::zeros();
        state[ROV_QUATERNION_INDEX] = 1.0;
        let mut rov = Self {
            rigid_body_mass: params.rigid_body_mass,
            mass_inverse,
            has_added_mass: params.added_mass.iter().any(|v| *v != 0.0),
            derived: Derived::of(
                &params.rigid_body_mass,
                &mass_inverse,
                &params.damping,
                &params.restoring,
            ),
            restoring: params.restoring,
            thrust_map: params.thruster_configuration,
            faults: ThrusterFaults::healthy(),
            current_ned_mps: Vector3::zeros(),
            current_speed: [0.0; 6],
            disturbance_force: Vector6::zeros(),
            state,
            initial_state: state,
            params,
        };
        rov.update_thrust_map();
        Ok(rov)
    }

    /// Sets the initial state (also the state [`Plant::reset`] returns to): NED position (m),
    /// ZYX Euler angles (rad), body velocities ν.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] for non-finite values.
    pub fn with_initial_state(
        mut self,
        position_ned_m: &Vector3<f64>,
        euler_rad: &Vector3<f64>,
        velocity_body: &Vector6<f64>,
    ) -> Result<Self, PlantError> {
        check_all_finite(
            position_ned_m
                .iter()
                .chain(euler_rad.iter())
                .chain(velocity_body.iter()),
            "initial state",
        )?;
        let q = quaternion_from_euler(euler_rad.x, euler_rad.y, euler_rad.z);
        let mut s = RovStateVector::zeros();
        s.fixed_rows_mut::<3>(ROV_POSITION_INDEX)
            .copy_from(position_ned_m);
        s.fixed_rows_mut::<4>(ROV_QUATERNION_INDEX).copy_from(&q);
        s.fixed_rows_mut::<6>(ROV_VELOCITY_INDEX)
            .copy_from(velocity_body);
        self.state = s;
        self.initial_state = s;
        Ok(self)
    }

    /// The parameters given at construction (before payload changes and faults).
    #[must_use]
    pub fn params(&self) -> &RovParams<M> {
        &self.params
    }

    /// The present mass matrix M = M_RB + M_A (after payload changes).
    #[must_use]
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        self.rigid_body_mass + self.params.added_mass
    }

    /// The present restoring-force parameters (after payload changes).
    #[must_use]
    pub fn restoring(&self) -> &Restoring {
        &self.restoring
    }

    /// The body velocity ν = [u, v, w, p, q, r].
    #[must_use]
    pub fn velocity_body(&self) -> Vector6<f64> {
        self.state.fixed_rows::<6>(ROV_VELOCITY_INDEX).into_owned()
    }

    /// The attitude quaternion [q₀, q₁, q₂, q₃] (unit, scalar first).
    #[must_use]
    pub fn quaternion(&self) -> Vector4<f64> {
        self.state
            .fixed_rows::<4>(ROV_QUATERNION_INDEX)
            .into_owned()
    }

    /// The rotation matrix R from BODY to NED.
    #[must_use]
    pub fn rotation(&self) -> Matrix3<f64> {
        rotation_from_quaternion(&self.quaternion())
    }

    /// Kinetic energy ½ νᵀ M ν (J), with M = M_RB + M_A.
    #[must_use]
    pub fn kinetic_energy_j(&self) -> f64 {
        let nu = self.velocity_body();
        0.5 * nu.dot(&(self.mass_matrix() * nu))
    }

    /// Sets a constant ocean current v_c in NED (m/s), held until changed. Sample a
    /// [`Current`](crate::Current) and set it between steps for a varying one.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`].
    pub fn set_current_ned(&mut self, current_ned_mps: &Vector3<f64>) -> Result<(), PlantError> {
        check_all_finite(current_ned_mps.iter(), "ocean current")?;
        self.current_ned_mps = *current_ned_mps;
        let speed = current_ned_mps.norm();
        self.current_speed = [speed, speed, speed, 0.0, 0.0, 0.0];
        Ok(())
    }

    /// Sets an additive generalised disturbance force τ_d (N, N·m) in BODY, held until changed.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`].
    pub fn set_disturbance_force(&mut self, tau_d: &Vector6<f64>) -> Result<(), PlantError> {
        check_all_finite(tau_d.iter(), "disturbance force")?;
        self.disturbance_force = *tau_d;
        Ok(())
    }

    /// Sets each thruster's efficiency e ∈ [0, 1] (1 = healthy, 0 = dead) for fault studies
    /// ([`ThrusterFaults::set_efficiency`]).
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] / [`PlantError::OutOfRange`] outside [0, 1].
    pub fn set_thruster_efficiency(
        &mut self,
        efficiency: &SVector<f64, M>,
    ) -> Result<(), PlantError> {
        self.faults.set_efficiency(efficiency)?;
        self.update_thrust_map();
        Ok(())
    }

    /// The thruster efficiencies.
    #[must_use]
    pub fn thruster_efficiency(&self) -> &SVector<f64, M> {
        self.faults.efficiency()
    }

    /// Thruster `thruster` holds the force `force_n` (N) whatever it is commanded from now
    /// on, or works again (`None`) ([`ThrusterFaults::set_stuck`]): the held force goes
    /// through the thrust map like a commanded one, τ = T diag(g ∘ e) f̃.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] for a thruster index out of range;
    /// [`PlantError::NonFinite`] for a non-finite force.
    pub fn set_thruster_stuck(
        &mut self,
        thruster: usize,
        force_n: Option<f64>,
    ) -> Result<(), PlantError> {
        self.faults.set_stuck(thruster, force_n)
    }

    /// The thrusters' faults: efficiencies and stuck forces.
    #[must_use]
    pub fn thruster_faults(&self) -> &ThrusterFaults<M> {
        &self.faults
    }

    /// Applies a payload change (mass and buoyancy step; see [`PayloadChange`]): updates
    /// M_RB (a point mass Δm at r_p adds [Δm I, −Δm S(r_p); Δm S(r_p), −Δm S(r_p)²]),
    /// M⁻¹, W, B, r_G and r_B. Allocates nothing. On error nothing changes.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] for a non-finite change; [`PlantError::OutOfRange`] if W or
    /// B would become negative; [`PlantError::NotPositiveDefinite`] if M would lose positive
    /// definiteness (e.g. dropping more mass than the vehicle has).
    pub fn apply_payload_change(&mut self, change: &PayloadChange) -> Result<(), PlantError> {
        change.validate()?;
        let dm = change.mass_kg;
        let r_p = Vector3::from(change.position_m);
        let s = skew(&r_p);
        let mut point_mass = Matrix6::zeros();
        point_mass
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * dm));
        point_mass
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-dm * s));
        point_mass.fixed_view_mut::<3, 3>(3, 0).copy_from(&(dm * s));
        point_mass
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-dm * s * s));
        let rigid_body_mass = self.rigid_body_mass + point_mass;
        // Symmetric by construction; positive definiteness is checked by the Cholesky
        // factorisation inside `invert_mass` (stack only: no allocation on success).
        let mass_inverse = invert_mass(&(rigid_body_mass + self.params.added_mass))?;

        let old = self.restoring;
        let d_weight = dm * GRAVITY_MPS2;
        let weight_n = old.weight_n + d_weight;
        let buoyancy_n = old.buoyancy_n + change.buoyancy_n;
        for (what, value) in [
            ("weight after payload change (N)", weight_n),
            ("buoyancy after payload change (N)", buoyancy_n),
        ] {
            check_non_negative(value, what)?;
        }
        let weighted_mean = |w0: f64, r0: &Vector3<f64>, dw: f64, total: f64| {
            if total > 0.0 {
                (r0 * w0 + r_p * dw) / total
            } else {
                *r0
            }
        };
        self.restoring = Restoring {
            weight_n,
            buoyancy_n,
            centre_of_gravity_m: weighted_mean(
                old.weight_n,
                &old.centre_of_gravity_m,
                d_weight,
                weight_n,
            ),
            centre_of_buoyancy_m: weighted_mean(
                old.buoyancy_n,
                &old.centre_of_buoyancy_m,
                change.buoyancy_n,
                buoyancy_n,
            ),
        };
        self.rigid_body_mass = rigid_body_mass;
        self.mass_inverse = mass_inverse;
        self.derived = Derived::of(
            &rigid_body_mass,
            &mass_inverse,
            &self.params.damping,
            &self.restoring,
        );
        Ok(())
    }

    /// The fastest local rate of the body dynamics at the current state (1/s), which sets the
    /// substeps ([`substeps_for_rate`]): per DOF i, the damping's slope over the inertia,
    /// (Σ_j |D_l,ij| + 2 D_q,i (|ν_i| + ‖v_c‖)) (M⁻¹)_ii, the largest of the six, plus ‖ω‖
    /// for the Coriolis and kinematic rotation terms (the constant factors are
    /// [`Derived::rate_linear`] and [`Derived::rate_quadratic`]).
    fn fastest_rate_per_s(&self) -> f64 {
        // ν is x[0..6] and ω is x[3..6].
        const { assert!(ROV_VELOCITY_INDEX == 0) };
        let x = &self.state.data.0[0];
        let d = &self.derived;
        let slope = |i: usize| {
            d.rate_linear[i] + d.rate_quadratic[i] * (x[i].abs() + self.current_speed[i])
        };
        // Two independent chains of maxima (the six slopes are independent).
        let fastest =
            (slope(0).max(slope(2)).max(slope(4))).max(slope(1).max(slope(3)).max(slope(5)));
        fastest + (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]).sqrt()
    }

    /// The state derivative ẋ at the present state for commanded thruster forces `forces_n`
    /// (a stuck thruster's replaced by its held force), with the present current and
    /// disturbance force (layout as the state).
    #[must_use]
    pub fn state_derivative(&self, forces_n: &SVector<f64, M>) -> RovStateVector {
        let tau = self.thrust_map * self.faults.held(forces_n) + self.disturbance_force;
        self.derivative(&self.state, &tau)
    }

    /// The right-hand side of Eq. 63 in quaternion coordinates, for total applied force `tau`.
    ///
    /// R(q) enters only through products (R v, Rᵀ v_c, the down vector k = Rᵀe₃), each formed
    /// with |q|²R and scaled by 1/|q|² afterwards so that the division overlaps them.
    #[inline]
    fn derivative(&self, x: &RovStateVector, tau: &Vector6<f64>) -> RovStateVector {
        let nu = x.fixed_rows::<6>(ROV_VELOCITY_INDEX).into_owned();
        let quaternion = x.fixed_rows::<4>(ROV_QUATERNION_INDEX).into_owned();
        let v = Vector3::new(nu[0], nu[1], nu[2]);
        let omega = Vector3::new(nu[3], nu[4], nu[5]);
        let (r_scaled, inv_norm2) = scaled_rotation_from_quaternion(&quaternion);

        // η̇₁ = R v and q̇ = T_q(q) ω (the attitude part of η̇ = J(η)ν).
        let position_rate = (r_scaled * v) * inv_norm2;
        let quaternion_rate = quaternion_rate(&quaternion, &omega);

        // g(η) from k = Rᵀe₃, the third row of R.
        let down = Vector3::new(r_scaled[(2, 0)], r_scaled[(2, 1)], r_scaled[(2, 2)]) * inv_norm2;
        let restoring_force = self.derived.restoring_from_down(&down);

        // Current in BODY, v_c^b = Rᵀ v_c, and the relative velocity ν_r = ν − [v_c^b; 0].
        let current_body = r_scaled.tr_mul(&self.current_ned_mps) * inv_norm2;
        let nu_r = Vector6::new(
            v.x - current_body.x,
            v.y - current_body.y,
            v.z - current_body.z,
            omega.x,
            omega.y,
            omega.z,
        );

        // M ν̇ = τ − C_RB(ν)ν − D(ν_r)ν_r − g(η) [− C_A(ν_r)ν_r + M_A ν̇_c].
        let sparsity = self.derived.sparsity;
        let momenta = mul_blocks(&self.rigid_body_mass, &nu, sparsity.rigid_body_mass);
        let coriolis = coriolis_from_momenta(&nu, &momenta);
        let damping = if sparsity.linear_damping {
            diagonal_damping(&self.params.damping, &nu_r)
        } else {
            self.params.damping.force(&nu_r)
        };
        let mut rhs = tau - coriolis - damping - restoring_force;
        if self.has_added_mass {
            // ν̇_c = [−ω × v_c^b; 0] for a current constant in NED.
            let m_a = &self.params.added_mass;
            let added_coriolis = coriolis_from_momenta(&nu_r, &(m_a * nu_r));
            let current_accel = -omega.cross(&current_body);
            let nu_c_dot = Vector6::new(
                current_accel.x,
                current_accel.y,
                current_accel.z,
                0.0,
                0.0,
                0.0,
            );
            rhs += m_a * nu_c_dot - added_coriolis;
        }
        let nu_dot = mul_blocks(&self.mass_inverse, &rhs, sparsity.mass_inverse);
        RovStateVector::from([
            nu_dot[0],
            nu_dot[1],
            nu_dot[2],
            nu_dot[3],
            nu_dot[4],
            nu_dot[5],
            quaternion_rate[0],
            quaternion_rate[1],
            quaternion_rate[2],
            quaternion_rate[3],
            position_rate.x,
            position_rate.y,
            position_rate.z,
        ])
    }

    fn update_thrust_map(&mut self) {
        let mut t = self.params.thruster_configuration;
        for j in 0..M {
            let g = self.params.thruster_gains[j] * self.faults.efficiency()[j];
            t.column_mut(j).scale_mut(g);
        }
        self.thrust_map = t;
    }
}

/// What the derivative and the substep rate need of the vehicle's constants, found once at
/// construction and after a payload change instead of in every evaluation.
#[derive(Debug, Clone, Copy)]
struct Derived {
    /// Which products of the derivative can be shorter.
    sparsity: Sparsity,
    /// −(W − B): the force of g(η) is −(W − B) k = `negative_net_weight` k.
    negative_net_weight: f64,
    /// W r_G − B r_B: the moment of g(η) is −(W r_G − B r_B) × k = k × `moment_arm`.
    moment_arm: Vector3<f64>,
    /// Σ_j |D_l,ij| (M⁻¹)_ii per DOF i: the linear part of the substep rate's slopes.
    rate_linear: [f64; 6],
    /// 2 D_q,i (M⁻¹)_ii per DOF i: the slope's growth per unit relative speed.
    rate_quadratic: [f64; 6],
}

impl Derived {
    fn of(
        rigid_body_mass: &Matrix6<f64>,
        mass_inverse: &Matrix6<f64>,
        damping: &Damping,
        restoring: &Restoring,
    ) -> Self {
        Self {
            sparsity: Sparsity::of(rigid_body_mass, mass_inverse, damping),
            negative_net_weight: restoring.negative_net_weight(),
            moment_arm: restoring.moment_arm(),
            rate_linear: core::array::from_fn(|i| {
                damping.linear.row(i).abs().sum() * mass_inverse[(i, i)]
            }),
            rate_quadratic: core::array::from_fn(|i| {
                2.0 * damping.quadratic[i] * mass_inverse[(i, i)]
            }),
        }
    }

    /// g(η) from k = Rᵀe₃ ([`Restoring::force_from_down`] with its constants precomputed).
    #[inline]
    fn restoring_from_down(&self, k: &Vector3<f64>) -> Vector6<f64> {
        force_from_constants(self.negative_net_weight, &self.moment_arm, k)
    }
}

/// Which 6 × 6 matrices of the derivative are sparse enough for a shorter product. The
/// shorter products leave out only terms that are exactly zero, so they give the same sums.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Sparsity {
    /// M_RB is block diagonal (r_G = 0): M_RB ν is two 3 × 3 products.
    rigid_body_mass: bool,
    /// (M_RB + M_A)⁻¹ is block diagonal.
    mass_inverse: bool,
    /// D_l is diagonal (Table 2's): D(ν_r) ν_r is element-wise.
    linear_damping: bool,
}

impl Sparsity {
    fn of(rigid_body_mass: &Matrix6<f64>, mass_inverse: &Matrix6<f64>, damping: &Damping) -> Self {
        let off_diagonal_zero = |m: &Matrix6<f64>, off: fn(usize, usize) -> bool| {
            (0..6).all(|i| (0..6).all(|j| !off(i, j) || m[(i, j)] == 0.0))
        };
        let other_block = |i: usize, j: usize| (i < 3) != (j < 3);
        Self {
            rigid_body_mass: off_diagonal_zero(rigid_body_mass, other_block),
            mass_inverse: off_diagonal_zero(mass_inverse, other_block),
            linear_damping: off_diagonal_zero(&damping.linear, |i, j| i != j),
        }
    }
}

/// M v, as two 3 × 3 products when `block_diagonal` (M's off-diagonal 3 × 3 blocks are
/// zero), each row summed in the same column order as the full product.
#[inline]
fn mul_blocks(m: &Matrix6<f64>, v: &Vector6<f64>, block_diagonal: bool) -> Vector6<f64> {
    if !block_diagonal {
        return m * v;
    }
    let upper = m.fixed_view::<3, 3>(0, 0) * v.fixed_rows::<3>(0);
    let lower = m.fixed_view::<3, 3>(3, 3) * v.fixed_rows::<3>(3);
    Vector6::new(upper.x, upper.y, upper.z, lower.x, lower.y, lower.z)
}

/// [`Damping::force`] for a diagonal D_l: `D_l,ii ν_i + d_q,i |ν_i| ν_i` per entry.
#[inline]
fn diagonal_damping(damping: &Damping, nu_r: &Vector6<f64>) -> Vector6<f64> {
    Vector6::from_fn(|i, _| {
        let v = nu_r[i];
        damping.linear[(i, i)] * v + damping.quadratic[i] * (v.abs() * v)
    })
}

/// (M_RB + M_A)⁻¹ by Cholesky (stack only).
fn invert_mass(mass: &Matrix6<f64>) -> Result<Matrix6<f64>, PlantError> {
    match mass.cholesky() {
        Some(c) => Ok(c.inverse()),
        None => Err(PlantError::NotPositiveDefinite {
            what: "mass matrix M = M_RB + M_A",
            min_eigenvalue: crate::rigid_body::min_symmetric_eigenvalue(mass),
        }),
    }
}

impl<const M: usize> Plant for Rov<M> {
    fn input_dim(&self) -> usize {
        M
    }

    fn output_dim(&self) -> usize {
        ROV_OUTPUT_DIM
    }

    fn state_dim(&self) -> usize {
        ROV_STATE_DIM
    }

    fn step(&mut self, sample_period_s: f64, input: &[f64]) -> Result<(), PlantError> {
        check_positive(sample_period_s, "sample period (s)")?;
        check_len(input.len(), M, "ROV input (thruster forces)")?;
        check_all_finite(input.iter(), "ROV input (thruster forces)")?;
        let forces = self
            .faults
            .held(&SVector::<f64, M>::from_column_slice(input));
        let tau = self.thrust_map * forces + self.disturbance_force;
        let substeps = substeps_for_rate(
            self.params.substeps,
            sample_period_s,
            self.fastest_rate_per_s(),
        );
        // usize -> f64 is exact for any realistic substep count.
        #[allow(clippy::cast_precision_loss)]
        let dt = sample_period_s / substeps as f64;
        let mut x = self.state;
        for _ in 0..substeps {
            x = rk4_step(&x, dt, 1, |s| self.derivative(s, &tau));
            let inverse_norm = 1.0 / x.fixed_rows::<4>(ROV_QUATERNION_INDEX).norm();
            x.fixed_rows_mut::<4>(ROV_QUATERNION_INDEX)
                .scale_mut(inverse_norm);
        }
        self.state = check_not_diverged(x)?;
        Ok(())
    }

    fn output(&self, output: &mut [f64]) {
        let euler = euler_from_rotation(&self.rotation());
        let values = [
            self.state[ROV_POSITION_INDEX],
            self.state[ROV_POSITION_INDEX + 1],
            self.state[ROV_POSITION_INDEX + 2],
            euler.x,
            euler.y,
            euler.z,
            self.state[0],
            self.state[1],
            self.state[2],
            self.state[3],
            self.state[4],
            self.state[5],
        ];
        for (o, v) in output.iter_mut().zip(values) {
            *o = v;
        }
    }

    fn state(&self) -> &[f64] {
        self.state.as_slice()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<(), PlantError> {
        check_len(state.len(), ROV_STATE_DIM, "ROV state")?;
        check_all_finite(state.iter(), "ROV state")?;
        let mut s = RovStateVector::from_column_slice(state);
        let norm = s.fixed_rows::<4>(ROV_QUATERNION_INDEX).norm();
        if norm < 1e-9 {
            return Err(PlantError::OutOfRange {
                what: "attitude quaternion norm",
                value: norm,
                min: 1e-9,
                max: f64::INFINITY,
            });
        }
        s.fixed_rows_mut::<4>(ROV_QUATERNION_INDEX)
            .unscale_mut(norm);
        self.state = s;
        Ok(())
    }

    fn reset(&mut self) {
        self.state = self.initial_state;
    }
}
