//! Identification logs: what `umv run --log-csv` writes reads back, and each malformed log
//! is refused naming its line and column.

use std::path::Path;

use umv_report::ReportError;
use umv_report::log::{SPACING_TOLERANCE, log_csv, read_log};
use umv_scenario::LogColumns;
use umv_sim::Record;

fn columns() -> LogColumns {
    LogColumns {
        time: "t_s".into(),
        commands: vec!["u".into()],
        outputs: vec!["y1".into(), "y2".into()],
    }
}

/// A log with a header and `rows` rows at h = 0.1 s, u = k, y1 = 2k, y2 = −k.
fn good_log(rows: usize) -> String {
    let mut text = String::from("t_s,y2,u,y1,extra\n");
    for k in 0..rows {
        let k = k as f64;
        text.push_str(&format!("{},{},{},{},x\n", k * 0.1, -k, k, 2.0 * k));
    }
    text
}

/// Replaces line `line` (1-based) of `text`.
fn with_line(text: &str, line: usize, replacement: &str) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == line { replacement } else { l })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The message of the refusal of `text`, checked to name line `line` and `column`.
fn refused(text: &str, line: u64, column: Option<&str>) -> String {
    let err = read_log(text.as_bytes(), Path::new("log.csv"), &columns()).expect_err("refused");
    let ReportError::Log {
        line: at,
        column: named,
        ..
    } = &err
    else {
        panic!("not a log error: {err:?}");
    };
    let message = err.to_string();
    assert_eq!((*at, named.as_deref()), (line, column), "{message}");
    let prefix = match column {
        Some(column) => format!("log.csv:{line}: column `{column}`: "),
        None => format!("log.csv:{line}: "),
    };
    assert!(message.starts_with(&prefix), "{message}");
    message
}

#[test]
fn a_good_log_is_read_in_the_columns_order() {
    let log = read_log(good_log(5).as_bytes(), Path::new("log.csv"), &columns()).expect("valid");
    assert_eq!(log.rows(), 5);
    assert!((log.sample_period_s - 0.1).abs() < 1e-12);
    assert_eq!(log.commands, [0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(log.outputs[6..8], [6.0, -3.0]);
}

#[test]
fn what_run_writes_reads_back_exactly() {
    let (t, n, r) = (7, 2, 2);
    let record = Record {
        tracked: r,
        measured: 3,
        commands: n,
        signal_names: &["psi_rad", "u_mps", "x_m"],
        command_names: &["rudder_rad", "thruster_cmd"],
        time_s: (0..t).map(|k| k as f64 * 0.01).collect(),
        measurement: (0..t * r).map(|i| (i as f64).sin() / 3.0).collect(),
        command: (0..t * n).map(|i| (i as f64).cos() * 1e-7).collect(),
        ..Record::default()
    };
    let bytes = log_csv(&record).expect("encoded");
    let text = String::from_utf8(bytes.clone()).expect("UTF-8");
    assert!(
        text.starts_with("t_s,rudder_rad,thruster_cmd,psi_rad,u_mps\n"),
        "{text}"
    );
    let columns = LogColumns {
        time: "t_s".into(),
        commands: vec!["rudder_rad".into(), "thruster_cmd".into()],
        outputs: vec!["psi_rad".into(), "u_mps".into()],
    };
    let log = read_log(&bytes, Path::new("run.csv"), &columns).expect("valid");
    assert_eq!(log.time_s, record.time_s);
    assert_eq!(log.commands, record.command);
    assert_eq!(log.outputs, record.measurement);
}

#[test]
fn a_missing_or_repeated_column_is_named_on_the_header_line() {
    let text = good_log(4).replace("y1", "why");
    let message = refused(&text, 1, Some("y1"));
    assert!(
        message.contains("not in the header (it has: t_s, y2, u, why, extra)"),
        "{message}"
    );
    let text = good_log(4).replace("extra", "u");
    let message = refused(&text, 1, Some("u"));
    assert!(message.contains("named twice"), "{message}");
}

#[test]
fn a_nan_an_empty_or_a_non_numeric_value_is_named_by_line_and_column() {
    let text = with_line(&good_log(6), 4, "0.2,-2,NaN,4,x");
    assert!(refused(&text, 4, Some("u")).contains("`NaN` is not finite"));
    let text = with_line(&good_log(6), 5, "0.3,-3,3,inf,x");
    assert!(refused(&text, 5, Some("y1")).contains("`inf` is not finite"));
    let text = with_line(&good_log(6), 3, "0.1,,1,2,x");
    assert!(refused(&text, 3, Some("y2")).contains("empty"));
    let text = with_line(&good_log(6), 6, "0.4,-4,four,8,x");
    assert!(refused(&text, 6, Some("u")).contains("`four` is not a number"));
}

#[test]
fn a_short_row_names_the_first_column_it_lacks_and_a_long_row_its_line() {
    let text = with_line(&good_log(6), 5, "0.3,-3,3");
    let message = refused(&text, 5, Some("y1"));
    assert!(message.contains("3 fields, the header has 5"), "{message}");
    // Only the unread `extra` is missing: still refused, the row is not the header's.
    let text = with_line(&good_log(6), 3, "0.1,-1,1,2");
    assert!(refused(&text, 3, None).contains("4 fields, the header has 5"));
    let text = with_line(&good_log(6), 4, "0.2,-2,2,4,x,y");
    assert!(refused(&text, 4, None).contains("6 fields, the header has 5"));
}

#[test]
fn time_that_does_not_increase_is_refused() {
    let text = with_line(&good_log(6), 5, "0.1,-3,3,6,x");
    let message = refused(&text, 5, Some("t_s"));
    assert!(
        message.contains("time 0.1 s does not increase (the row before has 0.2 s)"),
        "{message}"
    );
    let text = with_line(&good_log(6), 3, "0,-1,1,2,x");
    assert!(refused(&text, 3, Some("t_s")).contains("does not increase"));
}

#[test]
fn a_gap_is_refused_as_missing_rows() {
    // Line 5 (t = 0.3) removed: line 5 now holds t = 0.4, two periods after 0.2.
    let text: String = good_log(8)
        .lines()
        .enumerate()
        .filter(|(i, _)| *i != 4)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    let message = refused(&text, 5, Some("t_s"));
    assert!(
        message.contains("a gap") && message.contains("2.0 sample periods"),
        "{message}"
    );
}

#[test]
fn unequal_spacing_beyond_the_tolerance_is_refused_and_within_it_accepted() {
    let h = 0.1;
    let beyond = 0.3 + 2.0 * SPACING_TOLERANCE * h;
    let text = with_line(&good_log(8), 5, &format!("{beyond},-3,3,6,x"));
    let message = refused(&text, 5, Some("t_s"));
    assert!(
        message.contains("not the sample period h = 0.1"),
        "{message}"
    );
    assert!(message.contains("tolerance of 1 %"), "{message}");
    let within = 0.3 + 0.5 * SPACING_TOLERANCE * h;
    let text = with_line(&good_log(8), 5, &format!("{within},-3,3,6,x"));
    let log = read_log(text.as_bytes(), Path::new("log.csv"), &columns()).expect("within");
    assert_eq!(log.rows(), 8);
}

#[test]
fn a_log_of_fewer_than_two_rows_is_refused() {
    assert!(refused(&good_log(1), 2, None).contains("1 rows: a log needs at least two"));
    assert!(refused(&good_log(0), 1, None).contains("0 rows"));
}
