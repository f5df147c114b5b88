//! Transfer functions, realisations and zero-order-hold discretisation.

use nalgebra::{Complex, Matrix2, SMatrix, SVector, Vector2};
use proptest::prelude::*;
use umv_plant::{PlantError, TransferFunction, rk4_step};

/// Poles of Eq. 81's denominator s² + 45.09 s + 16.33 by the quadratic formula.
fn eq81_poles() -> (f64, f64) {
    let (b, c): (f64, f64) = (45.09, 16.33);
    let disc = (b * b - 4.0 * c).sqrt();
    ((-b + disc) / 2.0, (-b - disc) / 2.0)
}

/// Unit-step response of Eq. 81 by partial fractions:
/// y(t) = G(0) + Σᵢ N(pᵢ)/(pᵢ (pᵢ − pⱼ)) e^{pᵢ t}.
fn eq81_step(t: f64) -> f64 {
    let (p1, p2) = eq81_poles();
    let n = |s: f64| -28.77 * s + 16.28;
    let dc = 16.28 / 16.33;
    dc + n(p1) / (p1 * (p1 - p2)) * (p1 * t).exp() + n(p2) / (p2 * (p2 - p1)) * (p2 * t).exp()
}

#[test]
fn eq81_poles_zero_and_dc_gain() {
    let g = TransferFunction::usv_thruster_eq81();
    let (p1, p2) = eq81_poles();
    let mut poles: Vec<f64> = g.poles().iter().map(|p| p.re).collect();
    poles.sort_by(f64::total_cmp);
    assert!((poles[0] - p2).abs() < 1e-12 && (poles[1] - p1).abs() < 1e-12);
    assert!(g.poles().iter().all(|p| p.im.abs() < 1e-12));
    let zeros = g.zeros();
    assert_eq!(zeros.len(), 1);
    assert!((zeros[0].re - 16.28 / 28.77).abs() < 1e-14);
    assert!((g.dc_gain().expect("no pole at 0") - 16.28 / 16.33).abs() < 1e-15);
    // The rounded figures of docs/DESIGN.md §8.2: poles −0.365 and −44.72, zero +0.566,
    // DC gain 0.997.
    assert!((p1 + 0.365).abs() < 5e-4 && (p2 + 44.72).abs() < 5e-3);
    assert!((zeros[0].re - 0.566).abs() < 5e-4);
    assert!((g.dc_gain().expect("finite") - 0.997).abs() < 5e-4);
    let ss = g.realise::<2>().expect("order 2");
    assert!((ss.dc_gain().expect("finite") - 16.28 / 16.33).abs() < 1e-14);
}

/// The modal amplitudes Aᵢ = N(pᵢ)/(pᵢ (pᵢ − pⱼ)) of Eq. 81's step response.
fn eq81_modes() -> [(f64, f64); 2] {
    let (p1, p2) = eq81_poles();
    let n = |s: f64| -28.77 * s + 16.28;
    [
        (p1, n(p1) / (p1 * (p1 - p2))),
        (p2, n(p2) / (p2 * (p2 - p1))),
    ]
}

/// RK4's amplification factor for ż = λz over one step: 1 + z + z²/2 + z³/6 + z⁴/24.
fn rk4_factor(z: f64) -> f64 {
    1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0
}

#[test]
fn eq81_step_response_matches_partial_fractions() {
    let h = 0.01;
    let g = TransferFunction::usv_thruster_eq81();
    let ss = g.realise::<2>().expect("order 2");
    let mut zoh = ss.discretise_zoh(h).expect("valid h");
    let mut x = Vector2::zeros();
    for k in 1..=2000 {
        let t = f64::from(k) * h;
        let exact = eq81_step(t);
        // ZOH is exact for a step input: only rounding remains.
        let y_zoh = zoh.step(1.0);
        assert!(
            (y_zoh - exact).abs() < 1e-12,
            "ZOH at t = {t}: {y_zoh} vs {exact}"
        );
        // RK4 keeps the exact steady state and the modal amplitudes, and replaces each
        // e^{k hλᵢ} by R(hλᵢ)^k: its error is exactly Σᵢ Aᵢ (R(hλᵢ)^k − e^{k hλᵢ}).
        x = rk4_step(&x, h, 1, |x| ss.derivative(x, 1.0));
        let predicted_error: f64 = eq81_modes()
            .iter()
            .map(|(p, a)| a * (rk4_factor(p * h).powi(k) - (p * t).exp()))
            .sum();
        let rk4_error = ss.output(&x, 1.0) - exact;
        assert!(
            (rk4_error - predicted_error).abs() < 1e-12,
            "RK4 at t = {t}: error {rk4_error} vs predicted {predicted_error}"
        );
    }
    // Non-minimum phase: the step response starts the wrong way.
    assert!(eq81_step(0.01) < 0.0);
    let mut fresh = ss.discretise_zoh(h).expect("valid");
    assert!(fresh.step(1.0) < 0.0);
}

#[test]
fn zoh_matches_the_matrix_exponential_identity() {
    // Φ = e^{Ah} from the eigen-decomposition of the companion matrix (Vandermonde
    // eigenvectors [1, λ]ᵀ), and Γ = A⁻¹(Φ − I)B: independent of the augmented exponential.
    let ss = TransferFunction::usv_thruster_eq81()
        .realise::<2>()
        .expect("order 2");
    let (l1, l2) = eq81_poles();
    for h in [0.01, 0.1, 1.0] {
        let v = Matrix2::new(1.0, 1.0, l1, l2);
        let vinv = v.try_inverse().expect("distinct eigenvalues");
        let phi = v * Matrix2::from_diagonal(&Vector2::new((l1 * h).exp(), (l2 * h).exp())) * vinv;
        let ainv = ss.a.try_inverse().expect("no pole at 0");
        let gamma = ainv * (phi - Matrix2::identity()) * ss.b;
        let d = ss.discretise_zoh(h).expect("valid h");
        assert!(
            (d.phi - phi).amax() < 1e-12 * phi.amax().max(1.0),
            "h = {h}"
        );
        assert!(
            (d.gamma - gamma).amax() < 1e-12 * gamma.amax().max(1.0),
            "h = {h}"
        );
    }
}

#[test]
fn first_order_nomoto_heading_zoh_matches_closed_form() {
    // ψ/δ = K/(s(1 + Ts)): unit step ψ(t) = K (t − T(1 − e^{−t/T})).
    let (k, t_c, h) = (0.25, 1.0, 0.01);
    let g = TransferFunction::nomoto_first_order_heading(k, t_c).expect("valid");
    assert!(matches!(g.dc_gain(), Err(PlantError::PoleAtOrigin { .. })));
    let ss = g.realise::<2>().expect("order 2");
    assert!(matches!(ss.dc_gain(), Err(PlantError::PoleAtOrigin { .. })));
    let mut d = ss.discretise_zoh(h).expect("valid");
    for n in 1..=3000 {
        let t = f64::from(n) * h;
        let psi = d.step(1.0);
        let exact = k * (t - t_c * (1.0 - (-t / t_c).exp()));
        assert!(
            (psi - exact).abs() < 1e-10 * exact.abs().max(1.0),
            "t = {t}"
        );
    }
}

#[test]
fn second_order_nomoto_poles_zero_gain() {
    let (k, t1, t2, t3) = (0.25, 1.2, 0.3, 0.5);
    let g = TransferFunction::nomoto_second_order(k, t1, t2, t3).expect("valid");
    let mut poles: Vec<f64> = g.poles().iter().map(|p| p.re).collect();
    poles.sort_by(f64::total_cmp);
    assert!((poles[0] + 1.0 / t2).abs() < 1e-12 && (poles[1] + 1.0 / t1).abs() < 1e-12);
    assert!((g.zeros()[0].re + 1.0 / t3).abs() < 1e-12);
    assert!((g.dc_gain().expect("finite") - k).abs() < 1e-15);
    let first = TransferFunction::nomoto_first_order(k, 1.0).expect("valid");
    assert!((first.poles()[0].re + 1.0).abs() < 1e-15);
    assert!(first.zeros().is_empty());
}

#[test]
fn biproper_realisation_has_direct_feedthrough() {
    // (2s + 3)/(s + 1) = 2 + 1/(s + 1).
    let g = TransferFunction::new(&[2.0, 3.0], &[1.0, 1.0]).expect("proper");
    let ss = g.realise::<1>().expect("order 1");
    assert_eq!(ss.d, 2.0);
    assert_eq!(ss.c[0], 1.0);
    assert_eq!(ss.a[(0, 0)], -1.0);
    // Leading zeros and a non-monic denominator are normalised.
    let g2 = TransferFunction::new(&[0.0, 4.0, 6.0], &[2.0, 2.0]).expect("proper");
    assert_eq!(g2.numerator(), &[2.0, 3.0]);
    assert_eq!(g2.denominator(), &[1.0, 1.0]);
}

proptest! {
    /// The realisation reproduces G(s): C(sI − A)⁻¹B + D = N(s)/D(s) at random s.
    #[test]
    fn realisation_reproduces_the_transfer_function(
        num in prop::collection::vec(-5.0..5.0f64, 4),
        den in prop::collection::vec(-5.0..5.0f64, 3),
        re in -3.0..3.0f64, im in 0.1..3.0f64,
    ) {
        let denominator = [1.0, den[0], den[1], den[2]];
        let g = TransferFunction::new(&num, &denominator).expect("proper");
        let ss = g.realise::<3>().expect("order 3");
        let s = Complex::new(re, im);
        let a = ss.a.map(|v| Complex::new(v, 0.0));
        let si_minus_a = SMatrix::<Complex<f64>, 3, 3>::identity() * s - a;
        let b = ss.b.map(|v| Complex::new(v, 0.0));
        let x = si_minus_a.lu().solve(&b);
        prop_assume!(x.is_some());
        let x = x.expect("checked");
        let c = ss.c.map(|v| Complex::new(v, 0.0));
        let from_ss = c.dot(&x) + Complex::new(ss.d, 0.0);
        let from_tf = g.evaluate(s);
        prop_assert!((from_ss - from_tf).norm() < 1e-9 * from_tf.norm().max(1.0));
    }
}

#[test]
fn discrete_block_state_access() {
    let ss = TransferFunction::usv_thruster_eq81()
        .realise::<2>()
        .expect("order 2");
    let mut d = ss.discretise_zoh(0.01).expect("valid");
    let y1 = d.step(1.0);
    let saved = *d.state();
    d.step(1.0);
    d.set_state(&saved);
    assert_eq!(d.output(1.0), y1);
    d.reset();
    assert_eq!(*d.state(), SVector::<f64, 2>::zeros());
}

#[test]
fn bad_transfer_functions_are_typed_errors() {
    assert!(matches!(
        TransferFunction::new(&[1.0], &[0.0, 0.0]),
        Err(PlantError::ZeroPolynomial { .. })
    ));
    assert!(matches!(
        TransferFunction::new(&[1.0], &[]),
        Err(PlantError::ZeroPolynomial { .. })
    ));
    assert!(matches!(
        TransferFunction::new(&[1.0, 0.0, 0.0], &[1.0, 1.0]),
        Err(PlantError::NotProper {
            numerator_degree: 2,
            denominator_degree: 1
        })
    ));
    assert!(matches!(
        TransferFunction::new(&[f64::NAN], &[1.0, 1.0]),
        Err(PlantError::NonFinite { .. })
    ));
    assert!(matches!(
        TransferFunction::usv_thruster_eq81().realise::<3>(),
        Err(PlantError::Dimension {
            expected: 2,
            got: 3,
            ..
        })
    ));
    assert!(matches!(
        TransferFunction::nomoto_first_order(0.25, 0.0),
        Err(PlantError::OutOfRange { .. })
    ));
    assert!(matches!(
        TransferFunction::nomoto_second_order(0.25, 1.0, -1.0, 0.5),
        Err(PlantError::OutOfRange { .. })
    ));
    let ss = TransferFunction::usv_thruster_eq81()
        .realise::<2>()
        .expect("order 2");
    for h in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(ss.discretise_zoh(h).is_err(), "h = {h}");
    }
    let mut bad = ss;
    bad.a[(0, 0)] = f64::NAN;
    assert!(matches!(
        bad.discretise_zoh(0.01),
        Err(PlantError::NonFinite { .. })
    ));
}
