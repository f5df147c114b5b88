//! Controllers for unmanned marine vehicles behind one [`Controller`] trait: the U-model
//! internal-model-control (IMC) adaptive controller of Hussain et al. and the baselines it
//! is compared with.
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
    AndOperator, FUZZY_SETS, FuzzyChannel, FuzzyController, FuzzySettings, RULE_TABLE, SET_PEAKS,
    fuzzy_surface,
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
