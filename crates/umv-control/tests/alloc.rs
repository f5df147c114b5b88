//! The U-model IMC controller allocates nothing per step: 10,000 steady-state closed-loop
//! steps of the paper's structure and of ours (and the guards: a non-finite measurement or
//! reference, a frozen sensor), counted by a global allocator. The same for the FLC in both
//! forms.
//!
//! Its own test binary: a global allocator is per binary. stats_alloc counts without unsafe
//! code of ours.

use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;

use umv_control::{
    Controller, FuzzyController, FuzzyForm, FuzzySettings, RuleTable, UModelController,
};

#[path = "rov_axes.rs"]
#[allow(dead_code)]
mod rov_axes;

use rov_axes::{H, MatchedPlant, Plant3, RovAxes, waypoint};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Number of heap allocations (and reallocations) made while `f` runs.
fn allocations(f: impl FnOnce()) -> usize {
    let region = Region::new(GLOBAL);
    f();
    let change = region.change();
    change.allocations + change.reallocations
}

/// What a counted stretch of closed loop did.
#[derive(Debug, Default)]
struct Counts {
    allocations: usize,
    adapted: usize,
    iterations: u64,
    held: usize,
    stale: usize,
}

/// Runs `controller` in closed loop with the fixture plant: `warm_up` uncounted steps, then
/// `steps` counted ones. With `guards`, every 100th counted step gets a NaN measurement, the
/// next one a NaN reference, and the next one repeats the previous measurement exactly.
fn run(
    controller: &mut UModelController,
    plant: &mut dyn Plant3,
    warm_up: usize,
    steps: usize,
    guards: bool,
) -> Counts {
    let mut u = [0.0; 3];
    let mut counts = Counts::default();
    let mut previous = plant.output();
    let mut step = |k: usize, counts: &mut Counts| {
        let mut r = waypoint(k as f64 * H);
        let mut y = plant.output();
        if guards && k >= warm_up {
            match k % 100 {
                0 => y = [f64::NAN; 3],
                1 => r[0] = f64::NAN,
                2 => y = previous,
                _ => {}
            }
        }
        controller.step(&r, &y, &mut u).expect("three channels");
        previous = y;
        if let Some(diagnostics) = controller.diagnostics() {
            counts.adapted += usize::from(diagnostics.flags.adapted);
            counts.iterations += u64::from(diagnostics.solver_iterations);
            counts.held += usize::from(diagnostics.flags.non_finite_input);
            counts.stale += usize::from(diagnostics.flags.stale_input);
        }
        assert!(u.iter().all(|v| v.is_finite()));
        plant.step(&u);
    };
    for k in 0..warm_up {
        step(k, &mut counts);
    }
    counts = Counts::default();
    counts.allocations = allocations(|| {
        for k in warm_up..warm_up + steps {
            step(k, &mut counts);
        }
    });
    counts
}

/// The whole check, run by `main`: the counter is global, so nothing else may run at the
/// same time.
fn controller_steps_allocate_nothing() {
    // The counter sees an allocation when there is one.
    let region = Region::new(GLOBAL);
    std::hint::black_box(Vec::<f64>::with_capacity(4));
    assert_eq!(region.change().allocations, 1);

    for (name, build, matched) in [
        ("paper", rov_axes::paper as fn() -> UModelController, false),
        ("ours", rov_axes::ours, false),
        ("matched", rov_axes::matched, true),
    ] {
        let mut controller = build();
        let mut plant: Box<dyn Plant3> = if matched {
            Box::new(MatchedPlant::new())
        } else {
            Box::new(RovAxes::default())
        };
        let steady = run(&mut controller, plant.as_mut(), 500, 10_000, false);
        assert_eq!(
            steady.allocations, 0,
            "{name}: {steady:?} in 10,000 steady-state steps"
        );
        // The hot path really ran: the model learned and the inverse iterated.
        assert!(
            steady.adapted > 0 && steady.iterations > 0,
            "{name}: {steady:?}"
        );

        let guarded = run(&mut controller, plant.as_mut(), 500, 1_000, true);
        assert_eq!(
            guarded.allocations, 0,
            "{name}: {guarded:?} with the guards"
        );
        assert_eq!(
            (guarded.held, guarded.stale),
            (20, 10),
            "{name}: {guarded:?}"
        );
    }
}

/// The FLC on the fixture plant, position and incremental forms, with the guards of [`run`]
/// (a NaN measurement, then a NaN reference, every 100 steps).
fn fuzzy_steps_allocate_nothing() {
    for form in [FuzzyForm::Position, FuzzyForm::Incremental] {
        let settings = FuzzySettings {
            error_gain: 0.2,
            rate_gain: 1.0,
            output_gain: 133.0,
            form,
            rule_table: RuleTable::Pattern,
            derivative_filter_s: 0.05,
            ..FuzzySettings::default()
        };
        let mut controller =
            FuzzyController::new(&[settings; 3], H, rov_axes::limits()).expect("valid");
        let mut plant = RovAxes::default();
        let mut u = [0.0; 3];
        let mut step = |k: usize, held: &mut usize| {
            let mut r = waypoint(k as f64 * H);
            let mut y = plant.output();
            match k % 100 {
                0 => y = [f64::NAN; 3],
                1 => r[0] = f64::NAN,
                _ => {}
            }
            controller.step(&r, &y, &mut u).expect("three channels");
            if let Some(diagnostics) = controller.diagnostics() {
                *held += usize::from(diagnostics.flags.non_finite_input);
            }
            assert!(u.iter().all(|v| v.is_finite()));
            plant.step(&u);
        };
        let mut held = 0;
        for k in 1..500 {
            step(k, &mut held);
        }
        held = 0;
        let allocations = allocations(|| {
            for k in 500..10_500 {
                step(k, &mut held);
            }
        });
        assert_eq!(allocations, 0, "{form:?}: 10,000 steps");
        assert_eq!(held, 200, "{form:?}: the guards ran");
    }
}

/// The binary has no test harness (`harness = false`): its only thread is this one, so the
/// global counter sees nothing but the code under test.
fn main() {
    controller_steps_allocate_nothing();
    fuzzy_steps_allocate_nothing();
    println!("test result: ok. 2 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out");
}
