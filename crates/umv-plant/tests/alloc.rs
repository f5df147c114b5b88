//! The per-step hot paths allocate nothing: ROV steps, allocator calls, USV steps, the
//! discrete LTI block and the disturbance samplers, counted by a global allocator.
//!
//! A global allocator is per binary, hence this separate test binary; stats_alloc counts
//! without unsafe code of ours.

use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;

use nalgebra::{SVector, Vector3, Vector4, Vector6};
use umv_plant::{
    Allocator, Current, CurrentSettings, PayloadChange, Plant, Rov, SensorNoise,
    SensorNoiseSettings, TransferFunction, Usv3Dof, Usv3DofParams, UsvPaper, UsvPaperParams,
    VehicleDescription,
};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Number of heap allocations (and reallocations) made while `f` runs. The counter is
/// global, so the checks below run one after another on the only thread (see `main`).
fn allocations(f: impl FnOnce()) -> usize {
    let region = Region::new(GLOBAL);
    f();
    let change = region.change();
    change.allocations + change.reallocations
}

/// One test, so that no other test thread allocates while a loop is counted.
fn the_hot_paths_allocate_nothing() {
    the_counter_sees_allocations();
    ten_thousand_rov_steps_and_allocations_allocate_nothing();
    usv_and_lti_steps_allocate_nothing();
    bluerov2_redistribution_faults_and_actuators_allocate_nothing();
}

fn the_counter_sees_allocations() {
    // The instrument works: a Vec allocates.
    let n = allocations(|| {
        let v: Vec<f64> = std::hint::black_box(vec![1.0; 16]);
        drop(v);
    });
    assert!(n >= 1);
}

fn ten_thousand_rov_steps_and_allocations_allocate_nothing() {
    let mut rov = Rov::paper()
        .and_then(|r| {
            r.with_initial_state(
                &Vector3::zeros(),
                &Vector3::new(0.1, -0.1, 0.2),
                &Vector6::new(0.2, 0.0, 0.0, 0.0, 0.1, 0.0),
            )
        })
        .expect("valid");
    let allocator = Allocator::paper_rov(50.0).expect("valid");
    let mut current = Current::new(&CurrentSettings {
        speed_mps: 0.2,
        speed_std_mps: 0.05,
        direction_std_rad: 0.1,
        time_constant_s: 30.0,
        ..CurrentSettings::default()
    })
    .expect("valid");
    let mut noise = SensorNoise::new(&SensorNoiseSettings {
        std_dev: vec![0.01; 12],
        seed: 3,
    })
    .expect("valid");
    let payload = PayloadChange {
        time_s: 50.0,
        mass_kg: 5.0,
        buoyancy_n: 20.0,
        position_m: [0.1, 0.0, 0.0],
    };
    let mut y = [0.0; 12];
    let mut max_unmet = 0.0f64;
    let mut applied = false;
    let n = allocations(|| {
        for k in 0..10_000 {
            let t = f64::from(k) * 0.01;
            let demand = Vector6::new(30.0 * (0.01 * t).sin(), 20.0, -10.0, 0.0, 0.0, 0.0);
            let alloc = allocator.allocate(&demand).expect("finite");
            max_unmet = max_unmet.max(alloc.unmet.amax());
            let v_c = current.advance(0.01).expect("valid");
            rov.set_current_ned(&v_c).expect("finite");
            rov.set_disturbance_force(&Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.1 * t.sin()))
                .expect("finite");
            if k == 2500 {
                rov.set_thruster_efficiency(&Vector4::new(1.0, 0.7, 1.0, 1.0))
                    .expect("valid");
            }
            if payload.is_due(t) && !applied {
                rov.apply_payload_change(&payload).expect("valid");
                applied = true;
            }
            rov.step(0.01, alloc.forces_n.as_slice()).expect("finite");
            rov.output(&mut y);
            noise.apply(&mut y).expect("12 channels");
        }
    });
    assert_eq!(
        n, 0,
        "{n} heap allocations in 10,000 ROV steps and allocator calls"
    );
    assert!(applied, "the payload change ran inside the counted loop");
    assert!((rov.mass_matrix()[(0, 0)] - 120.0).abs() < 1e-12);
    assert!(y.iter().all(|v| v.is_finite()));
    assert!(max_unmet < 1e-9, "the demands were admissible");
}

fn usv_and_lti_steps_allocate_nothing() {
    let mut usv = UsvPaper::new(UsvPaperParams::default()).expect("valid");
    let mut ship = Usv3Dof::new(Usv3DofParams::cybership2()).expect("valid");
    let mut block = TransferFunction::usv_thruster_eq81()
        .realise::<2>()
        .and_then(|ss| ss.discretise_zoh(0.01))
        .expect("valid");
    let mut y5 = [0.0; 5];
    let mut y6 = [0.0; 6];
    let mut acc = 0.0;
    let n = allocations(|| {
        for k in 0..10_000 {
            let s = (f64::from(k) * 0.001).sin();
            usv.step(0.01, &[0.2 * s, 0.5]).expect("finite");
            usv.output(&mut y5);
            ship.step(0.01, &[2.0, 0.1 * s]).expect("finite");
            ship.output(&mut y6);
            acc += block.step(s);
        }
    });
    assert_eq!(n, 0, "{n} heap allocations in 10,000 USV / LTI steps");
    assert!(acc.is_finite() && y5[1] > 0.0 && y6[1] > 0.0);
}

fn bluerov2_redistribution_faults_and_actuators_allocate_nothing() {
    let mut description = VehicleDescription::bluerov2_heavy();
    for thruster in &mut description.thrusters {
        thruster.time_constant_s = Some(0.1);
    }
    let mut allocator = description.allocator::<8>().expect("valid");
    let mut actuators = description.actuators::<8>().expect("valid");
    let mut rov = description.rov::<8>().expect("valid");
    let (mut saturated, mut met) = (0, 0);
    let n = allocations(|| {
        for k in 0..5000 {
            let t = f64::from(k) * 0.01;
            // Beyond the 85 N surge reach half the time: the redistribution path runs.
            let demand = Vector6::new(
                120.0 * (0.2 * t).sin(),
                20.0 * (0.1 * t).cos(),
                -5.0,
                0.0,
                0.0,
                2.0 * (0.3 * t).sin(),
            );
            if k == 1000 {
                allocator.set_thruster_efficiency(2, 0.0).expect("valid");
                let mut efficiency = SVector::<f64, 8>::repeat(1.0);
                efficiency[2] = 0.0;
                rov.set_thruster_efficiency(&efficiency).expect("valid");
            }
            let allocation = allocator.allocate(&demand).expect("finite");
            if allocation.is_met() {
                met += 1;
            } else {
                saturated += 1;
            }
            let commands = actuators.commands_for_forces(&allocation.forces_n);
            let forces = actuators.step(0.01, &commands).expect("finite");
            rov.step(0.01, forces.as_slice()).expect("finite");
        }
    });
    assert_eq!(
        n, 0,
        "{n} heap allocations in 5,000 BlueROV2 steps with allocation"
    );
    assert!(
        saturated > 100 && met > 100,
        "both paths ran: {saturated} saturated, {met} met"
    );
}

/// The binary has no test harness (`harness = false`): its only thread is this one, so the
/// global counter sees nothing but the code under test.
fn main() {
    the_hot_paths_allocate_nothing();
    println!("test result: ok. 1 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out");
}
