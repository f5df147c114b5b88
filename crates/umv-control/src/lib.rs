//! Controllers for unmanned marine vehicles behind one [`Controller`] trait: the U-model
//! internal-model-control (IMC) adaptive controller of Hussain et al. (Sections II–III) and
//! the fuzzy-logic, sliding-mode and PID baselines it is compared with (Section IV).
//!
//! # The `Controller` trait
//!
//! At sample k the caller passes the reference r_k and the measurement y_k, and the
//! controller writes the command u_k, which the plant holds over [t_k, t_{k+1})
//! (docs/DESIGN.md, §1). Every controller in this crate guarantees, whatever its inputs:
//!
//! - the command is finite and inside the controller's [`CommandLimits`]: every command
//!   passes through [`CommandLimits::apply`], which clips it and replaces a non-finite entry
//!   by the last safe command;
//! - a non-finite reference or measurement is not an error: the last safe command is held,
//!   no state or parameter is touched, and [`StepFlags::non_finite_input`] says so;
//! - a slice of the wrong length is [`ControlError::Dimension`], with the command untouched;
//! - [`Diagnostics`] (model output, learning rate, ‖Φ‖², inverse iterations and residual,
//!   guards) are fixed-size, so recording them allocates nothing; the U-model's step
//!   allocates nothing after construction (counted by `tests/alloc.rs`).
//!
//! # The U-model IMC controller
//!
//! [`UModelController`] composes the online U-model of `umv_ident` with the inverse of
//! `umv_inverse` in the loop of Figs. 2–3. At sample k, per output row ρ with horizon H_ρ:
//!
//! ```text
//! E_k = y_k − ŷ_{k|k−H}                  model mismatch                      (Eq. 19)
//! θ_ρ ← θ_ρ + μ_ρ e_ρ Φ_{k−H,ρ}ᵀ         nLMS from the pair (Φ_{k−H}, y_k)   (Eqs. 15–16)
//! x_k = F(r_k − E_k)                     IMC filter: the target for ŷ_{k+H}  (Figs. 2–3)
//! u_k = G⁻¹(x_k), clipped to the limits  Newton–Raphson on the frozen model  (Eq. 17)
//! G(u) = c_k + Σ_{j=1..N} B_j u^{∘j}     the model's prediction of y_{k+H}   (Eqs. 5, 12)
//! ```
//!
//! where c_k is the free response (the RBF term of Eq. 13, optionally linear terms and a
//! bias) and μ_ρ the learning rate (normalised, μ̄/(ε + ‖Φ‖²), or a fraction κ of the Eq. 58
//! bound). With a perfect model y_{k+H} = x_k, so the output follows F r delayed by H and a
//! constant output disturbance, seen in E_k, is removed (Eq. 2). H = 1, F = 1, an RBF-only
//! free response, θ = 0.1 and μ̄ = 0.3 is the paper's bare structure
//! ([`UModelSettings::paper`]). The horizon H (a one-step model of a massive vehicle has a
//! near-zero input gain), the first-order filter ([`ImcFilter`]), the linear free response
//! and the initialisation by a batch fit of an excitation run ([`Excitation`], with
//! `umv_ident::fit_batch`; feature `std`) are ours: docs/DESIGN.md, §§3, 7 and 9.
//!
//! # The baselines
//!
//! The FLC, SMC and PID are per-channel laws ([`ChannelController`]) run side by side by
//! [`PerAxis`]: channel i computes u_i from (r_i, y_i) alone and ignores the coupling between
//! channels, which is what the U-model learns.
//!
//! - [`FuzzyController`] (Section IV-B, Table 5): a zero-order Sugeno controller with 49
//!   rules on the normalised error and its rate, seven triangular sets on each input, and
//!   the rule constants c_ij of Table 5 as printed ([`RULE_TABLE`]; or with its one
//!   non-monotone diagonal corrected, [`RuleTable::Pattern`]); in the paper's position form, or in the
//!   incremental (PI-type) form with anti-windup that can hold a steady command
//!   ([`FuzzyForm`]):
//!
//!   ```text
//!   e_n = clamp(k_e e, −1, 1),   ė_n = clamp(k_ė ė, −1, 1),   e = r − y
//!   f = Σ_ij w_ij c_ij / Σ_ij w_ij,   w_ij = μ_i(e_n) ∧ μ_j(ė_n)
//!   u_k = k_u f   (position),   u_k = clamp(u_{k−1} + h k_u f, u_min, u_max)   (incremental)
//!   ```
//!
//! - [`SlidingModeController`] (Section IV-C, Eqs. 65–70, Tables 3–4): a sliding variable
//!   and a switching term softened by a boundary layer of thickness Φ, with an optional
//!   equivalent control from a nominal model; the presets of Tables 3–4 in our units are
//!   [`SlidingModeSettings::paper_rov`] and [`SlidingModeSettings::paper_usv`]:
//!
//!   ```text
//!   s = ė + γ e   (or s = e + γ ∫e dt),   e = y − y_d
//!   u = u_eq − K sat(s/Φ),   sat(x) = x clamped to [−1, 1]                    (Eqs. 67, 70)
//!   ```
//!
//! - [`PidController`]: not in the paper, the baseline every user expects; parallel form
//!   with a filtered derivative (by default on the measurement) and anti-windup by
//!   conditional integration:
//!
//!   ```text
//!   u_k = k_p e_k + I_k + k_d D_k,   I_k = I_{k−1} + k_i h e_k
//!   ```
//!
//! # The heading frame
//!
//! The ROV's thrusters act in body axes, so a per-axis baseline must see body-frame errors.
//! [`HeadingFrame`] wraps a 3-channel controller: it takes the earth-frame (NED) position
//! reference [x, y, z] and the measurement [x, y, z, ψ], rotates both by the heading
//! ([`earth_to_body`]), and its inner controller's commands are the body-frame demand
//! (X, Y, Z) the thruster allocator meets:
//!
//! ```text
//! (x_b, y_b) = (cos ψ · x + sin ψ · y, −sin ψ · x + cos ψ · y),   z_b = z
//! ```
//!
//! The U-model needs no such wrapper: it learns the map from body demand to earth-frame
//! position, coupling included.
//!
//! # Example
//!
//! ```
//! use umv_control::{CommandLimits, Controller, UModelController, UModelSettings};
//! use umv_ident::{RbfConfig, UModelConfig};
//!
//! // The paper's structure for one output and one input (H = 1, N = 3, K = 5, θ = 0.1,
//! // μ̄ = 0.3) at 100 Hz, with the command limited to ±1.
//! let model = UModelConfig::paper(1, 1, RbfConfig::paper_usv());
//! let settings = UModelSettings::paper(model);
//! let mut controller = UModelController::new(settings, 0.01, CommandLimits::symmetric(1, 1.0)?)?;
//! let (mut y, mut u) = (0.0, [0.0]);
//! for _ in 0..500 {
//!     controller.step(&[0.5], &[y], &mut u)?;
//!     assert!(u[0].is_finite() && u[0].abs() <= 1.0);
//!     y = 0.95 * y + 0.05 * u[0]; // a first-order plant, u held over the sample
//! }
//! // A failed sensor: the last safe command is held, and the step says so.
//! let held = u;
//! controller.step(&[0.5], &[f64::NAN], &mut u)?;
//! assert_eq!(u, held);
//! assert!(controller.diagnostics().is_some_and(|d| d.flags.non_finite_input));
//! # Ok::<(), umv_control::ControlError>(())
//! ```
//!
//! # References
//!
//! - N. A. A. Hussain, S. S. A. Ali, M. Ovinis, M. R. Arshad, U. M. Al-Saggaf,
//!   "Underactuated coupled nonlinear adaptive control synthesis using U-model for
//!   multivariable unmanned marine robotics", IEEE Access.
//! - M. Morari, E. Zafiriou, *Robust Process Control*, Prentice Hall, 1989 (internal model
//!   control and its filter).
//! - T. Takagi, M. Sugeno, "Fuzzy identification of systems and its applications to modeling
//!   and control", IEEE Trans. Systems, Man and Cybernetics 15(1), 1985.
//! - J.-J. E. Slotine, W. Li, *Applied Nonlinear Control*, Prentice Hall, 1991, ch. 7
//!   (sliding surfaces and the boundary layer).
//! - K. J. Åström, T. Hägglund, *Advanced PID Control*, ISA, 2006, ch. 3.
//! - T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, Wiley, 2011
//!   (the body-frame rotation, Eq. 2.18).
#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

mod controller;
mod error;
mod limits;

pub use controller::{Controller, Diagnostics, MAX_CHANNELS, StepFlags, check_len};
pub use error::ControlError;
pub use limits::{CommandLimits, UNLIMITED_BOUND};

mod channel;
mod fuzzy;
mod gate;
mod heading;
mod pid;
mod rate;
mod sliding_mode;
mod validate;

pub use channel::{ChannelController, PerAxis};
pub use fuzzy::{
    AndOperator, FUZZY_SETS, FuzzyChannel, FuzzyController, FuzzyForm, FuzzySettings,
    PATTERN_TABLE, RULE_TABLE, RuleTable, SET_PEAKS, fuzzy_surface,
};
pub use gate::{GateSettings, InnovationGate, MAX_GATE_WINDOW, RECENTRE_SPAN, Verdict, WARM_UP};
pub use heading::{HeadingFrame, earth_to_body};
pub use pid::{PidChannel, PidController, PidSettings};
pub use rate::DerivativeSource;
pub use sliding_mode::{
    NominalModel, PAPER_ROV_BOUNDARY_LAYER, PAPER_ROV_DIVISOR, PAPER_ROV_TUNING,
    PAPER_USV_BOUNDARY_LAYER, PAPER_USV_DIVISOR, PAPER_USV_TUNING, ROV_BANDWIDTH,
    SlidingModeChannel, SlidingModeController, SlidingModeSettings, SlidingSurface, USV_BANDWIDTH,
    boundary_layer_saturation,
};

#[cfg(feature = "std")]
mod excitation;
mod umodel;

#[cfg(feature = "std")]
pub use excitation::{Excitation, ExcitationSignal};
pub use umodel::{ImcFilter, UModelController, UModelSettings};
