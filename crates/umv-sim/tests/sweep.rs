//! Monte Carlo sweeps: the draws are a function of (seed, run) only and follow the spec's
//! intervals and probabilities; the same seed gives the same CSV; shards merged give the
//! unsharded CSV; the CSV round-trips; the aggregate is what the rows say; the new fault
//! paths (USV thruster, sensor noise) act as documented. Tiny sweeps only (a few runs).

use std::path::{Path, PathBuf};

use umv_plant::{Plant, RovParams, UsvPaper, UsvPaperParams};
use umv_sim::scenario::EventSpec;
use umv_sim::sweep::{
    self, Draw, FaultEvent, NO_FAULT, RunRow, Shard, SweepOptions, SweepTable, UncertaintySpec,
};
use umv_sim::vehicle::Vehicle;
use umv_sim::{RunOptions, Scenario, SimError};

fn scenario(file: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    Scenario::from_file(&path).unwrap_or_else(|err| panic!("{err}"))
}

/// A tiny sweep of the ROV: a batch-initialised adaptive U-model, a tuned baseline and the
/// paper's U-model (which fails the criterion), over `runs` runs.
fn tiny(runs: usize, seed: u64, shard: Shard) -> SweepTable {
    let options = SweepOptions {
        runs,
        seed,
        shard,
        controllers: ["u-model-adaptive", "pid-tuned", "u-model-paper"]
            .map(String::from)
            .to_vec(),
        records: None,
    };
    sweep::run(&scenario("rov_sweep.toml"), &options, &|| {}).expect("the sweep runs")
}

fn csv(table: &SweepTable) -> Vec<u8> {
    table.to_csv().expect("encodes")
}

#[test]
fn the_same_seed_gives_the_same_csv_and_another_seed_another() {
    let first = csv(&tiny(4, 7, Shard::default()));
    let again = csv(&tiny(4, 7, Shard::default()));
    assert_eq!(first, again, "same seed, same bytes");
    let other = csv(&tiny(4, 8, Shard::default()));
    assert_ne!(first, other, "another seed draws other plants");
    // 3 controllers × 4 runs, one header line.
    let text = String::from_utf8(first).expect("utf-8");
    assert_eq!(text.lines().count(), 1 + 12);
}

#[test]
fn merged_shards_give_the_unsharded_csv() {
    let whole = tiny(5, 3, Shard::default());
    let shards: Vec<(PathBuf, SweepTable)> = (0..3)
        .rev()
        .map(|index| {
            let shard = Shard { index, count: 3 };
            let table = tiny(5, 3, shard);
            let runs: Vec<usize> = table.rows.iter().map(|r| r.run).collect();
            assert!(
                runs.iter().all(|run| run % 3 == index),
                "shard {index}: {runs:?}"
            );
            // Through the CSV, as a batch job hands them over.
            let path = PathBuf::from(format!("runs{}.csv", shard.suffix()));
            let read = SweepTable::from_csv(&csv(&table), &path).expect("reads back");
            (path, read)
        })
        .collect();
    let merged = SweepTable::merge(shards).expect("merges");
    assert_eq!(csv(&merged), csv(&whole));
    assert_eq!(merged.aggregate(), whole.aggregate());
}

#[test]
fn merge_refuses_missing_repeated_and_foreign_shards() {
    let shard = |index, seed| {
        let shard = Shard { index, count: 2 };
        (
            PathBuf::from(format!("s{index}-{seed}.csv")),
            tiny(4, seed, shard),
        )
    };
    let results = |error: Result<SweepTable, SimError>| match error {
        Err(SimError::Results { reason, .. }) => reason,
        Err(other) => panic!("expected a results error, got {other}"),
        Ok(_) => panic!("merged"),
    };
    let missing = results(SweepTable::merge(vec![shard(1, 1)]));
    assert!(missing.contains("not 0..n"), "{missing}");
    let repeated = results(SweepTable::merge(vec![
        shard(0, 1),
        shard(1, 1),
        shard(1, 1),
    ]));
    assert!(repeated.contains("not 0..n"), "{repeated}");
    let foreign = results(SweepTable::merge(vec![shard(0, 1), shard(1, 2)]));
    assert!(foreign.contains("different sweeps"), "{foreign}");
    assert!(SweepTable::merge(Vec::new()).is_err());
}

#[test]
fn the_csv_round_trips_byte_for_byte_and_has_the_promised_columns() {
    let table = tiny(3, 11, Shard::default());
    let bytes = csv(&table);
    let read = SweepTable::from_csv(&bytes, Path::new("runs.csv")).expect("reads back");
    assert_eq!(csv(&read), bytes);
    let header = table.header();
    for column in [
        "run",
        "seed",
        "controller",
        "mass_scale",
        "linear_damping_scale_w",
        "added_mass_fraction_r",
        "thruster_gain_scale_4",
        "fault",
        "fault_time_s",
        "fault_event",
        "completed",
        "success",
        "bound_ratio",
        "table_mse",
        "mse_x_m",
        "max_abs_error_z_m",
        "checked_abs_error_y_m",
        "saturated_samples",
        "saturation_time_s",
        "held_samples",
    ] {
        assert!(header.iter().any(|h| h == column), "no column {column}");
    }
    // A drawn fault is stored as the event that ran, and parses back.
    for row in &read.rows {
        if row.fault == NO_FAULT {
            assert!(row.fault_event.is_empty() && row.fault_time_s.is_nan());
        } else {
            let event: EventSpec = serde_json::from_str(&row.fault_event).expect("event JSON");
            assert_eq!(event.time_s(), row.fault_time_s);
        }
    }
    let garbage = SweepTable::from_csv(b"a,b\n1,2\n", Path::new("x.csv"));
    assert!(matches!(garbage, Err(SimError::Results { .. })));
    let mut broken = String::from_utf8(bytes).expect("utf-8");
    broken = broken.replacen(",u-model-adaptive,", ",u-model-adaptive,not-a-number-", 1);
    assert!(SweepTable::from_csv(broken.as_bytes(), Path::new("x.csv")).is_err());
}

/// The nearest-rank quantile, written out again for the check.
fn nearest_rank(mut values: Vec<f64>, p: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    let rank = ((p * values.len() as f64).ceil() as usize).max(1);
    values[rank - 1]
}

#[test]
fn the_aggregate_is_what_the_rows_say() {
    let table = tiny(4, 5, Shard::default());
    let aggregate = table.aggregate();
    assert_eq!(aggregate.len(), 3);
    for a in &aggregate {
        let rows: Vec<&RunRow> = table
            .rows
            .iter()
            .filter(|r| r.controller == a.controller)
            .collect();
        assert_eq!(a.runs, 4);
        assert_eq!(a.successes, rows.iter().filter(|r| r.success).count());
        assert_eq!(a.completed, rows.iter().filter(|r| r.completed).count());
        let mse: Vec<f64> = rows
            .iter()
            .map(|r| {
                if r.completed {
                    r.table_mse
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        assert_eq!(a.mse_p50, nearest_rank(mse.clone(), 0.5));
        assert_eq!(a.mse_p95, nearest_rank(mse.clone(), 0.95));
        assert_eq!(
            a.mse_max,
            mse.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        );
        for c in 0..3 {
            let worst = rows
                .iter()
                .map(|r| r.checked_abs_error[c])
                .fold(0.0, f64::max);
            assert_eq!(a.checked_error_max[c], worst);
        }
        for row in rows {
            // Success is exactly the stated criterion.
            let bounds = [0.5, 0.5, 0.5];
            let within = row
                .checked_abs_error
                .iter()
                .zip(bounds)
                .all(|(e, b)| *e <= b);
            assert_eq!(row.success, row.completed && within, "{row:?}");
            assert!(
                row.checked_abs_error
                    .iter()
                    .zip(&row.max_abs_error)
                    .all(|(c, m)| c <= m)
            );
        }
    }
    // The paper's U-model never meets a 0.5 m bound on this vehicle (docs/REPRODUCTION.md).
    let paper = aggregate.iter().find(|a| a.controller == "u-model-paper");
    assert_eq!(paper.map(|a| a.successes), Some(0));
    let md = sweep::markdown(&table);
    assert!(
        md.contains("| u-model-adaptive |") && md.contains("| none |"),
        "{md}"
    );
}

#[test]
fn the_sweep_writes_its_files_atomically_into_the_folder() {
    let out = tempfile::tempdir().expect("temporary folder");
    let table = tiny(2, 1, Shard { index: 1, count: 2 });
    let written = sweep::write(&table, "rov_sweep", out.path(), "-shard-1-of-2").expect("writes");
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "runs-shard-1-of-2.csv",
            "aggregate-shard-1-of-2.json",
            "aggregate-shard-1-of-2.md",
            "mse-shard-1-of-2.svg",
            "bound-shard-1-of-2.svg"
        ]
    );
    // Nothing else is left in the folder (no temporary files).
    assert_eq!(std::fs::read_dir(out.path()).expect("folder").count(), 5);
    let aggregate: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&written[1]).expect("aggregate exists"))
            .expect("JSON");
    assert_eq!(aggregate.as_array().map(Vec::len), Some(3));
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
            records: None,
        },
        &|| {},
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
                assert!(
                    (fault.time_s[0]..=fault.time_s[1]).contains(&t),
                    "{label} at {t}"
                );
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
fn interval_of(uncertainty: &UncertaintySpec, name: &str) -> [f64; 2] {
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

fn inside(interval: [f64; 2], value: f64) -> bool {
    (interval[0]..=interval[1]).contains(&value)
}

/// A drawn event's magnitudes lie in the fault's intervals.
fn check_magnitudes(fault: &FaultEvent, event: &EventSpec) {
    let ok = match (fault, event) {
        (
            FaultEvent::ThrusterEfficiency {
                thruster,
                efficiency,
            },
            EventSpec::ThrusterEfficiency {
                thruster: t,
                efficiency: e,
                ..
            },
        ) => (thruster[0]..=thruster[1]).contains(t) && inside(*efficiency, *e),
        (
            FaultEvent::ThrusterStuck { thruster, force_n },
            EventSpec::ThrusterStuck {
                thruster: t,
                force_n: f,
                ..
            },
        ) => (thruster[0]..=thruster[1]).contains(t) && inside(*force_n, *f),
        (
            FaultEvent::SensorDropout { duration_s, frozen },
            EventSpec::SensorDropout {
                duration_s: d,
                frozen: f,
                ..
            },
        ) => inside(*duration_s, *d) && frozen == f,
        (
            FaultEvent::SensorBias { channel, bias },
            EventSpec::SensorBias {
                channel: c,
                bias: b,
                ..
            },
        ) => (channel[0]..=channel[1]).contains(c) && inside(*bias, *b),
        (FaultEvent::SensorNoise { std_dev }, EventSpec::SensorNoise { std_dev: s, .. }) => {
            std_dev.len() == s.len() && std_dev.iter().zip(s).all(|(i, v)| inside(*i, *v))
        }
        (
            FaultEvent::Payload {
                mass_kg,
                buoyancy_n,
                ..
            },
            EventSpec::Payload(change),
        ) => inside(*mass_kg, change.mass_kg) && inside(*buoyancy_n, change.buoyancy_n),
        (
            FaultEvent::Current {
                speed_mps,
                direction_rad,
            },
            EventSpec::Current {
                speed_mps: s,
                direction_rad: d,
                ..
            },
        ) => inside(*speed_mps, *s) && inside(*direction_rad, *d),
        (
            FaultEvent::SwaySpeed { sway_speed_mps },
            EventSpec::SwaySpeed {
                sway_speed_mps: s, ..
            },
        ) => inside(*sway_speed_mps, *s),
        (FaultEvent::Force { force }, EventSpec::Force { force: f, .. }) => {
            force.iter().zip(f).all(|(i, v)| inside(*i, *v))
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
    rov.validate("inline").expect("valid");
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
    let reference = umv_sim::reference::Reference::new(&rov.reference);
    let names: &'static [&'static str] = &["x_m", "y_m", "z_m", "psi_rad"];
    let mut record = umv_sim::Record::with_capacity(4000, 3, names, &["X_n", "Y_n", "Z_n"]);
    for k in 0..4000 {
        let t = k as f64 * 0.01;
        let mut r = [0.0; 3];
        reference.at(t, &mut r);
        record.time_s.push(t);
        record.reference.extend_from_slice(&r);
        // A 3 m error in x just before 15 s, a 0.2 m error in y at 17 s, 4 m in z at 25 s.
        let e = [
            if (14.0..14.99).contains(&t) { 3.0 } else { 0.0 },
            if (17.0..17.01).contains(&t) { 0.2 } else { 0.0 },
            if (25.0..25.01).contains(&t) { 4.0 } else { 0.0 },
        ];
        record
            .output
            .extend_from_slice(&[r[0] - e[0], r[1] - e[1], r[2] - e[2], 0.0]);
    }
    let checked = sweep::checked_abs_error(&record, &reference, 15.0);
    assert_eq!(checked[0], 0.0, "x: inside the first allowance");
    assert!((checked[1] - 0.2).abs() < 1e-12, "y: outside it");
    assert_eq!(
        checked[2], 0.0,
        "z: inside the allowance after the 20 s step"
    );
}

#[test]
fn sweep_scenarios_carry_their_base_scenarios_unchanged() {
    for (sweep_file, base_file) in [
        ("rov_sweep.toml", "rov_realistic.toml"),
        ("usv_sweep.toml", "usv_realistic.toml"),
    ] {
        let mut swept = scenario(sweep_file);
        let base = scenario(base_file);
        assert!(swept.sweep.is_some() && base.sweep.is_none());
        let extras: Vec<String> = swept
            .controllers
            .iter()
            .map(|c| c.name().to_string())
            .filter(|name| base.controller(name).is_err())
            .collect();
        assert_eq!(
            extras,
            ["u-model-adaptive-mu0.3", "u-model-adaptive-kappa0.9"],
            "{sweep_file}"
        );
        // The variants differ from u-model-adaptive in the learning rate only.
        let reference = base.controller("u-model-adaptive").expect("exists");
        for extra in &extras {
            let mut variant = swept.controller(extra).expect("exists").clone();
            let (
                umv_sim::ControllerSpec::Umodel(variant_spec),
                umv_sim::ControllerSpec::Umodel(reference_spec),
            ) = (&mut variant, reference)
            else {
                panic!("U-models")
            };
            variant_spec.name = reference_spec.name.clone();
            variant_spec.adaptation.learning_rate = reference_spec.adaptation.learning_rate;
            assert_eq!(&variant, reference, "{extra}");
        }
        swept
            .controllers
            .retain(|c| !extras.iter().any(|e| e == c.name()));
        swept.name = base.name.clone();
        swept.description = base.description.clone();
        swept.sweep = None;
        assert_eq!(swept, base, "{sweep_file} has drifted from {base_file}");
    }
}

#[test]
fn invalid_sweep_tables_name_the_field() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/rov_sweep.toml"),
    )
    .expect("readable");
    let cases: [(&str, &str, &str); 8] = [
        (
            "error_bound = [0.5, 0.5, 0.5]",
            "error_bound = [0.5, 0.5]",
            "sweep.success.error_bound",
        ),
        (
            "settling_allowance_s = 15.0",
            "settling_allowance_s = -1.0",
            "sweep.success.settling_allowance_s",
        ),
        (
            "mass_scale = [0.7, 1.3]",
            "mass_scale = [0.0, 1.3]",
            "sweep.uncertainty.mass_scale",
        ),
        (
            "inertia_scale = [0.7, 1.3]",
            "inertia_scale = [1.3, 0.7]",
            "sweep.uncertainty.inertia_scale",
        ),
        (
            "label = \"thruster_dead\"\nprobability = 0.1",
            "label = \"thruster_dead\"\nprobability = 1.1",
            "sweep.faults[0].probability",
        ),
        (
            "thruster = [0, 3], efficiency = [0.0, 0.0]",
            "thruster = [0, 4], efficiency = [0.0, 0.0]",
            "sweep.faults[0].event",
        ),
        (
            "label = \"payload\"",
            "label = \"current\"",
            "sweep.faults[8].label",
        ),
        (
            "kind = \"rov\"\nmass_scale",
            "kind = \"usv_paper\"\nmass_scale",
            "sweep.uncertainty",
        ),
    ];
    for (old, new, field) in cases {
        assert!(text.contains(old), "{old}");
        let bad = text.replacen(old, new, 1);
        match Scenario::from_toml(&bad, "bad.toml") {
            Err(SimError::Scenario { field: got, .. }) => {
                assert!(
                    got.starts_with(field),
                    "{new}: field `{got}`, expected `{field}`"
                );
            }
            other => panic!("{new}: {other:?}"),
        }
    }
    let heavy = text.replace("probability = 0.1\n", "probability = 0.2\n");
    match Scenario::from_toml(&heavy, "bad.toml") {
        Err(SimError::Scenario { field, .. }) => assert_eq!(field, "sweep.faults"),
        other => panic!("{other:?}"),
    }
    let without = scenario("rov_realistic.toml");
    assert!(matches!(
        sweep::spec_of(&without),
        Err(SimError::Scenario { field, .. }) if field == "sweep"
    ));
}
