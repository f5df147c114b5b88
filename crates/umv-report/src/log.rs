//! Logs for identification: time, commands and measured outputs as CSV with a header naming
//! every column, written by `umv run --log-csv` and read back, validated row by row, by
//! `umv identify`.
//!
//! A log is refused, never repaired: a row that cannot be read or has not as many fields as
//! the header, a value that is not a
//! finite number, a time that does not increase, a gap (missing rows) or a spacing that
//! differs from the sample period h by more than [`SPACING_TOLERANCE`] of h. The error
//! names the file, the 1-based line and the column. h is the median spacing of the log's
//! times, so one odd row is named as such rather than every row after it.

use std::path::Path;

use umv_scenario::LogColumns;
use umv_sim::Record;

use crate::ReportError;

/// Largest accepted relative difference |Δt − h| / h between a row's spacing Δt and the
/// log's sample period h (1 %): the horizon and lags of a U-model are counted in samples,
/// so an irregularly sampled log is refused rather than resampled.
pub const SPACING_TOLERANCE: f64 = 0.01;

/// A validated log: T rows of time, commands and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    /// The sample period h, s: the median spacing of the times.
    pub sample_period_s: f64,
    /// t_k, s (T entries).
    pub time_s: Vec<f64>,
    /// u_k row after row (T × n), in the order of [`LogColumns::commands`].
    pub commands: Vec<f64>,
    /// y_k row after row (T × r), in the order of [`LogColumns::outputs`].
    pub outputs: Vec<f64>,
}

impl Log {
    /// Number of rows T.
    pub fn rows(&self) -> usize {
        self.time_s.len()
    }
}

/// The identification log of a run: `t_s`, the commands and the tracked measurements the
/// controller was given (noise and sensor faults included), one row per sample, the header
/// naming the plant's commands and signals.
///
/// # Errors
///
/// [`ReportError::Output`] if the CSV cannot be encoded.
pub fn log_csv(record: &Record) -> Result<Vec<u8>, ReportError> {
    let encode = |reason: String| ReportError::Output {
        path: "<csv>".into(),
        reason,
    };
    let (r, n) = (record.tracked, record.commands);
    let mut writer = csv::Writer::from_writer(Vec::new());
    let header = std::iter::once("t_s")
        .chain(record.command_names.iter().copied())
        .chain(record.signal_names[..r].iter().copied());
    writer
        .write_record(header)
        .map_err(|err| encode(err.to_string()))?;
    for k in 0..record.samples() {
        let row = std::iter::once(record.time_s[k])
            .chain(record.command[k * n..(k + 1) * n].iter().copied())
            .chain(record.measurement[k * r..(k + 1) * r].iter().copied())
            .map(|value| value.to_string());
        writer
            .write_record(row)
            .map_err(|err| encode(err.to_string()))?;
    }
    writer.into_inner().map_err(|err| encode(err.to_string()))
}

/// Reads the `columns` of the CSV log `bytes` (from `path`, which errors name) and
/// validates it: every named column in the header (others are ignored), every row complete
/// with finite numbers, at least two rows, times increasing at a constant spacing.
///
/// # Errors
///
/// [`ReportError::Log`] naming the line (1-based, the header is line 1) and the column.
pub fn read_log(bytes: &[u8], path: &Path, columns: &LogColumns) -> Result<Log, ReportError> {
    let refuse = |line: u64, column: Option<&str>, reason: String| ReportError::Log {
        path: path.to_path_buf(),
        line,
        column: column.map(String::from),
        reason,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(bytes);
    let header = reader
        .headers()
        .map_err(|err| refuse(1, None, err.to_string()))?
        .clone();
    let names: Vec<&str> = columns.names().collect();
    let mut indices = Vec::with_capacity(names.len());
    for name in &names {
        let mut found = header.iter().enumerate().filter(|(_, h)| h == name);
        match (found.next(), found.next()) {
            (Some((index, _)), None) => indices.push(index),
            (Some(_), Some(_)) => {
                return Err(refuse(1, Some(name), "named twice in the header".into()));
            }
            (None, _) => {
                let has = header.iter().collect::<Vec<_>>().join(", ");
                return Err(refuse(
                    1,
                    Some(name),
                    format!("not in the header (it has: {has})"),
                ));
            }
        }
    }
    let n = columns.commands.len();
    let mut log = Log {
        sample_period_s: f64::NAN,
        time_s: Vec::new(),
        commands: Vec::new(),
        outputs: Vec::new(),
    };
    let mut lines = Vec::new();
    for row in reader.records() {
        let row = row.map_err(|err| {
            let line = err.position().map_or(0, csv::Position::line);
            refuse(line, None, err.to_string())
        })?;
        let line = row.position().map_or(0, csv::Position::line);
        if row.len() != header.len() {
            // A short row names the first named column it lacks; a long one, none.
            let missing = indices
                .iter()
                .zip(&names)
                .find(|(index, _)| **index >= row.len())
                .map(|(_, name)| *name);
            let reason = format!("{} fields, the header has {}", row.len(), header.len());
            return Err(refuse(line, missing, reason));
        }
        for (slot, (&index, name)) in indices.iter().zip(&names).enumerate() {
            let text = row.get(index).unwrap_or("");
            let value = match text.parse::<f64>() {
                Ok(value) if value.is_finite() => value,
                Ok(_) => return Err(refuse(line, Some(name), format!("`{text}` is not finite"))),
                Err(_) if text.is_empty() => {
                    return Err(refuse(line, Some(name), "empty".into()));
                }
                Err(_) => {
                    return Err(refuse(
                        line,
                        Some(name),
                        format!("`{text}` is not a number"),
                    ));
                }
            };
            match slot {
                0 => log.time_s.push(value),
                s if s <= n => log.commands.push(value),
                _ => log.outputs.push(value),
            }
        }
        lines.push(line);
    }
    if log.rows() < 2 {
        return Err(refuse(
            lines.last().map_or(1, |line| *line),
            None,
            format!("{} rows: a log needs at least two", log.rows()),
        ));
    }
    log.sample_period_s = check_spacing(&log.time_s, &lines, |line, reason| {
        refuse(line, Some(&columns.time), reason)
    })?;
    Ok(log)
}

/// The median spacing h of `times` (at least two, finite), after checking that every
/// spacing is h within [`SPACING_TOLERANCE`]; `refuse(line, reason)` builds the error of the
/// first row that is not.
fn check_spacing(
    times: &[f64],
    lines: &[u64],
    refuse: impl Fn(u64, String) -> ReportError,
) -> Result<f64, ReportError> {
    let spacings: Vec<f64> = times.windows(2).map(|pair| pair[1] - pair[0]).collect();
    let mut sorted = spacings.clone();
    sorted.sort_by(f64::total_cmp);
    let h = sorted[sorted.len() / 2];
    for (k, &dt) in spacings.iter().enumerate() {
        let line = lines[k + 1];
        let (before, now) = (seconds(times[k]), seconds(times[k + 1]));
        if dt <= 0.0 {
            return Err(refuse(
                line,
                format!("time {now} s does not increase (the row before has {before} s)"),
            ));
        }
        if h <= 0.0 {
            // More than half the spacings are not positive: the first one is refused above.
            continue;
        }
        if (dt - h).abs() <= SPACING_TOLERANCE * h {
            continue;
        }
        let reason = if dt > 1.5 * h {
            format!(
                "a gap: time {now} s follows {before} s, {:.1} sample periods of h = {} s \
                 (rows missing?); the log must be sampled at one constant period",
                dt / h,
                seconds(h)
            )
        } else {
            format!(
                "time {now} s follows {before} s: a spacing of {} s, not the sample period \
                 h = {} s (the median spacing) within the tolerance of {} %",
                seconds(dt),
                seconds(h),
                SPACING_TOLERANCE * 100.0
            )
        };
        return Err(refuse(line, reason));
    }
    Ok(h)
}

/// A time in seconds for messages, to the nanosecond: `0.3`, not `0.30000000000000004`.
pub fn seconds(value: f64) -> String {
    format!("{}", (value * 1e9).round() / 1e9)
}
