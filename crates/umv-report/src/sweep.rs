//! A sweep's results as files: the rows as CSV (written and read back byte for byte),
//! shard merging, the aggregate per controller and per fault, its Markdown tables and box
//! plots.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;
use umv_scenario::NO_FAULT;
use umv_sim::sweep::{RunRow, SweepTable};

use crate::ReportError;
use crate::format::format_mse;
use crate::quantile::quantile;

/// The leading columns of a sweep CSV, before the parameters.
const LEADING: [&str; 6] = [
    "scenario",
    "sweep_seed",
    "sweep_runs",
    "run",
    "seed",
    "controller",
];
/// The columns between the parameters and the per-channel metrics.
const MIDDLE: [&str; 7] = [
    "fault",
    "fault_time_s",
    "fault_event",
    "completed",
    "success",
    "bound_ratio",
    "table_mse",
];
/// The per-channel metric prefixes, in CSV order.
const PER_CHANNEL: [&str; 3] = ["mse_", "max_abs_error_", "checked_abs_error_"];
/// The trailing columns.
const TRAILING: [&str; 4] = [
    "saturated_samples",
    "saturation_time_s",
    "held_samples",
    "failure",
];

fn flag(value: bool) -> String {
    u8::from(value).to_string()
}

/// The CSV header of `table`.
pub fn header(table: &SweepTable) -> Vec<String> {
    let mut header: Vec<String> = LEADING.map(String::from).to_vec();
    header.extend(table.parameter_names.iter().cloned());
    header.extend(MIDDLE.map(String::from));
    for prefix in PER_CHANNEL {
        header.extend(table.channel_names.iter().map(|c| format!("{prefix}{c}")));
    }
    header.extend(TRAILING.map(String::from));
    header
}

/// The rows as CSV (numbers in Rust's shortest round-trip form, flags as 0/1), so that
/// reading and writing again reproduces the bytes.
///
/// # Errors
///
/// [`ReportError::Output`] if the CSV cannot be encoded.
pub fn to_csv(table: &SweepTable) -> Result<Vec<u8>, ReportError> {
    let encode = |err: csv::Error| ReportError::Output {
        path: "<csv>".into(),
        reason: err.to_string(),
    };
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(header(table)).map_err(encode)?;
    let mut record: Vec<String> = Vec::new();
    for row in &table.rows {
        record.clear();
        record.extend([
            row.scenario.clone(),
            row.sweep_seed.to_string(),
            row.sweep_runs.to_string(),
            row.run.to_string(),
            row.seed.to_string(),
            row.controller.clone(),
        ]);
        record.extend(row.parameters.iter().map(f64::to_string));
        record.extend([
            row.fault.clone(),
            row.fault_time_s.to_string(),
            row.fault_event.clone(),
            flag(row.completed),
            flag(row.success),
            row.bound_ratio.to_string(),
            row.table_mse.to_string(),
        ]);
        for values in [&row.channel_mse, &row.max_abs_error, &row.checked_abs_error] {
            record.extend(values.iter().map(f64::to_string));
        }
        record.extend([
            row.saturated_samples.to_string(),
            row.saturation_time_s.to_string(),
            row.held_samples.to_string(),
            row.failure.clone(),
        ]);
        writer.write_record(&record).map_err(encode)?;
    }
    writer.into_inner().map_err(|err| ReportError::Output {
        path: "<csv>".into(),
        reason: err.to_string(),
    })
}

/// Reads a CSV written by [`to_csv`]; `path` names it in errors.
///
/// # Errors
///
/// [`ReportError::Results`] for a header or a field that does not parse.
pub fn from_csv(bytes: &[u8], path: &Path) -> Result<SweepTable, ReportError> {
    let bad = |reason: String| ReportError::Results {
        path: path.to_path_buf(),
        reason,
    };
    let mut reader = csv::Reader::from_reader(bytes);
    let header: Vec<String> = reader
        .headers()
        .map_err(|err| bad(err.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let fault_column = header
        .iter()
        .position(|h| h == MIDDLE[0])
        .filter(|&i| i >= LEADING.len() && header[..LEADING.len()] == LEADING)
        .ok_or_else(|| bad("not a sweep CSV (unexpected header)".into()))?;
    let parameter_names = header[LEADING.len()..fault_column].to_vec();
    let channels_start = fault_column + MIDDLE.len();
    let channel_names: Vec<String> = header
        .get(channels_start..)
        .unwrap_or_default()
        .iter()
        .map_while(|h| h.strip_prefix(PER_CHANNEL[0]).map(String::from))
        .collect();
    let table = SweepTable {
        parameter_names,
        channel_names,
        rows: Vec::new(),
    };
    if self::header(&table) != header {
        return Err(bad("not a sweep CSV (unexpected header)".into()));
    }
    let (p, c) = (table.parameter_names.len(), table.channel_names.len());
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|err| bad(err.to_string()))?;
        let field = |i: usize| record.get(i).unwrap_or_default();
        let at = |what: &str| format!("row {}: `{what}`", line + 1);
        let number = |i: usize| -> Result<f64, ReportError> {
            field(i)
                .parse::<f64>()
                .map_err(|err| bad(format!("{}: {err}", at(&header[i]))))
        };
        let count = |i: usize| -> Result<u64, ReportError> {
            field(i)
                .parse::<u64>()
                .map_err(|err| bad(format!("{}: {err}", at(&header[i]))))
        };
        let boolean = |i: usize| -> Result<bool, ReportError> {
            match field(i) {
                "0" => Ok(false),
                "1" => Ok(true),
                other => Err(bad(format!("{}: `{other}` is not 0 or 1", at(&header[i])))),
            }
        };
        let numbers = |start: usize, len: usize| -> Result<Vec<f64>, ReportError> {
            (start..start + len).map(number).collect()
        };
        let m = fault_column;
        let per = channels_start;
        let t = per + 3 * c;
        rows.push(RunRow {
            scenario: field(0).to_string(),
            sweep_seed: count(1)?,
            sweep_runs: count(2)? as usize,
            run: count(3)? as usize,
            seed: count(4)?,
            controller: field(5).to_string(),
            parameters: numbers(LEADING.len(), p)?,
            fault: field(m).to_string(),
            fault_time_s: number(m + 1)?,
            fault_event: field(m + 2).to_string(),
            completed: boolean(m + 3)?,
            success: boolean(m + 4)?,
            bound_ratio: number(m + 5)?,
            table_mse: number(m + 6)?,
            channel_mse: numbers(per, c)?,
            max_abs_error: numbers(per + c, c)?,
            checked_abs_error: numbers(per + 2 * c, c)?,
            saturated_samples: count(t)? as usize,
            saturation_time_s: number(t + 1)?,
            held_samples: count(t + 2)? as usize,
            failure: field(t + 3).to_string(),
        });
    }
    Ok(SweepTable { rows, ..table })
}

/// Joins shard tables into the table of the whole sweep: rows by run index (each run's
/// controllers in their order), as the unsharded sweep writes them.
///
/// # Errors
///
/// [`ReportError::Results`] naming the shard when the shards have different columns, and
/// both shards when they come from different sweeps (scenario, sweep seed or run count N),
/// when a (run, controller) pair appears twice, or when the merged runs are not 0..N with
/// the same controllers in every run.
pub fn merge(shards: Vec<(std::path::PathBuf, SweepTable)>) -> Result<SweepTable, ReportError> {
    let mut shards = shards.into_iter();
    let (first_path, mut merged) = shards.next().ok_or_else(|| ReportError::Results {
        path: "<none>".into(),
        reason: "no shard to merge".into(),
    })?;
    let bad = |path: &Path, reason: String| ReportError::Results {
        path: path.to_path_buf(),
        reason,
    };
    let sweep_of = |row: &RunRow| {
        format!(
            "scenario `{}`, seed {}, {} runs",
            row.scenario, row.sweep_seed, row.sweep_runs
        )
    };
    let differing = |table: &SweepTable, sweep: &str| {
        table.rows.iter().map(sweep_of).find(|other| other != sweep)
    };
    let expected = merged.rows.first().map(sweep_of).unwrap_or_default();
    if let Some(other) = differing(&merged, &expected) {
        return Err(bad(
            &first_path,
            format!("its rows come from two sweeps: {expected} and {other}"),
        ));
    }
    for (path, shard) in shards {
        if shard.parameter_names != merged.parameter_names
            || shard.channel_names != merged.channel_names
        {
            return Err(bad(
                &path,
                format!("its columns differ from those of {}", first_path.display()),
            ));
        }
        if let Some(other) = differing(&shard, &expected) {
            return Err(bad(
                &path,
                format!(
                    "comes from another sweep than {}: {other} against {expected}",
                    first_path.display()
                ),
            ));
        }
        merged.rows.extend(shard.rows);
    }
    // Stable: each run's rows keep their shard's controller order.
    merged.rows.sort_by_key(|row| row.run);
    let mut controllers: Vec<&str> = Vec::new();
    for row in merged.rows.iter().take_while(|row| row.run == 0) {
        controllers.push(&row.controller);
    }
    let runs = merged.rows.first().map_or(0, |row| row.sweep_runs);
    let complete = !controllers.is_empty()
        && merged.rows.len() == runs * controllers.len()
        && merged.rows.iter().enumerate().all(|(k, row)| {
            row.run == k / controllers.len() && row.controller == controllers[k % controllers.len()]
        });
    if !complete {
        return Err(bad(
            &first_path,
            format!(
                "the merged runs are not 0..{runs} with the same controllers in each (a \
                 shard is missing or repeated?)"
            ),
        ));
    }
    Ok(merged)
}

/// The aggregate of every controller.
pub fn aggregate(table: &SweepTable) -> Vec<Aggregate> {
    table
        .controllers()
        .into_iter()
        .map(|name| {
            let rows: Vec<&RunRow> = table.rows.iter().filter(|r| r.controller == name).collect();
            Aggregate::of(name, &rows, table.channel_names.len())
        })
        .collect()
}

/// Successes per controller and fault label (`none` first, then the labels in sorted
/// order): `[controller][label]` (runs, successes).
pub fn fault_breakdown(table: &SweepTable) -> (Vec<String>, Vec<Vec<(usize, usize)>>) {
    let mut labels: Vec<String> = table
        .rows
        .iter()
        .map(|row| row.fault.clone())
        .filter(|label| label != NO_FAULT)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    labels.insert(0, NO_FAULT.to_string());
    let mut cells: BTreeMap<(&str, &str), (usize, usize)> = BTreeMap::new();
    for row in &table.rows {
        let cell = cells.entry((&row.controller, &row.fault)).or_default();
        cell.0 += 1;
        cell.1 += usize::from(row.success);
    }
    let cells_table = table
        .controllers()
        .iter()
        .map(|controller| {
            labels
                .iter()
                .map(|label| {
                    cells
                        .get(&(*controller, label.as_str()))
                        .copied()
                        .unwrap_or_default()
                })
                .collect()
        })
        .collect();
    (labels, cells_table)
}

/// One controller's results over a sweep. Failed runs count as +∞ in the quantiles and
/// maxima of the MSE and the errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aggregate {
    /// The controller.
    pub controller: String,
    /// Runs.
    pub runs: usize,
    /// Runs that completed with finite signals.
    pub completed: usize,
    /// Runs that met the success criterion.
    pub successes: usize,
    /// Median of the summed table MSE.
    pub mse_p50: f64,
    /// 95th percentile of the summed table MSE.
    pub mse_p95: f64,
    /// Largest summed table MSE.
    pub mse_max: f64,
    /// 95th percentile per channel of the error outside the settling allowances.
    pub checked_error_p95: Vec<f64>,
    /// Largest error outside the settling allowances per channel (the worst case).
    pub checked_error_max: Vec<f64>,
    /// Mean saturation time per run, s.
    pub saturation_time_mean_s: f64,
    /// Mean number of held samples per run.
    pub held_samples_mean: f64,
}

impl Aggregate {
    fn of(controller: &str, rows: &[&RunRow], channels: usize) -> Self {
        let sorted = |value: &dyn Fn(&RunRow) -> f64| {
            let mut values: Vec<f64> = rows
                .iter()
                .map(|row| {
                    let v = value(row);
                    if row.completed && !v.is_nan() {
                        v
                    } else {
                        f64::INFINITY
                    }
                })
                .collect();
            values.sort_by(f64::total_cmp);
            values
        };
        let mse = sorted(&|row| row.table_mse);
        let errors: Vec<Vec<f64>> = (0..channels)
            .map(|c| sorted(&|row| row.checked_abs_error.get(c).copied().unwrap_or(f64::NAN)))
            .collect();
        let mean = |value: &dyn Fn(&RunRow) -> f64| {
            rows.iter().map(|row| value(row)).sum::<f64>() / rows.len().max(1) as f64
        };
        Self {
            controller: controller.to_string(),
            runs: rows.len(),
            completed: rows.iter().filter(|row| row.completed).count(),
            successes: rows.iter().filter(|row| row.success).count(),
            mse_p50: quantile(&mse, 0.5),
            mse_p95: quantile(&mse, 0.95),
            mse_max: quantile(&mse, 1.0),
            checked_error_p95: errors.iter().map(|e| quantile(e, 0.95)).collect(),
            checked_error_max: errors.iter().map(|e| quantile(e, 1.0)).collect(),
            saturation_time_mean_s: mean(&|row| row.saturation_time_s),
            held_samples_mean: mean(&|row| row.held_samples as f64),
        }
    }

    /// The success rate, %.
    pub fn success_pct(&self) -> f64 {
        100.0 * self.successes as f64 / self.runs.max(1) as f64
    }
}

/// The aggregate and the fault breakdown as Markdown tables.
pub fn markdown(table: &SweepTable) -> String {
    let mut md = String::new();
    let channels = &table.channel_names;
    let runs = table.runs();
    let _ = writeln!(
        md,
        "{runs} runs per controller; failed runs count as +∞ (shown as \"diverged\").\n"
    );
    let mut header =
        String::from("| controller | success | completed | MSE p50 | MSE p95 | MSE max |");
    let mut rule = String::from("|---|---:|---:|---:|---:|---:|");
    for c in channels {
        let _ = write!(header, " worst \\|e\\| {c} (p95 / max) |");
        rule.push_str("---:|");
    }
    header.push_str(" saturated (mean s) | held (mean samples) |");
    rule.push_str("---:|---:|");
    let _ = writeln!(md, "{header}\n{rule}");
    for a in aggregate(table) {
        let mut line = format!(
            "| {} | {:.1} % | {} / {} | {} | {} | {} |",
            a.controller,
            a.success_pct(),
            a.completed,
            a.runs,
            format_mse(a.mse_p50),
            format_mse(a.mse_p95),
            format_mse(a.mse_max),
        );
        for (p95, max) in a.checked_error_p95.iter().zip(&a.checked_error_max) {
            let _ = write!(line, " {} / {} |", format_mse(*p95), format_mse(*max));
        }
        let _ = write!(
            line,
            " {:.2} | {:.1} |",
            a.saturation_time_mean_s, a.held_samples_mean
        );
        let _ = writeln!(md, "{line}");
    }
    let (labels, cells) = fault_breakdown(table);
    let _ = writeln!(
        md,
        "\nSuccess rate per fault (runs with that fault in parentheses):\n"
    );
    let _ = writeln!(
        md,
        "| controller | {} |\n|---|{}",
        labels.join(" | "),
        "---:|".repeat(labels.len())
    );
    for (controller, row) in table.controllers().iter().zip(&cells) {
        let cells: Vec<String> = row
            .iter()
            .map(|&(runs, successes)| {
                if runs == 0 {
                    "–".to_string()
                } else {
                    format!("{:.1} % ({runs})", 100.0 * successes as f64 / runs as f64)
                }
            })
            .collect();
        let _ = writeln!(md, "| {controller} | {} |", cells.join(" | "));
    }
    md
}

/// Writes the sweep's files into `out` with `suffix` in their names (see
/// [`umv_sim::sweep::Shard::suffix`]): `runs{suffix}.csv` (one row per run and controller),
/// `aggregate{suffix}.json`, `aggregate{suffix}.md` (the tables of [`markdown`]), and two
/// box plots, `mse{suffix}.svg` (log₁₀ of the summed table MSE) and `bound{suffix}.svg`
/// (log₁₀ of `bound_ratio`, ratios below 10⁻⁶ drawn at −6: success needs ≤ 0). Failed runs
/// are not drawn (the plots count them under each box). Every file is written atomically.
/// Returns the paths.
///
/// # Errors
///
/// [`ReportError::Io`] or [`ReportError::Output`] naming the file.
pub fn write(
    table: &SweepTable,
    scenario_name: &str,
    out: &Path,
    suffix: &str,
) -> Result<Vec<std::path::PathBuf>, ReportError> {
    let path = |name: &str, extension: &str| out.join(format!("{name}{suffix}.{extension}"));
    let mut written = Vec::new();
    let runs = path("runs", "csv");
    crate::output::write_atomic(&runs, &to_csv(table)?)?;
    written.push(runs);
    let summary = path("aggregate", "json");
    crate::output::write_atomic(&summary, &crate::output::json(&aggregate(table))?)?;
    written.push(summary);
    let md = path("aggregate", "md");
    crate::output::write_atomic(&md, markdown(table).as_bytes())?;
    written.push(md);
    let per_controller = |value: &dyn Fn(&RunRow) -> f64| -> Vec<(String, Vec<f64>)> {
        table
            .controllers()
            .into_iter()
            .map(|name| {
                let values = table
                    .rows
                    .iter()
                    .filter(|row| row.controller == name)
                    .map(|row| if row.completed { value(row) } else { f64::NAN })
                    .collect();
                (name.to_string(), values)
            })
            .collect()
    };
    let mse = path("mse", "svg");
    crate::plots::distribution(
        &format!("{scenario_name}: summed table MSE per run"),
        "log₁₀ summed table MSE",
        &per_controller(&|row| row.table_mse.log10()),
        &mse,
    )?;
    written.push(mse);
    let bound = path("bound", "svg");
    crate::plots::distribution(
        &format!("{scenario_name}: worst checked error / bound per run"),
        "log₁₀ of the largest |e| / bound over the channels (success: ≤ 0)",
        &per_controller(&|row| row.bound_ratio.max(1e-6).log10()),
        &bound,
    )?;
    written.push(bound);
    Ok(written)
}
