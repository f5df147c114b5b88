//! The energy study of Eq. 42 (umv_sim::energy), cross-checked from its own per-step terms
//! against the closed forms of docs/DESIGN.md §5, independently of the monitor's sums.

use umv_sim::energy::{self, EnergyCase, ROWS};

/// Relative round-off allowed between a sum and the same sum formed another way.
const ROUND_OFF: f64 = 1e-10;

fn study() -> Vec<EnergyCase> {
    energy::run().expect("the energy study runs").cases
}

/// μ‖Φ‖² of every row of every update, from the per-step terms (μ/η = μ‖Φ‖²).
fn step_times_norm(case: &EnergyCase) -> impl Iterator<Item = f64> + '_ {
    case.terms.iter().map(|t| t.step / t.eta)
}

/// For every rule with μ_k ≤ η_k the report's "held at every update" is true and the final
/// LHS ≤ RHS; for every rule, per row, LHS − RHS of Eq. 42 equals the sum of the exact step
/// gaps Σ μ (e_a + d)² (μ/η − 1) formed from the per-step terms, and both sides equal their
/// definitions summed from those terms.
#[test]
fn eq42_sides_match_the_closed_form_identity() {
    let cases = study();
    assert!(cases.len() >= 2, "at least two step rules");
    let mut below_eta = 0;
    let mut above_eta = 0;
    for case in &cases {
        assert_eq!(case.terms.len(), case.points.len() * ROWS);
        let mut initial = [0.0; ROWS];
        let (mut gap, mut weighted_a_priori, mut weighted_disturbance) =
            ([0.0; ROWS], [0.0; ROWS], [0.0; ROWS]);
        let mut scale = [0.0; ROWS];
        for (k, (update, point)) in case.updates().zip(&case.points).enumerate() {
            let mut lhs = 0.0;
            let mut rhs = 0.0;
            for (row, t) in update.iter().enumerate() {
                if k == 0 {
                    initial[row] = t.error_energy_before;
                }
                let e = t.a_priori + t.disturbance;
                gap[row] += t.step * e * e * (t.step / t.eta - 1.0);
                weighted_a_priori[row] += t.step * t.a_priori * t.a_priori;
                weighted_disturbance[row] += t.step * t.disturbance * t.disturbance;
                scale[row] += t.error_energy_before + t.step * e * e;
                let row_lhs = t.error_energy_after + weighted_a_priori[row];
                let row_rhs = initial[row] + weighted_disturbance[row];
                let tolerance = ROUND_OFF * (scale[row] + row_rhs);
                assert!(
                    (row_lhs - row_rhs - gap[row]).abs() <= tolerance,
                    "{}, update {k}, row {row}: LHS − RHS = {} but Σ μ(e_a+d)²(μ/η−1) = {}",
                    case.name,
                    row_lhs - row_rhs,
                    gap[row]
                );
                lhs += row_lhs;
                rhs += row_rhs;
            }
            let tolerance = ROUND_OFF * (point.lhs.abs() + point.rhs.abs());
            assert!((point.lhs - lhs).abs() <= tolerance, "{}: LHS", case.name);
            assert!((point.rhs - rhs).abs() <= tolerance, "{}: RHS", case.name);
        }
        let initial_total: f64 = initial.iter().sum();
        assert!((case.initial_error_energy - initial_total).abs() <= ROUND_OFF * initial_total);
        let last = case.last().expect("updates");
        if step_times_norm(case).all(|p| p <= 1.0) {
            below_eta += 1;
            assert_eq!(
                case.summed_violations(),
                0,
                "{}: μ ≤ η, yet Eq. 42 reported violated",
                case.name
            );
            assert_eq!(case.step_violations(), 0, "{}: Eq. 40", case.name);
            assert!(last.lhs <= last.rhs, "{}: final LHS > RHS", case.name);
        } else if step_times_norm(case).all(|p| p > 1.0) {
            above_eta += 1;
            // Every step gap is positive, so the sums leave the bound for good once the
            // gaps outweigh the rounding: the final LHS is above the RHS.
            assert!(last.lhs > last.rhs, "{}: μ > η, yet LHS ≤ RHS", case.name);
        }
    }
    assert!(below_eta >= 1, "a rule with μ ≤ η");
    assert!(
        above_eta >= 1,
        "a rule with μ > η (the paper's adaptive rate)"
    );
}

/// The study's data model is stable and the learner identifies it: every rule ends far
/// below the initial parameter error (the disturbance keeps it above zero), and the
/// rules' μ‖Φ‖² lie where their learning rates put them (μ̄/(1 + ε/‖Φ‖²) ≤ μ̄).
#[test]
fn every_rule_identifies_the_known_model() {
    assert!(energy::truth_spectral_radius() < 1.0);
    for (case, (_, _, rule)) in study().iter().zip(energy::EnergyStudy::RULES) {
        let nominal = match rule {
            umv_ident::LearningRate::Normalised { rate, .. } => rate,
            umv_ident::LearningRate::Bounded { fraction, .. } => 2.0 * fraction,
            umv_ident::LearningRate::Fixed { .. } => continue,
        };
        let (low, high) = case.step_range;
        assert!(
            high <= nominal && low >= nominal * (1.0 - 1e-5),
            "{}",
            case.name
        );
        assert!(
            case.final_error_ratio() < 1e-2,
            "{}: ‖θ̃‖² fell only to {} of its start",
            case.name,
            case.final_error_ratio()
        );
        let truth_distance: f64 = case
            .final_parameters
            .iter()
            .zip(energy::TRUTH)
            .map(|(t, s)| (s - t) * (s - t))
            .sum();
        let reported = case.last().expect("updates").error_energy;
        assert!((truth_distance - reported).abs() <= ROUND_OFF * truth_distance.max(1e-300));
    }
}
