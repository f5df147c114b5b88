//! The paper's USV experiment on the coupled 3-DOF vessel (`usv3_paper`, `usv3_realistic`):
//! the sway disturbance is the force whose steady sway is the paper's 0.01 m/s, the
//! realistic limits can fly the schedule, and the unlimited mode's effort budget is the
//! realistic mode's limits.

use nalgebra::Vector3;
use umv_plant::{Plant, Usv3Dof, Usv3DofParams};
use umv_scenario::{EventSpec, PlantSpec, Scenario};

use crate::support::scenario;

/// The paper's sway-speed disturbance (Section V-B), m/s.
const PAPER_SWAY_MPS: f64 = 0.01;

/// The two scenarios with their plant parameters and force limits.
fn both() -> [(Scenario, Usv3DofParams, Option<[f64; 2]>); 2] {
    ["usv3_paper.toml", "usv3_realistic.toml"].map(|file| {
        let scenario = scenario(file);
        let PlantSpec::Usv3Dof(spec) = &scenario.plant else {
            panic!("{file}: not the 3-DOF vessel");
        };
        let (params, limits) = (spec.params, spec.force_limits);
        (scenario, params, limits)
    })
}

/// Each scenario's only event is the constant sway force from t = 0 whose steady sway alone
/// (u = r = 0, Eq. 75: d₂₂(v, 0) v = F_v) is 0.01 m/s, F_v = (Y_v + Y_|v|v · 0.01) · 0.01;
/// and the plant under that force alone, from rest, settles at 0.01 m/s of sway with no
/// surge or yaw.
#[test]
fn the_sway_force_gives_the_papers_sway_speed_in_the_dynamics() {
    for (scenario, p, _) in both() {
        let closed_form = (p.sway_linear + p.sway_abs_v * PAPER_SWAY_MPS) * PAPER_SWAY_MPS;
        let [EventSpec::Force { time_s, force }] = scenario.events.as_slice() else {
            panic!("{}: one force event expected", scenario.name);
        };
        assert_eq!(*time_s, 0.0, "{}", scenario.name);
        assert_eq!(force.len(), 3);
        assert!(force[0] == 0.0 && force[2] == 0.0, "{force:?}");
        assert!(
            (force[1] - closed_form).abs() <= 1e-9 * closed_form,
            "{}: F_v = {} against the closed form {closed_form}",
            scenario.name,
            force[1]
        );
        let mut usv = Usv3Dof::new(p).expect("valid");
        usv.set_disturbance_force(&Vector3::from_column_slice(force))
            .expect("finite");
        // The sway time constant at 0.01 m/s is m₂₂ / (Y_v + 2 Y_|v|v |v|) ≈ 21 s: 400 s
        // is 19 of them.
        for _ in 0..8_000 {
            usv.step(0.05, &[0.0, 0.0]).expect("finite");
        }
        let [_, _, psi, u, v, r] = usv.state() else {
            panic!("six states");
        };
        assert!(
            (v - PAPER_SWAY_MPS).abs() < 1e-7,
            "{}: steady sway {v}",
            scenario.name
        );
        assert!(psi.abs() < 1e-12 && u.abs() < 1e-12 && r.abs() < 1e-12);
    }
}

/// The realistic limits suffice for the schedule: the surge force limit holds more than the
/// top speed of 0.8 m/s (d₁₁(0.8) · 0.8 ≈ 4.43 N needs less than half of it), and the yaw
/// moment limit arrests the steady turn of 0.1 rad/s at 0.8 m/s, whose moment
/// d₃₃ r − (m₁₁ − m₂₂) u v (with the sway v at which Eq. 75 settles in that turn) needs more
/// than half of it; the unlimited mode's effort budget is those limits.
#[test]
fn the_realistic_limits_fly_the_schedule_and_are_the_papers_budget() {
    let [(paper, _, unlimited), (_, p, limits)] = both();
    assert_eq!(unlimited, None, "the paper's mode limits no force");
    let [yaw_limit, surge_limit] = limits.expect("the realistic mode limits the forces");
    let budget = paper.effort_budget.expect("an effort budget");
    assert_eq!(budget.peak, vec![yaw_limit, surge_limit]);

    let top = 0.8;
    let surge_need = (p.surge_linear + p.surge_abs_u * top + p.surge_u2 * top * top) * top;
    assert!(
        surge_need < 0.5 * surge_limit,
        "{surge_need} N of {surge_limit}"
    );

    // Steady turn at r, u: 0 = −m₁₁ u r − d₂₂(v, r) v, solved for v by bisection (the
    // right-hand side decreases in v).
    let (u, r) = (top, 0.1);
    let sway = |v: f64| {
        -p.m11_kg * u * r - (p.sway_linear + p.sway_abs_v * v.abs() + p.sway_abs_r * r) * v
    };
    let (mut lo, mut hi) = (-2.0, 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if sway(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let v = 0.5 * (lo + hi);
    let d33 = p.yaw_linear + p.yaw_abs_v * v.abs() + p.yaw_abs_r * r;
    let yaw_need = (d33 * r - (p.m11_kg - p.m22_kg) * u * v).abs();
    assert!(
        yaw_need < yaw_limit && yaw_need > 0.5 * yaw_limit,
        "{yaw_need} N m of {yaw_limit} (sway {v} m/s)"
    );
}
