//! Verdicts on the paper's ranking claims ("controller A has the lowest MSE in these
//! cells"), aware of ties and of the physical floor.
//!
//! In each claimed cell the claimed controller's value c is set against the lowest of the
//! others, b (the rival). With the relative margin
//!
//! ```text
//! m = (b − c) / max(b, c)          (> 0: the claimed controller is lower)
//! ```
//!
//! the cell is a **tie** when |m| ≤ [`TIE_TOLERANCE`] (2 %), or when a floor f is known and
//! both c and b lie within [`FLOOR_MARGIN`] (5 %) above it, c, b ≤ (1 + 0.05) f (both at the
//! physical limit, so their order says nothing about the controllers); otherwise it **holds**
//! when m > 0 and **does not hold** when m < 0. A claim holds when every cell holds, does
//! not hold when any cell does not, and is a tie otherwise. A non-finite claimed value does
//! not hold against a finite rival.

/// Two values within this relative margin of each other are a tie.
pub const TIE_TOLERANCE: f64 = 0.02;

/// Values at most this far above the floor (relative) are at the floor.
pub const FLOOR_MARGIN: f64 = 0.05;

/// The outcome of a claim in one cell, or over all its cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// The claimed controller is lower by more than the tolerance.
    Holds,
    /// Within the tolerance of each other, or both at the floor.
    Tie,
    /// A rival is lower by more than the tolerance.
    DoesNotHold,
}

impl Outcome {
    /// The word the report prints.
    #[must_use]
    pub fn word(self) -> &'static str {
        match self {
            Self::Holds => "holds",
            Self::Tie => "tie",
            Self::DoesNotHold => "does not hold",
        }
    }
}

/// The relative margin m = (b − c)/max(b, c) of a claimed value c over its rival b (module
/// docs); +1 or −1 when only one of them is finite, 0 when both are equal or neither is
/// finite.
#[must_use]
pub fn margin(claimed: f64, rival: f64) -> f64 {
    match (claimed.is_finite(), rival.is_finite()) {
        (true, true) if claimed == rival => 0.0,
        (true, true) => (rival - claimed) / rival.max(claimed),
        (true, false) => 1.0,
        (false, true) => -1.0,
        (false, false) => 0.0,
    }
}

/// The outcome in one cell of claimed value `claimed` against the lowest rival `rival`,
/// with the cell's floor if one is known (module docs).
#[must_use]
pub fn cell_outcome(claimed: f64, rival: f64, floor: Option<f64>) -> Outcome {
    let at_floor = |v: f64| floor.is_some_and(|f| f.is_finite() && v <= (1.0 + FLOOR_MARGIN) * f);
    let m = margin(claimed, rival);
    if m.abs() <= TIE_TOLERANCE || (at_floor(claimed) && at_floor(rival)) {
        Outcome::Tie
    } else if m > 0.0 {
        Outcome::Holds
    } else {
        Outcome::DoesNotHold
    }
}

/// The outcome of a claim over its cells' outcomes (module docs); `None` for no cell.
#[must_use]
pub fn claim_outcome(cells: impl IntoIterator<Item = Outcome>) -> Option<Outcome> {
    cells.into_iter().max()
}
