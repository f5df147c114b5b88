//! Integration tests of umv-control (one binary).

mod excitation;
mod fuzzy;
mod gate;
mod guards;
mod heading;
mod pid;
mod plants;
mod recovery;
mod sliding_mode;
mod umodel;
