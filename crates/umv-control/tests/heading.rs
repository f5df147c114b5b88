//! The heading-frame wrapper: the inner controller sees body-frame errors
//! R_z(ψ)ᵀ (r − p), checked against an independent rotation (nalgebra's).

use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;
use umv_control::{
    CommandLimits, ControlError, Controller, HeadingFrame, PidController, PidSettings,
    earth_to_body,
};

const H: f64 = 0.01;

/// Proportional-only per-axis controllers with gains `kp` on x, y, z, unlimited.
fn proportional(kp: [f64; 3]) -> PidController {
    let settings = kp.map(|kp| PidSettings {
        kp,
        ..PidSettings::default()
    });
    PidController::new(&settings, H, CommandLimits::unlimited(3)).expect("valid")
}

proptest! {
    #[test]
    fn inner_controller_sees_body_frame_errors(
        psi in -10.0..10.0f64,
        reference in prop::array::uniform3(-20.0..20.0f64),
        position in prop::array::uniform3(-20.0..20.0f64),
        kp in prop::array::uniform3(0.1..100.0f64),
    ) {
        let mut controller = HeadingFrame::new(proportional(kp)).expect("3 channels");
        let mut u = [0.0; 3];
        let measurement = [position[0], position[1], position[2], psi];
        controller.step(&reference, &measurement, &mut u).expect("dims");
        // Body from earth: the inverse of the yaw rotation about z (NED: z down).
        let earth_error = Vector3::from(reference) - Vector3::from(position);
        let body_error = Rotation3::from_axis_angle(&Vector3::z_axis(), psi).inverse() * earth_error;
        for i in 0..3 {
            prop_assert!((u[i] - kp[i] * body_error[i]).abs() < 1e-9 * (1.0 + kp[i] * 40.0),
                "axis {}: {} vs {}", i, u[i], kp[i] * body_error[i]);
        }
    }
}

#[test]
fn heading_east_turns_a_north_error_into_a_port_demand() {
    // ψ = 90°: the bow points east (y), so north (x) lies to port (body −y).
    let (xb, yb) = earth_to_body(core::f64::consts::FRAC_PI_2, 1.0, 0.0);
    assert!(xb.abs() < 1e-15 && (yb + 1.0).abs() < 1e-15);
    let mut controller = HeadingFrame::new(proportional([2.0, 3.0, 4.0])).expect("3 channels");
    let mut u = [0.0; 3];
    let measurement = [0.0, 0.0, 1.0, core::f64::consts::FRAC_PI_2];
    controller
        .step(&[1.0, 0.0, 1.5], &measurement, &mut u)
        .expect("dims");
    assert!(u[0].abs() < 1e-12, "surge {}", u[0]);
    assert!((u[1] + 3.0).abs() < 1e-12, "sway {}", u[1]);
    assert!((u[2] - 4.0 * 0.5).abs() < 1e-12, "heave {}", u[2]);
}

#[test]
fn a_non_finite_heading_holds_x_and_y_but_not_z() {
    let mut controller = HeadingFrame::new(proportional([1.0; 3])).expect("3 channels");
    let mut u = [0.0; 3];
    controller
        .step(&[1.0, 2.0, 3.0], &[0.0, 0.0, 0.0, 0.3], &mut u)
        .expect("dims");
    let held = u;
    controller
        .step(&[1.0, 2.0, 3.0], &[0.0, 0.0, 1.0, f64::NAN], &mut u)
        .expect("dims");
    assert_eq!(&u[..2], &held[..2]);
    assert!((u[2] - 2.0).abs() < 1e-12);
    assert!(
        controller
            .diagnostics()
            .is_some_and(|d| d.flags.non_finite_input)
    );
}

#[test]
fn wrapper_checks_the_inner_dimensions_and_keeps_its_name() {
    let two = PidController::new(&[PidSettings::default(); 2], H, CommandLimits::unlimited(2))
        .expect("valid");
    assert!(matches!(
        HeadingFrame::new(two),
        Err(ControlError::Dimension {
            expected: 3,
            got: 2,
            ..
        })
    ));
    let controller = HeadingFrame::new(proportional([1.0; 3]).with_name("pid-rov")).expect("3");
    assert_eq!(controller.name(), "pid-rov");
    assert_eq!(
        (
            controller.reference_dim(),
            controller.measurement_dim(),
            controller.command_dim()
        ),
        (3, 4, 3)
    );
    assert_eq!(controller.inner().name(), "pid-rov");
}
