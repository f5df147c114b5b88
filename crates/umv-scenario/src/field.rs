//! Field-level refusals: what a spec's `validate` returns before the file is known.

/// A refused field: its dotted path relative to the spec that refused it, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    /// Dotted path of the field (`thrust_limit_n`, `channels[1].times_s`).
    pub field: String,
    /// Why it was refused, with the offending value.
    pub reason: String,
}

impl FieldError {
    /// A refusal of `field`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// The same refusal seen from the parent spec: `prefix.field` (or `prefix` alone when
    /// the field is the spec itself).
    #[must_use]
    pub fn within(self, prefix: &str) -> Self {
        let field = match (prefix.is_empty(), self.field.is_empty()) {
            (true, _) => self.field,
            (false, true) => prefix.to_string(),
            (false, false) if self.field.starts_with('[') => format!("{prefix}{}", self.field),
            (false, false) => format!("{prefix}.{}", self.field),
        };
        Self { field, ..self }
    }
}

/// `Err` refusing `field` for `reason`.
pub(crate) fn refuse<T>(
    field: impl Into<String>,
    reason: impl Into<String>,
) -> Result<T, FieldError> {
    Err(FieldError::new(field, reason))
}

/// Whether `value` is finite and > 0.
pub(crate) fn positive(value: f64) -> bool {
    value.is_finite() && value > 0.0
}

/// Whether `value` is finite and ≥ 0.
pub(crate) fn non_negative(value: f64) -> bool {
    value.is_finite() && value >= 0.0
}
