//! Integration tests of umv-ident: the energy relations of Section III, convergence, the
//! horizon pairing, batch identification and its held-out scoring, persistence and bad input.

mod bad_input;
mod batch;
mod energy;
mod identify;
mod learner;
mod model;
mod rbf;
mod support;
