//! Thruster faults kept by the plants: a stuck thruster acts on its held input whatever it
//! is commanded, next to a weak one's efficiency.

use nalgebra::{Vector4, Vector6};
use umv_plant::{Plant, PlantError, Rov, RovParams, UsvPaper, UsvPaperParams};

const H: f64 = 0.01;

/// The paper's ROV at rest, level (W = B, r_G = 0, r_B on the z axis: g(η) = 0, and no
/// velocity: no Coriolis or damping), so M ν̇ = τ = T diag(e) f̃: the applied force is the
/// thruster matrix times the commanded forces with the stuck entry replaced by its held
/// force, each scaled by its efficiency.
#[test]
fn a_stuck_thruster_applies_its_held_force_through_the_thruster_matrix() {
    let params = RovParams::paper();
    let mut rov = Rov::new(params.clone()).expect("valid");
    rov.set_thruster_efficiency(&Vector4::new(1.0, 1.0, 0.5, 1.0))
        .expect("valid");
    rov.set_thruster_stuck(1, Some(7.0)).expect("valid");
    let commanded = Vector4::new(10.0, -25.0, 3.0, -4.0);
    let nu_dot: Vector6<f64> = rov.state_derivative(&commanded).fixed_rows::<6>(0).into();

    let held = Vector4::new(10.0, 7.0, 0.5 * 3.0, -4.0);
    let tau = params.thruster_configuration * held;
    let mass = params.rigid_body_mass + params.added_mass;
    let expected = mass.try_inverse().expect("invertible") * tau;
    assert!(
        (nu_dot - expected).amax() <= 1e-12 * expected.amax(),
        "{nu_dot} vs {expected}"
    );
}

/// Over a trajectory, a vehicle with thruster 0 stuck at s is the healthy vehicle commanded
/// s on that thruster, bit for bit, whatever the stuck thruster is commanded; released, it
/// follows its commands again.
#[test]
fn a_stuck_thruster_ignores_its_command_until_released() {
    let mut stuck = Rov::paper().expect("valid");
    stuck.set_thruster_stuck(0, Some(12.0)).expect("valid");
    let mut healthy = Rov::paper().expect("valid");
    for k in 0..200 {
        // k < 200: exact in f64.
        #[allow(clippy::cast_precision_loss)]
        let wild = 40.0 * (0.1 * k as f64).sin();
        stuck.step(H, &[wild, 5.0, -3.0, 2.0]).expect("finite");
        healthy.step(H, &[12.0, 5.0, -3.0, 2.0]).expect("finite");
    }
    assert_eq!(stuck.state(), healthy.state());
    assert_eq!(
        stuck.thruster_faults().stuck(),
        &[Some(12.0), None, None, None]
    );

    stuck.set_thruster_stuck(0, None).expect("valid");
    stuck.step(H, &[-30.0, 5.0, -3.0, 2.0]).expect("finite");
    healthy.step(H, &[12.0, 5.0, -3.0, 2.0]).expect("finite");
    assert_ne!(stuck.state(), healthy.state());
}

#[test]
fn a_stuck_thruster_refuses_a_bad_index_or_force_and_keeps_its_faults() {
    let mut rov = Rov::paper().expect("valid");
    rov.set_thruster_stuck(2, Some(1.0)).expect("valid");
    assert_eq!(
        rov.set_thruster_stuck(4, Some(1.0)),
        Err(PlantError::Dimension {
            what: "thruster index (must be below the number of thrusters)",
            expected: 4,
            got: 4,
        })
    );
    assert!(matches!(
        rov.set_thruster_stuck(2, Some(f64::NAN)),
        Err(PlantError::NonFinite { .. })
    ));
    assert_eq!(
        rov.thruster_faults().stuck(),
        &[None, None, Some(1.0), None]
    );
}

/// The paper USV's stuck thruster delivers its limited stuck command whatever it is
/// commanded, scaled by its efficiency as on the ROV: stuck at 3.5 (limited to 2) with
/// efficiency 0.4, the same surge as a healthy one commanded 0.4 · 2 = 0.8.
#[test]
fn the_paper_usvs_stuck_thruster_delivers_its_limited_command() {
    let params = UsvPaperParams {
        thruster_command_limit: Some(2.0),
        ..UsvPaperParams::default()
    };
    let surge_after = |usv: &mut UsvPaper, command: f64| {
        for _ in 0..300 {
            usv.step(H, &[0.0, command]).expect("finite");
        }
        let mut y = [0.0; 5];
        usv.output(&mut y);
        y[1]
    };
    let mut healthy = UsvPaper::new(params).expect("valid");
    let reference = surge_after(&mut healthy, 0.8);
    let mut faulty = UsvPaper::new(params).expect("valid");
    faulty.set_thruster_efficiency(0.4).expect("valid");
    faulty.set_thruster_stuck(Some(3.5)).expect("valid");
    assert_eq!(faulty.thruster_faults().stuck(), &[Some(3.5)]);
    assert_eq!(
        surge_after(&mut faulty, -1.0).to_bits(),
        reference.to_bits()
    );
}
