//! Integration tests of umv-scenario: every shipped scenario parses and validates, and each
//! kind of malformed file is refused with the field, the position and the reason; the
//! identification file and model-file paths.

mod errors;
mod identify;
mod shipped;
mod support;
mod sweep;
mod vehicle;
