//! The guards every baseline shares: fed random finite, huge, NaN and infinite references
//! and measurements, a baseline never panics and always writes finite commands inside its
//! limits; a non-finite input holds the last command and leaves the state untouched.

use proptest::prelude::*;
use umv_control::{
    CommandLimits, ControlError, Controller, DerivativeSource, FuzzyController, FuzzySettings,
    HeadingFrame, NominalModel, PidController, PidSettings, SlidingModeController,
    SlidingModeSettings, SlidingSurface,
};

const H: f64 = 0.01;

/// Which baseline a case builds.
#[derive(Debug, Clone, Copy)]
enum Baseline {
    Fuzzy,
    SlidingMode,
    SlidingModeNominal,
    SlidingModeIntegral,
    Pid,
}

const BASELINES: [Baseline; 5] = [
    Baseline::Fuzzy,
    Baseline::SlidingMode,
    Baseline::SlidingModeNominal,
    Baseline::SlidingModeIntegral,
    Baseline::Pid,
];

/// A 3-channel baseline with gains in the ROV's range and filters on, so every internal
/// state (rates, filters, integrators) is exercised.
fn fuzzy(limits: CommandLimits) -> FuzzyController {
    let s = FuzzySettings {
        error_gain: 0.2,
        rate_gain: 1.0,
        output_gain: 133.0,
        derivative_filter_s: 0.05,
        ..FuzzySettings::default()
    };
    FuzzyController::new(&[s; 3], H, limits).expect("valid")
}

/// The SMC variant of `baseline` (rate surface, with or without the nominal model, or
/// the integral surface).
fn sliding_mode(baseline: Baseline, limits: CommandLimits) -> SlidingModeController {
    let nominal = matches!(baseline, Baseline::SlidingModeNominal).then_some(NominalModel {
        mass: 115.0,
        linear_damping: 26.114,
        quadratic_damping: 145.76,
    });
    let surface = if matches!(baseline, Baseline::SlidingModeIntegral) {
        SlidingSurface::ErrorIntegral
    } else {
        SlidingSurface::ErrorRate
    };
    let s = SlidingModeSettings {
        surface,
        switching_gain: 100.0,
        nominal,
        derivative_filter_s: 0.02,
        ..SlidingModeSettings::default()
    };
    SlidingModeController::new(&[s; 3], H, limits).expect("valid")
}

fn pid(limits: CommandLimits) -> PidController {
    let s = PidSettings {
        kp: 115.0,
        ki: 10.0,
        kd: 200.0,
        derivative_filter_s: 0.05,
        derivative_source: DerivativeSource::Error,
    };
    PidController::new(&[s; 3], H, limits).expect("valid")
}

/// The per-axis baseline, on x, y, z.
fn build(baseline: Baseline, limits: CommandLimits) -> Box<dyn Controller> {
    match baseline {
        Baseline::Fuzzy => Box::new(fuzzy(limits)),
        Baseline::Pid => Box::new(pid(limits)),
        _ => Box::new(sliding_mode(baseline, limits)),
    }
}

/// The same baseline in the ROV's heading frame (measurement [x, y, z, ψ]).
fn build_framed(baseline: Baseline, limits: CommandLimits) -> Box<dyn Controller> {
    let framed: Result<Box<dyn Controller>, ControlError> = match baseline {
        Baseline::Fuzzy => HeadingFrame::new(fuzzy(limits)).map(|c| Box::new(c) as _),
        Baseline::Pid => HeadingFrame::new(pid(limits)).map(|c| Box::new(c) as _),
        _ => HeadingFrame::new(sliding_mode(baseline, limits)).map(|c| Box::new(c) as _),
    };
    framed.expect("3 channels")
}

fn limits(finite: bool) -> CommandLimits {
    if finite {
        CommandLimits::new(vec![-100.0, -70.7, -50.0], vec![100.0, 70.7, 20.0]).expect("limits")
    } else {
        CommandLimits::unlimited(3)
    }
}

/// A signal value: mostly ordinary, sometimes huge, NaN or infinite.
fn signal() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -20.0..20.0f64,
        1 => prop::num::f64::ANY,
        1 => prop_oneof![Just(f64::MAX), Just(f64::MIN), Just(1e300), Just(-1e300)],
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ]
}

fn inside(limits: &CommandLimits, command: &[f64]) -> bool {
    command
        .iter()
        .zip(limits.lower().iter().zip(limits.upper()))
        .all(|(&u, (&lo, &hi))| u.is_finite() && lo <= u && u <= hi)
}

proptest! {
    #[test]
    fn commands_stay_finite_and_inside_the_limits(
        samples in prop::collection::vec((prop::array::uniform3(signal()), prop::array::uniform4(signal())), 1..40),
        finite_limits in any::<bool>(),
    ) {
        for baseline in BASELINES {
            let limits = limits(finite_limits);
            let mut per_axis = build(baseline, limits.clone());
            let mut framed = build_framed(baseline, limits.clone());
            let mut previous = [0.0; 3];
            for (reference, measurement) in &samples {
                let mut u = [f64::NAN; 3];
                per_axis.step(reference, &measurement[..3], &mut u).expect("dims");
                prop_assert!(inside(&limits, &u), "{baseline:?}: {u:?}");
                let any_bad = reference.iter().chain(&measurement[..3]).any(|v| !v.is_finite());
                let flags = per_axis.diagnostics().expect("kept").flags;
                prop_assert_eq!(flags.non_finite_input, any_bad);
                for i in 0..3 {
                    if !reference[i].is_finite() || !measurement[i].is_finite() {
                        prop_assert_eq!(u[i], previous[i], "{:?}: channel {} not held", baseline, i);
                    }
                }
                previous = u;

                let mut u = [f64::NAN; 3];
                framed.step(reference, measurement, &mut u).expect("dims");
                prop_assert!(inside(&limits, &u), "{baseline:?} in heading frame: {u:?}");
                let flags = framed.diagnostics().expect("kept").flags;
                if reference.iter().chain(measurement).any(|v| !v.is_finite()) {
                    prop_assert!(flags.non_finite_input);
                }
            }
            // After any garbage, ordinary inputs still give ordinary commands.
            let mut u = [f64::NAN; 3];
            for _ in 0..3 {
                per_axis.step(&[1.0, 2.0, 3.0], &[0.0, 0.0, 0.0], &mut u).expect("dims");
                prop_assert!(inside(&limits, &u));
                prop_assert!(!per_axis.diagnostics().expect("kept").flags.non_finite_input);
            }
        }
    }

    /// A sample with a non-finite entry is skipped as if it never happened: the commands
    /// that follow are bit-for-bit those of a controller that never saw it.
    #[test]
    fn non_finite_samples_leave_the_state_untouched(
        before in prop::collection::vec(prop::array::uniform3(-5.0..5.0f64), 1..10),
        bad_channel in 0..3usize,
        bad_value in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
        bad_in_reference in any::<bool>(),
        after in prop::collection::vec(prop::array::uniform3(-5.0..5.0f64), 1..10),
    ) {
        let reference = [1.0, -2.0, 0.5];
        for baseline in BASELINES {
            let mut clean = build(baseline, limits(true));
            let mut disturbed = build(baseline, limits(true));
            let (mut u_clean, mut u_disturbed) = ([0.0; 3], [0.0; 3]);
            for y in &before {
                clean.step(&reference, y, &mut u_clean).expect("dims");
                disturbed.step(&reference, y, &mut u_disturbed).expect("dims");
            }
            let held = u_disturbed;
            let (mut bad_reference, mut bad_measurement) = (reference, before[before.len() - 1]);
            if bad_in_reference {
                bad_reference[bad_channel] = bad_value;
            } else {
                bad_measurement[bad_channel] = bad_value;
            }
            disturbed.step(&bad_reference, &bad_measurement, &mut u_disturbed).expect("dims");
            prop_assert_eq!(u_disturbed[bad_channel], held[bad_channel]);
            prop_assert!(disturbed.diagnostics().expect("kept").flags.non_finite_input);
            // The other channels' states have moved on; compare the held channel only.
            for y in &after {
                clean.step(&reference, y, &mut u_clean).expect("dims");
                disturbed.step(&reference, y, &mut u_disturbed).expect("dims");
                prop_assert_eq!(u_clean[bad_channel].to_bits(), u_disturbed[bad_channel].to_bits(),
                    "{:?}: channel {} diverged", baseline, bad_channel);
            }
        }
    }
}

#[test]
fn wrong_lengths_are_errors_and_leave_the_command_untouched() {
    for baseline in BASELINES {
        let mut controller = build(baseline, limits(true));
        let mut u = [7.0; 3];
        let err = controller.step(&[0.0; 2], &[0.0; 3], &mut u);
        assert!(matches!(
            err,
            Err(ControlError::Dimension {
                what: "reference",
                expected: 3,
                got: 2
            })
        ));
        assert!(controller.step(&[0.0; 3], &[0.0; 4], &mut u).is_err());
        assert!(
            controller
                .step(&[0.0; 3], &[0.0; 3], &mut [0.0; 2])
                .is_err()
        );
        assert_eq!(u, [7.0; 3]);
        let mut framed = build_framed(baseline, limits(true));
        assert!(matches!(
            framed.step(&[0.0; 3], &[0.0; 3], &mut u),
            Err(ControlError::Dimension {
                what: "measurement",
                expected: 4,
                got: 3
            })
        ));
        assert!(framed.step(&[0.0; 4], &[0.0; 4], &mut u).is_err());
        assert_eq!(u, [7.0; 3]);
    }
}

#[test]
fn construction_rejects_bad_shapes_and_sample_periods() {
    let s = PidSettings::default();
    assert!(matches!(
        PidController::new(&[s; 3], H, CommandLimits::unlimited(2)),
        Err(ControlError::Dimension {
            expected: 3,
            got: 2,
            ..
        })
    ));
    assert!(PidController::new(&[], H, CommandLimits::unlimited(0)).is_err());
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            FuzzyController::new(&[FuzzySettings::default()], h, CommandLimits::unlimited(1)),
            Err(ControlError::OutOfRange {
                what: "sample_period_s",
                ..
            })
        ));
    }
}

/// Non-finite bounds are refused with the bound in the error; the unlimited box is finite,
/// so the most extreme finite candidate still clamps to a finite command.
#[test]
fn command_limits_must_be_finite() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (lower, upper) in [(bad, 1.0), (-1.0, bad)] {
            match CommandLimits::new(vec![0.0, lower], vec![1.0, upper]) {
                Err(ControlError::OutOfRange { value, .. }) => {
                    assert!(value.is_nan() == bad.is_nan() && (bad.is_nan() || value == bad));
                }
                other => panic!("{lower}, {upper}: expected OutOfRange, got {other:?}"),
            }
        }
        assert!(CommandLimits::symmetric(1, bad).is_err());
    }
    assert!(matches!(
        CommandLimits::new(vec![1.0], vec![-1.0]),
        Err(ControlError::OutOfRange { value: 1.0, .. })
    ));
    let open = CommandLimits::unlimited(2);
    assert!(
        open.lower()
            .iter()
            .chain(open.upper())
            .all(|b| b.is_finite())
    );
    let mut command = [0.0; 2];
    open.apply(&[f64::MAX, f64::MIN], &[0.0, 0.0], &mut command);
    assert_eq!(command, [f64::MAX, f64::MIN]);
    // A PID on the open box emits a finite command for the most extreme finite inputs.
    let mut pid = pid(CommandLimits::unlimited(3));
    let mut u = [0.0; 3];
    pid.step(&[f64::MAX; 3], &[f64::MIN; 3], &mut u)
        .expect("three channels");
    assert!(u.iter().all(|c| c.is_finite()), "{u:?}");
}
