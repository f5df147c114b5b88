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
        // The exact zero-order hold: rounding only (ψ grows to 3.5 rad, whose ulp is 4e-16).
        assert!(
            (y[4] - k * delta * (1.0 - decay)).abs() < 1e-13,
            "r at t = {t}"
        );
        assert!(
            (y[0] - k * delta * (t - t_c * (1.0 - decay))).abs() < 1e-11,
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
        assert!((out(&usv)[4] - r).abs() < 1e-12, "r at t = {t}");
    }
}

#[test]
fn surge_channel_is_eq81() {
    // Surge speed from a unit command: the partial-fraction step response of Eq. 81,
    // y(t) = G(0) + Σᵢ Aᵢ e^{pᵢt}. The model advances Eq. 81 by its exact zero-order hold,
    // so it matches to rounding at every sample, fast pole (−44.7 /s) included.
    let mut usv = UsvPaper::new(UsvPaperParams::default()).expect("valid");
    let g = TransferFunction::usv_thruster_eq81();
    let poles: Vec<f64> = g.poles().iter().map(|p| p.re).collect();
    let (p1, p2) = (poles[0], poles[1]);
    let n = |s: f64| -28.77 * s + 16.28;
    let modes = [
        (p1, n(p1) / (p1 * (p1 - p2))),
        (p2, n(p2) / (p2 * (p2 - p1))),
    ];
    let mut first = None;
    // 60 s: the slow pole's mode has decayed to e^{−0.365·60} ≈ 3e-10.
    for k in 1..=6000 {
        usv.step(H, &[0.0, 1.0]).expect("finite");
        let u = out(&usv)[1];
        first.get_or_insert(u);
        let t = f64::from(k) * H;
        let exact: f64 = 16.28 / 16.33 + modes.iter().map(|(p, a)| a * (p * t).exp()).sum::<f64>();
        assert!((u - exact).abs() < 1e-12, "t = {t}: {u} against {exact}");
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

#[test]
fn position_on_a_steady_turn_is_the_circle() {
    // From a steady turn (r = Kδ, u = G(0) c held), ψ = ψ₀ + r t and Eqs. 71–72 integrate to
    // x = (u/r)(sin ψ − sin ψ₀) + (v/r)(cos ψ − cos ψ₀),
    // y = −(u/r)(cos ψ − cos ψ₀) + (v/r)(sin ψ − sin ψ₀).
    // The model's Simpson quadrature along the exact heading has an O(Δ⁴) error: at the
    // experiment's 0.01 s it is below rounding, so this runs at 1 s samples, where halving
    // Δ (twice the intervals) must cut it about 16-fold.
    let (delta, c, psi0, v) = (0.3, 0.5, 0.2, 0.01);
    let r = 0.25 * delta;
    let u = 16.28 / 16.33 * c;
    let error = |substeps: usize| {
        let params = UsvPaperParams {
            rudder_limit_rad: None,
            substeps,
            ..UsvPaperParams::default()
        };
        let start = [psi0, r, 0.0, c / 16.33, 0.0, 0.0, 0.0];
        let mut usv = UsvPaper::new(params)
            .and_then(|usv| usv.with_initial_state(&start))
            .expect("valid");
        for _ in 0..20 {
            usv.step(1.0, &[delta, c]).expect("finite");
        }
        let psi = psi0 + r * 20.0;
        let x = (u / r) * (psi.sin() - psi0.sin()) + (v / r) * (psi.cos() - psi0.cos());
        let y = -(u / r) * (psi.cos() - psi0.cos()) + (v / r) * (psi.sin() - psi0.sin());
        let got = out(&usv);
        assert!((got[0] - psi).abs() < 1e-12, "ψ {} against {psi}", got[0]);
        (got[2] - x).abs().max((got[3] - y).abs())
    };
    let (one, two) = (error(1), error(2));
    assert!(one < 1e-6, "position error {one:e} m after 20 s");
    assert!(
        two < one / 12.0,
        "twice the intervals: {two:e} against {one:e} (fourth order: 1/16)"
    );
}

proptest::proptest! {
    /// A step reuses the previous step's last heading sine and cosine; from the same state it
    /// gives the same next state, bit for bit, as a fresh plant with nothing to reuse (also
    /// after `set_state` moved the warm plant elsewhere).
    #[test]
    fn a_warm_step_is_a_fresh_step(
        inputs in proptest::collection::vec((-0.7f64..0.7, -2.5f64..2.5), 1..40),
        jump in -4.0f64..4.0,
    ) {
        let mut warm = UsvPaper::new(UsvPaperParams::default()).expect("valid");
        for (k, &(rudder, thrust)) in inputs.iter().enumerate() {
            if k == inputs.len() / 2 {
                let mut moved = warm.state().to_vec();
                moved[0] += jump;
                warm.set_state(&moved).expect("finite");
            }
            let mut fresh = UsvPaper::new(UsvPaperParams::default())
                .expect("valid")
                .with_initial_state(warm.state())
                .expect("finite");
            warm.step(H, &[rudder, thrust]).expect("steps");
            fresh.step(H, &[rudder, thrust]).expect("steps");
            let bits = |usv: &UsvPaper| usv.state().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            proptest::prop_assert_eq!(bits(&warm), bits(&fresh));
        }
    }
}
