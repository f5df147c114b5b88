//! Integration tests of umv-plant (one test binary; one module per concept).

mod actuator;
mod bluerov2;
mod disturbance;
mod errors;
mod kinematics;
mod lti;
mod rigid_body;
mod rk4;
mod rov;
mod rov_derivative;
mod settings;
mod thruster_faults;
mod thrusters;
mod usv3dof;
mod usv_paper;
mod vehicle_description;
