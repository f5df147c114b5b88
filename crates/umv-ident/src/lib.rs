//! Online identification of the coupled MIMO U-model (Hussain et al., Section II-B and
//! Section III).
//!
//! For r outputs and n inputs, row ρ of the model predicts, in scaled units,
//!
//! ```text
//! ŷ_{k+H,ρ} = W_ρ·φ(z_{k,ρ}) + A_ρ·z_k + b_ρ + Σ_{j=1..N} B_{j,ρ}·u_k^{∘j}          (Eqs. 5, 12, 13)
//! φ_m(z) = exp(−(z − c_m)²/β²),  m = 1..K                                         (Eq. 14)
//! ```
//!
//! where u^{∘j} is the element-wise power (Eq. 6), so every output sees every input's powers
//! (the coupling of Eq. 12). The free response B_0 = Wφ + Az + b does not depend on u_k, so the
//! model is a polynomial of degree N in u_k and can be inverted by root solving (Eq. 17). With
//! Φ_ρ = [φ; z; 1; u; …; u^{∘N}] the model is linear in θ_ρ = [W_ρ, A_ρ, b_ρ, B_{1,ρ}, …],
//! and normalised LMS updates it (Eqs. 15–16):
//!
//! ```text
//! θ_ρ ← θ_ρ + μ_ρ e_ρ Φ_ρᵀ,   e_ρ = y_ρ − θ_ρ Φ_ρ,   μ_ρ = μ̄/(ε + ‖Φ_ρ‖²)
//! ```
//!
//! stable for 0 < μ_ρ‖Φ_ρ‖² < 2 (Eq. 58). The paper's structure is H = 1, RBF-only B_0, N = 3,
//! K = 5, θ = 0.1 and μ̄ = 0.3 ([`UModelConfig::paper`], [`Adaptation::paper`]); the horizon H,
//! the linear term and bias, the signal scales and the robust modifications are ours
//! (docs/DESIGN.md, §3 "Prediction horizon" and §9 "Two reproduction modes").
//!
//! - [`UModel`]: parameters, regressor, prediction, Jacobian; nothing allocates after
//!   construction.
//! - [`Nlms`]: the update with its [`LearningRate`] and [`RobustAdaptation`].
//! - [`OnlineLearner`]: the update paired with a horizon H (a preallocated ring of past
//!   regressors).
//! - [`energy`]: the energy relations of Section III, for studies with a known θ*.
//! - [`fit_batch`] (feature `std`): least squares from a logged run, to initialise the model;
//!   [`identify`] fits it on part of a log and scores its [`prediction_rms`] on the rest
//!   beside a linear ARX baseline ([`fit_arx`]).
//! - [`SavedModel`]: save and load with serde.
//!
//! # Example
//!
//! ```
//! use umv_ident::{Adaptation, OnlineLearner, RbfConfig, UModel, UModelConfig};
//!
//! // The paper's USV structure: 2 outputs, 2 inputs, N = 3, K = 5, θ = 0.1, μ̄ = 0.3.
//! let model = UModel::new(UModelConfig::paper(2, 2, RbfConfig::paper_usv()))?;
//! let mut learner = OnlineLearner::new(model, Adaptation::paper())?;
//! for k in 0..100 {
//!     let y = [0.01 * k as f64, 0.2];
//!     learner.observe(&y)?;
//!     // … the controller solves for u_k from learner.free_response_scaled() …
//!     learner.commit(&[0.0, 0.5])?;
//! }
//! # Ok::<(), umv_ident::IdentError>(())
//! ```
//!
//! # References
//!
//! - N. A. A. Hussain, S. S. A. Ali, M. Ovinis, M. R. Arshad, U. M. Al-Saggaf,
//!   "Underactuated coupled nonlinear adaptive control synthesis using U-model for
//!   multivariable unmanned marine robotics", IEEE Access.
//! - A. H. Sayed, *Fundamentals of Adaptive Filtering*, Wiley, 2003 (energy conservation of
//!   nLMS, Chapter 15).
#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

#[cfg(feature = "std")]
mod arx;
#[cfg(feature = "std")]
mod batch;
mod config;
pub mod energy;
mod error;
mod exp;
mod history;
#[cfg(feature = "std")]
mod identify;
mod learner;
mod learning_rate;
mod model;
mod nlms;
mod persist;
mod rbf;

#[cfg(feature = "std")]
pub use arx::{ARX_MIN_PIVOT_RATIO, ArxFit, ArxOrders, fit_arx};
#[cfg(feature = "std")]
pub use batch::{BatchFit, MIN_INVERSE_CONDITION, fit_batch, prediction_rms, predictions};
pub use config::{
    FreeResponse, Horizon, Layout, LinearTerms, MAX_DEGREE, MAX_DIM, MAX_HORIZON, MAX_LAGS,
    MAX_MAGNITUDE, MAX_NEURONS, MIN_SCALE, RbfConfig, UModelConfig,
};
pub use error::IdentError;
pub use history::OutputHistory;
#[cfg(feature = "std")]
pub use identify::{Identification, identify};
pub use learner::{Observation, OnlineLearner};
pub use learning_rate::{Adaptation, DEFAULT_PROJECTION_FACTOR, LearningRate, RobustAdaptation};
pub use model::UModel;
pub use nlms::{Nlms, UpdateReport};
pub use persist::SavedModel;
pub use rbf::Rbf;
