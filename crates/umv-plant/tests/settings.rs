//! Settings structs read from scenario files (TOML): defaults fill what is left out, unknown
//! keys are rejected.

use umv_plant::{
    CurrentSettings, NomotoSecondOrder, PayloadChange, RovUncertainty, UsvPaperParams, YawModel,
};

#[test]
fn usv_settings_parse_with_defaults() {
    let p: UsvPaperParams = toml::from_str(
        r#"
        sway_speed_mps = 0.02
        [yaw.second_order]
        t3_s = 0.4
        "#,
    )
    .expect("valid TOML");
    assert_eq!(p.sway_speed_mps, 0.02);
    assert_eq!(p.rudder_limit_rad, Some(35f64.to_radians()));
    assert_eq!(
        p.yaw,
        YawModel::SecondOrder(NomotoSecondOrder {
            t3_s: 0.4,
            ..NomotoSecondOrder::default()
        })
    );
    let empty: UsvPaperParams = toml::from_str("").expect("all defaults");
    assert_eq!(empty, UsvPaperParams::default());
    assert!(toml::from_str::<UsvPaperParams>("sway_speed = 0.02").is_err());
}

#[test]
fn disturbance_and_uncertainty_settings_parse_with_defaults() {
    let u: RovUncertainty = toml::from_str(
        r#"
        mass_scale = 1.2
        quadratic_damping_scale = [1.0, 1.0, 1.0, 1.0, 1.0, 0.5]
        "#,
    )
    .expect("valid TOML");
    assert_eq!(u.mass_scale, 1.2);
    assert_eq!(u.inertia_scale, 1.0);
    assert_eq!(u.quadratic_damping_scale[5], 0.5);
    assert!(u.thruster_gain_scale.is_empty());
    let c: CurrentSettings = toml::from_str("speed_mps = 0.3\nseed = 9").expect("valid TOML");
    assert_eq!((c.speed_mps, c.seed, c.time_constant_s), (0.3, 9, 60.0));
    let p: PayloadChange =
        toml::from_str("time_s = 20.0\nmass_kg = 5.0\nposition_m = [0.1, 0.0, 0.0]")
            .expect("valid");
    assert_eq!(p.buoyancy_n, 0.0);
    assert!(toml::from_str::<PayloadChange>("mass = 5.0").is_err());
    // Round trip.
    let text = toml::to_string(&u).expect("serialisable");
    assert_eq!(toml::from_str::<RovUncertainty>(&text).expect("parses"), u);
}

#[test]
fn vehicle_parameters_round_trip() {
    let paper = umv_plant::RovParams::paper();
    let text = toml::to_string(&paper).expect("serialisable");
    let back: umv_plant::RovParams = toml::from_str(&text).expect("parses");
    assert_eq!(back, paper);
    let ship = umv_plant::Usv3DofParams::cybership2();
    let back: umv_plant::Usv3DofParams =
        toml::from_str(&toml::to_string(&ship).expect("serialisable")).expect("parses");
    assert_eq!(back, ship);
}
