//! Writing results: CSV time series and JSON summaries, each written to a temporary file in
//! the same folder and renamed into place, so a reader never sees a half-written file.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use umv_sim::Record;

use crate::ReportError;

/// Writes `contents` to `path` atomically (temporary file + rename), creating the folder.
///
/// # Errors
///
/// [`ReportError::Io`] naming the path.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), ReportError> {
    let folder = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(folder).map_err(|err| ReportError::io(folder, err))?;
    let mut builder = tempfile::Builder::new();
    // Named so that a held folder recognises the debris of an interrupted write.
    builder.prefix(crate::folder::TEMP_PREFIX);
    // Results are for everyone to read, as a plainly created file would be.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644));
    let mut file = builder
        .tempfile_in(folder)
        .map_err(|err| ReportError::io(folder, err))?;
    file.write_all(contents)
        .map_err(|err| ReportError::io(path, err))?;
    file.persist(path)
        .map_err(|err| ReportError::io(path, err.error))?;
    Ok(())
}

/// The record as CSV: one row per sample with t, the references, the true outputs, the
/// measurements the controller saw, the commands, the model outputs, the learning rates μ
/// and regressor norms ‖Φ‖² per output row, the solver statistics and the saturation flags.
///
/// # Errors
///
/// [`ReportError::Output`] if the CSV cannot be encoded.
pub fn record_csv(record: &Record) -> Result<Vec<u8>, ReportError> {
    let encode = |err: csv::Error| ReportError::Output {
        path: "<csv>".into(),
        reason: err.to_string(),
    };
    let mut writer = csv::Writer::from_writer(Vec::new());
    let (r, m, n) = (record.tracked, record.measured, record.commands);
    let mut header = vec!["t_s".to_string()];
    header.extend((0..r).map(|i| format!("ref_{}", record.signal_names[i])));
    header.extend(record.signal_names.iter().map(|s| (*s).to_string()));
    header.extend((0..r).map(|i| format!("meas_{}", record.signal_names[i])));
    header.extend(record.command_names.iter().map(|s| (*s).to_string()));
    header.extend((0..r).map(|i| format!("model_{}", record.signal_names[i])));
    header.extend((0..r).map(|i| format!("mu_{i}")));
    header.extend((0..r).map(|i| format!("phi_norm_sq_{i}")));
    header.extend(["solver_iterations", "solver_residual", "saturated", "held"].map(String::from));
    writer.write_record(&header).map_err(encode)?;
    let mut row: Vec<String> = Vec::with_capacity(header.len());
    for k in 0..record.samples() {
        row.clear();
        row.push(record.time_s[k].to_string());
        let push = |row: &mut Vec<String>, data: &[f64], width: usize| {
            row.extend(data[k * width..(k + 1) * width].iter().map(f64::to_string));
        };
        push(&mut row, &record.reference, r);
        push(&mut row, &record.output, m);
        push(&mut row, &record.measurement, r);
        push(&mut row, &record.command, n);
        push(&mut row, &record.model_output, r);
        push(&mut row, &record.learning_rate, r);
        push(&mut row, &record.regressor_norm_sq, r);
        row.push(record.solver_iterations[k].to_string());
        row.push(record.solver_residual[k].to_string());
        let saturated = record.flags[k].saturated || record.actuator_saturated[k];
        row.push(u8::from(saturated).to_string());
        row.push(u8::from(record.flags[k].non_finite_input).to_string());
        writer.write_record(&row).map_err(encode)?;
    }
    writer.into_inner().map_err(|err| ReportError::Output {
        path: "<csv>".into(),
        reason: err.to_string(),
    })
}

/// Pretty JSON of any serialisable value.
///
/// # Errors
///
/// [`ReportError::Output`] if it cannot be encoded.
pub fn json<T: Serialize>(value: &T) -> Result<Vec<u8>, ReportError> {
    serde_json::to_vec_pretty(value).map_err(|err| ReportError::Output {
        path: "<json>".into(),
        reason: err.to_string(),
    })
}
