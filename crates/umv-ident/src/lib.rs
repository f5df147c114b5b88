//! Online identification of the MIMO U-model.
//!
//! The crate is being built; see the workspace `README.md`.
#![cfg_attr(not(feature = "std"), no_std)]
