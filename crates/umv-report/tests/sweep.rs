//! Sweep tables: the same seed gives the same CSV; shards merged give the unsharded CSV;
//! merging refuses missing, repeated and foreign shards; the CSV round-trips; the aggregate
//! is what the rows say; the files are written atomically. Tiny sweeps only (a few runs).

use std::path::{Path, PathBuf};

use umv_report::ReportError;
use umv_report::sweep::{aggregate, from_csv, header, markdown, merge, to_csv, write};
use umv_scenario::{EventSpec, NO_FAULT, Scenario};
use umv_sim::sweep::{self, RunRow, Shard, SweepOptions, SweepTable};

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
        keep_records: false,
    };
    let no_records = |_: &RunRow, _: &umv_sim::Record| -> Result<(), String> {
        Err("no record was asked for".into())
    };
    sweep::run(&scenario("rov_sweep.toml"), &options, &(), &no_records).expect("the sweep runs")
}

fn csv(table: &SweepTable) -> Vec<u8> {
    to_csv(table).expect("encodes")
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
            let read = from_csv(&csv(&table), &path).expect("reads back");
            (path, read)
        })
        .collect();
    let merged = merge(shards).expect("merges");
    assert_eq!(csv(&merged), csv(&whole));
    assert_eq!(aggregate(&merged), aggregate(&whole));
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
    let results = |error: Result<SweepTable, ReportError>| match error {
        Err(ReportError::Results { reason, .. }) => reason,
        Err(other) => panic!("expected a results error, got {other}"),
        Ok(_) => panic!("merged"),
    };
    let missing = results(merge(vec![shard(1, 1)]));
    assert!(missing.contains("not 0..4"), "{missing}");
    let repeated = results(merge(vec![shard(0, 1), shard(1, 1), shard(1, 1)]));
    assert!(repeated.contains("not 0..4"), "{repeated}");
    // A shard of another sweep: the error names it, the first shard, and both sweeps.
    match merge(vec![shard(0, 1), shard(1, 2)]) {
        Err(ReportError::Results { path, reason }) => {
            assert_eq!(path, PathBuf::from("s1-2.csv"));
            assert!(
                reason.contains("another sweep") && reason.contains("s0-1.csv"),
                "{reason}"
            );
            assert!(
                reason.contains("seed 2") && reason.contains("seed 1"),
                "{reason}"
            );
        }
        other => panic!("expected a results error, got {other:?}"),
    }
    assert!(merge(Vec::new()).is_err());
}

#[test]
fn the_csv_round_trips_byte_for_byte_and_has_the_promised_columns() {
    let table = tiny(3, 11, Shard::default());
    let bytes = csv(&table);
    let read = from_csv(&bytes, Path::new("runs.csv")).expect("reads back");
    assert_eq!(csv(&read), bytes);
    let header = header(&table);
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
    let garbage = from_csv(b"a,b\n1,2\n", Path::new("x.csv"));
    assert!(matches!(garbage, Err(ReportError::Results { .. })));
    let mut broken = String::from_utf8(bytes).expect("utf-8");
    broken = broken.replacen(",u-model-adaptive,", ",u-model-adaptive,not-a-number-", 1);
    assert!(from_csv(broken.as_bytes(), Path::new("x.csv")).is_err());
}

/// The p-quantile linear between order statistics (Hyndman and Fan's definition 7, as R
/// and NumPy): at rank h = (n − 1) p, x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋+1 − x_⌊h⌋), written out
/// again for the check; a failed run (+∞) above a fractional rank makes it +∞.
fn linear_quantile(mut values: Vec<f64>, p: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    let h = (values.len() - 1) as f64 * p;
    let (low, fraction) = (h.floor() as usize, h - h.floor());
    if fraction == 0.0 {
        values[low]
    } else if values[low + 1].is_infinite() {
        values[low + 1]
    } else {
        values[low] + fraction * (values[low + 1] - values[low])
    }
}

#[test]
fn the_linear_quantile_interpolates_between_order_statistics() {
    // Four runs: the median is the mean of the middle two, the 95th percentile 85 % of the
    // way from the third to the fourth.
    let values = [4.0, 1.0, 3.0, 2.0];
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(umv_report::quantile(&sorted, 0.5), 2.5);
    assert!((umv_report::quantile(&sorted, 0.95) - 3.85).abs() < 1e-12);
    assert_eq!(umv_report::quantile(&sorted, 0.0), 1.0);
    assert_eq!(umv_report::quantile(&sorted, 1.0), 4.0);
    assert!(umv_report::quantile(&[], 0.5).is_nan());
    assert_eq!(
        umv_report::quantile(&[1.0, f64::INFINITY], 0.5),
        f64::INFINITY
    );
    assert_eq!(linear_quantile(values.to_vec(), 0.5), 2.5);
}

#[test]
fn the_aggregate_is_what_the_rows_say() {
    let table = tiny(4, 5, Shard::default());
    let aggregate = aggregate(&table);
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
        assert_eq!(a.mse_p50, linear_quantile(mse.clone(), 0.5));
        assert_eq!(a.mse_p95, linear_quantile(mse.clone(), 0.95));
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
    let md = markdown(&table);
    assert!(
        md.contains("| u-model-adaptive |") && md.contains("| none |"),
        "{md}"
    );
}

#[test]
fn the_sweep_writes_its_files_atomically_into_the_folder() {
    let out = tempfile::tempdir().expect("temporary folder");
    let table = tiny(2, 1, Shard { index: 1, count: 2 });
    let written = write(&table, "rov_sweep", out.path(), "-shard-1-of-2").expect("writes");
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
