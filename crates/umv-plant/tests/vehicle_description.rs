//! Vehicles as data: the paper's ROV as a description reproduces today's model exactly, and
//! validation names the offending field.

use nalgebra::{Vector3, Vector6};
use umv_plant::{
    Allocator, Matrix6Description, Plant, PlantError, Rov, RovParams, VehicleDescription,
};

fn paper_toml() -> VehicleDescription {
    toml::from_str(include_str!("../../../vehicles/paper_rov.toml")).expect("valid TOML")
}

#[test]
fn paper_description_gives_the_paper_parameters_exactly() {
    let description = VehicleDescription::paper_rov(f64::INFINITY);
    description.validate().expect("valid");
    let params = description.rov_params::<4>().expect("valid");
    let paper = RovParams::paper();
    assert_eq!(params.rigid_body_mass, paper.rigid_body_mass);
    assert_eq!(params.added_mass, paper.added_mass);
    assert_eq!(params.damping, paper.damping);
    assert_eq!(params.restoring, paper.restoring);
    assert_eq!(params.thruster_configuration, paper.thruster_configuration);
    assert_eq!(params, paper);
    // The shipped file says the same.
    assert_eq!(paper_toml(), description);
    assert_eq!(
        description.allocator::<4>().expect("valid"),
        Allocator::paper_rov(f64::INFINITY).expect("valid")
    );
}

#[test]
fn paper_description_reproduces_the_trajectory_bit_for_bit() {
    let start = |rov: Rov| {
        rov.with_initial_state(
            &Vector3::new(1.0, -2.0, 3.0),
            &Vector3::new(0.1, -0.05, 0.3),
            &Vector6::new(0.3, 0.1, -0.05, 0.02, 0.01, 0.05),
        )
        .expect("finite")
    };
    let mut from_description = start(paper_toml().rov::<4>().expect("valid"));
    let mut today = start(Rov::paper().expect("valid"));
    for rov in [&mut from_description, &mut today] {
        rov.set_current_ned(&Vector3::new(0.2, -0.1, 0.05))
            .expect("finite");
    }
    for k in 0..3000 {
        let t = f64::from(k) * 0.01;
        let forces = [40.0 * (0.3 * t).sin(), 25.0, -30.0 * (0.1 * t).cos(), 10.0];
        from_description.step(0.01, &forces).expect("finite");
        today.step(0.01, &forces).expect("finite");
        assert_eq!(from_description.state(), today.state(), "step {k}");
    }
}

/// The BlueROV2 preset with one change.
fn bluerov2_with(change: impl FnOnce(&mut VehicleDescription)) -> VehicleDescription {
    let mut d = VehicleDescription::bluerov2_heavy();
    change(&mut d);
    d
}

/// The field an error names, and the error inside.
fn field_of(result: Result<(), PlantError>) -> (String, PlantError) {
    match result {
        Err(PlantError::InField { field, source }) => (field, *source),
        other => panic!("expected a field error, got {other:?}"),
    }
}

#[test]
fn validation_names_the_field() {
    let (field, source) = field_of(bluerov2_with(|d| d.rigid_body.mass_kg = Some(-1.0)).validate());
    assert_eq!(field, "rigid_body.mass_kg");
    assert!(matches!(source, PlantError::OutOfRange { value, .. } if value == -1.0));

    // Added mass that makes M = M_RB + M_A indefinite.
    let (field, source) = field_of(
        bluerov2_with(|d| {
            d.added_mass = Some(Matrix6Description::Diagonal([
                -20.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            ]));
        })
        .validate(),
    );
    assert_eq!(field, "added_mass");
    match source {
        PlantError::NotPositiveDefinite { min_eigenvalue, .. } => {
            assert!((min_eigenvalue - (13.5 - 20.0)).abs() < 1e-9);
        }
        other => panic!("expected NotPositiveDefinite, got {other:?}"),
    }

    // An inertia that is not positive definite.
    let (field, source) = field_of(
        bluerov2_with(|d| {
            d.rigid_body.inertia_kgm2 =
                Some(umv_plant::Matrix3Description::Diagonal([0.26, -0.23, 0.37]));
        })
        .validate(),
    );
    assert_eq!(field, "rigid_body.inertia_kgm2");
    assert!(matches!(source, PlantError::NotPositiveDefinite { .. }));

    // Negative damping.
    let (field, source) = field_of(bluerov2_with(|d| d.damping.quadratic[2] = -190.0).validate());
    assert_eq!(field, "damping");
    assert!(matches!(source, PlantError::OutOfRange { value, .. } if value == -190.0));
    let (field, source) = field_of(
        bluerov2_with(|d| {
            d.damping.linear = Matrix6Description::Diagonal([13.7, 0.0, -33.0, 0.0, 0.8, 0.0]);
        })
        .validate(),
    );
    assert_eq!(field, "damping");
    assert!(matches!(
        source,
        PlantError::NotDissipative { min_eigenvalue, .. } if (min_eigenvalue + 33.0).abs() < 1e-9
    ));

    // Negative buoyancy.
    let (field, source) = field_of(bluerov2_with(|d| d.buoyancy_n = -1.0).validate());
    assert_eq!(field, "buoyancy_n");
    assert!(matches!(source, PlantError::OutOfRange { value, .. } if value == -1.0));

    // A zero thrust direction.
    let (field, source) =
        field_of(bluerov2_with(|d| d.thrusters[2].direction = Some([0.0; 3])).validate());
    assert_eq!(field, "thrusters[2].direction");
    assert!(matches!(source, PlantError::OutOfRange { value, .. } if value == 0.0));

    // Position and column both given.
    let (field, source) = field_of(
        bluerov2_with(|d| d.thrusters[5].configuration_column = Some([0.0; 6])).validate(),
    );
    assert_eq!(field, "thrusters[5]");
    assert!(matches!(source, PlantError::ExclusiveFields { .. }));

    // r_G that disagrees with a given M_RB.
    let (field, source) = field_of(
        {
            let mut d = VehicleDescription::paper_rov(50.0);
            d.rigid_body.centre_of_gravity_m = [0.0, 0.0, 0.02];
            d
        }
        .validate(),
    );
    assert_eq!(field, "rigid_body.centre_of_gravity_m");
    assert!(
        matches!(source, PlantError::Inconsistent { mismatch, .. } if (mismatch - 2.3).abs() < 1e-12)
    );

    // A thrust limit the T200 cannot reach.
    let (field, source) = field_of(bluerov2_with(|d| d.thrusters[7].max_force_n = 40.0).validate());
    assert_eq!(field, "thrusters[7]");
    assert!(matches!(source, PlantError::OutOfRange { value, .. } if value == 40.0));

    // The message carries the path.
    let message = bluerov2_with(|d| d.thrusters[2].direction = Some([0.0; 3]))
        .validate()
        .expect_err("invalid")
        .to_string();
    assert!(message.contains("`thrusters[2].direction`"), "{message}");
}

#[test]
fn a_thruster_set_that_cannot_produce_a_demanded_dof_is_refused() {
    // Only the four horizontal thrusters: no heave force.
    let horizontal_only = bluerov2_with(|d| {
        d.thrusters.truncate(4);
        d.allocated_dofs = vec![
            umv_plant::Dof::Surge,
            umv_plant::Dof::Sway,
            umv_plant::Dof::Heave,
            umv_plant::Dof::Yaw,
        ];
    });
    let (field, source) = field_of(horizontal_only.validate());
    assert_eq!(field, "allocated_dofs");
    assert!(
        matches!(
            source,
            PlantError::UnreachableDof {
                dof: "heave",
                rank: 2,
                selected: 4
            }
        ),
        "{source:?}"
    );
    // Asking only for what they can produce is accepted.
    let mut planar = horizontal_only;
    planar.allocated_dofs = vec![
        umv_plant::Dof::Surge,
        umv_plant::Dof::Sway,
        umv_plant::Dof::Yaw,
    ];
    planar
        .validate()
        .expect("surge, sway and yaw are reachable");

    // The paper's T: roll is −0.414 × sway on thrusters 3 and 4.
    let mut paper = VehicleDescription::paper_rov(50.0);
    paper.allocated_dofs = vec![umv_plant::Dof::Sway, umv_plant::Dof::Roll];
    let (field, source) = field_of(paper.validate());
    assert_eq!(field, "allocated_dofs");
    assert!(matches!(
        source,
        PlantError::UnreachableDof {
            dof: "roll",
            rank: 1,
            selected: 2
        }
    ));
}

#[test]
fn directions_are_normalised() {
    let unit = VehicleDescription::bluerov2_heavy();
    let scaled = bluerov2_with(|d| d.thrusters[4].direction = Some([0.0, 0.0, -3.5]));
    let a = unit.thruster_configuration().expect("valid");
    let b = scaled.thruster_configuration().expect("valid");
    assert!((a - b).amax() < 1e-15);
}

#[test]
fn files_are_checked_strictly() {
    let text = include_str!("../../../vehicles/paper_rov.toml");
    let unknown = text.replace("substeps = 1", "substeps = 1\nsubstep = 2");
    let error = toml::from_str::<VehicleDescription>(&unknown).expect_err("unknown field");
    assert!(error.to_string().contains("substep"), "{error}");
    // A missing thruster limit is an error, not a silent default.
    let missing = text.replacen("min_force_n = -inf\n", "", 1);
    assert!(toml::from_str::<VehicleDescription>(&missing).is_err());
    // Building for the wrong number of thrusters.
    assert!(matches!(
        paper_toml().rov::<8>(),
        Err(PlantError::InField { ref field, ref source })
            if field == "thrusters"
                && matches!(**source, PlantError::Dimension { expected: 8, got: 4, .. })
    ));
    // The description's current reaches the model.
    let mut drifting = paper_toml();
    drifting.current_ned_mps = [0.5, 0.0, 0.0];
    let mut rov = drifting.rov::<4>().expect("valid");
    for _ in 0..100 {
        rov.step(0.1, &[0.0; 4]).expect("finite");
    }
    assert!(rov.state()[10] > 0.5, "carried north by the current");
}

#[test]
fn table_2_is_a_geometry_up_to_its_rounding() {
    // Table 2 prints T, not the geometry, so the paper preset gives T by columns. T is
    // nonetheless the T of thrusters 1–2 pushing forward at y = ∓0.31 m, z = −0.016 m and
    // thrusters 3–4 pushing along (0, ±1, 1)/√2 at x = 0.012·√2 m, y = ∓0.293/√2 m,
    // z = 0 (r × d = (±y, −x, ±x)/√2 up to the signs of d, i.e. K = ∓0.293, M = −0.012, N = ±0.012): the
    // columns agree to the four digits printed (0.7071 for 1/√2).
    let s = std::f64::consts::SQRT_2;
    let geometry = [
        ([0.0, -0.31, -0.016], [1.0, 0.0, 0.0]),
        ([0.0, 0.31, -0.016], [1.0, 0.0, 0.0]),
        ([0.012 * s, -0.293 * s, 0.0], [0.0, 1.0, 1.0]),
        ([0.012 * s, 0.293 * s, 0.0], [0.0, -1.0, 1.0]),
    ];
    let mut description = VehicleDescription::paper_rov(50.0);
    for (thruster, (r, d)) in description.thrusters.iter_mut().zip(geometry) {
        thruster.configuration_column = None;
        thruster.position_m = Some(r);
        thruster.direction = Some(d);
    }
    let from_geometry = description.thruster_configuration().expect("valid");
    let table_2 = umv_plant::paper_rov_configuration();
    for i in 0..6 {
        for j in 0..4 {
            assert!(
                (from_geometry[(i, j)] - table_2[(i, j)]).abs() < 5e-5,
                "T[{i}][{j}]"
            );
        }
    }
}
