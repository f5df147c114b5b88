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

/// A described vehicle's floor axes are its own surge, sway and heave: the paper's ROV as a
/// description gives Table 2's axes, and the BlueROV2 Heavy von Benzon et al.'s Table A1
/// (m = 13.5 kg; −X_u̇ = 6.36, −Y_v̇ = 7.12, −Z_ẇ = 18.68 kg; −X_u = 13.7, −Y_v = 0,
/// −Z_w = 33 N·s/m; −X_u|u| = 141, −Y_v|v| = 217, −Z_w|w| = 190 N·s²/m²).
#[test]
fn described_axes_are_the_vehicles_own() {
    let paper = umv_plant::VehicleDescription::paper_rov(50.0);
    for index in 0..3 {
        let described = Axis::described(&paper, index, 70.0).expect("valid");
        assert_eq!(described, Axis::paper_rov(index, 70.0));
    }
    let bluerov = umv_plant::VehicleDescription::bluerov2_heavy();
    let published = [
        (13.5 + 6.36, 13.7, 141.0),
        (13.5 + 7.12, 0.0, 217.0),
        (13.5 + 18.68, 33.0, 190.0),
    ];
    for (index, (mass_kg, linear_damping, quadratic_damping)) in published.into_iter().enumerate() {
        let axis = Axis::described(&bluerov, index, 40.0).expect("valid");
        assert!((axis.mass_kg - mass_kg).abs() < 1e-12, "{index}: {axis:?}");
        assert!((axis.linear_damping - linear_damping).abs() < 1e-12);
        assert!((axis.quadratic_damping - quadratic_damping).abs() < 1e-12);
        assert_eq!(axis.max_force_n, 40.0);
    }
}
