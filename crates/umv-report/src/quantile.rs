//! The one quantile definition of every table and figure: linear interpolation between
//! order statistics (Hyndman and Fan 1996, definition 7, the default of R and NumPy), so a
//! sweep's Markdown table and its box plots agree on the median of the same runs.

/// The `p`-quantile (0 ≤ p ≤ 1) of values sorted ascending, linear between order
/// statistics; NaN when there are none. Infinite values (failed runs) take part as such:
/// a quantile that falls between a finite and an infinite value is infinite.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let Some(last) = sorted.len().checked_sub(1) else {
        return f64::NAN;
    };
    let rank = p.clamp(0.0, 1.0) * last as f64;
    let below = (rank.floor() as usize).min(last);
    let above = (below + 1).min(last);
    let fraction = rank - below as f64;
    if fraction == 0.0 || sorted[below] == sorted[above] {
        sorted[below]
    } else {
        sorted[below] + fraction * (sorted[above] - sorted[below])
    }
}
