//! Numbers as tables print them.

/// A number as the paper prints them: three significant digits.
pub fn format_mse(value: f64) -> String {
    if !value.is_finite() {
        "diverged".to_string()
    } else if value == 0.0 {
        "0".to_string()
    } else if (0.01..1000.0).contains(&value.abs()) {
        let digits = (2 - value.abs().log10().floor() as i32).max(0) as usize;
        format!("{value:.digits$}")
    } else {
        format!("{value:.2e}")
    }
}
