//! Integration tests of umv-scenario: every shipped scenario parses and validates, and each
//! kind of malformed file is refused with the field, the position and the reason.

mod errors;
mod shipped;
mod support;
mod sweep;
mod vehicle;
