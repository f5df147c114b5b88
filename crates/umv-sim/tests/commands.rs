//! What a controller commands on a 6-DOF vehicle (docs/DESIGN.md §8.5): the thruster-level
//! U-model within every thruster's box, its inverse against the closed forms of Table 2's
//! thruster matrix, the heading on the circle, and the 4-DOF U-model on the BlueROV2
//! mission.

use umv_inverse::{Limits, PolynomialModel, Solver, SolverSettings, Vector};
use umv_plant::paper_rov_configuration;
use umv_scenario::{CommandInterface, ControllerSpec, Scenario};
use umv_sim::metrics::Reading;
use umv_sim::{HEADING_CHANNEL, Record, RunOptions, Vehicle, build, run_loop, wrap_angle};

use crate::support::{scenario, text};

/// The first-degree model G(f) = B f whose rows are Table 2's rows `rows` of T, and the
/// solver's answer for the target `tau` inside ±`limit` from f = 0.
fn solve_rows(rows: &[usize], tau: &[f64], limit: f64) -> Vector {
    let t = paper_rov_configuration();
    let mut model = PolynomialModel::new(rows.len(), 4, 1).expect("valid");
    for (i, &row) in rows.iter().enumerate() {
        let coefficients: Vec<f64> = (0..4).map(|j| t[(row, j)]).collect();
        model.set_row(i, 0.0, &coefficients).expect("finite");
    }
    let limits = Limits::new(&[-limit; 4], &[limit; 4]).expect("valid");
    let mut target = Vector::zeros();
    target.as_mut_slice()[..tau.len()].copy_from_slice(tau);
    let solver = Solver::new(SolverSettings::default()).expect("valid");
    let (f, report) = solver
        .solve(&model, &target, &Vector::zeros(), &limits)
        .expect("solves");
    assert!(report.converged, "{report:?}");
    f
}

/// On the square block of T the allocator uses (surge, sway, heave, yaw), a feasible body
/// force τ is met exactly by the thruster-level inverse, with the forces of the closed form:
/// f₃,₄ = (Z ± Y)/(2a) from sway a(f₃ − f₄) = Y and heave a(f₃ + f₄) = Z (a = 0.7071), and
/// f₁,₂ = (X ± d)/2 from surge f₁ + f₂ = X and yaw 0.31 (f₁ − f₂) + 0.012 (f₃ − f₄) = N,
/// d = (N − 0.012 Y/a)/0.31.
#[test]
fn on_the_square_block_the_inverse_meets_the_body_force_in_closed_form() {
    // Table 2 prints 1/√2 as 0.7071: the closed forms use T's own entry.
    let a = paper_rov_configuration()[(1, 2)];
    for tau in [
        [40.0, -20.0, 30.0, 5.0],
        [-60.0, 35.0, 20.0, -8.0],
        [0.0, 0.0, 0.0, 1.0],
    ] {
        let [x, y, z, n] = tau;
        let f = solve_rows(&[0, 1, 2, 5], &tau, 50.0);
        let d = (n - 0.012 * y / a) / 0.31;
        let expected = [
            (x + d) / 2.0,
            (x - d) / 2.0,
            (z + y) / (2.0 * a),
            (z - y) / (2.0 * a),
        ];
        let achieved =
            paper_rov_configuration() * nalgebra::Vector4::from_column_slice(&f.as_slice()[..4]);
        for (i, row) in [0, 1, 2, 5].into_iter().enumerate() {
            assert!(
                (achieved[row] - tau[i]).abs() < 1e-9,
                "{tau:?}: T f = {achieved:?}"
            );
        }
        for (j, e) in expected.iter().enumerate() {
            assert!(
                (f[j] - e).abs() < 1e-9,
                "{tau:?}: f = {f:?}, closed form {expected:?}"
            );
            assert!(f[j].abs() <= 50.0);
        }
    }
}

/// From the (x, y, z) rows alone (r = 3 < n = 4) the inverse gives the minimum-norm forces
/// f₁ = f₂ = X/2 (nothing along the null space f₁ = −f₂, a pure yaw moment); when sway and
/// heave together ask more of thruster 3 than its limit, it holds f₃ at the limit and gives
/// the least-squares f₄ = (Z − Y)/(2a) for the rest, inside the box.
#[test]
fn from_the_body_rows_alone_the_inverse_is_minimum_norm_inside_the_box() {
    // Table 2 prints 1/√2 as 0.7071: the closed forms use T's own entry.
    let a = paper_rov_configuration()[(1, 2)];
    let [x, y, z] = [40.0, 20.0, -30.0];
    let f = solve_rows(&[0, 1, 2], &[x, y, z], 50.0);
    let expected = [x / 2.0, x / 2.0, (z + y) / (2.0 * a), (z - y) / (2.0 * a)];
    for (j, e) in expected.iter().enumerate() {
        assert!(
            (f[j] - e).abs() < 1e-9,
            "f = {f:?}, closed form {expected:?}"
        );
    }
    // Y = Z = 60 N asks f₃ = 120/(2a) ≈ 84.9 N of a 50 N thruster.
    let f = solve_rows(&[0, 1, 2], &[x, 60.0, 60.0], 50.0);
    let expected = [x / 2.0, x / 2.0, 50.0, 0.0];
    for (j, e) in expected.iter().enumerate() {
        assert!((f[j] - e).abs() < 1e-6, "f = {f:?}, expected {expected:?}");
    }
}

/// The thruster-level U-model on the realistic ROV: every command of the run is finite and
/// inside its thruster's ±50 N, and the limits bind (some thruster is commanded at its
/// limit, so the check is not vacuous).
#[test]
fn the_thruster_level_umodel_commands_stay_in_every_thrusters_box() {
    let mut scenario = scenario("rov_realistic.toml");
    scenario.duration_s = 20.0;
    let run =
        umv_sim::run_one(&scenario, "u-model-thrusters", &RunOptions::default()).expect("runs");
    assert!(run.scores.summary.completed, "{:?}", run.record.failure);
    assert_eq!(run.record.command_names, ["f1_n", "f2_n", "f3_n", "f4_n"]);
    let mut largest: f64 = 0.0;
    for u in &run.record.command {
        assert!(u.is_finite() && u.abs() <= 50.0, "command {u} N");
        largest = largest.max(u.abs());
    }
    assert!(largest >= 50.0 - 1e-9, "largest command {largest} N");
}

/// The BlueROV2 scenario `file` with `reference` (TOML lines of the channel list) over
/// `duration_s`, the 4-DOF U-model's excitation run `excitation_s` long.
fn bluerov2_variant(file: &str, reference: &str, duration_s: f64, excitation_s: f64) -> Scenario {
    let original = text(file);
    let start = original.find("[reference]\n").expect("a [reference] table");
    let end = start + original[start..].find("\n]\n").expect("the list ends") + 3;
    let replaced = format!(
        "{}[reference]\nchannels = [\n{reference}]\n{}",
        &original[..start],
        &original[end..]
    );
    let path = format!("{}/../../scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    let mut scenario = Scenario::from_toml(&replaced, &path).unwrap_or_else(|err| panic!("{err}"));
    scenario.duration_s = duration_s;
    scenario.tables.clear();
    for spec in &mut scenario.controllers {
        if let ControllerSpec::Umodel(spec) = spec
            && let umv_scenario::Initialisation::Batch { duration_s, .. } = &mut spec.initialisation
        {
            *duration_s = excitation_s;
        }
    }
    scenario
}

/// Facing 179°, the 4-DOF U-model (no heading loop) is asked for −179°: the heading error
/// is on the circle, so it turns 2° through south (the heading never leaves 180° ± 2.5°,
/// where the long way round would sweep through north) and settles there, the position
/// held meanwhile.
#[test]
fn the_4dof_umodel_turns_the_short_way_across_south() {
    let reference = "    { times_s = [0.0], values = [0.0] },\n".repeat(3)
        + "    { times_s = [0.0, 5.0], values = [179.0, -179.0], unit = \"degrees\" },\n";
    let scenario = bluerov2_variant("bluerov2_mission.toml", &reference, 15.0, 30.0);
    let spec = scenario
        .controller("u-model-4dof")
        .expect("in the scenario");
    assert_eq!(spec.commands(), CommandInterface::BodyYaw);
    let mut vehicle = Vehicle::new(&scenario.plant, None)
        .and_then(|v| v.with_commands(spec.commands()))
        .expect("builds");
    vehicle
        .set_initial_heading(179.0_f64.to_radians())
        .expect("finite");
    let controller = build(&scenario, spec, &vehicle, scenario.seed).expect("builds");
    let mut record = Record::default();
    run_loop(
        &scenario,
        vehicle,
        controller,
        &RunOptions::default(),
        scenario.seed,
        &mut record,
    )
    .expect("runs");
    assert!(record.failure.is_none(), "{:?}", record.failure);
    let c = HEADING_CHANNEL;
    let headings: Vec<f64> = Record::channel(&record.output, record.measured, c).collect();
    for (k, psi) in headings.iter().enumerate() {
        let from_south = wrap_angle(psi - std::f64::consts::PI).to_degrees();
        assert!(
            from_south.abs() <= 2.5,
            "t = {} s: ψ = {psi} rad",
            k as f64 * 0.01
        );
    }
    let errors: Vec<f64> = record.error(c).collect();
    let worst = errors
        .iter()
        .fold(0.0_f64, |m, e| m.max(e.abs()))
        .to_degrees();
    assert!(worst <= 2.5, "largest heading error {worst}°");
    let last = errors.last().expect("samples").to_degrees();
    assert!(last.abs() < 0.1, "final heading error {last}°");
    for axis in 0..3 {
        let drift = record.error(axis).fold(0.0_f64, |m, e| m.max(e.abs()));
        assert!(drift < 0.05, "axis {axis} left its station by {drift} m");
    }
}

/// A U-model flies the BlueROV2 mission in still water (batch-initialised, frozen): every
/// waypoint is reached and held (each axis within 1 cm at the end of its 20 s window, the
/// time-optimal move of each axis alone taking about 5 s of it), and every position cell's
/// MSE is at most twice the floor of that axis moving alone under its full command limit
/// (the three axes move at once and share thrusters: a move up to twice as long as each
/// axis's fastest). Returns the run.
fn flies_the_bluerov2_mission_near_the_floor(name: &str) -> umv_sim::RunResult {
    flies_near_the_floor("bluerov2_mission.toml", name)
}

/// [`flies_the_bluerov2_mission_near_the_floor`] on the mission of scenario `file`.
fn flies_near_the_floor(file: &str, name: &str) -> umv_sim::RunResult {
    let scenario = scenario(file);
    let run = umv_sim::run_one(&scenario, name, &RunOptions::default()).expect("runs");
    assert!(run.scores.summary.completed, "{:?}", run.record.failure);
    let axes = umv_sim::reproduction::floor_axes(&scenario)
        .expect("valid")
        .expect("thrust-limited");
    for (t, table) in scenario.tables.iter().enumerate() {
        let floor = umv_sim::floor::rov_floor(&scenario, table, &axes, Reading::Windowed);
        for (w, window) in table.windows_s.iter().enumerate() {
            for (c, (mse, floor)) in run.scores.tables[t][w].iter().zip(&floor[w]).enumerate() {
                if table.channels[c] >= axes.len() {
                    assert!(floor.is_nan(), "no floor is known for the heading");
                    continue;
                }
                let bound = 2.0 * floor;
                assert!(
                    *mse <= bound,
                    "{name} {window:?}, channel {c}: {mse} vs 2 × floor {bound}"
                );
            }
            let end = (window[1] / scenario.sample_period_s).round() as usize - 1;
            for c in 0..3 {
                let error = run.record.error(c).nth(end).expect("a sample");
                assert!(
                    error.abs() < 0.01,
                    "{name} {window:?}, channel {c}: error {error} m"
                );
            }
        }
    }
    run
}

#[test]
fn the_umodel_flies_the_bluerov2_mission_near_the_floor() {
    flies_the_bluerov2_mission_near_the_floor("u-model");
}

/// The 4-DOF U-model, commanding the yaw moment itself, flies the mission as the 3-DOF one
/// behind the heading loop does ([`flies_the_bluerov2_mission_near_the_floor`]), and holds
/// the heading within 2° of north throughout: a heading error turns every body demand by as
/// much, so 2° moves a straight leg's path sideways by at most sin 2° ≈ 3.5 % of its length.
#[test]
fn the_4dof_umodel_flies_the_bluerov2_mission_holding_its_heading() {
    let run = flies_the_bluerov2_mission_near_the_floor("u-model-4dof");
    assert_eq!(run.record.command_names, ["X_n", "Y_n", "Z_n", "N_nm"]);
    let worst = run
        .record
        .error(HEADING_CHANNEL)
        .fold(0.0_f64, |m, e| m.max(e.abs()))
        .to_degrees();
    assert!(worst <= 2.0, "heading error up to {worst}°");
}

/// An earth-fixed demand is the body demand turned by the heading: from rest at headings
/// around the circle, a vehicle commanded (X_e, Y_e, Z) with `commands = "earth"` follows,
/// to round-off, the trajectory of one commanded the body demand
/// (X, Y) = (cos ψ X_e + sin ψ Y_e, −sin ψ X_e + cos ψ Y_e) computed here from its measured ψ
/// (Fossen 2011, Eq. 2.18); and a northward demand moves it north whatever way it faces.
/// (The trajectories are not bit for bit the same: the vehicle turns at its state's yaw
/// angle, the test at the measured, unwrapped heading.)
#[test]
fn an_earth_fixed_demand_is_the_body_demand_turned_by_the_heading() {
    let scenario = scenario("bluerov2_turns.toml");
    let demand = [20.0, 0.0, 5.0];
    for heading_deg in [0.0_f64, 30.0, 90.0, 180.0, -135.0] {
        let at_heading = |commands| {
            let mut vehicle = Vehicle::new(&scenario.plant, None)
                .and_then(|v| v.with_commands(commands))
                .expect("builds");
            vehicle
                .set_initial_heading(heading_deg.to_radians())
                .expect("finite");
            vehicle.set_heading_reference(heading_deg.to_radians());
            vehicle
        };
        let (mut earth, mut body) = (
            at_heading(CommandInterface::Earth),
            at_heading(CommandInterface::Body),
        );
        let (mut y_earth, mut y_body) = ([0.0; 4], [0.0; 4]);
        for _ in 0..200 {
            body.measure(&mut y_body);
            let (sin, cos) = y_body[HEADING_CHANNEL].sin_cos();
            let turned = [
                cos * demand[0] + sin * demand[1],
                -sin * demand[0] + cos * demand[1],
                demand[2],
            ];
            earth.step(0.01, &demand).expect("steps");
            body.step(0.01, &turned).expect("steps");
            earth.measure(&mut y_earth);
            body.measure(&mut y_body);
            for (a, b) in y_earth.iter().zip(&y_body) {
                assert!(
                    (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                    "{heading_deg}°: {y_earth:?} vs {y_body:?}"
                );
            }
        }
        // Facing along a body axis the force is along one principal axis of the added mass
        // and damping, so the path is straight north; at an oblique heading surge and sway
        // answer differently (the vehicle's M_A and D differ between them) and it leans.
        let (north, east) = (y_earth[0], y_earth[1]);
        let lean = if heading_deg % 90.0 == 0.0 { 0.02 } else { 0.1 };
        assert!(north > 0.3, "{heading_deg}°: moved {north} m north in 2 s");
        assert!(
            east.abs() < lean * north,
            "{heading_deg}°: {east} m east for {north} m north"
        );
    }
}

/// On the mission that turns at every waypoint (north, east, south), the U-model whose
/// input gains are those of north fails once the vehicle faces south (its body demand then
/// pushes the wrong way), and the same model commanding the earth-fixed demand flies it as
/// the still-water mission ([`flies_the_bluerov2_mission_near_the_floor`]), with the
/// 3-DOF model behind the heading loop and the 4-DOF one steering itself.
#[test]
fn with_an_earth_fixed_demand_the_umodel_flies_a_mission_that_turns() {
    for name in ["u-model-earth", "u-model-4dof-earth"] {
        flies_near_the_floor("bluerov2_turns.toml", name);
    }
    let scenario = scenario("bluerov2_turns.toml");
    let body = umv_sim::run_one(&scenario, "u-model", &RunOptions::default()).expect("runs");
    let facing_south = &body.scores.tables[0][2];
    assert!(
        facing_south[0] > 10.0 * body.scores.tables[0][0][0],
        "body demand facing south: x MSE {} against {} facing north",
        facing_south[0],
        body.scores.tables[0][0][0]
    );
}

/// `wrap_angle` gives the representative in (−π, π]: within it, and a whole number of
/// turns from its argument; ±π map to π.
#[test]
fn angles_wrap_into_the_half_open_circle() {
    use std::f64::consts::{PI, TAU};
    for k in -400..=400 {
        let angle = f64::from(k) * 0.0371 * PI;
        let wrapped = wrap_angle(angle);
        assert!(wrapped > -PI && wrapped <= PI, "{angle} -> {wrapped}");
        let turns = (angle - wrapped) / TAU;
        assert!((turns - turns.round()).abs() < 1e-9, "{angle} -> {wrapped}");
    }
    assert_eq!(wrap_angle(PI), PI);
    assert_eq!(wrap_angle(-PI), PI);
    let step = wrap_angle((-179.0_f64).to_radians() - 179.0_f64.to_radians());
    assert!(
        (step.to_degrees() - 2.0).abs() < 1e-9,
        "{}",
        step.to_degrees()
    );
}
