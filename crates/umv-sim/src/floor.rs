//! The physical floor of a thrust-limited ROV: the windowed MSE of the time-optimal
//! bang-bang response of each axis alone.
//!
//! For one axis, m v̇ = F − d_l v − d_q |v| v and ṗ = v (Table 2's surge, sway or heave
//! coefficients; no restoring force in translation). From rest at the previous reference
//! value, the time-optimal move to the next one under |F| ≤ F_max is full thrust towards it
//! until a switching time, then full reverse thrust until the vehicle stops on the target
//! (one switch: bang-bang), then rest. The switching time is found by bisection so that the
//! vehicle stops exactly on the target. The floor is optimistic for the 3-D run: each axis
//! is given its full demand limit on its own, while sway and heave share thrusters 3 and 4.

use nalgebra::Matrix6;
use umv_plant::{Damping, PlantError, RovParams, VehicleDescription};

use crate::metrics::{Reading, Scorer};
use crate::observer::{Observer, RunShape, Sample};
use crate::reference::Reference;
use umv_control::Diagnostics;
use umv_scenario::{Cells, Scenario, TableSpec};

/// One translational axis of the ROV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Mass (rigid body plus added mass), kg.
    pub mass_kg: f64,
    /// Linear damping, N·s/m.
    pub linear_damping: f64,
    /// Quadratic damping, N·s²/m².
    pub quadratic_damping: f64,
    /// Largest force, N.
    pub max_force_n: f64,
}

impl Axis {
    /// Axis `index` (0 surge, 1 sway, 2 heave) of the paper's ROV with the given force limit.
    pub fn paper_rov(index: usize, max_force_n: f64) -> Self {
        let params = RovParams::paper();
        Self::of(
            &params.rigid_body_mass,
            &params.added_mass,
            &params.damping,
            index,
            max_force_n,
        )
    }

    /// Axis `index` (0 surge, 1 sway, 2 heave) of a described vehicle with the given force
    /// limit: the diagonal entries of its M_RB, M_A and damping.
    ///
    /// # Errors
    ///
    /// [`PlantError`] when the description's mass or damping is invalid.
    pub fn described(
        description: &VehicleDescription,
        index: usize,
        max_force_n: f64,
    ) -> Result<Self, PlantError> {
        Ok(Self::of(
            &description.rigid_body_mass()?,
            &description.added_mass()?,
            &description.damping()?,
            index,
            max_force_n,
        ))
    }

    fn of(
        rigid_body_mass: &Matrix6<f64>,
        added_mass: &Matrix6<f64>,
        damping: &Damping,
        index: usize,
        max_force_n: f64,
    ) -> Self {
        Self {
            mass_kg: rigid_body_mass[(index, index)] + added_mass[(index, index)],
            linear_damping: damping.linear[(index, index)],
            quadratic_damping: damping.quadratic[index],
            max_force_n,
        }
    }

    /// One RK4 step of (p, v) under force `force`.
    fn step(&self, state: (f64, f64), force: f64, h: f64) -> (f64, f64) {
        let f = |(_, v): (f64, f64)| {
            (
                v,
                (force - self.linear_damping * v - self.quadratic_damping * v.abs() * v)
                    / self.mass_kg,
            )
        };
        let add = |(p, v): (f64, f64), (dp, dv): (f64, f64), s: f64| (p + s * dp, v + s * dv);
        let k1 = f(state);
        let k2 = f(add(state, k1, h / 2.0));
        let k3 = f(add(state, k2, h / 2.0));
        let k4 = f(add(state, k3, h));
        (
            state.0 + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            state.1 + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    }

    /// The bang-bang move of `distance` (sign = direction) switched after `switch` samples,
    /// sampled every `h` for `samples` samples: positions, and where it came to rest.
    fn bang_bang(&self, distance: f64, switch: usize, h: f64, samples: usize) -> (Vec<f64>, f64) {
        let sign = distance.signum();
        let mut state = (0.0, 0.0);
        let mut positions = Vec::with_capacity(samples);
        let mut braking = false;
        let mut stopped = false;
        for k in 0..samples {
            positions.push(state.0);
            if stopped {
                continue;
            }
            braking |= k >= switch;
            let force = if braking { -sign } else { sign } * self.max_force_n;
            let next = self.step(state, force, h);
            if braking && next.1 * sign <= 0.0 {
                // Stops within this sample: interpolate the stopping point.
                let fraction = state.1 / (state.1 - next.1);
                state = (state.0 + fraction * (next.0 - state.0), 0.0);
                stopped = true;
            } else {
                state = next;
            }
        }
        let rest = if stopped { state.0 } else { f64::NAN };
        (positions, rest)
    }

    /// The time-optimal response to a move of `distance`, `samples` long.
    pub fn optimal_move(&self, distance: f64, h: f64, samples: usize) -> Vec<f64> {
        if distance == 0.0 {
            return vec![0.0; samples];
        }
        // The stopping point grows with the switching sample: bisect on it.
        let reaches = |switch: usize| {
            let (_, rest) = self.bang_bang(distance, switch, h, samples + 2 * switch + 10);
            rest.abs() >= distance.abs()
        };
        let (mut low, mut high) = (0usize, 1usize);
        while !reaches(high) && high < 1 << 24 {
            low = high;
            high *= 2;
        }
        while high - low > 1 {
            let mid = (low + high) / 2;
            if reaches(mid) { high = mid } else { low = mid }
        }
        // The first switch that reaches the target; the few millimetres it may go past are
        // clipped (the vehicle is taken to stop on the target).
        let (positions, _) = self.bang_bang(distance, high, h, samples);
        let sign = distance.signum();
        positions
            .into_iter()
            .map(|p| {
                if (p - distance) * sign > 0.0 {
                    distance
                } else {
                    p
                }
            })
            .collect()
    }
}

/// The signals of the record a 6-DOF vehicle's floor is computed on.
static FLOOR_SIGNALS: [&str; 4] = ["x", "y", "z", "psi"];

/// The floor of each cell of `table` (`[window][channel]` MSE) for a 6-DOF vehicle scenario,
/// tracked channel i moving as `axes[i]` alone, under `reading`; NaN (none known) for a
/// channel without an axis (the heading ψ).
pub fn rov_floor(scenario: &Scenario, table: &TableSpec, axes: &[Axis], reading: Reading) -> Cells {
    let h = scenario.sample_period_s;
    let samples = scenario.samples();
    let reference = Reference::new(&scenario.reference);
    let tracked = scenario.tracked();
    // Score the optimal trajectories as a run is scored, so the table uses the same MSE.
    let mut references = vec![0.0; samples * tracked];
    for (k, r) in references.chunks_exact_mut(tracked.max(1)).enumerate() {
        reference.at(k as f64 * h, r);
    }
    let mut outputs = vec![0.0; samples * tracked];
    for (i, axis) in axes.iter().enumerate().take(tracked) {
        let mut previous = 0.0;
        let mut starts: Vec<f64> = vec![0.0];
        starts.extend_from_slice(reference.step_times(i));
        for (j, &start) in starts.iter().enumerate() {
            let first = (start / h).round() as usize;
            let last = starts
                .get(j + 1)
                .map_or(samples, |t| (t / h).round() as usize);
            let target = references
                .get(first * tracked + i)
                .copied()
                .unwrap_or(previous);
            let path = axis.optimal_move(target - previous, h, last - first);
            for (k, p) in (first..last).zip(path) {
                outputs[k * tracked + i] = previous + p;
            }
            previous = target;
        }
    }
    let mut scorer = Scorer::new(std::slice::from_ref(table), &reference, h);
    scorer.observe_start(&RunShape {
        samples,
        tracked,
        signal_names: &FLOOR_SIGNALS[..tracked],
        command_names: &[],
        sample_period_s: h,
    });
    let diagnostics = Diagnostics::default();
    for k in 0..samples {
        let rows = k * tracked..(k + 1) * tracked;
        scorer.observe_sample(&Sample {
            index: k,
            time_s: k as f64 * h,
            reference: &references[rows.clone()],
            output: &outputs[rows.clone()],
            measurement: &outputs[rows],
            command: &[],
            diagnostics: &diagnostics,
            actuator_saturated: false,
        });
    }
    scorer.observe_end(None);
    let mut cells = scorer.finish().cells(reading)[0].clone();
    for window in &mut cells {
        for (cell, &channel) in window.iter_mut().zip(&table.channels) {
            if channel >= axes.len() {
                *cell = f64::NAN;
            }
        }
    }
    cells
}

/// The floor that a right-half-plane zero sets on step tracking, for any controller.
///
/// For a stable linear plant with a real zero at s = z > 0, starting at steady state, every
/// output satisfies ∫₀^∞ Δy(t) e^{−zt} dt = 0 whatever the input (the transform of the
/// output vanishes at the zero). For a reference step of size Δ this gives
/// ∫₀^∞ e(t) e^{−zt} dt = Δ/z, and by the Cauchy–Schwarz inequality
/// ∫₀^∞ e² dt ≥ 2Δ²/z (Qiu and Davison 1993; Morari and Zafiriou 1989, Sec. 4.1). The window
/// floor is the sum of 2Δ²/z over the steps in the window divided by its length (the tail
/// beyond the window, of weight e^{−zT}, is negligible for windows much longer than 1/z).
pub fn right_half_plane_zero_floor(
    zero: f64,
    step_sizes_at: &[(f64, f64)],
    window: [f64; 2],
) -> f64 {
    let energy: f64 = step_sizes_at
        .iter()
        .filter(|(t, _)| *t >= window[0] - 1e-9 && *t < window[1] - 1e-9)
        .map(|(_, size)| 2.0 * size * size / zero)
        .sum();
    energy / (window[1] - window[0])
}

/// The right-half-plane-zero floor of each cell of `table` whose channel is `channel`
/// (NaN for other channels), for the reference schedule of the scenario, under `reading`
/// (the running reading counts every step from t = 0 to the window's end).
pub fn zero_floor_table(
    scenario: &Scenario,
    table: &TableSpec,
    (channel, zero): (usize, f64),
    reading: Reading,
) -> Cells {
    let reference = Reference::new(&scenario.reference);
    let mut r = vec![0.0; scenario.tracked()];
    let mut steps = Vec::new();
    let mut previous = 0.0;
    let mut times = vec![0.0];
    times.extend_from_slice(reference.step_times(channel));
    for t in times {
        reference.at(t, &mut r);
        steps.push((t, r[channel] - previous));
        previous = r[channel];
    }
    table
        .windows_s
        .iter()
        .map(|window| {
            let span = match reading {
                Reading::Windowed => *window,
                Reading::Running => [0.0, window[1]],
            };
            table
                .channels
                .iter()
                .map(|&c| {
                    if c == channel {
                        right_half_plane_zero_floor(zero, &steps, span)
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect()
}
