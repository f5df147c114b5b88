//! The [`Plant`] trait every model implements; the harness in umv-sim drives it.

use crate::PlantError;

/// A sampled plant: input held over one sample (zero-order hold), integrated by RK4.
///
/// Implementations are `Clone + Send` so that Monte Carlo sweeps can copy them across
/// threads. `step` never leaves a non-finite state behind: on error the state is unchanged.
pub trait Plant {
    /// Number of inputs (length of the `input` slice of [`Plant::step`]).
    fn input_dim(&self) -> usize;

    /// Number of measured outputs (length of the slice [`Plant::output`] fills).
    fn output_dim(&self) -> usize;

    /// Length of the state vector ([`Plant::state`], [`Plant::set_state`]).
    fn state_dim(&self) -> usize;

    /// Advances one sample of `sample_period_s` with `input` held (zero-order hold), by RK4
    /// with the model's configured number of substeps.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] for a wrong input length, [`PlantError::NonFinite`] for a
    /// non-finite input, [`PlantError::OutOfRange`] for a non-positive or non-finite sample
    /// period (state untouched); [`PlantError::Diverged`] if the state became non-finite
    /// (state restored to before the step).
    fn step(&mut self, sample_period_s: f64, input: &[f64]) -> Result<(), PlantError>;

    /// Writes the measured outputs into `output` (length [`Plant::output_dim`]; extra
    /// entries are left alone, a shorter slice receives the leading outputs).
    fn output(&self, output: &mut [f64]);

    /// The state vector (layout documented by each model).
    fn state(&self) -> &[f64];

    /// Replaces the state vector.
    ///
    /// # Errors
    /// [`PlantError::Dimension`] for a wrong length, [`PlantError::NonFinite`] for a
    /// non-finite entry, or a model-specific error (e.g. a zero quaternion).
    fn set_state(&mut self, state: &[f64]) -> Result<(), PlantError>;

    /// Returns the state to the initial state given at construction (disturbance, fault and
    /// payload settings are left as they are).
    fn reset(&mut self);
}
