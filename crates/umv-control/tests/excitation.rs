//! Excitation signals stay inside the limits, hold for the configured times, follow the
//! chirp's closed form and repeat for a seed.

use umv_control::{CommandLimits, Excitation, ExcitationSignal};

const H: f64 = 0.01;

fn steps(amplitude: Vec<f64>) -> ExcitationSignal {
    ExcitationSignal::RandomSteps {
        amplitude,
        min_hold_s: 0.5,
        max_hold_s: 2.0,
    }
}

#[test]
fn random_steps_hold_and_stay_inside_the_limits() {
    let limits = CommandLimits::new(vec![-1.0, -5.0], vec![2.0, 5.0]).expect("valid");
    let mut excitation = Excitation::new(steps(vec![3.0, 4.0]), limits, H, 9).expect("valid");
    let mut u = [0.0; 2];
    let mut trace = Vec::new();
    for _ in 0..10_000 {
        excitation.next(&mut u).expect("sizes");
        assert!(
            (-1.0..=2.0).contains(&u[0]) && (-4.0..=4.0).contains(&u[1]),
            "{u:?}"
        );
        trace.push(u);
    }
    // Runs of equal values last between the hold times (the first and last may be cut, and
    // two clipped levels in a row may merge, so look at channel 1, never clipped).
    let mut runs = Vec::new();
    let mut length = 1;
    for pair in trace.windows(2) {
        if pair[0][1] == pair[1][1] {
            length += 1;
        } else {
            runs.push(length);
            length = 1;
        }
    }
    assert!(runs.len() > 20);
    for &run in &runs[1..] {
        assert!((50..=200).contains(&run), "hold of {run} samples");
    }
    let again: Vec<[f64; 2]> = {
        let limits = CommandLimits::new(vec![-1.0, -5.0], vec![2.0, 5.0]).expect("valid");
        let mut excitation = Excitation::new(steps(vec![3.0, 4.0]), limits, H, 9).expect("valid");
        (0..10_000)
            .map(|_| {
                excitation.next(&mut u).expect("sizes");
                u
            })
            .collect()
    };
    assert_eq!(trace, again, "a seed gives the same signal");
}

#[test]
fn the_chirp_follows_its_closed_form() {
    let limits = CommandLimits::unlimited(2);
    let signal = ExcitationSignal::Chirp {
        amplitude: vec![2.0, 1.0],
        start_hz: 0.1,
        end_hz: 2.0,
        duration_s: 30.0,
    };
    let mut excitation = Excitation::new(signal, limits, H, 0).expect("valid");
    let mut u = [0.0; 2];
    for k in 0..3000 {
        excitation.next(&mut u).expect("sizes");
        let t = k as f64 * H;
        let phase = 2.0 * std::f64::consts::PI * (0.1 * t + 1.9 * t * t / 60.0);
        assert!((u[0] - 2.0 * phase.sin()).abs() < 1e-12);
        assert!((u[1] - (phase + std::f64::consts::PI).sin()).abs() < 1e-12);
    }
}

#[test]
fn invalid_excitations_are_refused() {
    let limits = CommandLimits::symmetric(2, 1.0).expect("valid");
    assert!(Excitation::new(steps(vec![1.0]), limits.clone(), H, 0).is_err());
    assert!(Excitation::new(steps(vec![1.0, f64::NAN]), limits.clone(), H, 0).is_err());
    let bad_hold = ExcitationSignal::RandomSteps {
        amplitude: vec![1.0, 1.0],
        min_hold_s: 2.0,
        max_hold_s: 1.0,
    };
    assert!(Excitation::new(bad_hold, limits.clone(), H, 0).is_err());
    assert!(Excitation::new(steps(vec![1.0, 1.0]), limits, 0.0, 0).is_err());
}
