//! The 3-DOF surface vessel (Eqs. 71–76, CyberShip II).

use proptest::prelude::*;
use umv_plant::{Plant, PlantError, Usv3Dof, Usv3DofParams};

const H: f64 = 0.01;

fn out(usv: &Usv3Dof) -> [f64; 6] {
    let mut y = [0.0; 6];
    usv.output(&mut y);
    y
}

/// Positive root of a u + b u² + c u³ = x by bisection (monotone for a, b, c ≥ 0).
fn cubic_root(a: f64, b: f64, c: f64, x: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if a * mid + b * mid * mid + c * mid * mid * mid < x {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn steady_surge_speed_solves_the_cubic_damping_law() {
    let p = Usv3DofParams::cybership2();
    for tau_u in [0.5, 2.0, 5.0] {
        let mut usv = Usv3Dof::new(p).expect("valid");
        for _ in 0..20_000 {
            usv.step(H, &[tau_u, 0.0]).expect("finite");
        }
        let expected = cubic_root(p.surge_linear, p.surge_abs_u, p.surge_u2, tau_u);
        let y = out(&usv);
        assert!(
            (y[1] - expected).abs() < 1e-9,
            "τ_u = {tau_u}: {} vs {expected}",
            y[1]
        );
        assert!(
            y[4].abs() < 1e-15 && y[5].abs() < 1e-15,
            "no yaw or sway without τ_r"
        );
        assert!(y[2] > 0.0 && y[3] == 0.0, "travels due north");
    }
}

#[test]
fn steady_yaw_rate_solves_the_yaw_damping_law() {
    // With u = v = 0: m₃₃ ṙ = τ_r − (1.9 + 0.75|r|) r.
    let p = Usv3DofParams::cybership2();
    let mut usv = Usv3Dof::new(p).expect("valid");
    for _ in 0..10_000 {
        usv.step(H, &[0.0, 0.3]).expect("finite");
    }
    let r = (-p.yaw_linear + (p.yaw_linear.powi(2) + 4.0 * p.yaw_abs_r * 0.3).sqrt())
        / (2.0 * p.yaw_abs_r);
    assert!((out(&usv)[4] - r).abs() < 1e-9);
}

proptest! {
    /// Without forces the kinetic energy ½(m₁₁u² + m₂₂v² + m₃₃r²) never increases (the
    /// Coriolis terms of Eqs. 74–76 cancel exactly).
    #[test]
    fn kinetic_energy_never_increases_without_forcing(
        u in -1.5..1.5f64, v in -0.5..0.5f64, r in -1.0..1.0f64, psi in -3.0..3.0f64,
    ) {
        let mut usv = Usv3Dof::new(Usv3DofParams::cybership2())
            .and_then(|s| s.with_initial_state(&[0.0, 0.0, psi, u, v, r]))
            .expect("valid");
        let mut e = usv.kinetic_energy_j();
        for _ in 0..500 {
            usv.step(H, &[0.0, 0.0]).expect("finite");
            let next = usv.kinetic_energy_j();
            prop_assert!(next <= e * (1.0 + 1e-12), "energy rose from {e} to {next}");
            e = next;
        }
    }
}

#[test]
fn pure_sway_moves_along_the_rotated_y_axis() {
    // ẏ = u sin ψ + v cos ψ with u = 0, ψ = 0: y grows with v (Eq. 72 with the sign fixed).
    let mut usv = Usv3Dof::new(Usv3DofParams::cybership2())
        .and_then(|s| s.with_initial_state(&[0.0, 0.0, 0.0, 0.0, 0.2, 0.0]))
        .expect("valid");
    usv.step(H, &[0.0, 0.0]).expect("finite");
    let y = out(&usv);
    assert!(y[3] > 0.0019 && y[3] < 0.002);
    assert!(y[2].abs() < 1e-15);
}

#[test]
fn disturbance_forces_act_like_inputs() {
    let p = Usv3DofParams::cybership2();
    let mut a = Usv3Dof::new(p).expect("valid");
    let mut b = Usv3Dof::new(p).expect("valid");
    b.set_disturbance_force(&nalgebra::Vector3::new(1.0, 0.0, 0.1))
        .expect("finite");
    for _ in 0..500 {
        a.step(H, &[1.0, 0.1]).expect("finite");
        b.step(H, &[0.0, 0.0]).expect("finite");
    }
    assert_eq!(a.state(), b.state());
}

#[test]
fn bad_3dof_input_and_parameters_are_typed_errors() {
    let mut usv = Usv3Dof::new(Usv3DofParams::cybership2()).expect("valid");
    assert!(matches!(
        usv.step(H, &[f64::NAN, 0.0]),
        Err(PlantError::NonFinite { .. })
    ));
    assert!(matches!(
        usv.step(H, &[0.0; 3]),
        Err(PlantError::Dimension { .. })
    ));
    assert!(usv.step(f64::NAN, &[0.0, 0.0]).is_err());
    assert!(usv.set_state(&[0.0; 5]).is_err());
    assert!(
        usv.set_disturbance_force(&nalgebra::Vector3::new(f64::NAN, 0.0, 0.0))
            .is_err()
    );
    let p = Usv3DofParams::cybership2();
    for bad in [
        Usv3DofParams { m11_kg: 0.0, ..p },
        Usv3DofParams {
            m33_kgm2: f64::NAN,
            ..p
        },
        Usv3DofParams {
            surge_u2: -1.0,
            ..p
        },
        Usv3DofParams {
            yaw_abs_v: f64::INFINITY,
            ..p
        },
        Usv3DofParams { substeps: 0, ..p },
    ] {
        assert!(Usv3Dof::new(bad).is_err(), "{bad:?}");
    }
    // Blow-up is caught and the state restored.
    let before = usv.state().to_vec();
    assert!(matches!(
        usv.step(H, &[1e308, 1e308]),
        Err(PlantError::Diverged { .. })
    ));
    assert_eq!(usv.state(), &before[..]);
}
