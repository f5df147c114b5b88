//! The 3-DOF surface-vessel model of the paper's Eqs. 71–76, with CyberShip II parameters.
//!
//! ```text
//! ẋ = u cos ψ − v sin ψ,   ẏ = u sin ψ + v cos ψ,   ψ̇ = r                 (Eqs. 71–73, 72 fixed)
//! u̇ = (m₂₂/m₁₁) v r − d₁₁(u) u/m₁₁ + τ_u/m₁₁ + D_u                         (Eq. 74)
//! v̇ = −(m₁₁/m₂₂) u r − d₂₂(v, r) v/m₂₂ + D_v                                (Eq. 75)
//! ṙ = ((m₁₁ − m₂₂)/m₃₃) u v − d₃₃(v, r) r/m₃₃ + τ_r/m₃₃ + D_r               (Eq. 76)
//! ```
//!
//! so f_u = d₁₁u/m₁₁, f_v = d₂₂v/m₂₂, f_r = d₃₃r/m₃₃ in the paper's notation. The paper gives no
//! parameters; these are CyberShip II, a 1:70 supply-ship model (L = 1.255 m, m = 23.8 kg),
//! from Skjetne, Smogeli and Fossen (2004), Tables 1, 2 and 4, in the diagonal form used for
//! underactuated-ship control (mass off-diagonals m x_g = 1.09 kg·m and the off-diagonal
//! damping terms dropped):
//!
//! ```text
//! m₁₁ = m − X_u̇ = 25.8 kg,   m₂₂ = m − Y_v̇ = 33.8 kg,   m₃₃ = I_z − N_ṙ = 2.76 kg·m²
//! d₁₁(u)    = −X_u − X_|u|u |u| − X_uuu u²  = 0.72253 + 1.32742 |u| + 5.86643 u²
//! d₂₂(v, r) = −Y_v − Y_|v|v |v| − Y_|r|v |r| = 0.88965 + 36.47287 |v| + 0.805 |r|
//! d₃₃(v, r) = −N_r − N_|v|r |v| − N_|r|r |r| = 1.900 − 0.080 |v| + 0.750 |r|
//! ```
//!
//! Inputs: [τ_u (N), τ_r (N·m)]. Outputs: [ψ (rad), u (m/s), x (m), y (m), r (rad/s),
//! v (m/s)]. State: [x, y, ψ, u, v, r]. The disturbances D_u, D_v, D_r are set as forces
//! ([`Usv3Dof::set_disturbance_force`]: τ_d = [m₁₁D_u, m₂₂D_v, m₃₃D_r]).
//!
//! The kinetic energy ½(m₁₁u² + m₂₂v² + m₃₃r²) obeys Ė = τ_u u + τ_r r − d₁₁u² − d₂₂v² − d₃₃r²:
//! the Coriolis terms cancel exactly. d₃₃ stays positive for |v| < 23.75 m/s, far beyond
//! the model's range.

use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::PlantError;
use crate::error::{
    check_all_finite, check_finite, check_len, check_non_negative, check_not_diverged,
    check_positive, check_substeps,
};
use crate::plant::Plant;
use crate::rk4::{rk4_step, substeps_for_rate};

/// Length of the 3-DOF state vector [x, y, ψ, u, v, r].
pub const USV3DOF_STATE_DIM: usize = 6;
/// Number of 3-DOF outputs [ψ, u, x, y, r, v].
pub const USV3DOF_OUTPUT_DIM: usize = 6;

/// Parameters of [`Usv3Dof`] (defaults: CyberShip II, see module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Usv3DofParams {
    /// m₁₁, surge mass including added mass (kg, > 0).
    pub m11_kg: f64,
    /// m₂₂, sway mass including added mass (kg, > 0).
    pub m22_kg: f64,
    /// m₃₃, yaw inertia including added inertia (kg·m², > 0).
    pub m33_kgm2: f64,
    /// d₁₁ = surge_linear + surge_abs_u |u| + surge_u2 u² (N·s/m, …), each ≥ 0.
    pub surge_linear: f64,
    /// See `surge_linear`.
    pub surge_abs_u: f64,
    /// See `surge_linear`.
    pub surge_u2: f64,
    /// d₂₂ = sway_linear + sway_abs_v |v| + sway_abs_r |r|; the first two ≥ 0.
    pub sway_linear: f64,
    /// See `sway_linear`.
    pub sway_abs_v: f64,
    /// See `sway_linear` (cross term, any sign).
    pub sway_abs_r: f64,
    /// d₃₃ = yaw_linear + yaw_abs_v |v| + yaw_abs_r |r|; `yaw_linear`, `yaw_abs_r` ≥ 0.
    pub yaw_linear: f64,
    /// See `yaw_linear` (cross term, any sign).
    pub yaw_abs_v: f64,
    /// See `yaw_linear`.
    pub yaw_abs_r: f64,
    /// RK4 substeps per sample at rest (≥ 1), multiplied when the state's fastest rate needs
    /// more ([`substeps_for_rate`]).
    pub substeps: usize,
}

impl Default for Usv3DofParams {
    fn default() -> Self {
        Self::cybership2()
    }
}

impl Usv3DofParams {
    /// CyberShip II (Skjetne, Smogeli and Fossen 2004), diagonal form (module docs).
    #[must_use]
    pub fn cybership2() -> Self {
        Self {
            m11_kg: 25.8,
            m22_kg: 33.8,
            m33_kgm2: 2.76,
            surge_linear: 0.72253,
            surge_abs_u: 1.32742,
            surge_u2: 5.86643,
            sway_linear: 0.88965,
            sway_abs_v: 36.47287,
            sway_abs_r: 0.805,
            yaw_linear: 1.900,
            yaw_abs_v: -0.080,
            yaw_abs_r: 0.750,
            substeps: 1,
        }
    }

    /// Checks masses > 0, finite coefficients, the self-damping terms ≥ 0, substeps ≥ 1.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] or [`PlantError::OutOfRange`].
    pub fn validate(&self) -> Result<(), PlantError> {
        check_positive(self.m11_kg, "m11 (kg)")?;
        check_positive(self.m22_kg, "m22 (kg)")?;
        check_positive(self.m33_kgm2, "m33 (kg m^2)")?;
        check_finite(self.sway_abs_r, "sway |r| damping")?;
        check_finite(self.yaw_abs_v, "yaw |v| damping")?;
        for (what, value) in [
            ("surge linear damping", self.surge_linear),
            ("surge |u| damping", self.surge_abs_u),
            ("surge u^2 damping", self.surge_u2),
            ("sway linear damping", self.sway_linear),
            ("sway |v| damping", self.sway_abs_v),
            ("yaw linear damping", self.yaw_linear),
            ("yaw |r| damping", self.yaw_abs_r),
        ] {
            check_non_negative(value, what)?;
        }
        check_substeps(self.substeps)
    }
}

/// The 3-DOF surface vessel of Eqs. 71–76 (see module docs).
#[derive(Debug, Clone)]
pub struct Usv3Dof {
    params: Usv3DofParams,
    disturbance_force: Vector3<f64>,
    state: SVector<f64, USV3DOF_STATE_DIM>,
    initial_state: SVector<f64, USV3DOF_STATE_DIM>,
}

impl Usv3Dof {
    /// The vessel at rest at the origin, heading north.
    ///
    /// # Errors
    /// [`Usv3DofParams::validate`]'s errors.
    pub fn new(params: Usv3DofParams) -> Result<Self, PlantError> {
        params.validate()?;
        Ok(Self {
            params,
            disturbance_force: Vector3::zeros(),
            state: SVector::zeros(),
            initial_state: SVector::zeros(),
        })
    }

    /// Sets the initial state [x, y, ψ, u, v, r] (also the state [`Plant::reset`] returns to).
    ///
    /// # Errors
    /// As [`Plant::set_state`].
    pub fn with_initial_state(mut self, state: &[f64]) -> Result<Self, PlantError> {
        self.set_state(state)?;
        self.initial_state = self.state;
        Ok(self)
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &Usv3DofParams {
        &self.params
    }

    /// Sets the disturbance forces [m₁₁D_u (N), m₂₂D_v (N), m₃₃D_r (N·m)], held until changed.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`].
    pub fn set_disturbance_force(&mut self, force: &Vector3<f64>) -> Result<(), PlantError> {
        check_all_finite(force.iter(), "USV disturbance force")?;
        self.disturbance_force = *force;
        Ok(())
    }

    /// Kinetic energy ½(m₁₁u² + m₂₂v² + m₃₃r²) (J).
    #[must_use]
    pub fn kinetic_energy_j(&self) -> f64 {
        let p = &self.params;
        let (u, v, r) = (self.state[3], self.state[4], self.state[5]);
        0.5 * (p.m11_kg * u * u + p.m22_kg * v * v + p.m33_kgm2 * r * r)
    }

    /// The fastest local rate at the current state (1/s), which sets the substeps: the
    /// slopes of the damping forces over their inertia, ∂(d₁₁u)/∂u / m₁₁ =
    /// (X-linear + 2 X_|u|u |u| + 3 X_uuu u²)/m₁₁ and likewise for v and r, the largest, plus
    /// |r| for the rotation of the position kinematics and the Coriolis coupling of Eqs. 74–76,
    /// (m_max/m_min) |r| + |m₁₁ − m₂₂|/m₃₃ (|u| + |v|).
    fn fastest_rate_per_s(&self) -> f64 {
        let p = &self.params;
        let (u, v, r) = (
            self.state[3].abs(),
            self.state[4].abs(),
            self.state[5].abs(),
        );
        let surge =
            (p.surge_linear + 2.0 * p.surge_abs_u * u + 3.0 * p.surge_u2 * u * u) / p.m11_kg;
        let sway = (p.sway_linear + 2.0 * p.sway_abs_v * v + p.sway_abs_r * r) / p.m22_kg;
        let yaw = (p.yaw_linear + p.yaw_abs_v.abs() * v + 2.0 * p.yaw_abs_r * r) / p.m33_kgm2;
        let coupling = (p.m11_kg.max(p.m22_kg) / p.m11_kg.min(p.m22_kg)) * r
            + (p.m11_kg - p.m22_kg).abs() / p.m33_kgm2 * (u + v);
        surge.max(sway).max(yaw) + r + coupling
    }

    fn derivative(
        &self,
        x: &SVector<f64, USV3DOF_STATE_DIM>,
        tau_u: f64,
        tau_r: f64,
    ) -> SVector<f64, USV3DOF_STATE_DIM> {
        let p = &self.params;
        let (psi, u, v, r) = (x[2], x[3], x[4], x[5]);
        let d11 = p.surge_linear + p.surge_abs_u * u.abs() + p.surge_u2 * u * u;
        let d22 = p.sway_linear + p.sway_abs_v * v.abs() + p.sway_abs_r * r.abs();
        let d33 = p.yaw_linear + p.yaw_abs_v * v.abs() + p.yaw_abs_r * r.abs();
        let d = &self.disturbance_force;
        let (s, c) = psi.sin_cos();
        SVector::<f64, USV3DOF_STATE_DIM>::from([
            u * c - v * s,
            u * s + v * c,
            r,
            (p.m22_kg * v * r - d11 * u + tau_u + d.x) / p.m11_kg,
            (-p.m11_kg * u * r - d22 * v + d.y) / p.m22_kg,
            ((p.m11_kg - p.m22_kg) * u * v - d33 * r + tau_r + d.z) / p.m33_kgm2,
        ])
    }
}

impl Plant for Usv3Dof {
    fn input_dim(&self) -> usize {
        2
    }

    fn output_dim(&self) -> usize {
        USV3DOF_OUTPUT_DIM
    }

    fn state_dim(&self) -> usize {
        USV3DOF_STATE_DIM
    }

    fn step(&mut self, sample_period_s: f64, input: &[f64]) -> Result<(), PlantError> {
        check_positive(sample_period_s, "sample period (s)")?;
        check_len(input.len(), 2, "3-DOF USV input [tau_u, tau_r]")?;
        check_all_finite(input.iter(), "3-DOF USV input [tau_u, tau_r]")?;
        let (tau_u, tau_r) = (input[0], input[1]);
        let substeps = substeps_for_rate(
            self.params.substeps,
            sample_period_s,
            self.fastest_rate_per_s(),
        );
        let x = rk4_step(&self.state, sample_period_s, substeps, |s| {
            self.derivative(s, tau_u, tau_r)
        });
        self.state = check_not_diverged(x)?;
        Ok(())
    }

    fn output(&self, output: &mut [f64]) {
        let x = &self.state;
        let values = [x[2], x[3], x[0], x[1], x[5], x[4]];
        for (o, v) in output.iter_mut().zip(values) {
            *o = v;
        }
    }

    fn state(&self) -> &[f64] {
        self.state.as_slice()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<(), PlantError> {
        check_len(state.len(), USV3DOF_STATE_DIM, "3-DOF USV state")?;
        check_all_finite(state.iter(), "3-DOF USV state")?;
        self.state = SVector::from_column_slice(state);
        Ok(())
    }

    fn reset(&mut self) {
        self.state = self.initial_state;
    }
}
