//! The bang-bang floor against the closed form of an undamped axis.

use umv_sim::floor::Axis;

#[test]
fn an_undamped_axis_moves_in_two_sqrt_dm_over_f() {
    // ẍ = ±F/m: accelerate to the midpoint, brake to the end, T = 2√(d m / F); on the way
    // p(t) = a t²/2 up to T/2 and d − a (T − t)²/2 after.
    let axis = Axis {
        mass_kg: 100.0,
        linear_damping: 0.0,
        quadratic_damping: 0.0,
        max_force_n: 50.0,
    };
    let (distance, h) = (4.0, 1e-3);
    let a = axis.max_force_n / axis.mass_kg;
    let arrival = 2.0 * (distance / a).sqrt();
    let path = axis.optimal_move(distance, h, 8000);
    for (k, p) in path.iter().enumerate() {
        let t = k as f64 * h;
        let exact = if t < arrival / 2.0 {
            a * t * t / 2.0
        } else if t < arrival {
            distance - a * (arrival - t).powi(2) / 2.0
        } else {
            distance
        };
        assert!((p - exact).abs() < 2e-3, "t = {t}: {p} vs {exact}");
    }
}

#[test]
fn a_damped_move_stops_on_the_target_and_never_passes_it() {
    let axis = Axis::paper_rov(0, 100.0);
    for distance in [5.0, -2.0, 0.3] {
        let path = axis.optimal_move(distance, 0.01, 3000);
        assert!(
            path.iter()
                .all(|p| (p - distance) * distance.signum() <= 0.0)
        );
        assert_eq!(path.last().copied(), Some(distance));
        // Monotone towards the target.
        assert!(
            path.windows(2)
                .all(|w| (w[1] - w[0]) * distance.signum() >= -1e-12)
        );
    }
}
