//! Described vehicles: the paper's ROV written as a vehicle description (vehicles/
//! paper_rov.toml) runs sample for sample as the built-in ROV does, in the unlimited and the
//! realistic mode and in a current; declared thruster faults reach the allocator.

use nalgebra::Vector6;
use umv_scenario::{EventSpec, Scenario};
use umv_sim::{Record, RunOptions, Vehicle, axis_reach_n, rov_demand_limits, simulate};

use crate::support::text;

/// The shipped scenario `file` with its `[plant]` table replaced by `plant` (TOML lines),
/// parsed as if it lay in `scenarios/`, and its runs cut to `duration_s`.
fn variant(file: &str, plant: &str, duration_s: f64) -> Scenario {
    let original = text(file);
    let start = original.find("[plant]\n").expect("a [plant] table");
    let end = start + original[start..].find("\n\n").expect("the table ends");
    let replaced = format!("{}[plant]\n{plant}{}", &original[..start], &original[end..]);
    let path = format!("{}/../../scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    let mut scenario = Scenario::from_toml(&replaced, &path).unwrap_or_else(|err| panic!("{err}"));
    scenario.duration_s = duration_s;
    scenario
}

/// The built-in ROV form and the described form of scenario `file` (with `limit`, N).
fn both_forms(file: &str, limit: Option<f64>, duration_s: f64) -> (Scenario, Scenario) {
    let limit_line = limit.map_or_else(String::new, |l| format!("\nthrust_limit_n = {l:?}"));
    let builtin = variant(file, &format!("kind = \"rov\"{limit_line}"), duration_s);
    // The built-in ROV's command limits are the design values 2l and 2l/√2 (Table 2's T
    // rounds 1/√2 to 0.7071): the described form is given them explicitly.
    let demand = limit.map_or_else(String::new, |l| {
        format!("\ndemand_limits_n = {:?}", rov_demand_limits(l))
    });
    let described = variant(
        file,
        &format!("kind = \"vehicle\"\nfile = \"../vehicles/paper_rov.toml\"{limit_line}{demand}"),
        duration_s,
    );
    (builtin, described)
}

/// Bit-for-bit equality of two runs, sample by sample (NaN model outputs included).
fn assert_identical(a: &Record, b: &Record, what: &str) {
    assert_eq!(a.samples(), b.samples(), "{what}: samples");
    assert_eq!(a.failure, b.failure, "{what}: failure");
    for (name, x, y) in [
        ("output", &a.output, &b.output),
        ("command", &a.command, &b.command),
        ("measurement", &a.measurement, &b.measurement),
        ("model output", &a.model_output, &b.model_output),
        ("learning rate", &a.learning_rate, &b.learning_rate),
    ] {
        assert_eq!(x.len(), y.len(), "{what}: {name}");
        for (k, (u, v)) in x.iter().zip(y).enumerate() {
            assert!(
                u.to_bits() == v.to_bits(),
                "{what}: {name}[{k}] = {u} vs {v}"
            );
        }
    }
    assert_eq!(a.actuator_saturated, b.actuator_saturated, "{what}");
}

fn check_identity(file: &str, limit: Option<f64>, duration_s: f64) {
    let (builtin, described) = both_forms(file, limit, duration_s);
    assert_eq!(builtin.controllers, described.controllers);
    for spec in &builtin.controllers {
        let options = RunOptions::default();
        let a = simulate(&builtin, spec, &options).expect("runs");
        let b = simulate(&described, spec, &options).expect("runs");
        assert!(a.samples() > 0);
        assert_identical(&a, &b, &format!("{file} / {}", spec.name()));
    }
}

#[test]
fn the_described_paper_rov_reproduces_the_unlimited_mode() {
    check_identity("rov_paper.toml", None, 8.0);
}

#[test]
fn the_described_paper_rov_reproduces_the_realistic_mode() {
    check_identity("rov_realistic.toml", Some(50.0), 8.0);
}

#[test]
fn the_described_paper_rov_reproduces_the_current_scenario() {
    check_identity("rov_current.toml", Some(50.0), 8.0);
}

/// Without `demand_limits_n`, a described vehicle's command limits are what its allocator
/// meets on each axis alone: for the paper's ROV, 2l on X (two unit-gain thrusters) and
/// 2·0.7071·l on Y and Z (Table 2's rounded cos 45°).
#[test]
fn default_command_limits_are_the_allocators_reach() {
    let (_, described) = both_forms("rov_realistic.toml", Some(50.0), 1.0);
    let mut scenario = described;
    let umv_scenario::PlantSpec::Vehicle(spec) = &mut scenario.plant else {
        panic!("a described vehicle")
    };
    spec.demand_limits_n = None;
    let vehicle = Vehicle::new(&scenario.plant, None).expect("builds");
    let Vehicle::Rov(rov) = &vehicle else {
        panic!("four thrusters")
    };
    // Table 2 prints 0.7071, not 1/√2: the described paper ROV keeps the paper's number.
    #[allow(clippy::approx_constant)]
    let cos_45 = 0.7071;
    let expected = [100.0, 2.0 * cos_45 * 50.0, 2.0 * cos_45 * 50.0];
    for (axis, e) in expected.iter().enumerate() {
        let reach = axis_reach_n(rov.allocator(), axis);
        assert!((reach - e).abs() < 1e-6 * e, "axis {axis}: {reach} vs {e}");
    }
    let limits = vehicle.command_limits(&scenario.plant).expect("a box");
    for (axis, e) in expected.iter().enumerate() {
        assert!((limits.upper()[axis] - e).abs() < 1e-6 * e);
    }
}

/// A dead thruster declared on the BlueROV2 Heavy reaches the allocator, which then plans
/// without it; a stuck one is planned around with its known force.
#[test]
fn declared_thruster_faults_reach_the_allocator() {
    let mut scenario = crate::support::scenario("bluerov2_mission.toml");
    scenario.events.clear();
    let mut vehicle = Vehicle::new(&scenario.plant, None).expect("builds");
    vehicle
        .apply(&EventSpec::ThrusterEfficiency {
            time_s: 0.0,
            thruster: 2,
            efficiency: 0.0,
        })
        .expect("applies");
    vehicle
        .apply(&EventSpec::ThrusterEfficiency {
            time_s: 0.0,
            thruster: 5,
            efficiency: 0.5,
        })
        .expect("applies");
    let Vehicle::Rov8(rov) = &vehicle else {
        panic!("eight thrusters")
    };
    let declared = rov.allocator().thruster_efficiency();
    assert_eq!(declared[2], 0.0);
    assert_eq!(declared[5], 0.5);
    assert_eq!(*rov.rov().thruster_efficiency(), *declared);
    // Surge with a dead horizontal thruster: met by the other three, thruster 2 idle.
    let allocation = rov
        .allocator()
        .allocate(&Vector6::new(20.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        .expect("finite");
    assert!(allocation.is_met(), "{:?}", allocation.unmet);
    assert_eq!(allocation.forces_n[2], 0.0);
    vehicle
        .apply(&EventSpec::ThrusterStuck {
            time_s: 0.0,
            thruster: 0,
            force_n: 10.0,
        })
        .expect("applies");
    let Vehicle::Rov8(rov) = &vehicle else {
        panic!("eight thrusters")
    };
    assert_eq!(rov.allocator().thruster_efficiency()[0], 0.0);
}

/// The BlueROV2 scenarios' command box: every corner, with a yaw moment of ±5 N·m for the
/// heading loop and roll and pitch moments of ±2 N·m for the attitude loop on top, is met by
/// the allocator within the T200 limits; well beyond the box it is not.
///
/// The attitude margin is what the vertical thrusters leave at Z = ±70 N: with
/// Σf = ∓70 N and every |f| ≤ 30 N the pair at x = ±0.12 m gives at most 0.12 · 50 = 6 N·m
/// of pitch, of which 0.085 m · 40 N = 3.4 N·m cancels the horizontal thrusters' own moment,
/// leaving 2.6 N·m.
#[test]
fn the_bluerov2_command_box_is_within_the_thrusters_reach() {
    for file in [
        "bluerov2_mission.toml",
        "bluerov2_current.toml",
        "bluerov2_turns.toml",
    ] {
        let scenario = crate::support::scenario(file);
        let vehicle = Vehicle::new(&scenario.plant, None).expect("builds");
        let limits = vehicle.command_limits(&scenario.plant).expect("a box");
        assert_eq!(limits.upper(), [40.0, 40.0, 70.0]);
        let Vehicle::Rov8(rov) = &vehicle else {
            panic!("eight thrusters")
        };
        for corner in 0..64 {
            let sign = |bit: usize| if corner & (1 << bit) == 0 { 1.0 } else { -1.0 };
            let demand = Vector6::new(
                sign(0) * 40.0,
                sign(1) * 40.0,
                sign(2) * 70.0,
                sign(4) * 2.0,
                sign(5) * 2.0,
                sign(3) * 5.0,
            );
            let allocation = rov.allocator().allocate(&demand).expect("finite");
            assert!(
                allocation.is_met(),
                "{file}: {demand:?}: {:?}",
                allocation.unmet
            );
            assert!(allocation.forces_n.amax() <= 30.0);
        }
        let beyond = rov
            .allocator()
            .allocate(&Vector6::new(60.0, 60.0, 0.0, 0.0, 0.0, 0.0))
            .expect("finite");
        assert!(!beyond.is_met());
    }
}

/// The whole thruster chain of the simulated BlueROV2 Heavy (allocator, T200 curve inverse,
/// T200 curve, plant) under a constant surge demand X with the net weight W − B cancelled
/// and the heading held: the surge speed settles at the root of the damping law
/// X = d_l u + d_q u|u| (d_l = 13.7 N·s/m, d_q = 141 N·s²/m²), with no other motion.
#[test]
fn bluerov2_steady_surge_speed_through_the_thrusters() {
    let scenario = crate::support::scenario("bluerov2_mission.toml");
    let umv_scenario::PlantSpec::Vehicle(spec) = &scenario.plant else {
        panic!("a described vehicle")
    };
    let description = spec.description.as_ref().expect("read");
    let net_weight = description.weight_n - description.buoyancy_n;
    for surge in [15.0, -30.0] {
        let mut vehicle = Vehicle::new(&scenario.plant, None).expect("builds");
        for _ in 0..3000 {
            let saturated = vehicle
                .step(0.01, &[surge, 0.0, -net_weight])
                .expect("finite");
            assert!(!saturated);
        }
        let (d_l, d_q) = (13.7, 141.0);
        let x: f64 = surge;
        let expected = x.signum() * (-d_l + (d_l * d_l + 4.0 * d_q * x.abs()).sqrt()) / (2.0 * d_q);
        let Vehicle::Rov8(rov) = &vehicle else {
            panic!("eight thrusters")
        };
        let nu = rov.rov().velocity_body();
        assert!(
            (nu[0] - expected).abs() < 1e-8,
            "u = {} vs {expected}",
            nu[0]
        );
        for (i, v) in nu.iter().enumerate().skip(1) {
            assert!(v.abs() < 1e-8, "ν[{i}] = {v}");
        }
    }
}
