//! The [`Controller`] trait: one interface for the U-model IMC controller and every baseline,
//! so the harness drives them all the same way.

use crate::ControlError;

/// A discrete-time feedback controller sampled at a fixed period.
///
/// At sample `k` the harness passes the reference `r_k` and the measurement `y_k` and the
/// controller writes the command `u_k`, held by the plant over `[t_k, t_{k+1})`.
///
/// Every implementation guarantees that the command it writes is finite and inside its
/// command limits, whatever the inputs: a non-finite reference or measurement makes it hold
/// its last safe command (and says so in its diagnostics), never propagate the NaN.
pub trait Controller {
    /// A short, stable name used in reports (`"u-model"`, `"flc"`, `"smc"`, `"pid"`).
    fn name(&self) -> &str;

    /// Length of the reference vector `r_k`.
    fn reference_dim(&self) -> usize;

    /// Length of the measurement vector `y_k` (may carry auxiliary signals beyond the
    /// tracked outputs, e.g. the heading used to rotate errors into the body frame).
    fn measurement_dim(&self) -> usize;

    /// Length of the command vector `u_k`.
    fn command_dim(&self) -> usize;

    /// Computes the command for one sample.
    ///
    /// # Errors
    ///
    /// [`ControlError::Dimension`] when a slice length differs from the dimensions above;
    /// `command` is then left untouched. Non-finite inputs are not errors: they are handled
    /// by the guards and reported in the diagnostics.
    fn step(
        &mut self,
        reference: &[f64],
        measurement: &[f64],
        command: &mut [f64],
    ) -> Result<(), ControlError>;

    /// Returns the controller to its initial state (parameters, filters, integrators).
    fn reset(&mut self);

    /// Per-step diagnostics of the last [`Controller::step`], if the controller keeps any.
    fn diagnostics(&self) -> Option<&Diagnostics> {
        None
    }
}

/// Checks that a slice has the length a controller expects.
///
/// # Errors
///
/// [`ControlError::Dimension`] naming the slice when the lengths differ.
pub fn check_len(what: &'static str, slice: &[f64], expected: usize) -> Result<(), ControlError> {
    if slice.len() == expected {
        Ok(())
    } else {
        Err(ControlError::Dimension {
            what,
            expected,
            got: slice.len(),
        })
    }
}

/// Maximum number of channels a controller reports diagnostics for.
pub const MAX_CHANNELS: usize = 6;

// The U-model controller keeps per-channel state in arrays of MAX_CHANNELS and hands its
// model (umv-ident) to the inverse (umv-inverse): the three bounds must agree, and so must
// the largest polynomial degree either side accepts.
const _: () = assert!(
    MAX_CHANNELS == umv_ident::MAX_DIM && MAX_CHANNELS == umv_inverse::MAX_DIM,
    "MAX_CHANNELS, umv_ident::MAX_DIM and umv_inverse::MAX_DIM must be equal"
);
const _: () = assert!(
    umv_ident::MAX_DEGREE == umv_inverse::MAX_DEGREE,
    "umv_ident::MAX_DEGREE and umv_inverse::MAX_DEGREE must be equal"
);

/// What a controller did at its last step: the signals the paper plots (model output,
/// learning rate) and the guards that fired. Fixed-size so that recording it allocates
/// nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    /// Number of tracked channels filled in below.
    pub channels: usize,
    /// Model output ŷ per channel (the U-model's prediction of the current output), NaN for
    /// controllers without a model.
    pub model_output: [f64; MAX_CHANNELS],
    /// nLMS step size μ used per output row at this step (0 when no update was made).
    pub learning_rate: [f64; MAX_CHANNELS],
    /// ‖Φ‖² per output row at this step.
    pub regressor_norm_sq: [f64; MAX_CHANNELS],
    /// Iterations the inverse took.
    pub solver_iterations: u32,
    /// Residual norm ‖G(u) − x‖ the inverse stopped at.
    pub solver_residual: f64,
    /// Samples the innovation gate rejected since construction or reset
    /// ([`crate::InnovationGate`]; summed over channels for a per-axis controller).
    pub rejected_samples: u64,
    /// Guards and events of this step.
    pub flags: StepFlags,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self {
            channels: 0,
            model_output: [f64::NAN; MAX_CHANNELS],
            learning_rate: [0.0; MAX_CHANNELS],
            regressor_norm_sq: [0.0; MAX_CHANNELS],
            solver_iterations: 0,
            solver_residual: 0.0,
            rejected_samples: 0,
            flags: StepFlags::default(),
        }
    }
}

/// Guards and events of one controller step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepFlags {
    /// The measurement or reference was not finite: the last safe command was held and no
    /// parameter was touched.
    pub non_finite_input: bool,
    /// The inverse failed or did not converge, and the command fell back to the last safe
    /// one (or to the best admissible iterate, see the controller's docs).
    pub inverse_fallback: bool,
    /// The inverse spent its whole per-sample iteration budget
    /// (`SolverSettings::sample_budget`) without converging: the command is the best
    /// admissible iterate found within it.
    pub inverse_budget_exhausted: bool,
    /// At least one command entry was clipped to its limit.
    pub saturated: bool,
    /// The learning-rate bound of Eq. 58 (0 < μ‖Φ‖² < 2) was violated at this step.
    pub learning_rate_bound_violated: bool,
    /// The model parameters were updated at this step.
    pub adapted: bool,
    /// The measurement repeated the previous one exactly (a frozen sensor): the command was
    /// computed from it, but the model did not learn from it.
    pub stale_input: bool,
    /// The innovation gate rejected the measurement as an outlier: the last safe command
    /// was held, and the sample entered no filter, integrator or model.
    pub gated: bool,
    /// The innovation gate re-centred at this step (a persistent change got through).
    pub gate_recentred: bool,
}
