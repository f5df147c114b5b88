//! The draws of a sweep's runs: run i's parameters and fault are a function of the sweep
//! seed S and i only (see [`run_seed`]).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use umv_plant::{RovParams, RovUncertainty, YawModel};
use umv_scenario::{
    EventSpec, FaultSpec, IndexInterval, Interval, PlantSpec, Scenario, SweepSpec, UncertaintySpec,
};

/// SplitMix64 (Steele, Lea and Flood 2014): a bijective 64-bit mixer.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of run `run` of a sweep with seed `sweep_seed`: s_i = splitmix64(S ⊕
/// splitmix64(i)).
pub fn run_seed(sweep_seed: u64, run: usize) -> u64 {
    splitmix64(sweep_seed ^ splitmix64(run as u64))
}

/// A uniform draw from `interval` (exactly `min` when min = max).
fn uniform(rng: &mut ChaCha8Rng, interval: Interval) -> f64 {
    let unit: f64 = rng.random();
    interval[0] + (interval[1] - interval[0]) * unit
}

/// A uniform draw from the inclusive index interval.
fn uniform_index(rng: &mut ChaCha8Rng, interval: IndexInterval) -> usize {
    let unit: f64 = rng.random();
    let count = (interval[1] - interval[0]) as f64 + 1.0;
    (interval[0] + (unit * count) as usize).min(interval[1])
}

/// What run `run` of a sweep draws.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// The run index i.
    pub run: usize,
    /// Its seed s_i.
    pub seed: u64,
    /// The drawn parameters, in the order of [`parameter_names`].
    pub parameters: Vec<f64>,
    /// The run's plant (the scenario's, with the drawn USV parameters or ROV added mass).
    pub plant: PlantSpec,
    /// The ROV's drawn uncertainty.
    pub uncertainty: Option<RovUncertainty>,
    /// The drawn fault: its label and event.
    pub fault: Option<(String, EventSpec)>,
}

/// The degrees of freedom, for the ROV's per-DOF parameter names.
const DOF: [&str; 6] = ["u", "v", "w", "p", "q", "r"];

/// The names of a sweep's drawn parameters, in CSV order.
pub fn parameter_names(spec: &SweepSpec) -> Vec<String> {
    match spec.uncertainty {
        UncertaintySpec::None => Vec::new(),
        UncertaintySpec::Rov(_) => {
            let mut names = vec!["mass_scale".to_string(), "inertia_scale".to_string()];
            for prefix in [
                "linear_damping_scale",
                "quadratic_damping_scale",
                "added_mass_fraction",
            ] {
                names.extend(DOF.iter().map(|dof| format!("{prefix}_{dof}")));
            }
            names.extend((1..=4).map(|i| format!("thruster_gain_scale_{i}")));
            names
        }
        UncertaintySpec::UsvPaper(_) => [
            "nomoto_gain_scale",
            "nomoto_time_constant_scale",
            "thruster_gain_scale",
            "sway_speed_scale",
        ]
        .map(String::from)
        .to_vec(),
    }
}

/// The draws of run `run`: a function of `sweep_seed` and `run` only.
pub fn draw(scenario: &Scenario, spec: &SweepSpec, sweep_seed: u64, run: usize) -> Draw {
    let seed = run_seed(sweep_seed, run);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut plant = scenario.plant.clone();
    let mut parameters = Vec::new();
    let mut uncertainty = None;
    match (&spec.uncertainty, &mut plant) {
        (UncertaintySpec::Rov(ranges), PlantSpec::Rov(rov)) => {
            let mut u = RovUncertainty {
                mass_scale: uniform(&mut rng, ranges.mass_scale),
                inertia_scale: uniform(&mut rng, ranges.inertia_scale),
                ..RovUncertainty::default()
            };
            for scale in &mut u.linear_damping_scale {
                *scale = uniform(&mut rng, ranges.linear_damping_scale);
            }
            for scale in &mut u.quadratic_damping_scale {
                *scale = uniform(&mut rng, ranges.quadratic_damping_scale);
            }
            let rigid = RovParams::paper().rigid_body_mass;
            let mut added = rov.added_mass_diagonal.unwrap_or([0.0; 6]);
            let mut fractions = [0.0; 6];
            for (i, (m, f)) in added.iter_mut().zip(&mut fractions).enumerate() {
                *f = uniform(&mut rng, ranges.added_mass_fraction);
                *m += *f * rigid[(i, i)];
            }
            rov.added_mass_diagonal = Some(added);
            u.thruster_gain_scale = (0..4)
                .map(|_| uniform(&mut rng, ranges.thruster_gain_scale))
                .collect();
            parameters.extend([u.mass_scale, u.inertia_scale]);
            parameters.extend(u.linear_damping_scale);
            parameters.extend(u.quadratic_damping_scale);
            parameters.extend(fractions);
            parameters.extend(&u.thruster_gain_scale);
            uncertainty = Some(u);
        }
        (UncertaintySpec::UsvPaper(ranges), PlantSpec::UsvPaper(usv)) => {
            let gain = uniform(&mut rng, ranges.nomoto_gain_scale);
            let time = uniform(&mut rng, ranges.nomoto_time_constant_scale);
            let thruster = uniform(&mut rng, ranges.thruster_gain_scale);
            let sway = uniform(&mut rng, ranges.sway_speed_scale);
            let params = &mut usv.params;
            match &mut params.yaw {
                YawModel::FirstOrder(n) => {
                    n.gain_per_s *= gain;
                    n.time_constant_s *= time;
                }
                YawModel::SecondOrder(n) => {
                    n.gain_per_s *= gain;
                    n.t1_s *= time;
                    n.t2_s *= time;
                    n.t3_s *= time;
                }
            }
            params.thruster_gain *= thruster;
            params.sway_speed_mps *= sway;
            parameters.extend([gain, time, thruster, sway]);
        }
        // Validation admits no other combination.
        _ => {}
    }
    let fault = pick_fault(&mut rng, &spec.faults);
    Draw {
        run,
        seed,
        parameters,
        plant,
        uncertainty,
        fault,
    }
}

/// At most one fault: entry j with probability p_j, its time and magnitudes uniform.
fn pick_fault(rng: &mut ChaCha8Rng, faults: &[FaultSpec]) -> Option<(String, EventSpec)> {
    let unit: f64 = rng.random();
    let mut cumulative = 0.0;
    let fault = faults.iter().find(|fault| {
        cumulative += fault.probability;
        unit < cumulative
    })?;
    // One generator for both closures: they are called one at a time, the start time first.
    let rng = std::cell::RefCell::new(rng);
    let event = fault.event.map(
        |interval| uniform(&mut rng.borrow_mut(), *interval),
        |index| uniform_index(&mut rng.borrow_mut(), *index),
    );
    Some((fault.label(), event))
}
