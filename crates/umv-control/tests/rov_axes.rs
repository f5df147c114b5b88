//! Closed-loop fixtures for the U-model IMC benchmarks and the allocation test, with the
//! realistic mode's body-demand limits (±100, ±70.7, ±70.7 N) and the ROV experiment's
//! waypoints (5, 5, 1) m for 0–20 s, then (10, 10, 2) m:
//!
//! - [`RovAxes`]: three decoupled copies of the ROV's surge axis (the feasibility study of
//!   docs/DESIGN.md §9, Table 2: m v̇ = X − 26.114 v − 145.76 |v| v, ẋ = v, RK4 at
//!   h = 0.01 s) standing for x, y and z;
//! - [`MatchedPlant`]: a plant that is itself a U-model of the paper's structure, so that a
//!   controller of that structure started at its parameters has a perfect model.
//!
//! Not a test module of its own: `tests/alloc.rs` and `benches/umodel.rs` include it by path.

use umv_control::{
    CommandLimits, Controller, Excitation, ExcitationSignal, ImcFilter, UModelController,
    UModelSettings,
};
use umv_ident::{
    Adaptation, FreeResponse, Horizon, LearningRate, LinearTerms, OutputHistory, RbfConfig,
    RobustAdaptation, UModel, UModelConfig, fit_batch,
};

/// Sample period, s.
pub const H: f64 = 0.01;
/// Surge mass (kg), Table 2.
const MASS_KG: f64 = 115.0;
/// Linear surge damping (N·s/m), Table 2.
const LINEAR_DAMPING: f64 = 26.114;
/// Quadratic surge damping (N·s²/m²), Table 2.
const QUADRATIC_DAMPING: f64 = 145.76;

/// A three-output plant driven by three commands.
pub trait Plant3 {
    /// The measured outputs y_k.
    fn output(&self) -> [f64; 3];
    /// Holds the command over one sample.
    fn step(&mut self, command: &[f64]);
}

/// Positions and speeds of the three axes.
#[derive(Debug, Clone, Copy, Default)]
pub struct RovAxes {
    /// (x, v) per axis, m and m/s.
    state: [[f64; 2]; 3],
}

impl Plant3 for RovAxes {
    /// The positions x, y, z, m.
    fn output(&self) -> [f64; 3] {
        self.state.map(|[x, _]| x)
    }

    /// One RK4 step over h with the forces held.
    fn step(&mut self, force: &[f64]) {
        for (axis, &f) in self.state.iter_mut().zip(force) {
            let rate = |[_, v]: [f64; 2]| {
                [
                    v,
                    (f - LINEAR_DAMPING * v - QUADRATIC_DAMPING * v.abs() * v) / MASS_KG,
                ]
            };
            let along = |a: [f64; 2], k: [f64; 2], t: f64| [a[0] + t * k[0], a[1] + t * k[1]];
            let k1 = rate(*axis);
            let k2 = rate(along(*axis, k1, 0.5 * H));
            let k3 = rate(along(*axis, k2, 0.5 * H));
            let k4 = rate(along(*axis, k3, H));
            *axis = [0, 1].map(|i| axis[i] + H / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        }
    }
}

/// The paper's structure (3×3, N = 3, K = 5 on the ROV centres, H = 1) with fixed
/// parameters θ*: y_{k+1} = θ* Φ_k, with W = 0.1, B_1 = 0.5 I + 0.05 (coupled), B_2 = 0.001,
/// B_3 = 0.0001 (monotone in each command over the limits), measured with a slow sinusoidal
/// output disturbance of 0.01 (so the loop never settles on an exact fixed point, where every
/// measurement would repeat and count as a frozen sensor).
#[derive(Debug, Clone)]
pub struct MatchedPlant {
    model: UModel,
    history: OutputHistory,
    phi: Vec<f64>,
    output: [f64; 3],
    sample: usize,
}

impl MatchedPlant {
    /// The plant at rest at 0.
    pub fn new() -> Self {
        let mut model =
            UModel::new(UModelConfig::paper(3, 3, RbfConfig::paper_rov())).expect("valid");
        model
            .set_parameters(&matched_parameters(&model))
            .expect("finite");
        let mut history = model.new_history();
        history.push(&[0.0; 3]);
        Self {
            phi: model.new_regressor(),
            history,
            model,
            output: [0.0; 3],
            sample: 0,
        }
    }

    /// θ*.
    pub fn parameters(&self) -> &[f64] {
        self.model.parameters()
    }
}

impl Plant3 for MatchedPlant {
    fn output(&self) -> [f64; 3] {
        let t = self.sample as f64 * H;
        core::array::from_fn(|row| self.output[row] + 0.01 * (0.5 * t + row as f64).sin())
    }

    fn step(&mut self, command: &[f64]) {
        self.sample += 1;
        let model = &self.model;
        model
            .write_free_regressor(&self.history, &mut self.phi)
            .expect("sizes");
        model
            .write_input_regressor(command, &mut self.phi)
            .expect("sizes");
        model.predict(&self.phi, &mut self.output).expect("sizes");
        self.history.push(&self.output);
    }
}

/// θ* of [`MatchedPlant`].
fn matched_parameters(model: &UModel) -> Vec<f64> {
    let layout = model.layout();
    let p = layout.row_len();
    let mut theta = vec![0.1; layout.len()];
    for (row, t) in theta.chunks_exact_mut(p).enumerate() {
        for input in 0..layout.inputs {
            t[layout.input_power_index(1, input)] = if input == row { 0.55 } else { 0.05 };
            t[layout.input_power_index(2, input)] = 0.001;
            t[layout.input_power_index(3, input)] = 0.0001;
        }
    }
    theta
}

/// The paper's structure started at the parameters of [`MatchedPlant`] (a perfect model),
/// adapting with nLMS μ̄ = 0.3.
pub fn matched() -> UModelController {
    let mut controller = paper();
    controller
        .set_initial_parameters(MatchedPlant::new().parameters())
        .expect("finite");
    controller
}

/// The realistic mode's body-demand limits, N.
pub fn limits() -> CommandLimits {
    CommandLimits::new(vec![-100.0, -70.7, -70.7], vec![100.0, 70.7, 70.7]).expect("limits")
}

/// The ROV experiment's waypoints at time `t_s`.
pub fn waypoint(t_s: f64) -> [f64; 3] {
    if t_s < 20.0 {
        [5.0, 5.0, 1.0]
    } else {
        [10.0, 10.0, 2.0]
    }
}

/// The paper's structure (scenarios/rov_realistic.toml, `u-model-paper`): r = n = 3, N = 3,
/// K = 5 RBF neurons on the ROV centres, H = 1, θ = 0.1, nLMS μ̄ = 0.3, no IMC filter.
pub fn paper() -> UModelController {
    let model = UModelConfig::paper(3, 3, RbfConfig::paper_rov());
    UModelController::new(UModelSettings::paper(model), H, limits()).expect("valid")
}

/// Ours, adapting (scenarios/rov_realistic.toml, `u-model-adaptive`): N = 1, H = 10, a free
/// response linear in the scaled output and its velocity plus a bias, a 0.5 s first-order
/// IMC filter, nLMS μ̄ = 0.05 on hold-consistent pairs, batch-initialised on a 60 s
/// random-step excitation run of the plant.
pub fn ours() -> UModelController {
    let model = UModelConfig {
        outputs: 3,
        inputs: 3,
        degree: 1,
        free_response: FreeResponse {
            rbf: None,
            linear: Some(LinearTerms {
                lags: 0,
                difference_scale: vec![0.005; 3],
                coupled: false,
            }),
            bias: true,
        },
        horizon: Horizon::Uniform(10),
        input_scale: vec![100.0, 70.7, 70.7],
        output_scale: vec![10.0; 3],
        initial_parameter: 0.0,
    };
    let settings = UModelSettings {
        model,
        adaptation: Adaptation {
            learning_rate: LearningRate::Normalised {
                rate: 0.05,
                epsilon: 1e-6,
            },
            robust: RobustAdaptation {
                hold_tolerance: Some(0.001),
                ..RobustAdaptation::default()
            },
        },
        adaptive: true,
        gate: umv_control::GateSettings::default(),
        filter: ImcFilter::FirstOrder {
            time_constants_s: vec![0.5; 3],
        },
        solver: Default::default(),
    };
    let mut controller = UModelController::new(settings, H, limits()).expect("valid");
    let signal = ExcitationSignal::RandomSteps {
        amplitude: vec![100.0, 70.7, 70.7],
        min_hold_s: 1.0,
        max_hold_s: 5.0,
    };
    let mut excitation = Excitation::new(signal, limits(), H, 1).expect("valid");
    let mut plant = RovAxes::default();
    let (mut inputs, mut outputs) = (Vec::new(), Vec::new());
    let mut u = [0.0; 3];
    for _ in 0..6000 {
        outputs.extend_from_slice(&plant.output());
        excitation.next(&mut u).expect("three channels");
        inputs.extend_from_slice(&u);
        plant.step(&u);
    }
    let fit = fit_batch(controller.learner().model(), &inputs, &outputs).expect("fit");
    controller
        .set_initial_parameters(&fit.parameters)
        .expect("finite");
    controller
}

/// The signals of a closed-loop run, sample by sample.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// r_k.
    pub references: Vec<[f64; 3]>,
    /// y_k.
    pub measurements: Vec<[f64; 3]>,
    /// Inverse iterations per sample.
    pub iterations: Vec<u32>,
}

/// Runs `controller` on `plant` for `samples` samples.
pub fn closed_loop(
    controller: &mut UModelController,
    plant: &mut (impl Plant3 + ?Sized),
    samples: usize,
) -> Trajectory {
    let mut trajectory = Trajectory::default();
    let mut u = [0.0; 3];
    for k in 0..samples {
        let r = waypoint(k as f64 * H);
        let y = plant.output();
        controller.step(&r, &y, &mut u).expect("three channels");
        trajectory.references.push(r);
        trajectory.measurements.push(y);
        trajectory
            .iterations
            .push(controller.diagnostics().map_or(0, |d| d.solver_iterations));
        plant.step(&u);
    }
    trajectory
}
