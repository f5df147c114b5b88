//! The U-model IMC controller and its baselines.
//!
//! The crate is being built; see the workspace `README.md`.
#![cfg_attr(not(feature = "std"), no_std)]
