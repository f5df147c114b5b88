//! Recovery after a hostile measurement phase, as properties, on the paper's USV (Eqs. 78
//! and 81, rudder ±35°, thruster command ±2) and ROV (Table 2, thrusters ±50 N, auto-heading)
//! from umv-plant, with the controllers of `scenarios/usv_realistic.toml` and
//! `scenarios/rov_realistic.toml` built as umv-sim builds them (the U-models batch-fitted
//! on a 60 s random-step excitation run, the ROV's baselines in the heading frame).
//!
//! A run tracks a step reference; at a drawn time the measurement goes hostile for one
//! phase — a single finite spike of magnitude 10^1…10^300 on any measured channel, a burst
//! of such spikes, the same spike held for 33–200 samples (past the gate's re-centring), a
//! stretch of NaN or ±∞, a frozen stretch — and is sane afterwards. The
//! unharmed run of the same controller is the yardstick. The properties:
//!
//! - every command is finite and inside the controller's limits, at every sample;
//! - an adaptive U-model's θ stays in its projection set ‖θ_ρ − θ₀,ρ‖ ≤ R_ρ;
//! - the recovery time — the time after the phase ends until the RMS tracking error of
//!   every channel over every 2 s block stays within twice the unharmed run's over the same
//!   block (plus a stated floor, for blocks where the unharmed error is near zero) for the
//!   rest of a 10 s check window — is at most 30 s on the USV and 20 s on the ROV; after a
//!   stretch of outliers longer than the gate's re-centring count (which the gate lets
//!   through by design) this is not required of the PID on the USV
//!   ([`Phase::recovery_required`]).
//!
//! The paper's U-model presets are not included: their unharmed copies do not track in
//! the realistic mode (docs/REPRODUCTION.md, docs/ROBUSTNESS.md), so there is no tracking
//! to recover.

use std::sync::OnceLock;

use nalgebra::Vector6;
use proptest::prelude::*;
use umv_control::{
    CommandLimits, Controller, Excitation, ExcitationSignal, FuzzyController, FuzzyForm,
    FuzzySettings, HeadingFrame, ImcFilter, PidController, PidSettings, SlidingModeController,
    SlidingModeSettings, SlidingSurface, UModelController, UModelSettings,
};
use umv_ident::{
    Adaptation, FreeResponse, Horizon, LearningRate, LinearTerms, RobustAdaptation, UModelConfig,
    fit_batch,
};
use umv_inverse::SolverSettings;
use umv_plant::{Allocator, Plant, Rov, UsvPaper, UsvPaperParams};

/// Sample period, s.
const H: f64 = 0.01;
/// Length of the check window after the recovery time, s.
const WINDOW_S: f64 = 10.0;

/// The two vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Vehicle {
    /// The paper's USV, tracking heading ψ and surge speed u.
    Usv,
    /// The paper's ROV, tracking x, y, z (heading held by the auto-heading loop).
    Rov,
}

/// The controllers under test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Our U-model, batch-fitted, frozen (`u-model`).
    UModelFrozen,
    /// Our U-model, batch-fitted, adapting (`u-model-adaptive`).
    UModelAdaptive,
    /// The fuzzy baseline (`flc`).
    Fuzzy,
    /// The tuned fuzzy controller with the incremental form on the surge speed
    /// (`flc-tuned`; USV only).
    FuzzyIncremental,
    /// The sliding-mode baseline (`smc`).
    SlidingMode,
    /// The PID baseline (`pid`).
    Pid,
}

/// Every controller, in table order.
pub const KINDS: [Kind; 6] = [
    Kind::UModelFrozen,
    Kind::UModelAdaptive,
    Kind::Fuzzy,
    Kind::FuzzyIncremental,
    Kind::SlidingMode,
    Kind::Pid,
];

impl Vehicle {
    /// The controllers tested on the vehicle, in table order.
    pub fn kinds(self) -> Vec<Kind> {
        KINDS
            .into_iter()
            .filter(|&kind| kind != Kind::FuzzyIncremental || self == Self::Usv)
            .collect()
    }

    /// Tracked channels.
    fn tracked(self) -> usize {
        match self {
            Self::Usv => 2,
            Self::Rov => 3,
        }
    }

    /// Run length, s.
    fn duration_s(self) -> f64 {
        match self {
            Self::Usv => 100.0,
            Self::Rov => 60.0,
        }
    }

    /// The recovery time the properties require, s.
    pub fn recovery_bound_s(self) -> f64 {
        match self {
            Self::Usv => 30.0,
            Self::Rov => 20.0,
        }
    }

    /// The earliest and latest start of the hostile phase, s.
    fn phase_start_s(self) -> (f64, f64) {
        match self {
            Self::Usv => (35.0, 55.0),
            Self::Rov => (10.0, 25.0),
        }
    }

    /// The absolute error floor per tracked channel (rad and m/s; m).
    fn floor(self) -> [f64; 3] {
        match self {
            Self::Usv => [0.01, 0.01, 0.0],
            Self::Rov => [0.05; 3],
        }
    }

    /// The reference at time t (usv_realistic's first 100 s; rov_realistic's waypoints).
    fn reference(self, t: f64, out: &mut [f64; 3]) {
        match self {
            Self::Usv => {
                let heading_deg = 5.0 * (1.0 + (t / 30.0).floor()).min(4.0);
                *out = [
                    heading_deg.to_radians(),
                    if t < 60.0 { 0.2 } else { 0.4 },
                    0.0,
                ];
            }
            Self::Rov => {
                *out = if t < 20.0 {
                    [5.0, 5.0, 1.0]
                } else {
                    [10.0, 10.0, 2.0]
                };
            }
        }
    }

    /// The command limits of the scenario (`umv_sim::Vehicle::command_limits`).
    fn limits(self) -> CommandLimits {
        let bounds: &[f64] = match self {
            Self::Usv => &[0.6109, 2.0],
            Self::Rov => &[100.0, 70.710_678_118_654_76, 70.710_678_118_654_76],
        };
        CommandLimits::new(bounds.iter().map(|b| -b).collect(), bounds.to_vec())
            .expect("finite limits")
    }
}

/// A vehicle with its command interface, as umv-sim's `Vehicle` drives it.
#[derive(Debug, Clone)]
enum Sim {
    Usv(Box<UsvPaper>),
    Rov(Box<Rov>, Box<Allocator>),
}

impl Sim {
    fn new(vehicle: Vehicle) -> Self {
        match vehicle {
            Vehicle::Usv => Self::Usv(Box::new(
                UsvPaper::new(UsvPaperParams {
                    rudder_limit_rad: Some(0.6109),
                    thruster_command_limit: Some(2.0),
                    ..UsvPaperParams::default()
                })
                .expect("paper USV"),
            )),
            Vehicle::Rov => Self::Rov(
                Box::new(Rov::paper().expect("paper ROV")),
                Box::new(Allocator::paper_rov(50.0).expect("allocator")),
            ),
        }
    }

    /// The measured signals: USV (ψ, u, x, y); ROV (x, y, z, ψ).
    fn measure(&self, out: &mut [f64; 4]) {
        match self {
            Self::Usv(usv) => {
                let mut y = [0.0; 5];
                usv.output(&mut y);
                out.copy_from_slice(&y[..4]);
            }
            Self::Rov(rov, _) => {
                let mut y = [0.0; 12];
                rov.output(&mut y);
                *out = [y[0], y[1], y[2], y[5]];
            }
        }
    }

    /// One sample with `command` held; the ROV's heading is held by N = −20ψ − 5r.
    fn step(&mut self, command: &[f64]) {
        match self {
            Self::Usv(usv) => usv.step(H, command).expect("finite command"),
            Self::Rov(rov, allocator) => {
                let mut y = [0.0; 12];
                rov.output(&mut y);
                let yaw_moment = -20.0 * y[5] - 5.0 * y[11];
                let demand = Vector6::new(command[0], command[1], command[2], 0.0, 0.0, yaw_moment);
                let allocation = allocator.allocate(&demand).expect("finite demand");
                rov.step(H, allocation.forces_n.as_slice())
                    .expect("finite forces");
            }
        }
    }
}

/// Our U-model's structure on each vehicle (the scenarios' `u-model`).
fn umodel_config(vehicle: Vehicle) -> (UModelConfig, ImcFilter) {
    let (r, horizon, input_scale, output_scale, difference, tau) = match vehicle {
        Vehicle::Usv => (
            2,
            Horizon::PerRow(vec![20, 200]),
            vec![0.6, 2.0],
            vec![0.5, 1.0],
            vec![0.001; 2],
            vec![0.3, 2.0],
        ),
        Vehicle::Rov => (
            3,
            Horizon::Uniform(10),
            vec![100.0, 70.7, 70.7],
            vec![10.0; 3],
            vec![0.005; 3],
            vec![0.5; 3],
        ),
    };
    let config = UModelConfig {
        outputs: r,
        inputs: r,
        degree: 1,
        free_response: FreeResponse {
            rbf: None,
            linear: Some(LinearTerms {
                lags: 0,
                difference_scale: difference,
                coupled: false,
            }),
            bias: true,
        },
        horizon,
        input_scale,
        output_scale,
        initial_parameter: 0.0,
    };
    (
        config,
        ImcFilter::FirstOrder {
            time_constants_s: tau,
        },
    )
}

/// Our U-model's settings, frozen or adapting (nLMS μ̄ = 0.05 on hold-consistent pairs).
fn umodel_settings(vehicle: Vehicle, adaptive: bool) -> UModelSettings {
    let (model, filter) = umodel_config(vehicle);
    let adaptation = if adaptive {
        Adaptation {
            learning_rate: LearningRate::Normalised {
                rate: 0.05,
                epsilon: 1e-6,
            },
            robust: RobustAdaptation {
                hold_tolerance: Some(0.001),
                ..RobustAdaptation::default()
            },
        }
    } else {
        Adaptation::paper()
    };
    UModelSettings {
        model,
        adaptation,
        adaptive,
        filter,
        solver: SolverSettings::default(),
        gate: umv_control::GateSettings::default(),
    }
}

/// The batch fit of the U-model of `vehicle` on a 60 s random-step excitation run (seed 1),
/// as `umv_sim::controllers::build_umodel` makes it.
fn batch_fit(vehicle: Vehicle) -> Vec<f64> {
    let limits = vehicle.limits();
    let controller =
        UModelController::new(umodel_settings(vehicle, false), H, limits.clone()).expect("valid");
    let amplitude = limits.upper().to_vec();
    let signal = ExcitationSignal::RandomSteps {
        amplitude,
        min_hold_s: 1.0,
        max_hold_s: 5.0,
    };
    let mut excitation = Excitation::new(signal, limits, H, 1).expect("valid excitation");
    let mut sim = Sim::new(vehicle);
    let r = vehicle.tracked();
    let (mut inputs, mut outputs) = (Vec::new(), Vec::new());
    let (mut y, mut u) = ([0.0; 4], vec![0.0; r]);
    for _ in 0..6000 {
        sim.measure(&mut y);
        excitation.next(&mut u).expect("one command per channel");
        outputs.extend_from_slice(&y[..r]);
        inputs.extend_from_slice(&u);
        sim.step(&u);
    }
    fit_batch(controller.learner().model(), &inputs, &outputs)
        .expect("the excitation run identifies the model")
        .parameters
}

/// A controller under test, with access to the U-model's parameters.
enum Under {
    UModel(Box<UModelController>),
    Baseline(Box<dyn Controller>),
}

impl Under {
    fn controller(&mut self) -> &mut dyn Controller {
        match self {
            Self::UModel(c) => c.as_mut(),
            Self::Baseline(c) => c.as_mut(),
        }
    }

    /// Whether an adapting U-model's θ lies in its projection set around `anchor`.
    fn in_projection_set(&self, anchor: &[f64]) -> bool {
        let Self::UModel(c) = self else {
            return true;
        };
        let model = c.learner().model();
        let robust = c.settings().adaptation.robust;
        let p = model.row_len();
        model
            .parameters()
            .chunks_exact(p)
            .zip(anchor.chunks_exact(p))
            .all(|(theta, theta0)| {
                let distance = theta
                    .iter()
                    .zip(theta0)
                    .map(|(t, a)| (t - a) * (t - a))
                    .sum::<f64>()
                    .sqrt();
                distance <= robust.radius(theta0) * (1.0 + 1e-12)
            })
    }
}

/// Builds controller `kind` for `vehicle` (the scenario's gains).
fn build(vehicle: Vehicle, kind: Kind, fit: &[f64]) -> Under {
    let limits = vehicle.limits();
    let umodel = |adaptive| {
        let mut c = UModelController::new(umodel_settings(vehicle, adaptive), H, limits.clone())
            .expect("valid");
        c.set_initial_parameters(fit).expect("fitted θ");
        Under::UModel(Box::new(c))
    };
    let baseline: Box<dyn Controller> = match (kind, vehicle) {
        (Kind::UModelFrozen, _) => return umodel(false),
        (Kind::UModelAdaptive, _) => return umodel(true),
        (Kind::Fuzzy, Vehicle::Usv) => {
            let channels = [(5.0, 10.0, 0.81), (5.0, 1.0, 2.67)].map(fuzzy);
            Box::new(FuzzyController::new(&channels, H, limits).expect("valid"))
        }
        (Kind::FuzzyIncremental, Vehicle::Usv) => {
            let channels = [
                fuzzy(FLC_TUNED_HEADING),
                FuzzySettings {
                    form: FuzzyForm::Incremental,
                    ..fuzzy(FLC_TUNED_SURGE)
                },
            ];
            Box::new(FuzzyController::new(&channels, H, limits).expect("valid"))
        }
        (Kind::Fuzzy | Kind::FuzzyIncremental, Vehicle::Rov) => {
            let channels = [(0.2, 1.0, 133.0), (0.2, 1.0, 94.3), (0.2, 1.0, 94.3)].map(fuzzy);
            let c = FuzzyController::new(&channels, H, limits).expect("valid");
            Box::new(HeadingFrame::new(c).expect("3 channels"))
        }
        (Kind::SlidingMode, Vehicle::Usv) => {
            let channels = [
                smc(SlidingSurface::ErrorRate, 5.0, 0.2444, 0.7),
                smc(SlidingSurface::ErrorIntegral, 0.3, 1.0, 0.7),
            ];
            Box::new(SlidingModeController::new(&channels, H, limits).expect("valid"))
        }
        (Kind::SlidingMode, Vehicle::Rov) => {
            let channels = [100.0, 49.5, 70.7].map(|k| smc(SlidingSurface::ErrorRate, 1.0, k, 0.1));
            let c = SlidingModeController::new(&channels, H, limits).expect("valid");
            Box::new(HeadingFrame::new(c).expect("3 channels"))
        }
        (Kind::Pid, Vehicle::Usv) => {
            let channels = [pid(3.0, 0.01, 2.0, 0.05), pid(1.0, 1.0, 0.01, 0.0)];
            Box::new(PidController::new(&channels, H, limits).expect("valid"))
        }
        (Kind::Pid, Vehicle::Rov) => {
            let channels = [pid(100.0, 1.0, 150.0, 0.05); 3];
            let c = PidController::new(&channels, H, limits).expect("valid");
            Box::new(HeadingFrame::new(c).expect("3 channels"))
        }
    };
    Under::Baseline(baseline)
}

/// `flc-tuned` of scenarios/usv_realistic.toml: (k_e, k_ė, k_u) of the heading (position
/// form) and of the surge speed (incremental form).
const FLC_TUNED_HEADING: (f64, f64, f64) = (23.27449717555155, 5.0, 42.657981993750745);
const FLC_TUNED_SURGE: (f64, f64, f64) =
    (0.48928603104385043, 1.0671404006768246, 1.729119406201345);

fn fuzzy((error_gain, rate_gain, output_gain): (f64, f64, f64)) -> FuzzySettings {
    FuzzySettings {
        error_gain,
        rate_gain,
        output_gain,
        ..FuzzySettings::default()
    }
}

fn smc(
    surface: SlidingSurface,
    bandwidth: f64,
    switching_gain: f64,
    boundary_layer: f64,
) -> SlidingModeSettings {
    SlidingModeSettings {
        surface,
        bandwidth,
        switching_gain,
        boundary_layer,
        ..SlidingModeSettings::default()
    }
}

fn pid(kp: f64, ki: f64, kd: f64, derivative_filter_s: f64) -> PidSettings {
    PidSettings {
        kp,
        ki,
        kd,
        derivative_filter_s,
        ..PidSettings::default()
    }
}

/// A hostile measurement phase.
#[derive(Debug, Clone, PartialEq)]
pub enum Phase {
    /// One sample with `sign · 10^exponent` added to one channel.
    Spike {
        /// The measured channel.
        channel: usize,
        /// log10 of the magnitude, 1…300.
        exponent: f64,
        /// Whether the spike is negative.
        negative: bool,
    },
    /// Consecutive samples, each with a spike (channel, exponent, negative).
    Burst(Vec<(usize, f64, bool)>),
    /// Samples where one channel (`None`: every channel) reads `value` (NaN or ±∞).
    NonFinite {
        /// The channel, or all.
        channel: Option<usize>,
        /// NaN, +∞ or −∞.
        value: f64,
        /// Length, samples.
        samples: usize,
    },
    /// Consecutive samples with the same spike (channel, exponent, negative), more than
    /// the gate's re-centring count (32): the gate takes the outliers for a real change
    /// and lets them through, so the controllers' own sanitised state must contain them.
    Stretch {
        /// The spike added at every sample of the stretch.
        spike: (usize, f64, bool),
        /// Length, samples.
        samples: usize,
    },
    /// Samples that repeat the last sane measurement.
    Frozen {
        /// Length, samples.
        samples: usize,
    },
}

impl Phase {
    /// Length, samples.
    pub fn samples(&self) -> usize {
        match self {
            Self::Spike { .. } => 1,
            Self::Burst(spikes) => spikes.len(),
            Self::NonFinite { samples, .. }
            | Self::Stretch { samples, .. }
            | Self::Frozen { samples } => *samples,
        }
    }

    /// Whether `kind` must recover within the bound on `vehicle` after this phase. Every
    /// phase but a stretch is held out by the gate or the non-finite guard. A stretch gets
    /// through the re-centred gate, so the controller really acts on the outliers for up
    /// to 1.7 s. The PID on the USV does not always recover from that within the bound:
    /// its surge channel rings for more than 30 s after such a kick (docs/ROBUSTNESS.md,
    /// below the recovery table); for it only the finite, in-limit commands are properties
    /// after a stretch.
    fn recovery_required(&self, vehicle: Vehicle, kind: Kind) -> bool {
        !(matches!(self, Self::Stretch { .. }) && kind == Kind::Pid && vehicle == Vehicle::Usv)
    }

    /// Corrupts `y` at sample `j` of the phase (`frozen`: the last sane measurement).
    fn apply(&self, j: usize, frozen: &[f64; 4], y: &mut [f64; 4]) {
        let spike = |y: &mut [f64; 4], (channel, exponent, negative): (usize, f64, bool)| {
            let magnitude = 10f64.powf(exponent);
            y[channel] += if negative { -magnitude } else { magnitude };
        };
        match self {
            Self::Spike {
                channel,
                exponent,
                negative,
            } => spike(y, (*channel, *exponent, *negative)),
            Self::Burst(spikes) => spike(y, spikes[j]),
            Self::Stretch { spike: s, .. } => spike(y, *s),
            Self::NonFinite { channel, value, .. } => match channel {
                Some(c) => y[*c] = *value,
                None => y.fill(*value),
            },
            Self::Frozen { .. } => *y = *frozen,
        }
    }
}

/// What a run found.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// |r − y| per sample and tracked channel (true output).
    pub errors: Vec<[f64; 3]>,
    /// The first sample with a non-finite or out-of-limit command, if any.
    pub bad_command: Option<usize>,
    /// The first sample with θ outside its projection set, if any.
    pub outside_projection: Option<usize>,
    /// Samples the controller's innovation gate rejected.
    pub rejected: u64,
}

/// Runs `kind` on `vehicle` for the vehicle's duration, with `phase` from sample `start`.
pub fn run(vehicle: Vehicle, kind: Kind, phase: Option<(&Phase, usize)>) -> Outcome {
    let fit = fitted(vehicle);
    let mut under = build(vehicle, kind, fit);
    let limits = vehicle.limits();
    let mut sim = Sim::new(vehicle);
    let r = vehicle.tracked();
    let steps = (vehicle.duration_s() / H).round() as usize;
    let measured = under.controller().measurement_dim();
    let mut outcome = Outcome {
        errors: Vec::with_capacity(steps),
        bad_command: None,
        outside_projection: None,
        rejected: 0,
    };
    let (mut reference, mut y, mut sane) = ([0.0; 3], [0.0; 4], [0.0; 4]);
    let mut u = vec![0.0; r];
    for k in 0..steps {
        vehicle.reference(k as f64 * H, &mut reference);
        sim.measure(&mut y);
        outcome.errors.push(core::array::from_fn(|i| {
            if i < r {
                (reference[i] - y[i]).abs()
            } else {
                0.0
            }
        }));
        match phase {
            Some((phase, start)) if (start..start + phase.samples()).contains(&k) => {
                phase.apply(k - start, &sane, &mut y);
            }
            _ => sane = y,
        }
        under
            .controller()
            .step(&reference[..r], &y[..measured], &mut u)
            .expect("dimensions match");
        let inside = u
            .iter()
            .zip(limits.lower().iter().zip(limits.upper()))
            .all(|(&c, (&lo, &hi))| c.is_finite() && lo <= c && c <= hi);
        if !inside && outcome.bad_command.is_none() {
            outcome.bad_command = Some(k);
        }
        if !under.in_projection_set(fit) && outcome.outside_projection.is_none() {
            outcome.outside_projection = Some(k);
        }
        sim.step(&u);
    }
    outcome.rejected = under
        .controller()
        .diagnostics()
        .map_or(0, |d| d.rejected_samples);
    outcome
}

/// Length of the blocks the recovery time compares, s: an oscillating loop (the FLC's
/// limit cycle on the USV) perturbed once comes back with a phase shift, so instants are
/// compared through the RMS error of a block rather than one by one.
pub const BLOCK_S: f64 = 2.0;

/// The recovery time, s, after a phase that ended at sample `end`: the check window
/// `[end, end + bound + WINDOW_S]` is cut into blocks of [`BLOCK_S`]; the recovery time is
/// the end of the last block in which some channel's RMS error exceeded twice the unharmed
/// run's RMS error over the same block plus the floor (0 when none did).
pub fn recovery_time_s(vehicle: Vehicle, harmed: &Outcome, unharmed: &Outcome, end: usize) -> f64 {
    let floor = vehicle.floor();
    let block = (BLOCK_S / H).round() as usize;
    let blocks = ((vehicle.recovery_bound_s() + WINDOW_S) / BLOCK_S).round() as usize;
    let rms = |errors: &[[f64; 3]], i: usize| {
        (errors.iter().map(|e| e[i] * e[i]).sum::<f64>() / errors.len() as f64).sqrt()
    };
    (0..blocks)
        .rev()
        .find(|&b| {
            let range = end + b * block..(end + (b + 1) * block).min(harmed.errors.len());
            !range.is_empty()
                && (0..vehicle.tracked()).any(|i| {
                    rms(&harmed.errors[range.clone()], i)
                        > 2.0 * rms(&unharmed.errors[range.clone()], i) + floor[i]
                })
        })
        .map_or(0.0, |b| (b + 1) as f64 * BLOCK_S)
}

/// The batch fit of each vehicle, made once per test binary.
fn fitted(vehicle: Vehicle) -> &'static [f64] {
    static USV: OnceLock<Vec<f64>> = OnceLock::new();
    static ROV: OnceLock<Vec<f64>> = OnceLock::new();
    match vehicle {
        Vehicle::Usv => USV.get_or_init(|| batch_fit(vehicle)),
        Vehicle::Rov => ROV.get_or_init(|| batch_fit(vehicle)),
    }
}

/// The unharmed run of every controller on `vehicle`, made once per test binary.
pub fn unharmed(vehicle: Vehicle, kind: Kind) -> &'static Outcome {
    static USV: OnceLock<Vec<Outcome>> = OnceLock::new();
    static ROV: OnceLock<Vec<Outcome>> = OnceLock::new();
    let runs = |vehicle: Vehicle| {
        vehicle
            .kinds()
            .into_iter()
            .map(|kind| run(vehicle, kind, None))
            .collect::<Vec<_>>()
    };
    let index = vehicle.kinds().iter().position(|&k| k == kind).unwrap_or(0);
    match vehicle {
        Vehicle::Usv => &USV.get_or_init(|| runs(vehicle))[index],
        Vehicle::Rov => &ROV.get_or_init(|| runs(vehicle))[index],
    }
}

/// A spike: channel, log10 magnitude in [1, 300], sign.
fn spike(channels: usize) -> impl Strategy<Value = (usize, f64, bool)> {
    (0..channels, 1.0..=300.0f64, any::<bool>())
}

/// Any hostile phase on `channels` measured channels.
fn phase(channels: usize) -> impl Strategy<Value = Phase> {
    prop_oneof![
        spike(channels).prop_map(|(channel, exponent, negative)| Phase::Spike {
            channel,
            exponent,
            negative
        }),
        prop::collection::vec(spike(channels), 2..=20).prop_map(Phase::Burst),
        (
            prop::option::of(0..channels),
            prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
            1..=200usize
        )
            .prop_map(|(channel, value, samples)| Phase::NonFinite {
                channel,
                value,
                samples
            }),
        (spike(channels), 33..=200usize)
            .prop_map(|(spike, samples)| Phase::Stretch { spike, samples }),
        (10..=200usize).prop_map(|samples| Phase::Frozen { samples }),
    ]
}

/// Checks every property of one harmed run.
fn check(vehicle: Vehicle, kind: Kind, phase: &Phase, start_s: f64) -> Result<(), TestCaseError> {
    let start = (start_s / H).round() as usize;
    let harmed = run(vehicle, kind, Some((phase, start)));
    let reference = unharmed(vehicle, kind);
    prop_assert_eq!(reference.bad_command, None, "unharmed {:?} commands", kind);
    prop_assert_eq!(
        harmed.bad_command,
        None,
        "{:?}: non-finite or out-of-limit command",
        kind
    );
    prop_assert_eq!(
        harmed.outside_projection,
        None,
        "{:?}: θ left its projection set",
        kind
    );
    if !phase.recovery_required(vehicle, kind) {
        return Ok(());
    }
    let end = start + phase.samples();
    let recovery = recovery_time_s(vehicle, &harmed, reference, end);
    prop_assert!(
        recovery <= vehicle.recovery_bound_s(),
        "{:?} on {:?} after {:?}: recovered in {} s",
        kind,
        vehicle,
        phase,
        recovery
    );
    Ok(())
}

/// The controllers and the phase start of a case.
fn case(vehicle: Vehicle) -> impl Strategy<Value = (usize, Phase, f64)> {
    let (earliest, latest) = vehicle.phase_start_s();
    let channels = match vehicle {
        Vehicle::Usv => 2,
        Vehicle::Rov => 4,
    };
    (0..vehicle.kinds().len(), phase(channels), earliest..latest)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn usv_controllers_recover_from_any_hostile_phase((kind, phase, start) in case(Vehicle::Usv)) {
        check(Vehicle::Usv, Vehicle::Usv.kinds()[kind], &phase, start)?;
    }

    #[test]
    fn rov_controllers_recover_from_any_hostile_phase((kind, phase, start) in case(Vehicle::Rov)) {
        check(Vehicle::Rov, Vehicle::Rov.kinds()[kind], &phase, start)?;
    }
}

/// The gate never fires on an unharmed run: it costs the nominal loop nothing.
#[test]
fn the_gate_never_rejects_an_unharmed_sample() {
    for vehicle in [Vehicle::Usv, Vehicle::Rov] {
        for kind in vehicle.kinds() {
            assert_eq!(
                unharmed(vehicle, kind).rejected,
                0,
                "{kind:?} on {vehicle:?}"
            );
        }
    }
}

/// The recovery table of docs/ROBUSTNESS.md: the worst recovery time of each controller over
/// a grid of phases (`cargo test -p umv-control --test lib recovery_table -- --ignored
/// --nocapture`).
#[test]
#[ignore = "prints the table of docs/ROBUSTNESS.md"]
fn recovery_table() {
    for vehicle in [Vehicle::Usv, Vehicle::Rov] {
        let channels = if vehicle == Vehicle::Usv { 2 } else { 4 };
        let start = (vehicle.phase_start_s().0 / H).round() as usize;
        let phases: Vec<(&str, Vec<Phase>)> = vec![
            (
                "spike 1e1…1e300",
                (0..channels)
                    .flat_map(|channel| {
                        [1.0, 3.0, 6.0, 20.0, 100.0, 300.0].map(move |exponent| Phase::Spike {
                            channel,
                            exponent,
                            negative: false,
                        })
                    })
                    .collect(),
            ),
            (
                "burst of 20",
                (0..channels)
                    .map(|c| {
                        Phase::Burst(
                            (0..20)
                                .map(|j| (c, 1.0 + 15.0 * j as f64, j % 2 == 0))
                                .collect(),
                        )
                    })
                    .collect(),
            ),
            (
                "NaN / ±∞, 2 s",
                [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
                    .map(|value| Phase::NonFinite {
                        channel: None,
                        value,
                        samples: 200,
                    })
                    .to_vec(),
            ),
            (
                "stretch 2 s",
                (0..channels)
                    .flat_map(|channel| {
                        [1.0, 3.0, 6.0, 20.0, 100.0, 300.0].map(move |exponent| Phase::Stretch {
                            spike: (channel, exponent, false),
                            samples: 200,
                        })
                    })
                    .collect(),
            ),
            ("frozen 2 s", vec![Phase::Frozen { samples: 200 }]),
        ];
        println!("{vehicle:?}");
        for kind in vehicle.kinds() {
            let mut row = format!("| {kind:?} |");
            for (_, list) in &phases {
                let worst = list
                    .iter()
                    .map(|phase| {
                        let harmed = run(vehicle, kind, Some((phase, start)));
                        recovery_time_s(
                            vehicle,
                            &harmed,
                            unharmed(vehicle, kind),
                            start + phase.samples(),
                        )
                    })
                    .fold(0.0, f64::max);
                row.push_str(&format!(" {worst:.2} |"));
            }
            println!("{row}");
        }
    }
}

/// The stretch survey of docs/ROBUSTNESS.md: 60 stretches per vehicle drawn as the recovery
/// property draws them, from a fixed seed, and each per-axis baseline's recovery time after
/// them: how many miss the bound, and the worst (`cargo test -p umv-control --test lib
/// stretch_survey --release -- --ignored --nocapture`).
#[test]
#[ignore = "prints the stretch survey of docs/ROBUSTNESS.md"]
fn stretch_survey() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    for vehicle in [Vehicle::Usv, Vehicle::Rov] {
        let channels = if vehicle == Vehicle::Usv { 2 } else { 4 };
        let (earliest, latest) = vehicle.phase_start_s();
        let draw = (spike(channels), 33..=200usize, earliest..latest);
        let mut runner = TestRunner::new_with_rng(
            Config::default(),
            TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
        );
        let cases: Vec<_> = (0..60)
            .map(|_| draw.new_tree(&mut runner).expect("a draw").current())
            .collect();
        for kind in [Kind::Fuzzy, Kind::SlidingMode, Kind::Pid] {
            let times: Vec<f64> = cases
                .iter()
                .map(|&(spike, samples, start_s)| {
                    let phase = Phase::Stretch { spike, samples };
                    let start = (start_s / H).round() as usize;
                    let harmed = run(vehicle, kind, Some((&phase, start)));
                    recovery_time_s(vehicle, &harmed, unharmed(vehicle, kind), start + samples)
                })
                .collect();
            let missed = times
                .iter()
                .filter(|&&t| t > vehicle.recovery_bound_s())
                .count();
            let worst = times.iter().copied().fold(0.0, f64::max);
            println!("{vehicle:?} {kind:?}: {missed} of 60 over the bound, worst {worst:.0} s");
        }
    }
}
