//! The paper's USV experiment model: Nomoto + Eq. 81 + kinematics.

use umv_plant::{
    NomotoFirstOrder, NomotoSecondOrder, Plant, PlantError, TransferFunction, UsvPaper,
    UsvPaperParams, YawModel,
};

const H: f64 = 0.01;

fn out(usv: &UsvPaper) -> [f64; 5] {
    let mut y = [0.0; 5];
    usv.output(&mut y);
    y
}

#[test]
fn first_order_nomoto_step_matches_closed_form() {
    // T ṙ + r = K δ from rest: r = Kδ(1 − e^{−t/T}), ψ = Kδ(t − T(1 − e^{−t/T})).
    let params = UsvPaperParams::default();
    let YawModel::FirstOrder(NomotoFirstOrder {
        gain_per_s: k,
        time_constant_s: t_c,
    }) = params.yaw
    else {
        panic!("default is first order");
    };
    let mut usv = UsvPaper::new(params).expect("valid");
    let delta = 0.2;
    for n in 1..=2000 {
        usv.step(H, &[delta, 0.0]).expect("finite");
        let t = f64::from(n) * H;
        let decay = (-t / t_c).exp();
        let y = out(&usv);
        // RK4 on a linear first-order system: relative error ≈ (h/T)⁴/120 per unit time.
        assert!(
            (y[4] - k * delta * (1.0 - decay)).abs() < 1e-10,
            "r at t = {t}"
        );
        assert!(
            (y[0] - k * delta * (t - t_c * (1.0 - decay))).abs() < 1e-9,
            "ψ at t = {t}"
        );
    }
}

#[test]
fn second_order_nomoto_step_matches_partial_fractions() {
    // r(t) = Kδ [1 − (T₁ − T₃)/(T₁ − T₂) e^{−t/T₁} − (T₂ − T₃)/(T₂ − T₁) e^{−t/T₂}].
    let n = NomotoSecondOrder::default();
    let (k, t1, t2, t3) = (n.gain_per_s, n.t1_s, n.t2_s, n.t3_s);
    let mut usv = UsvPaper::new(UsvPaperParams {
        yaw: YawModel::SecondOrder(n),
        ..UsvPaperParams::default()
    })
    .expect("valid");
    let delta = -0.1;
    for step in 1..=1500 {
        usv.step(H, &[delta, 0.0]).expect("finite");
        let t = f64::from(step) * H;
        let r = k
            * delta
            * (1.0
                - (t1 - t3) / (t1 - t2) * (-t / t1).exp()
                - (t2 - t3) / (t2 - t1) * (-t / t2).exp());
        assert!((out(&usv)[4] - r).abs() < 1e-9, "r at t = {t}");
    }
}

#[test]
fn surge_channel_is_eq81() {
    // Surge speed from a unit command: the partial-fraction step response of Eq. 81,
    // y(t) = G(0) + Σᵢ Aᵢ e^{pᵢt}. The model integrates it by RK4, which keeps G(0) and the
    // Aᵢ and replaces e^{k h pᵢ} by R(h pᵢ)^k (R = RK4's amplification 1 + z + … + z⁴/24), so
    // its error is predicted exactly: Σᵢ Aᵢ (R(h pᵢ)^k − e^{k h pᵢ}), at most 1.2e-4 here.
    let mut usv = UsvPaper::new(UsvPaperParams::default()).expect("valid");
    let g = TransferFunction::usv_thruster_eq81();
    let poles: Vec<f64> = g.poles().iter().map(|p| p.re).collect();
    let (p1, p2) = (poles[0], poles[1]);
    let n = |s: f64| -28.77 * s + 16.28;
    let modes = [
        (p1, n(p1) / (p1 * (p1 - p2))),
        (p2, n(p2) / (p2 * (p2 - p1))),
    ];
    let rk4 = |z: f64| 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
    let mut first = None;
    // 60 s: the slow pole's mode has decayed to e^{−0.365·60} ≈ 3e-10.
    for k in 1..=6000 {
        usv.step(H, &[0.0, 1.0]).expect("finite");
        let u = out(&usv)[1];
        first.get_or_insert(u);
        let t = f64::from(k) * H;
        let exact: f64 = 16.28 / 16.33 + modes.iter().map(|(p, a)| a * (p * t).exp()).sum::<f64>();
        let predicted: f64 = modes
            .iter()
            .map(|(p, a)| a * (rk4(p * H).powi(k) - (p * t).exp()))
            .sum();
        assert!((u - exact - predicted).abs() < 1e-12, "t = {t}");
    }
    assert!(
        first.expect("stepped") < 0.0,
        "non-minimum phase: starts backwards"
    );
    assert!((out(&usv)[1] - 16.28 / 16.33).abs() < 1e-9);
}

#[test]
fn kinematics_use_the_corrected_sign_of_eq72() {
    // Hold the surge speed at its steady value (steady thruster state x = [c/a₀, 0]) with a
    // fixed heading ψ₀: x(t) = (u cos ψ₀ − v sin ψ₀) t, y(t) = (u sin ψ₀ + v cos ψ₀) t.
    let c = 0.8;
    let psi0 = 0.7;
    let v = 0.01;
    let start = [psi0, 0.0, 0.0, c / 16.33, 0.0, 0.0, 0.0];
    let mut usv = UsvPaper::new(UsvPaperParams::default())
        .and_then(|u| u.with_initial_state(&start))
        .expect("valid");
    let u = 16.28 / 16.33 * c;
    assert!((out(&usv)[1] - u).abs() < 1e-15);
    for _ in 0..1000 {
        usv.step(H, &[0.0, c]).expect("finite");
    }
    let y = out(&usv);
    let t = 10.0;
    assert!((y[2] - (u * psi0.cos() - v * psi0.sin()) * t).abs() < 1e-9);
    assert!((y[3] - (u * psi0.sin() + v * psi0.cos()) * t).abs() < 1e-9);
    // The paper's printed sign (−v cos ψ) would be off by 2 v cos ψ₀ t = 0.153 m.
    assert!((y[3] - (u * psi0.sin() - v * psi0.cos()) * t).abs() > 0.1);
    usv.reset();
    assert_eq!(usv.state(), &start[..]);
}

#[test]
fn rudder_stop_limits_the_turn_rate() {
    let mut usv = UsvPaper::new(UsvPaperParams::default()).expect("valid");
    for _ in 0..3000 {
        usv.step(H, &[2.0, 0.0]).expect("finite");
    }
    let r_max = 0.25 * 35f64.to_radians();
    assert!((out(&usv)[4] - r_max).abs() < 1e-9);
    let mut limited = UsvPaper::new(UsvPaperParams {
        thruster_command_limit: Some(1.0),
        ..UsvPaperParams::default()
    })
    .expect("valid");
    for _ in 0..6000 {
        limited.step(H, &[0.0, 5.0]).expect("finite");
    }
    assert!((out(&limited)[1] - 16.28 / 16.33).abs() < 1e-9);
}

#[test]
fn heading_follows_five_degree_steps_with_the_rudder_limit() {
    // The experiment's heading profile (5° steps every 30 s up to 30°, then back) with a
    // plain saturated PD autopilot δ = 2(ψ_ref − ψ) − 1.5 r: the chosen K, T can follow it,
    // settling to within 0.1° well inside each 30 s window.
    let mut usv = UsvPaper::new(UsvPaperParams::default()).expect("valid");
    let refs_deg = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 25.0, 20.0];
    for (window, reference) in refs_deg.iter().enumerate() {
        let psi_ref = f64::to_radians(*reference);
        for k in 0..3000 {
            let y = out(&usv);
            let delta = 2.0 * (psi_ref - y[0]) - 1.5 * y[4];
            usv.step(H, &[delta, 0.5]).expect("finite");
            if k == 1500 {
                let err = (out(&usv)[0] - psi_ref).abs().to_degrees();
                assert!(err < 0.1, "window {window}: {err}° off after 15 s");
            }
        }
    }
}

#[test]
fn bad_usv_input_and_parameters_are_typed_errors() {
    let mut usv = UsvPaper::new(UsvPaperParams::default()).expect("valid");
    assert!(matches!(
        usv.step(H, &[f64::NAN, 0.0]),
        Err(PlantError::NonFinite { .. })
    ));
    assert!(matches!(
        usv.step(H, &[0.0]),
        Err(PlantError::Dimension {
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert!(usv.step(-H, &[0.0, 0.0]).is_err());
    assert!(usv.set_state(&[0.0; 6]).is_err());
    assert!(
        usv.set_state(&[0.0, 0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0])
            .is_err()
    );
    assert!(usv.set_sway_speed(f64::INFINITY).is_err());
    assert_eq!(usv.state(), &[0.0; 7]);
    let bad_t = UsvPaperParams {
        yaw: YawModel::FirstOrder(NomotoFirstOrder {
            gain_per_s: 0.25,
            time_constant_s: 0.0,
        }),
        ..UsvPaperParams::default()
    };
    assert!(matches!(
        UsvPaper::new(bad_t),
        Err(PlantError::OutOfRange { .. })
    ));
    let bad_t2 = UsvPaperParams {
        yaw: YawModel::SecondOrder(NomotoSecondOrder {
            t2_s: f64::NAN,
            ..NomotoSecondOrder::default()
        }),
        ..UsvPaperParams::default()
    };
    assert!(matches!(
        UsvPaper::new(bad_t2),
        Err(PlantError::NonFinite { .. })
    ));
    let bad_limit = UsvPaperParams {
        rudder_limit_rad: Some(-0.1),
        ..UsvPaperParams::default()
    };
    assert!(matches!(
        UsvPaper::new(bad_limit),
        Err(PlantError::OutOfRange { .. })
    ));
    let bad_sway = UsvPaperParams {
        sway_speed_mps: f64::NAN,
        ..UsvPaperParams::default()
    };
    assert!(matches!(
        UsvPaper::new(bad_sway),
        Err(PlantError::NonFinite { .. })
    ));
    let zero_substeps = UsvPaperParams {
        substeps: 0,
        ..UsvPaperParams::default()
    };
    assert!(matches!(
        UsvPaper::new(zero_substeps),
        Err(PlantError::OutOfRange { .. })
    ));
}
