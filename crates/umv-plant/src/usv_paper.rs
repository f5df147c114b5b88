//! The paper's USV control-experiment model: Nomoto steering, the Eq. 81 thruster, and the
//! planar kinematics Eqs. 71–73.
//!
//! ```text
//! ψ̇ = r,                      r/δ(s) = K/(1 + T s)                      (Eq. 78, first order)
//!                            or r/δ(s) = K(1 + T₃s)/((1 + T₁s)(1 + T₂s))  (Eq. 77, second order)
//! u(s)/c(s) = (−28.77 s + 16.28)/(s² + 45.09 s + 16.33)                   (Eq. 81)
//! ẋ = u cos ψ − v sin ψ                                                    (Eq. 71)
//! ẏ = u sin ψ + v cos ψ                                                    (Eq. 72, sign fixed)
//! ```
//!
//! Inputs: [δ (rudder angle, rad), c (thruster command of Eq. 81, dimensionless/volts)].
//! Outputs: [ψ (rad), u (m/s), x (m), y (m), r (rad/s)]. The sway speed v is a disturbance
//! (paper: 0.01 m/s). ψ is not wrapped to (−π, π].
//!
//! The paper's Eq. 72 prints ẏ = u sin ψ − v cos ψ; rotating the body velocity [u, v] by ψ
//! gives +v cos ψ, which is what is implemented (docs/DESIGN.md §8.2). Eq. 78 prints
//! r/δ = K/(s(1 + Ts)); that right side is ψ/δ (Eq. 80 integrates it once more for y), so the
//! yaw rate obeys T ṙ + r = K δ.
//!
//! The rudder angle is clipped to ±`rudder_limit_rad` (a physical stop) and the thruster
//! command to ±`thruster_command_limit` when set.
//!
//! # Integration
//!
//! With the inputs held over a sample, everything but the position is linear: z = [ψ, yaw₁,
//! yaw₂, surge₁, surge₂] obeys ż = A z + B w, w = [δ, g c], so it advances by its exact
//! zero-order-hold discretisation (no integration error however fast Eq. 81's pole at
//! −44.7 /s is):
//!
//! ```text
//! z(t + τ) = Φ(τ) z(t) + Γ(τ) w,      exp([A B; 0 0] τ) = [Φ(τ) Γ(τ); 0 I]
//! ```
//!
//! The position integrates ẋ = u cos ψ − v sin ψ, ẏ = u sin ψ + v cos ψ along that exact
//! trajectory by composite Simpson quadrature on 2n equal intervals of the sample (n the
//! `substeps` setting), the nodes z(τ_{j+1}) = Φ(Δ) z(τ_j) + Γ(Δ) w being exact too. Its
//! error is O(Δ⁴) in a smooth integrand; doubling `substeps` halves Δ.
//!
//! State (7): [ψ, yaw₁, yaw₂, surge₁, surge₂, x, y]: for the first-order Nomoto model
//! yaw₁ = r and yaw₂ = 0; for the second-order model [yaw₁, yaw₂] is the controllable-canonical
//! state of Eq. 77 with r = C·[yaw₁, yaw₂]; [surge₁, surge₂] is that of Eq. 81 with
//! u = C·[surge₁, surge₂].

use nalgebra::{SMatrix, SVector, Vector2};
use serde::{Deserialize, Serialize};

use crate::PlantError;
use crate::error::{
    check_all_finite, check_finite, check_len, check_not_diverged, check_positive, check_substeps,
};
use crate::lti::{StateSpace, TransferFunction};
use crate::plant::Plant;
use crate::thruster_faults::ThrusterFaults;

/// Length of the paper-USV state vector.
pub const USV_PAPER_STATE_DIM: usize = 7;
/// Number of paper-USV outputs [ψ, u, x, y, r].
pub const USV_PAPER_OUTPUT_DIM: usize = 5;

/// First-order Nomoto constants (Eq. 78): T ṙ + r = K δ.
///
/// The paper gives no values. The defaults are ours, for a 2 m USV at the experiment's
/// 0.2–0.8 m/s: T = 1 s is the yaw time constant Fossen uses for the 2 m Otter USV
/// (Fossen 2021, Python Vehicle Simulator `otter.py`: N_r = −M₆₆/T_yaw, T_yaw = 1 s);
/// K = 0.25 1/s gives a steady turn rate of 0.153 rad/s (8.75°/s) at 35° rudder, a turning
/// diameter 2U/r ≈ 6.5 m ≈ 3.3 L at 0.5 m/s, inside IMO's 5 L tactical-diameter criterion
/// (IMO MSC.137(76)). A 5° heading step then needs about 0.6 s at full rudder plus T, far
/// within the experiment's 30 s between steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NomotoFirstOrder {
    /// K, the rudder-to-yaw-rate gain (1/s).
    pub gain_per_s: f64,
    /// T, the yaw time constant (s, > 0).
    pub time_constant_s: f64,
}

impl Default for NomotoFirstOrder {
    fn default() -> Self {
        Self {
            gain_per_s: 0.25,
            time_constant_s: 1.0,
        }
    }
}

/// Second-order Nomoto constants (Eq. 77): r/δ = K(1 + T₃s)/((1 + T₁s)(1 + T₂s)).
///
/// Defaults: K as [`NomotoFirstOrder`], and T₁ = 1.2 s, T₂ = 0.3 s, T₃ = 0.5 s, so that the
/// equivalent first-order constant T = T₁ + T₂ − T₃ (paper, text before Eq. 78) is the
/// first-order default's 1 s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NomotoSecondOrder {
    /// K (1/s).
    pub gain_per_s: f64,
    /// T₁ (s, > 0).
    pub t1_s: f64,
    /// T₂ (s, > 0).
    pub t2_s: f64,
    /// T₃ (s), the zero's time constant.
    pub t3_s: f64,
}

impl Default for NomotoSecondOrder {
    fn default() -> Self {
        Self {
            gain_per_s: 0.25,
            t1_s: 1.2,
            t2_s: 0.3,
            t3_s: 0.5,
        }
    }
}

/// Which Nomoto model steers the USV.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum YawModel {
    /// Eq. 78 (the paper's choice).
    FirstOrder(NomotoFirstOrder),
    /// Eq. 77.
    SecondOrder(NomotoSecondOrder),
}

impl Default for YawModel {
    fn default() -> Self {
        Self::FirstOrder(NomotoFirstOrder::default())
    }
}

/// Parameters of [`UsvPaper`], all in one place. Defaults are the paper's experiment with our
/// choices for what it leaves open (documented per field).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UsvPaperParams {
    /// Steering model (default first-order Nomoto, K = 0.25 1/s, T = 1 s).
    pub yaw: YawModel,
    /// Sway speed v (m/s) entering the kinematics as a disturbance (paper: 0.01 m/s).
    pub sway_speed_mps: f64,
    /// Rudder stop |δ| ≤ this (rad; default 35° = 0.6109 rad, a common rudder limit); `None`
    /// for no limit.
    pub rudder_limit_rad: Option<f64>,
    /// Thruster command limit |c| ≤ this; `None` (default) for no limit (the paper gives
    /// none; the controllers limit their own commands).
    pub thruster_command_limit: Option<f64>,
    /// Gain g of the thruster, ≥ 0 (default 1): the surge speed is u = g·G(s)·c with G the
    /// transfer function of Eq. 81 and c the limited command (for parameter-uncertainty
    /// studies; the paper's model is g = 1).
    pub thruster_gain: f64,
    /// n: the position's Simpson quadrature takes 2n intervals per sample (≥ 1; see the
    /// module docs); the rest of the state is advanced exactly.
    pub substeps: usize,
}

impl Default for UsvPaperParams {
    fn default() -> Self {
        Self {
            yaw: YawModel::default(),
            sway_speed_mps: 0.01,
            rudder_limit_rad: Some(35f64.to_radians()),
            thruster_command_limit: None,
            thruster_gain: 1.0,
            substeps: 1,
        }
    }
}

impl UsvPaperParams {
    /// Checks every parameter: finite sway speed, finite thruster gain ≥ 0, positive limits
    /// (+∞ counts as none), substeps ≥ 1, a valid Nomoto model.
    ///
    /// # Errors
    ///
    /// [`PlantError::NonFinite`], [`PlantError::OutOfRange`] or the Nomoto model's error,
    /// naming the parameter.
    pub fn validate(&self) -> Result<(), PlantError> {
        let params = self;
        check_finite(params.sway_speed_mps, "sway speed (m/s)")?;
        check_finite(params.thruster_gain, "thruster gain")?;
        if params.thruster_gain < 0.0 {
            return Err(PlantError::OutOfRange {
                what: "thruster gain",
                value: params.thruster_gain,
                min: 0.0,
                max: f64::INFINITY,
            });
        }
        // A limit must be positive; +∞ is the same as none (a scenario file cannot write None
        // over a default).
        for (limit, what) in [
            (params.rudder_limit_rad, "rudder limit (rad)"),
            (params.thruster_command_limit, "thruster command limit"),
        ] {
            if let Some(limit) = limit.filter(|l| *l != f64::INFINITY) {
                check_positive(limit, what)?;
            }
        }
        check_substeps(params.substeps)?;
        match params.yaw {
            YawModel::FirstOrder(n) => {
                check_finite(n.gain_per_s, "Nomoto gain K")?;
                check_positive(n.time_constant_s, "Nomoto time constant T (s)")?;
            }
            YawModel::SecondOrder(n) => {
                TransferFunction::nomoto_second_order(n.gain_per_s, n.t1_s, n.t2_s, n.t3_s)?;
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy)]
enum YawDynamics {
    FirstOrder {
        gain_per_s: f64,
        time_constant_s: f64,
    },
    SecondOrder(StateSpace<2>),
}

/// The paper's USV experiment model (see module docs).
#[derive(Debug, Clone)]
pub struct UsvPaper {
    params: UsvPaperParams,
    yaw: YawDynamics,
    surge: StateSpace<2>,
    state: SVector<f64, USV_PAPER_STATE_DIM>,
    initial_state: SVector<f64, USV_PAPER_STATE_DIM>,
    /// The thruster's efficiency and stuck command.
    faults: ThrusterFaults<1>,
    /// The exact discretisation of the linear part over one quadrature interval, for the
    /// sample period it was computed for.
    zoh: Option<Zoh>,
    /// The heading ψ of the last quadrature node and its (sin ψ, cos ψ): the last node of a
    /// sample is the first of the next, whose rate then reuses them (the same ψ bit for bit,
    /// so the same values; `None` before the first step).
    last_heading: Option<HeadingSinCos>,
}

/// A heading ψ with its sine and cosine.
#[derive(Debug, Clone, Copy)]
struct HeadingSinCos {
    heading: f64,
    sin: f64,
    cos: f64,
}

impl HeadingSinCos {
    /// ψ's sine and cosine: those of `cached` when it holds the same ψ (bit for bit, so
    /// that −0 is not taken for +0), else computed.
    fn of(heading: f64, cached: Option<Self>) -> Self {
        match cached {
            Some(c) if c.heading.to_bits() == heading.to_bits() => c,
            _ => {
                let (sin, cos) = heading.sin_cos();
                Self { heading, sin, cos }
            }
        }
    }
}

/// The linear part z = [ψ, yaw₁, yaw₂, surge₁, surge₂] with w = [δ, g c].
const LINEAR_DIM: usize = 5;

/// Φ(Δ), Γ(Δ) of the linear part for one quadrature interval Δ = h/(2n).
#[derive(Debug, Clone, Copy)]
struct Zoh {
    sample_period_s: f64,
    intervals: usize,
    phi: SMatrix<f64, LINEAR_DIM, LINEAR_DIM>,
    gamma: SMatrix<f64, LINEAR_DIM, 2>,
}

impl Zoh {
    /// Φ(Δ), Γ(Δ) for Δ = h/`intervals`: exp([A B; 0 0] Δ) (module docs).
    fn new(
        yaw: &YawDynamics,
        surge: &StateSpace<2>,
        sample_period_s: f64,
        intervals: usize,
    ) -> Self {
        let (a, b) = linear_system(yaw, surge);
        // usize -> f64 is exact for any realistic count.
        #[allow(clippy::cast_precision_loss)]
        let interval_s = sample_period_s / intervals as f64;
        let mut augmented = SMatrix::<f64, { LINEAR_DIM + 2 }, { LINEAR_DIM + 2 }>::zeros();
        augmented
            .fixed_view_mut::<LINEAR_DIM, LINEAR_DIM>(0, 0)
            .copy_from(&(a * interval_s));
        augmented
            .fixed_view_mut::<LINEAR_DIM, 2>(0, LINEAR_DIM)
            .copy_from(&(b * interval_s));
        let e = augmented.exp();
        Self {
            sample_period_s,
            intervals,
            phi: e.fixed_view::<LINEAR_DIM, LINEAR_DIM>(0, 0).into_owned(),
            gamma: e.fixed_view::<LINEAR_DIM, 2>(0, LINEAR_DIM).into_owned(),
        }
    }

    /// The next node Φ z + Γ w, each product summed in column order as nalgebra's
    /// matrix-vector product sums it (written out so that the fixed sizes unroll).
    fn advance(&self, z: &[f64; LINEAR_DIM], w: [f64; 2]) -> [f64; LINEAR_DIM] {
        let (p, g) = (&self.phi, &self.gamma);
        std::array::from_fn(|i| {
            let free = p[(i, 0)] * z[0]
                + p[(i, 1)] * z[1]
                + p[(i, 2)] * z[2]
                + p[(i, 3)] * z[3]
                + p[(i, 4)] * z[4];
            free + (g[(i, 0)] * w[0] + g[(i, 1)] * w[1])
        })
    }
}

/// ż = A z + B w of the linear part (module docs): ψ̇ = r, the Nomoto model, Eq. 81.
fn linear_system(
    yaw: &YawDynamics,
    surge: &StateSpace<2>,
) -> (
    SMatrix<f64, LINEAR_DIM, LINEAR_DIM>,
    SMatrix<f64, LINEAR_DIM, 2>,
) {
    let mut a = SMatrix::<f64, LINEAR_DIM, LINEAR_DIM>::zeros();
    let mut b = SMatrix::<f64, LINEAR_DIM, 2>::zeros();
    match yaw {
        YawDynamics::FirstOrder {
            gain_per_s,
            time_constant_s,
        } => {
            a[(0, 1)] = 1.0;
            a[(1, 1)] = -1.0 / time_constant_s;
            b[(1, 0)] = gain_per_s / time_constant_s;
        }
        YawDynamics::SecondOrder(ss) => {
            a[(0, 1)] = ss.c[0];
            a[(0, 2)] = ss.c[1];
            b[(0, 0)] = ss.d;
            a.fixed_view_mut::<2, 2>(1, 1).copy_from(&ss.a);
            b.fixed_view_mut::<2, 1>(1, 0).copy_from(&ss.b);
        }
    }
    a.fixed_view_mut::<2, 2>(3, 3).copy_from(&surge.a);
    b.fixed_view_mut::<2, 1>(3, 1).copy_from(&surge.b);
    (a, b)
}

impl UsvPaper {
    /// The model at rest at the origin, heading north (ψ = 0).
    ///
    /// # Errors
    /// [`UsvPaperParams::validate`]'s errors.
    pub fn new(params: UsvPaperParams) -> Result<Self, PlantError> {
        params.validate()?;
        let yaw = match params.yaw {
            YawModel::FirstOrder(n) => YawDynamics::FirstOrder {
                gain_per_s: n.gain_per_s,
                time_constant_s: n.time_constant_s,
            },
            YawModel::SecondOrder(n) => YawDynamics::SecondOrder(
                TransferFunction::nomoto_second_order(n.gain_per_s, n.t1_s, n.t2_s, n.t3_s)?
                    .realise::<2>()?,
            ),
        };
        let surge = TransferFunction::usv_thruster_eq81().realise::<2>()?;
        Ok(Self {
            params,
            yaw,
            surge,
            state: SVector::zeros(),
            initial_state: SVector::zeros(),
            faults: ThrusterFaults::healthy(),
            zoh: None,
            last_heading: None,
        })
    }

    /// Sets the initial state (also the state [`Plant::reset`] returns to); layout as in the
    /// module docs.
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
    pub fn params(&self) -> &UsvPaperParams {
        &self.params
    }

    /// Sets the sway-speed disturbance v (m/s).
    ///
    /// # Errors
    /// [`PlantError::NonFinite`].
    pub fn set_sway_speed(&mut self, sway_speed_mps: f64) -> Result<(), PlantError> {
        check_finite(sway_speed_mps, "sway speed (m/s)")?;
        self.params.sway_speed_mps = sway_speed_mps;
        Ok(())
    }

    /// The thruster delivers `efficiency` (0..=1; 0 = dead) of its limited command from now
    /// on: a thruster fault.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] / [`PlantError::OutOfRange`] outside [0, 1].
    pub fn set_thruster_efficiency(&mut self, efficiency: f64) -> Result<(), PlantError> {
        self.faults.set_efficiency(&SVector::from([efficiency]))
    }

    /// The thruster is stuck at `command` (limited like any command) whatever it is
    /// commanded from now on, or works again (`None`): a thruster fault.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] for a non-finite command.
    pub fn set_thruster_stuck(&mut self, command: Option<f64>) -> Result<(), PlantError> {
        self.faults.set_stuck(0, command)
    }

    /// The thruster's faults: efficiency and stuck command.
    #[must_use]
    pub fn thruster_faults(&self) -> &ThrusterFaults<1> {
        &self.faults
    }

    /// The thruster command c the plant acts on for the commanded `c`: the command (a stuck
    /// thruster's stuck command instead) limited once, then scaled by the efficiency, as on
    /// the ROV (a stuck thruster holds its input; a weak one delivers part of any input).
    fn delivered_command(&self, command: f64) -> f64 {
        let limit = self.params.thruster_command_limit;
        let input = self.faults.stuck()[0].unwrap_or(command);
        self.faults.efficiency()[0] * clip(input, limit)
    }

    /// The yaw rate r (rad/s) of a state.
    fn yaw_rate(&self, x: &SVector<f64, USV_PAPER_STATE_DIM>) -> f64 {
        match &self.yaw {
            YawDynamics::FirstOrder { .. } => x[1],
            YawDynamics::SecondOrder(ss) => ss.output(&Vector2::new(x[1], x[2]), 0.0),
        }
    }

    /// The surge speed u (m/s) of a state.
    fn surge_speed(&self, x: &SVector<f64, USV_PAPER_STATE_DIM>) -> f64 {
        // Eq. 81 is strictly proper (D = 0): u does not depend on the command directly.
        self.surge.output(&Vector2::new(x[3], x[4]), 0.0)
    }

    /// The exact discretisation over Δ = h/(2n) (cached for the last sample period).
    fn zoh(&mut self, sample_period_s: f64) -> &Zoh {
        let intervals = 2 * self.params.substeps.max(1);
        if self
            .zoh
            .as_ref()
            .is_some_and(|z| z.sample_period_s != sample_period_s || z.intervals != intervals)
        {
            self.zoh = None;
        }
        let (yaw, surge) = (&self.yaw, &self.surge);
        self.zoh
            .get_or_insert_with(|| Zoh::new(yaw, surge, sample_period_s, intervals))
    }
}

/// The position rate [ẋ, ẏ] (Eqs. 71–72) at the linear state z of a USV with thruster
/// dynamics `surge` and sway speed v = `sway_speed_mps`; `heading` holds ψ = z[0] with its
/// sine and cosine.
fn position_rate(
    surge: &StateSpace<2>,
    sway_speed_mps: f64,
    z: &[f64; LINEAR_DIM],
    heading: HeadingSinCos,
) -> Vector2<f64> {
    let u = surge.output(&Vector2::new(z[3], z[4]), 0.0);
    let v = sway_speed_mps;
    let (s, c) = (heading.sin, heading.cos);
    Vector2::new(u * c - v * s, u * s + v * c)
}

fn clip(value: f64, limit: Option<f64>) -> f64 {
    match limit {
        Some(l) => value.clamp(-l, l),
        None => value,
    }
}

impl Plant for UsvPaper {
    fn input_dim(&self) -> usize {
        2
    }

    fn output_dim(&self) -> usize {
        USV_PAPER_OUTPUT_DIM
    }

    fn state_dim(&self) -> usize {
        USV_PAPER_STATE_DIM
    }

    fn step(&mut self, sample_period_s: f64, input: &[f64]) -> Result<(), PlantError> {
        check_positive(sample_period_s, "sample period (s)")?;
        check_len(input.len(), 2, "USV input [rudder, thruster command]")?;
        check_all_finite(input.iter(), "USV input [rudder, thruster command]")?;
        let rudder = clip(input[0], self.params.rudder_limit_rad);
        let command = self.params.thruster_gain * self.delivered_command(input[1]);
        let w = [rudder, command];
        let (surge, sway) = (self.surge, self.params.sway_speed_mps);
        let mut z: [f64; LINEAR_DIM] = std::array::from_fn(|i| self.state[i]);
        // Composite Simpson on the 2n intervals: weights 1, 4, 2, 4, …, 4, 1 (times Δ/3).
        let mut heading = HeadingSinCos::of(z[0], self.last_heading);
        let mut sum = position_rate(&surge, sway, &z, heading);
        let zoh = self.zoh(sample_period_s);
        let intervals = zoh.intervals;
        for j in 1..intervals + 1 {
            z = zoh.advance(&z, w);
            let weight = if j == intervals {
                1.0
            } else if j % 2 == 1 {
                4.0
            } else {
                2.0
            };
            heading = HeadingSinCos::of(z[0], None);
            sum += position_rate(&surge, sway, &z, heading) * weight;
        }
        self.last_heading = Some(heading);
        // usize -> f64 is exact for any realistic count.
        #[allow(clippy::cast_precision_loss)]
        let third_interval = sample_period_s / (3.0 * intervals as f64);
        let mut x = self.state;
        x.fixed_rows_mut::<LINEAR_DIM>(0).copy_from_slice(&z);
        x[5] += third_interval * sum.x;
        x[6] += third_interval * sum.y;
        self.state = check_not_diverged(x)?;
        Ok(())
    }

    fn output(&self, output: &mut [f64]) {
        let x = &self.state;
        let values = [x[0], self.surge_speed(x), x[5], x[6], self.yaw_rate(x)];
        for (o, v) in output.iter_mut().zip(values) {
            *o = v;
        }
    }

    fn state(&self) -> &[f64] {
        self.state.as_slice()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<(), PlantError> {
        check_len(state.len(), USV_PAPER_STATE_DIM, "USV state")?;
        check_all_finite(state.iter(), "USV state")?;
        self.state = SVector::from_column_slice(state);
        Ok(())
    }

    fn reset(&mut self) {
        self.state = self.initial_state;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The written-out Φ z + Γ w is nalgebra's `phi * z + gamma * w`, bit for bit, for
        /// both Nomoto models and several quadrature intervals.
        #[test]
        fn advance_is_the_matrix_product(
            z in prop::array::uniform5(-1e3f64..1e3),
            w in prop::array::uniform2(-5.0f64..5.0),
            second_order in any::<bool>(),
            substeps in 1usize..4,
        ) {
            let yaw = if second_order {
                YawModel::SecondOrder(NomotoSecondOrder::default())
            } else {
                YawModel::FirstOrder(NomotoFirstOrder::default())
            };
            let mut usv = UsvPaper::new(UsvPaperParams { yaw, substeps, ..UsvPaperParams::default() })
                .expect("valid");
            let zoh = *usv.zoh(0.01);
            let direct = zoh.phi * SVector::from(z) + zoh.gamma * Vector2::from(w);
            let fast = zoh.advance(&z, w);
            for i in 0..LINEAR_DIM {
                prop_assert_eq!(fast[i].to_bits(), direct[i].to_bits());
            }
        }

        /// A cached sine and cosine are ψ's own, bit for bit: reused for the same ψ only.
        #[test]
        fn cached_sin_cos_are_the_headings(heading in -1e4f64..1e4, other in -1e4f64..1e4) {
            for cached in [None, Some(HeadingSinCos::of(other, None)), Some(HeadingSinCos::of(heading, None))] {
                let got = HeadingSinCos::of(heading, cached);
                let (sin, cos) = heading.sin_cos();
                prop_assert_eq!(got.heading.to_bits(), heading.to_bits());
                prop_assert_eq!(got.sin.to_bits(), sin.to_bits());
                prop_assert_eq!(got.cos.to_bits(), cos.to_bits());
            }
        }
    }

    #[test]
    fn negative_zero_heading_is_not_taken_for_positive_zero() {
        let got = HeadingSinCos::of(-0.0, Some(HeadingSinCos::of(0.0, None)));
        assert_eq!(got.sin.to_bits(), (-0.0f64).sin().to_bits());
        assert!(got.sin.is_sign_negative());
    }
}
