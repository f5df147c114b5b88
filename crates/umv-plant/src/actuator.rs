//! Thruster actuators: a thrust curve from a normalised command and a first-order lag.
//!
//! A thruster turns its input into the force f (N) the vehicle model receives:
//!
//! ```text
//! target  c = clip(F(clip(V, −1, 1)), f_min, f_max)   with a thrust curve F (V normalised)
//!         c = clip(u, f_min, f_max)                   without one (u is a force, N)
//! lag     τ_lag ḟ = c − f                             (optional; f = c without it)
//! F(V)    = c₀ + c₁ V + c₂ V² + …                      (a polynomial)
//! ```
//!
//! The lag is integrated exactly over a sample h with the target held:
//! f(h) = c + (f(0) − c) e^(−h/τ_lag). The plant holds its input over the sample (zero-order
//! hold), so [`ThrusterActuators::step`] returns the force averaged over the sample,
//! f̄ = c + (f(0) − c)(τ_lag/h)(1 − e^(−h/τ_lag)), which delivers the same impulse as the
//! lagging force.
//!
//! The allocator plans forces; [`ThrusterActuators::commands_for_forces`] turns them into the
//! inputs above (inverting each thrust curve on its rising branch through V = 0), so that
//! allocator → commands → actuators gives back the planned forces when there is no lag.

use nalgebra::SVector;

use crate::PlantError;
use crate::error::{check_all_finite, check_positive};

/// Largest thrust-curve degree.
pub const MAX_THRUST_CURVE_DEGREE: usize = 15;

/// Grid points per unit command on which the rising branch of a thrust curve is searched.
const BRANCH_SEARCH_POINTS: u32 = 4096;

/// A polynomial thrust curve F(V) (N) of a normalised command V ∈ [−1, 1], with its rising
/// branch through V = 0 (see module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustCurve {
    /// c₀, c₁, …: F(V) = Σ c_k V^k; unused entries are zero.
    coefficients: [f64; MAX_THRUST_CURVE_DEGREE + 1],
    /// The rising branch: F is increasing on [command_min, command_max] ∋ 0.
    command_min: f64,
    command_max: f64,
}

impl ThrustCurve {
    /// A thrust curve from its coefficients c₀, c₁, … (N; F(V) = Σ c_k V^k). Finds the
    /// command interval [V₋, V₊] ∋ 0 on which F increases: from V = 0 out to the first
    /// point where F′ ≤ 0 (searched on a grid of 1/4096 and refined by bisection) or to ±1.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] for no coefficients or a degree above
    /// [`MAX_THRUST_CURVE_DEGREE`]; [`PlantError::NonFinite`]; [`PlantError::OutOfRange`] if
    /// F′(0) ≤ 0 (the thrust must rise with the command through V = 0).
    pub fn new(coefficients: &[f64]) -> Result<Self, PlantError> {
        if coefficients.is_empty() || coefficients.len() > MAX_THRUST_CURVE_DEGREE + 1 {
            return Err(PlantError::Dimension {
                what: "thrust-curve coefficients (1 ..= 16)",
                expected: MAX_THRUST_CURVE_DEGREE + 1,
                got: coefficients.len(),
            });
        }
        check_all_finite(coefficients.iter(), "thrust-curve coefficients")?;
        let mut c = [0.0; MAX_THRUST_CURVE_DEGREE + 1];
        c[..coefficients.len()].copy_from_slice(coefficients);
        let mut curve = Self {
            coefficients: c,
            command_min: -1.0,
            command_max: 1.0,
        };
        let slope_at_zero = curve.slope(0.0);
        if slope_at_zero <= 0.0 {
            return Err(PlantError::OutOfRange {
                what: "thrust-curve slope dF/dV at V = 0 (N)",
                value: slope_at_zero,
                min: f64::MIN_POSITIVE,
                max: f64::INFINITY,
            });
        }
        curve.command_max = curve.branch_end(1.0);
        curve.command_min = curve.branch_end(-1.0);
        Ok(curve)
    }

    /// Where the rising branch ends going from V = 0 towards `direction` (±1).
    fn branch_end(&self, direction: f64) -> f64 {
        let mut inside = 0.0;
        for k in 1..=BRANCH_SEARCH_POINTS {
            let v = direction * f64::from(k) / f64::from(BRANCH_SEARCH_POINTS);
            if self.slope(v) <= 0.0 {
                // Bisect between the last rising point and v.
                let mut outside = v;
                for _ in 0..60 {
                    let mid = 0.5 * (inside + outside);
                    if self.slope(mid) > 0.0 {
                        inside = mid;
                    } else {
                        outside = mid;
                    }
                }
                return inside;
            }
            inside = v;
        }
        direction
    }

    /// F(V) (N), by Horner's rule (any V; the curve is meant for V ∈ [−1, 1]).
    #[must_use]
    pub fn force(&self, command: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * command + c)
    }

    /// dF/dV at V (N).
    #[must_use]
    pub fn slope(&self, command: f64) -> f64 {
        let mut acc = 0.0;
        for (k, c) in self.coefficients.iter().enumerate().skip(1).rev() {
            // k ≤ 15: exact in f64.
            #[allow(clippy::cast_precision_loss)]
            let power = k as f64;
            acc = acc * command + power * c;
        }
        acc
    }

    /// The rising branch [V₋, V₊] of commands.
    #[must_use]
    pub fn command_range(&self) -> (f64, f64) {
        (self.command_min, self.command_max)
    }

    /// The forces the rising branch spans, [F(V₋), F(V₊)] (N).
    #[must_use]
    pub fn force_range(&self) -> (f64, f64) {
        (self.force(self.command_min), self.force(self.command_max))
    }

    /// The command V on the rising branch with F(V) = `force_n` (the force clipped to
    /// [`ThrustCurve::force_range`] first), to the last bit of V. Allocates nothing.
    ///
    /// ```text
    /// bracket  [lo, hi] with F(lo) ≤ target ≤ F(hi), from [V₋, V₊]
    /// step     Newton from the last point if it lands inside the bracket and the bracket
    ///          has at least halved over the last two steps; the bracket's midpoint otherwise
    /// stop     F(V) = target, or lo and hi adjacent floats (the closer end is returned)
    /// ```
    ///
    /// F is continuous, so a root stays inside the bracket at every step, and a step that
    /// follows two steps without halving is a bisection: the bracket shrinks geometrically
    /// whatever Newton does, and the search ends after finitely many steps (a handful near
    /// a simple root, where Newton converges quadratically).
    #[must_use]
    pub fn command_for_force(&self, force_n: f64) -> f64 {
        let (f_lo, f_hi) = self.force_range();
        let target = force_n.clamp(f_lo, f_hi);
        let (mut lo, mut hi) = (self.command_min, self.command_max);
        let (mut r_lo, mut r_hi) = (f_lo - target, f_hi - target);
        if r_lo >= 0.0 {
            return lo;
        }
        if r_hi <= 0.0 {
            return hi;
        }
        let mut v = 0.0_f64.clamp(lo, hi);
        // Bracket widths one and two steps back.
        let mut widths = [hi - lo; 2];
        loop {
            let residual = self.force(v) - target;
            if residual == 0.0 {
                return v;
            }
            if residual > 0.0 {
                (hi, r_hi) = (v, residual);
            } else {
                (lo, r_lo) = (v, residual);
            }
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                return if r_hi < -r_lo { hi } else { lo };
            }
            let width = hi - lo;
            let newton = v - residual / self.slope(v);
            v = if newton > lo && newton < hi && width <= 0.5 * widths[1] {
                newton
            } else {
                mid
            };
            widths = [width, widths[0]];
        }
    }
}

/// One thruster's actuator parameters (see module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// f_min (N), ≤ 0; may be −∞.
    pub min_force_n: f64,
    /// f_max (N), ≥ 0; may be +∞.
    pub max_force_n: f64,
    /// τ_lag (s) of the first-order lag, > 0; `None` = no lag.
    pub time_constant_s: Option<f64>,
    /// The thrust curve; `None` = the input is the force itself.
    pub thrust_curve: Option<ThrustCurve>,
}

impl ActuatorParams {
    /// A thruster that delivers its input force within ±`limit_n`, without lag or curve.
    #[must_use]
    pub fn ideal(limit_n: f64) -> Self {
        Self {
            min_force_n: -limit_n,
            max_force_n: limit_n,
            time_constant_s: None,
            thrust_curve: None,
        }
    }

    /// Checks f_min ≤ 0 ≤ f_max (not NaN), τ_lag > 0 and finite, and, with a thrust curve,
    /// that the curve's rising branch reaches both limits.
    ///
    /// # Errors
    /// [`PlantError::NonFinite`] or [`PlantError::OutOfRange`] naming the value.
    pub fn validate(&self) -> Result<(), PlantError> {
        for (what, value, min, max) in [
            (
                "lower thrust limit (N)",
                self.min_force_n,
                f64::NEG_INFINITY,
                0.0,
            ),
            (
                "upper thrust limit (N)",
                self.max_force_n,
                0.0,
                f64::INFINITY,
            ),
        ] {
            if value.is_nan() {
                return Err(PlantError::NonFinite { what });
            }
            if !(min..=max).contains(&value) {
                return Err(PlantError::OutOfRange {
                    what,
                    value,
                    min,
                    max,
                });
            }
        }
        if let Some(tau) = self.time_constant_s {
            check_positive(tau, "thruster time constant (s)")?;
        }
        if let Some(curve) = &self.thrust_curve {
            let (f_lo, f_hi) = curve.force_range();
            if self.min_force_n < f_lo {
                return Err(PlantError::OutOfRange {
                    what: "lower thrust limit (N) beyond the thrust curve's reach",
                    value: self.min_force_n,
                    min: f_lo,
                    max: 0.0,
                });
            }
            if self.max_force_n > f_hi {
                return Err(PlantError::OutOfRange {
                    what: "upper thrust limit (N) beyond the thrust curve's reach",
                    value: self.max_force_n,
                    min: 0.0,
                    max: f_hi,
                });
            }
        }
        Ok(())
    }
}

/// The actuators of `M` thrusters with their lag states (see module docs). Allocates
/// nothing per step.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterActuators<const M: usize> {
    params: [ActuatorParams; M],
    /// The present (lagged) forces f (N).
    forces_n: SVector<f64, M>,
}

impl<const M: usize> ThrusterActuators<M> {
    /// Actuators at rest (every force zero).
    ///
    /// # Errors
    /// [`ActuatorParams::validate`]'s errors.
    pub fn new(params: [ActuatorParams; M]) -> Result<Self, PlantError> {
        params.iter().try_for_each(ActuatorParams::validate)?;
        Ok(Self {
            params,
            forces_n: SVector::zeros(),
        })
    }

    /// The per-thruster parameters.
    #[must_use]
    pub fn params(&self) -> &[ActuatorParams; M] {
        &self.params
    }

    /// The present forces f (N).
    #[must_use]
    pub fn forces_n(&self) -> &SVector<f64, M> {
        &self.forces_n
    }

    /// Sets every force back to zero.
    pub fn reset(&mut self) {
        self.forces_n = SVector::zeros();
    }

    /// The inputs that make each thruster's target force the given force (N): the command
    /// V on the rising branch for a thruster with a thrust curve, the force itself otherwise.
    #[must_use]
    pub fn commands_for_forces(&self, forces_n: &SVector<f64, M>) -> SVector<f64, M> {
        SVector::from_fn(|j, _| match &self.params[j].thrust_curve {
            Some(curve) => curve.command_for_force(forces_n[j]),
            None => forces_n[j],
        })
    }

    /// Advances the actuators over one sample of `sample_period_s` with `inputs` held
    /// (normalised commands for thrusters with a thrust curve, forces in N otherwise) and
    /// returns the force each thruster delivers, averaged over the sample (the input for
    /// [`Plant::step`](crate::Plant::step)).
    ///
    /// # Errors
    /// [`PlantError::OutOfRange`] for a non-positive sample period, [`PlantError::NonFinite`]
    /// for a non-finite input (state untouched).
    pub fn step(
        &mut self,
        sample_period_s: f64,
        inputs: &SVector<f64, M>,
    ) -> Result<SVector<f64, M>, PlantError> {
        check_positive(sample_period_s, "sample period (s)")?;
        check_all_finite(inputs.iter(), "thruster inputs")?;
        let mut mean = SVector::zeros();
        for (j, p) in self.params.iter().enumerate() {
            let demanded = match &p.thrust_curve {
                Some(curve) => curve.force(inputs[j].clamp(-1.0, 1.0)),
                None => inputs[j],
            };
            let target = demanded.clamp(p.min_force_n, p.max_force_n);
            let (end, average) = match p.time_constant_s {
                Some(tau) => {
                    let x = sample_period_s / tau;
                    let gap = self.forces_n[j] - target;
                    // 1 − e^(−x) without cancellation for small x.
                    let settled = -(-x).exp_m1();
                    (target + gap * (1.0 - settled), target + gap * settled / x)
                }
                None => (target, target),
            };
            self.forces_n[j] = end;
            mean[j] = average;
        }
        Ok(mean)
    }
}
