//! Monte Carlo robustness sweeps (`umv sweep`): every selected controller of a scenario, run
//! after run, on a plant whose parameters are drawn from the ranges of the scenario's
//! `[sweep]` table and with at most one fault drawn from its list; per-run metrics as CSV
//! rows, an aggregate per controller, a breakdown per fault, box plots.
//!
//! - Draws. Run i draws from ChaCha8 seeded with s_i = splitmix64(S ⊕ splitmix64(i)), S the
//!   sweep seed: its parameters and fault depend on (S, i) only, never on which thread runs
//!   it or on which other runs are in the same process, so a shard (`--shard I/M`: the runs
//!   with i ≡ I mod M) computes exactly the rows the whole sweep would. s_i also seeds the
//!   run's measurement noise.
//! - Uncertainty. Every parameter is a uniform draw from its interval: multiplicative factors
//!   on the nominal mass, inertia, each linear and quadratic damping coefficient and each
//!   thruster gain of the ROV (`umv_scenario::RovUncertaintySpec`); an added mass M_A,ii = (nominal) + f_i M_RB,ii
//!   per degree of freedom (the nominal M_A is zero, DESIGN.md, so a relative range on it
//!   would be void); factors on the paper USV's Nomoto K and T, Eq. 81's gain and the sway
//!   speed (`umv_scenario::UsvPaperUncertaintySpec`, applied through [`umv_plant::UsvPaperParams`]).
//! - Controllers keep their nominal settings: each is built once against the nominal plant
//!   (a batch-initialised U-model fits its excitation run of the nominal plant with the
//!   scenario's seed, exactly as in `umv compare`), and every run starts from a copy.
//! - Faults. One uniform number picks at most one entry of the list, entry j with its
//!   probability p_j (Σ p_j ≤ 1; the rest: no fault); its start time and magnitudes are
//!   uniform in their intervals. The drawn fault is an ordinary `umv_scenario::EventSpec`, added to the
//!   scenario's events through [`crate::RunOptions::extra_events`].
//! - Success (the bounded-tracking criterion of `umv_scenario::SuccessCriterion`): the run completes,
//!   every recorded signal is finite, and every tracked channel's |r − y| stays at or below
//!   its bound outside the settling allowances (the first `settling_allowance_s` after t = 0
//!   and after every reference step of any channel).
//! - A run whose plant refuses a drawn value (e.g. a payload that would make M indefinite)
//!   is a failed run with its reason, not an error of the sweep.

mod draw;
mod run;
mod shard;

pub use draw::{Draw, draw, parameter_names, run_seed};
pub use run::{
    CheckedError, RecordSink, RunRow, SweepOptions, SweepTable, run, selected_controllers, spec_of,
};
pub use shard::Shard;
