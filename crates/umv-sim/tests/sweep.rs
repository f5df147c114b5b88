//! Monte Carlo sweeps: the draws are a function of (seed, run) only and follow the spec's
//! intervals and probabilities; the drawn parameters reach the plant; the fault paths (USV
//! thruster, sensor noise) act as documented; shards split the runs; the success check skips
//! the settling allowances only. Tiny sweeps only (a few runs). (The CSV, merging, the
//! aggregate and the files are tested in umv-report.)

use umv_control::Diagnostics;
use umv_plant::{Plant, RovParams, UsvPaper, UsvPaperParams};
use umv_scenario::{EventSpec, IndexInterval, Interval, ScenarioError, UncertaintySpec};
use umv_sim::sweep::{self, Draw, Shard, SweepOptions};
use umv_sim::{Observer, Record, Reference, RunOptions, RunShape, Sample, SimError, Vehicle};

use crate::support::scenario;

/// A record sink that is never called (no sweep here keeps its records).
fn no_records(_: &sweep::RunRow, _: &Record) -> Result<(), String> {
    Err("no record was asked for".into())
}

#[test]
fn a_run_depends_on_the_seed_and_its_index_only() {
    let rov = scenario("rov_sweep.toml");
    let spec = rov.sweep.as_ref().expect("sweep");
    let alone = sweep::draw(&rov, spec, 42, 17);
    let table = sweep::run(
        &rov,
        &SweepOptions {
            runs: 18,
            seed: 42,
            shard: Shard {
                index: 17,
                count: 18,
            },
            controllers: vec!["pid-tuned".into()],
            keep_records: false,
        },
        &(),
        &no_records,
    )
    .expect("runs");
    assert_eq!(table.rows.len(), 1);
    assert_eq!(table.rows[0].seed, alone.seed);
    assert_eq!(table.rows[0].parameters, alone.parameters);
    assert_eq!(sweep::draw(&rov, spec, 42, 17), alone);
    assert_ne!(sweep::draw(&rov, spec, 42, 18).seed, alone.seed);
    assert_ne!(sweep::draw(&rov, spec, 43, 17).seed, alone.seed);
}

#[test]
fn draws_stay_in_their_intervals_and_faults_follow_their_probabilities() {
    for file in ["rov_sweep.toml", "usv_sweep.toml"] {
        let scenario = scenario(file);
        let spec = scenario.sweep.as_ref().expect("sweep");
        let draws: Vec<Draw> = (0..20_000)
            .map(|run| sweep::draw(&scenario, spec, 9, run))
            .collect();
        let names = sweep::parameter_names(spec);
        for draw in &draws {
            assert_eq!(draw.parameters.len(), names.len());
            for (name, value) in names.iter().zip(&draw.parameters) {
                let [low, high] = interval_of(&spec.uncertainty, name);
                assert!((low..=high).contains(value), "{file} {name} = {value}");
            }
        }
        // Every parameter spreads over its interval: the sample mean is near the middle
        // (uniform: σ of the mean = width / √(12 n)).
        for (j, name) in names.iter().enumerate() {
            let [low, high] = interval_of(&spec.uncertainty, name);
            let mean = draws.iter().map(|d| d.parameters[j]).sum::<f64>() / draws.len() as f64;
            let sigma = (high - low) / (12.0 * draws.len() as f64).sqrt();
            assert!(
                (mean - (low + high) / 2.0).abs() <= 5.0 * sigma,
                "{file} {name}: mean {mean}"
            );
        }
        let mut none = 0usize;
        for fault in &spec.faults {
            let label = fault.label();
            let hits: Vec<&EventSpec> = draws
                .iter()
                .filter_map(|d| d.fault.as_ref().filter(|(l, _)| *l == label))
                .map(|(_, e)| e)
                .collect();
            // Binomial: within 5 σ of n p.
            let (n, p) = (draws.len() as f64, fault.probability);
            let sigma = (n * p * (1.0 - p)).sqrt();
            assert!(
                (hits.len() as f64 - n * p).abs() <= 5.0 * sigma,
                "{file} {label}: {} of {n}",
                hits.len()
            );
            for event in hits {
                let t = event.time_s();
                let window = fault.event.time();
                assert!((window[0]..=window[1]).contains(&t), "{label} at {t}");
                assert!(
                    scenario
                        .events
                        .iter()
                        .chain([event])
                        .all(|e| e.time_s() >= 0.0)
                );
                check_magnitudes(&fault.event, event);
            }
        }
        none += draws.iter().filter(|d| d.fault.is_none()).count();
        let p_none = 1.0 - spec.faults.iter().map(|f| f.probability).sum::<f64>();
        let (n, sigma) = (
            draws.len() as f64,
            (draws.len() as f64 * p_none * (1.0 - p_none)).sqrt(),
        );
        assert!(
            (none as f64 - n * p_none).abs() <= 5.0 * sigma,
            "{file}: {none} without"
        );
    }
}

/// The interval a named parameter is drawn from.
fn interval_of(uncertainty: &UncertaintySpec, name: &str) -> Interval {
    match uncertainty {
        UncertaintySpec::Rov(r) => match name {
            "mass_scale" => r.mass_scale,
            "inertia_scale" => r.inertia_scale,
            n if n.starts_with("linear_damping_scale") => r.linear_damping_scale,
            n if n.starts_with("quadratic_damping_scale") => r.quadratic_damping_scale,
            n if n.starts_with("added_mass_fraction") => r.added_mass_fraction,
            n if n.starts_with("thruster_gain_scale") => r.thruster_gain_scale,
            other => panic!("unknown parameter {other}"),
        },
        UncertaintySpec::UsvPaper(u) => match name {
            "nomoto_gain_scale" => u.nomoto_gain_scale,
            "nomoto_time_constant_scale" => u.nomoto_time_constant_scale,
            "thruster_gain_scale" => u.thruster_gain_scale,
            "sway_speed_scale" => u.sway_speed_scale,
            other => panic!("unknown parameter {other}"),
        },
        UncertaintySpec::None => panic!("no parameters"),
    }
}

fn inside(interval: Interval, value: f64) -> bool {
    (interval[0]..=interval[1]).contains(&value)
}

/// A drawn event's magnitudes lie in the fault's intervals (its start time is checked by
/// the caller), and it is of the fault's kind.
fn check_magnitudes(fault: &EventSpec<Interval, IndexInterval>, event: &EventSpec) {
    let index = |interval: &IndexInterval, i: &usize| (interval[0]..=interval[1]).contains(i);
    let ok = match (fault, event) {
        (
            EventSpec::ThrusterEfficiency {
                thruster,
                efficiency,
                ..
            },
            EventSpec::ThrusterEfficiency {
                thruster: t,
                efficiency: e,
                ..
            },
        ) => index(thruster, t) && inside(*efficiency, *e),
        (
            EventSpec::ThrusterStuck {
                thruster, force_n, ..
            },
            EventSpec::ThrusterStuck {
                thruster: t,
                force_n: f,
                ..
            },
        ) => index(thruster, t) && inside(*force_n, *f),
        (
            EventSpec::SensorDropout {
                duration_s, frozen, ..
            },
            EventSpec::SensorDropout {
                duration_s: d,
                frozen: f,
                ..
            },
        ) => inside(*duration_s, *d) && frozen == f,
        (
            EventSpec::SensorBias { channel, bias, .. },
            EventSpec::SensorBias {
                channel: c,
                bias: b,
                ..
            },
        ) => index(channel, c) && inside(*bias, *b),
        (EventSpec::SensorNoise { std_dev, .. }, EventSpec::SensorNoise { std_dev: s, .. }) => {
            std_dev.len() == s.len() && std_dev.iter().zip(s).all(|(i, v)| inside(*i, *v))
        }
        (
            EventSpec::Payload {
                mass_kg,
                buoyancy_n,
                position_m,
                ..
            },
            EventSpec::Payload {
                mass_kg: m,
                buoyancy_n: b,
                position_m: p,
                ..
            },
        ) => inside(*mass_kg, *m) && inside(*buoyancy_n, *b) && position_m == p,
        (
            EventSpec::Current {
                speed_mps,
                direction_rad,
                ..
            },
            EventSpec::Current {
                speed_mps: s,
                direction_rad: d,
                ..
            },
        ) => inside(*speed_mps, *s) && inside(*direction_rad, *d),
        (
            EventSpec::SwaySpeed { sway_speed_mps, .. },
            EventSpec::SwaySpeed {
                sway_speed_mps: s, ..
            },
        ) => inside(*sway_speed_mps, *s),
        (EventSpec::Force { force, .. }, EventSpec::Force { force: f, .. }) => {
            force.len() == f.len() && force.iter().zip(f).all(|(i, v)| inside(*i, *v))
        }
        _ => false,
    };
    assert!(ok, "{fault:?} drew {event:?}");
}

#[test]
fn the_drawn_rov_parameters_reach_the_plant() {
    let rov = scenario("rov_sweep.toml");
    let spec = rov.sweep.as_ref().expect("sweep");
    let nominal = RovParams::paper();
    for run in 0..20 {
        let draw = sweep::draw(&rov, spec, 3, run);
        let vehicle = Vehicle::new(&draw.plant, draw.uncertainty.as_ref()).expect("builds");
        let Vehicle::Rov(built) = vehicle else {
            panic!("an ROV")
        };
        let params = built.rov().params();
        let p = &draw.parameters;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(close(
            params.rigid_body_mass[(0, 0)],
            p[0] * nominal.rigid_body_mass[(0, 0)]
        ));
        assert!(close(
            params.rigid_body_mass[(5, 5)],
            p[1] * nominal.rigid_body_mass[(5, 5)]
        ));
        for i in 0..6 {
            assert!(close(
                params.damping.quadratic[i],
                p[8 + i] * nominal.damping.quadratic[i]
            ));
            assert!(close(
                params.added_mass[(i, i)],
                p[14 + i] * nominal.rigid_body_mass[(i, i)]
            ));
        }
        for j in 0..4 {
            assert!(close(params.thruster_gains[j], p[20 + j]));
        }
    }
}

/// The surge speed of the paper USV after `steps` samples of a constant thruster command.
fn surge_after(usv: &mut UsvPaper, command: f64, steps: usize) -> f64 {
    for _ in 0..steps {
        usv.step(0.01, &[0.0, command]).expect("finite");
    }
    let mut y = [0.0; 5];
    usv.output(&mut y);
    y[1]
}

#[test]
fn the_eq81_gain_and_the_usv_thruster_faults_scale_the_surge_response() {
    // Eq. 81 is linear: a gain g scales the response exactly (up to rounding).
    let base = surge_after(
        &mut UsvPaper::new(UsvPaperParams::default()).expect("valid"),
        0.7,
        300,
    );
    let scaled = surge_after(
        &mut UsvPaper::new(UsvPaperParams {
            thruster_gain: 1.3,
            ..UsvPaperParams::default()
        })
        .expect("valid"),
        0.7,
        300,
    );
    assert!(
        (scaled - 1.3 * base).abs() <= 1e-12,
        "{scaled} vs {}",
        1.3 * base
    );
    assert!(
        UsvPaper::new(UsvPaperParams {
            thruster_gain: -1.0,
            ..UsvPaperParams::default()
        })
        .is_err()
    );
    // Through the vehicle: efficiency e scales the limited command, a stuck thruster holds
    // its command whatever the controller asks.
    let usv = scenario("usv_sweep.toml");
    let run_with = |event: Option<EventSpec>, command: f64| {
        let mut vehicle = Vehicle::new(&usv.plant, None).expect("builds");
        if let Some(event) = event {
            vehicle.apply(&event).expect("applies");
        }
        for _ in 0..300 {
            vehicle.step(0.01, &[0.0, command]).expect("steps");
        }
        let mut y = [0.0; 4];
        vehicle.measure(&mut y);
        y[1]
    };
    let full = run_with(None, 0.7);
    let half = run_with(
        Some(EventSpec::ThrusterEfficiency {
            time_s: 0.0,
            thruster: 0,
            efficiency: 0.5,
        }),
        0.7,
    );
    assert!((half - 0.5 * full).abs() <= 1e-12);
    // The command limit of usv_realistic is 2: efficiency acts on the limited command.
    let limited = run_with(
        Some(EventSpec::ThrusterEfficiency {
            time_s: 0.0,
            thruster: 0,
            efficiency: 0.5,
        }),
        5.0,
    );
    assert!((limited - 0.5 * run_with(None, 2.0)).abs() <= 1e-12);
    let stuck = run_with(
        Some(EventSpec::ThrusterStuck {
            time_s: 0.0,
            thruster: 0,
            force_n: 0.3,
        }),
        -2.0,
    );
    assert!((stuck - run_with(None, 0.3)).abs() <= 1e-15);
}

#[test]
fn a_sensor_noise_event_adds_noise_from_its_start_only() {
    let mut rov = scenario("rov_realistic.toml");
    rov.events.push(EventSpec::SensorNoise {
        time_s: 10.0,
        std_dev: vec![0.1, 0.0, 0.2],
    });
    rov.validate().expect("valid");
    let spec = rov.controller("pid-tuned").expect("exists").clone();
    let record = umv_sim::simulate(&rov, &spec, &RunOptions::default()).expect("runs");
    let (mut before, mut after) = (0.0f64, [Vec::new(), Vec::new(), Vec::new()]);
    for k in 0..record.samples() {
        for (c, after) in after.iter_mut().enumerate() {
            let noise = record.measurement[3 * k + c] - record.output[4 * k + c];
            if record.time_s[k] < 10.0 - 1e-9 {
                before = before.max(noise.abs());
            } else {
                after.push(noise);
            }
        }
    }
    assert_eq!(before, 0.0, "no noise before the event");
    let std = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    assert_eq!(std(&after[1]), 0.0);
    // 3000 samples: the sample standard deviation is within 5 % of σ (its σ is ≈ 1.3 %).
    assert!(
        (std(&after[0]) / 0.1 - 1.0).abs() < 0.05,
        "{}",
        std(&after[0])
    );
    assert!(
        (std(&after[2]) / 0.2 - 1.0).abs() < 0.05,
        "{}",
        std(&after[2])
    );
}

#[test]
fn shards_parse_as_i_of_m() {
    assert_eq!(
        "3/10".parse::<Shard>(),
        Ok(Shard {
            index: 3,
            count: 10
        })
    );
    for bad in ["10/10", "0/0", "a/b", "3", "-1/4", ""] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
    let runs: Vec<usize> = Shard { index: 2, count: 3 }.runs(10).collect();
    assert_eq!(runs, [2, 5, 8]);
    assert_eq!(Shard::default().suffix(), "");
}

/// The settling allowances: errors inside them are not checked, errors outside are.
#[test]
fn the_checked_error_skips_the_settling_allowances_only() {
    let rov = scenario("rov_realistic.toml");
    let reference = Reference::new(&rov.reference);
    let mut checked = sweep::CheckedError::new(&reference, 15.0);
    checked.observe_start(&RunShape {
        samples: 4000,
        tracked: 3,
        signal_names: &["x_m", "y_m", "z_m", "psi_rad"],
        command_names: &["X_n", "Y_n", "Z_n"],
        sample_period_s: 0.01,
    });
    let diagnostics = Diagnostics::default();
    for k in 0..4000 {
        let t = k as f64 * 0.01;
        let mut r = [0.0; 3];
        reference.at(t, &mut r);
        // A 3 m error in x just before 15 s, a 0.2 m error in y at 17 s, 4 m in z at 25 s.
        let e = [
            if (14.0..14.99).contains(&t) { 3.0 } else { 0.0 },
            if (17.0..17.01).contains(&t) { 0.2 } else { 0.0 },
            if (25.0..25.01).contains(&t) { 4.0 } else { 0.0 },
        ];
        let y = [r[0] - e[0], r[1] - e[1], r[2] - e[2], 0.0];
        checked.observe_sample(&Sample {
            index: k,
            time_s: t,
            reference: &r,
            output: &y,
            measurement: &y[..3],
            command: &[0.0; 3],
            diagnostics: &diagnostics,
            actuator_saturated: false,
        });
    }
    let checked = checked.worst();
    assert_eq!(checked[0], 0.0, "x: inside the first allowance");
    assert!((checked[1] - 0.2).abs() < 1e-12, "y: outside it");
    assert_eq!(
        checked[2], 0.0,
        "z: inside the allowance after the 20 s step"
    );
}

#[test]
fn a_scenario_without_a_sweep_table_has_no_sweep_spec() {
    let without = scenario("rov_realistic.toml");
    assert!(matches!(
        sweep::spec_of(&without),
        Err(SimError::Scenario(ScenarioError::Invalid { field, .. })) if field == "sweep"
    ));
    let run = sweep::run(
        &without,
        &SweepOptions {
            runs: 1,
            seed: 1,
            shard: Shard::default(),
            controllers: Vec::new(),
            keep_records: false,
        },
        &(),
        &no_records,
    );
    assert!(matches!(run, Err(SimError::Scenario(_))), "{run:?}");
}
