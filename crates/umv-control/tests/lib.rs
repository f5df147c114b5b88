//! Integration tests of umv-control (one binary).

mod budget;
mod excitation;
mod fuzzy;
mod gate;
mod guards;
mod heading;
mod pid;
mod plants;
mod recovery;
#[path = "rov_axes.rs"]
#[allow(dead_code)]
mod rov_axes;
mod sliding_mode;
mod umodel;
