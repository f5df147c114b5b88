//! Inversion of polynomial input models by Newton–Raphson.
//!
//! The crate is being built; see the workspace `README.md`.
#![cfg_attr(not(feature = "std"), no_std)]
