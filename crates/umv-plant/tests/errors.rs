//! Error messages carry the numbers that explain the failure.

use umv_plant::PlantError;

#[test]
fn messages_name_the_value_and_the_numbers() {
    let cases = [
        (
            PlantError::NotPositiveDefinite {
                what: "mass matrix M = M_RB + M_A",
                min_eigenvalue: -5.0,
            },
            ["mass matrix", "-5e0"].as_slice(),
        ),
        (
            PlantError::EulerSingularity {
                pitch_rad: 1.25,
                cos_pitch: 3e-8,
            },
            &["1.25", "3e-8"],
        ),
        (
            PlantError::Dimension {
                what: "ROV input",
                expected: 4,
                got: 3,
            },
            &["ROV input", "4", "3"],
        ),
        (
            PlantError::NonFinite { what: "ROV state" },
            &["ROV state", "not finite"],
        ),
        (
            PlantError::OutOfRange {
                what: "thruster efficiency",
                value: 1.5,
                min: 0.0,
                max: 1.0,
            },
            &["1.5", "[0, 1]"],
        ),
        (
            PlantError::NotSymmetric {
                what: "M_RB",
                max_asymmetry: 0.25,
            },
            &["M_RB", "2.5e-1"],
        ),
        (
            PlantError::Diverged { component: 7 },
            &["component 7", "restored"],
        ),
        (
            PlantError::NotProper {
                numerator_degree: 3,
                denominator_degree: 2,
            },
            &["3", "2"],
        ),
        (
            PlantError::SingularAllocation {
                min_singular_value: 1e-17,
                max_singular_value: 1.4,
            },
            &["1e-17", "1.4e0"],
        ),
    ];
    for (err, needles) in cases {
        let msg = err.to_string();
        for needle in needles {
            assert!(msg.contains(needle), "{msg:?} lacks {needle:?}");
        }
    }
}
