//! The crate's one error type.

/// Why a model, limit, setting or solve was rejected.
///
/// Non-convergence is not an error: [`crate::Solver::solve`] returns its best admissible
/// iterate with a [`crate::SolveReport`] that says why it stopped.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InverseError {
    /// A dimension (outputs `r`, inputs `n`, or a slice length) is zero or exceeds the
    /// fixed capacity.
    #[error("{what} = {got} is outside 1..={max}")]
    DimensionOutOfRange {
        /// Which dimension.
        what: &'static str,
        /// The dimension given.
        got: usize,
        /// The largest dimension supported.
        max: usize,
    },
    /// Two dimensions that must agree do not.
    #[error("{what} has dimension {got}, expected {expected}")]
    Dimension {
        /// Which object.
        what: &'static str,
        /// The dimension required.
        expected: usize,
        /// The dimension given.
        got: usize,
    },
    /// The polynomial degree `N` is zero or exceeds [`crate::MAX_DEGREE`].
    #[error("polynomial degree N = {got} is outside 1..={max}")]
    DegreeOutOfRange {
        /// The degree given.
        got: usize,
        /// The largest degree supported.
        max: usize,
    },
    /// A coefficient index `j` of `B_j` is outside `1..=N`.
    #[error("coefficient index j = {got} is outside 1..={degree}")]
    CoefficientIndexOutOfRange {
        /// The index given.
        got: usize,
        /// The model's degree `N`.
        degree: usize,
    },
    /// An output row index is outside `0..r`.
    #[error("output row {got} is outside 0..{rows}")]
    RowIndexOutOfRange {
        /// The index given.
        got: usize,
        /// The model's number of outputs `r`.
        rows: usize,
    },
    /// An entry of a vector (target, warm start, model constant or model value) is NaN or
    /// infinite.
    #[error("{what}[{index}] = {value} is not finite")]
    NonFiniteVector {
        /// Which vector.
        what: &'static str,
        /// The entry's index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An entry of a matrix (a coefficient `B_j` or the model's Jacobian) is NaN or infinite.
    #[error("{what}[({row}, {col})] = {value} is not finite")]
    NonFiniteMatrix {
        /// Which matrix.
        what: &'static str,
        /// The entry's row.
        row: usize,
        /// The entry's column.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A box limit has `lower > upper`, or a bound that is not finite.
    #[error("limit {index}: lower {lower} > upper {upper}, or a bound is not finite")]
    InvalidLimits {
        /// The input's index.
        index: usize,
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
    /// A solver setting is outside its valid range.
    #[error("solver setting `{what}` = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// The setting's field name.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The valid range, in words.
        expected: &'static str,
    },
    /// The eigenvalue iteration on a companion matrix did not converge (SISO path).
    #[error("the eigenvalues of the degree-{degree} companion matrix did not converge")]
    EigenvaluesDidNotConverge {
        /// Degree of the polynomial whose roots were sought.
        degree: usize,
    },
    /// The companion matrix's eigenvalues came out non-finite (its entries overflowed
    /// inside the iteration): the polynomial's roots are not representable this way.
    #[error("a root of the degree-{degree} polynomial came out non-finite ({re} + {im}i)")]
    NonFiniteRoot {
        /// The polynomial's degree.
        degree: usize,
        /// The root's real part.
        re: f64,
        /// The root's imaginary part.
        im: f64,
    },
}
