//! The reference's cursor lookup against its binary search.

use proptest::prelude::*;
use umv_scenario::{ChannelSchedule, Interpolation, ReferenceSpec, Unit};
use umv_sim::Reference;

proptest! {
    /// `at_cursor` is `at`, bit for bit, for steps and ramps, along increasing times (a
    /// run's), jumping back and forth, at the points themselves and before the first.
    #[test]
    fn the_cursor_finds_what_the_search_finds(
        gaps in prop::collection::vec(0.01f64..5.0, 1..8),
        values in prop::collection::vec(-10.0f64..10.0, 8),
        linear in any::<bool>(),
        times in prop::collection::vec(-1.0f64..45.0, 1..60),
        increasing in any::<bool>(),
    ) {
        let mut point_times = vec![0.0];
        for gap in &gaps {
            point_times.push(point_times.last().copied().unwrap_or(0.0) + gap);
        }
        let schedule = |values: &[f64]| ChannelSchedule {
            times_s: point_times.clone(),
            values: values[..point_times.len()].to_vec(),
            interpolation: if linear { Interpolation::Linear } else { Interpolation::Steps },
            unit: Unit::Si,
        };
        let reversed: Vec<f64> = values.iter().rev().copied().collect();
        let reference = Reference::new(&ReferenceSpec {
            channels: vec![schedule(&values), schedule(&reversed)],
        });
        let mut times = times;
        if increasing {
            times.sort_by(f64::total_cmp);
        }
        // The points themselves too.
        times.extend(point_times.iter().copied());
        times.push(f64::NAN);
        times.push(1.0);
        let mut cursor = [0; 2];
        for &t in &times {
            let (mut direct, mut found) = ([0.0; 2], [0.0; 2]);
            reference.at(t, &mut direct);
            reference.at_cursor(t, &mut cursor, &mut found);
            for c in 0..2 {
                prop_assert_eq!(direct[c].to_bits(), found[c].to_bits(), "t = {}", t);
            }
        }
    }
}
