//! Invalid configurations fail at construction; non-finite or degenerate data are rejected
//! with the parameters left untouched.

use umv_ident::{
    Adaptation, FreeResponse, Horizon, IdentError, LearningRate, LinearTerms, Nlms, OnlineLearner,
    RbfConfig, RobustAdaptation, SavedModel, UModel, UModelConfig,
};

fn paper() -> UModelConfig {
    UModelConfig::paper(2, 2, RbfConfig::paper_usv())
}

/// The field an `Invalid` or `OutOfRange` error names.
fn field_of(err: IdentError) -> &'static str {
    match err {
        IdentError::Invalid { what, .. } | IdentError::OutOfRange { what, .. } => what,
        other => panic!("expected Invalid or OutOfRange, got {other:?}"),
    }
}

#[test]
fn invalid_configurations_name_the_field() {
    let cases: Vec<(UModelConfig, &str)> = vec![
        (
            UModelConfig {
                degree: 0,
                ..paper()
            },
            "degree",
        ),
        (
            UModelConfig {
                degree: 6,
                ..paper()
            },
            "degree",
        ),
        (
            UModelConfig {
                outputs: 0,
                ..paper()
            },
            "outputs",
        ),
        (
            UModelConfig {
                inputs: 7,
                ..paper()
            },
            "inputs",
        ),
        (
            UModelConfig {
                horizon: Horizon::Uniform(0),
                ..paper()
            },
            "horizon",
        ),
        (
            UModelConfig {
                horizon: Horizon::PerRow(vec![3]),
                ..paper()
            },
            "horizon",
        ),
        (
            UModelConfig {
                horizon: Horizon::PerRow(vec![3, 0]),
                ..paper()
            },
            "horizon",
        ),
        (
            UModelConfig {
                initial_parameter: f64::NAN,
                ..paper()
            },
            "initial_parameter",
        ),
        (
            UModelConfig {
                input_scale: vec![1.0],
                ..paper()
            },
            "input_scale",
        ),
        (
            UModelConfig {
                output_scale: vec![1.0, -2.0],
                ..paper()
            },
            "output_scale",
        ),
        (
            UModelConfig {
                free_response: FreeResponse {
                    rbf: Some(RbfConfig {
                        centres: vec![],
                        width: None,
                        lag: 0,
                    }),
                    ..FreeResponse::default()
                },
                ..paper()
            },
            "free_response.rbf.centres",
        ),
        (
            UModelConfig {
                free_response: FreeResponse {
                    rbf: Some(RbfConfig {
                        centres: vec![0.0, 1.0],
                        width: Some(0.0),
                        lag: 0,
                    }),
                    ..FreeResponse::default()
                },
                ..paper()
            },
            "free_response.rbf.width",
        ),
        (
            UModelConfig {
                free_response: FreeResponse {
                    rbf: Some(RbfConfig {
                        centres: vec![1.0, 1.0],
                        width: None,
                        lag: 0,
                    }),
                    ..FreeResponse::default()
                },
                ..paper()
            },
            "free_response.rbf.width",
        ),
        (
            UModelConfig {
                free_response: FreeResponse {
                    linear: Some(LinearTerms {
                        lags: 1,
                        difference_scale: vec![0.1, 0.1],
                        coupled: false,
                    }),
                    ..FreeResponse::default()
                },
                ..paper()
            },
            "free_response.linear.difference_scale",
        ),
    ];
    for (config, field) in cases {
        assert_eq!(field_of(UModel::new(config).expect_err("invalid")), field);
    }
    let bad_rate = Adaptation {
        learning_rate: LearningRate::Normalised {
            rate: -0.3,
            epsilon: 0.0,
        },
        robust: RobustAdaptation::default(),
    };
    let model = UModel::new(paper()).expect("valid");
    assert_eq!(
        out_of_range(Nlms::new(bad_rate, &model)),
        ("learning_rate.rate", -0.3)
    );
    // The constants that may be zero must be finite and ≥ 0: a negative one is refused,
    // and so is +∞; 0 is accepted.
    for value in [-1e-3, f64::INFINITY] {
        let epsilon = Adaptation {
            learning_rate: LearningRate::Bounded {
                fraction: 0.9,
                epsilon: value,
            },
            robust: RobustAdaptation::default(),
        };
        assert_eq!(
            out_of_range(Nlms::new(epsilon, &model)),
            ("learning_rate.epsilon", value)
        );
        let dead_zone = Adaptation {
            robust: RobustAdaptation {
                dead_zone: Some(value),
                ..RobustAdaptation::default()
            },
            ..Adaptation::paper()
        };
        assert_eq!(
            out_of_range(Nlms::new(dead_zone, &model)),
            ("robust.dead_zone", value)
        );
    }
    let zero = Adaptation {
        robust: RobustAdaptation {
            dead_zone: Some(0.0),
            ..RobustAdaptation::default()
        },
        ..Adaptation::paper()
    };
    assert!(Nlms::new(zero, &model).is_ok());
}

#[test]
fn unknown_fields_are_rejected() {
    let json = r#"{"outputs":1,"inputs":1,"degre":3}"#;
    let err = serde_json::from_str::<UModelConfig>(json).expect_err("typo");
    assert!(err.to_string().contains("degre"), "{err}");
}

/// A log that is not whole rows is refused naming the longest whole-row length below it:
/// 7 input entries for n = 2 are 3 rows and one left over, so 6 were expected.
#[test]
fn a_log_of_partial_rows_names_the_whole_row_length() {
    let model = UModel::new(paper()).expect("valid");
    let err = umv_ident::fit_batch(&model, &[0.5; 7], &[0.0; 6]).expect_err("a partial row");
    assert!(
        matches!(
            err,
            IdentError::Dimension {
                what: "input log (whole rows of n)",
                expected: 6,
                got: 7,
            }
        ),
        "{err:?}"
    );
}

/// A configuration that leaves out the degree, the horizon and the initial parameter gets
/// the paper's (Section IV-D.3): N = 3, H = 1, every parameter 0.1.
#[test]
fn omitted_fields_take_the_paper_values() {
    let config: UModelConfig =
        serde_json::from_str(r#"{"outputs":2,"inputs":1}"#).expect("the rest has defaults");
    assert_eq!(config.degree, 3);
    assert_eq!(config.horizon, Horizon::Uniform(1));
    assert_eq!(config.initial_parameter, 0.1);
    let model = UModel::new(config).expect("valid");
    assert!(model.parameters().iter().all(|&t| t == 0.1));
}

#[test]
fn non_finite_data_leave_the_parameters_untouched() {
    let mut model = UModel::new(paper()).expect("valid");
    let mut nlms = Nlms::new(Adaptation::paper(), &model).expect("valid");
    let before = model.parameters().to_vec();
    let mut phi = model.new_regressor();
    phi.fill(0.5);
    for (phi, y) in [
        (phi.clone(), vec![f64::NAN, 0.0]),
        (phi.clone(), vec![0.0, f64::INFINITY]),
        (
            {
                let mut bad = phi.clone();
                bad[3] = f64::NAN;
                bad
            },
            vec![0.0, 0.0],
        ),
    ] {
        let err = nlms.update(&mut model, &phi, &y).expect_err("non-finite");
        assert!(matches!(err, IdentError::NonFinite { .. }), "{err:?}");
        assert_eq!(model.parameters(), &before[..]);
    }
    // A huge fixed step that overflows is refused as a whole.
    let mut overflow = Nlms::new(
        Adaptation {
            learning_rate: LearningRate::Fixed { rate: 1e300 },
            robust: RobustAdaptation::default(),
        },
        &model,
    )
    .expect("valid");
    let err = overflow
        .update(&mut model, &phi, &[1e300, 1e300])
        .expect_err("overflow");
    assert!(matches!(err, IdentError::NonFinite { .. }), "{err:?}");
    assert_eq!(model.parameters(), &before[..]);

    // A finite update whose distance from θ₀ overflows (‖θ' − θ₀‖² > f64::MAX) lies
    // outside the ball: it is taken, and projected onto the ball's boundary.
    let mut finite_but_far = Nlms::new(
        Adaptation {
            learning_rate: LearningRate::Fixed { rate: 1e150 },
            robust: RobustAdaptation {
                projection_radius: Some(1.0),
                ..RobustAdaptation::default()
            },
        },
        &model,
    )
    .expect("valid");
    let mut far = model.clone();
    finite_but_far
        .update(&mut far, &phi, &[1e150, 1e150])
        .expect("finite parameters");
    let p = far.row_len();
    for (row, centre) in far.parameters().chunks_exact(p).zip(before.chunks_exact(p)) {
        let distance = row
            .iter()
            .zip(centre)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        assert!(distance <= 1.0 + 1e-12, "distance {distance} from θ₀");
    }

    // The learner refuses a non-finite measurement or command and changes nothing.
    let mut learner = OnlineLearner::new(model.clone(), Adaptation::paper()).expect("valid");
    learner.observe(&[0.1, 0.2]).expect("finite");
    learner.commit(&[0.0, 0.0]).expect("finite");
    let snapshot = learner.clone();
    assert!(learner.observe(&[f64::NAN, 0.2]).is_err());
    assert!(learner.commit(&[f64::NEG_INFINITY, 0.0]).is_err());
    assert_eq!(learner, snapshot);
    assert!(
        learner.observe(&[0.1]).is_err(),
        "wrong length must be refused"
    );
}

/// A command whose powers overflow (u = 10²⁰⁰: u³ is ∞ in the committed regressor) is
/// refused when the learner comes to learn from it: a non-finite regressor, found from its
/// norm, with θ untouched (not a non-finite update).
#[test]
fn a_command_whose_powers_overflow_is_a_non_finite_regressor() {
    let model = UModel::new(paper()).expect("valid");
    let mut learner = OnlineLearner::new(model, Adaptation::paper()).expect("valid");
    learner.observe(&[0.1, 0.2]).expect("finite");
    learner.commit(&[1e200, 0.0]).expect("finite command");
    let before = learner.model().parameters().to_vec();
    let err = learner
        .observe(&[0.1, 0.2])
        .expect_err("overflowed regressor");
    assert!(
        matches!(err, IdentError::NonFinite { what: "regressor" }),
        "{err:?}"
    );
    assert_eq!(learner.model().parameters(), &before[..]);
}

/// An update given a regressor, measurement or model of the wrong size names which, and
/// changes nothing.
#[test]
fn an_update_of_the_wrong_size_is_a_dimension_error() {
    let mut model = UModel::new(paper()).expect("valid");
    let mut nlms = Nlms::new(Adaptation::paper(), &model).expect("valid");
    let before = model.parameters().to_vec();
    let phi = vec![0.5; model.parameters().len()];
    for (phi, y, field) in [
        (&phi[1..], &[0.1, 0.2][..], "regressor"),
        (&phi[..], &[0.1][..], "measurement"),
    ] {
        let err = nlms.update(&mut model, phi, y).expect_err("wrong length");
        assert!(
            matches!(err, IdentError::Dimension { what, .. } if what == field),
            "{err:?}"
        );
        assert_eq!(model.parameters(), &before[..]);
    }
    let mut other = UModel::new(UModelConfig::paper(1, 1, RbfConfig::paper_usv())).expect("valid");
    let phi_other = vec![0.5; other.parameters().len()];
    let err = nlms
        .update(&mut other, &phi_other, &[0.1])
        .expect_err("a rule built for another model");
    assert!(
        matches!(
            err,
            IdentError::Dimension {
                what: "parameters",
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn a_zero_regressor_with_zero_epsilon_is_refused() {
    let config = UModelConfig {
        free_response: FreeResponse::default(),
        ..paper()
    };
    let mut model = UModel::new(config).expect("valid");
    let before = model.parameters().to_vec();
    let mut nlms = Nlms::new(
        Adaptation {
            learning_rate: LearningRate::Normalised {
                rate: 0.5,
                epsilon: 0.0,
            },
            robust: RobustAdaptation::default(),
        },
        &model,
    )
    .expect("valid");
    let phi = model.new_regressor();
    let err = nlms
        .update(&mut model, &phi, &[1.0, 1.0])
        .expect_err("zero regressor");
    assert_eq!(err, IdentError::ZeroRegressor { row: 0 });
    assert_eq!(model.parameters(), &before[..]);
}

#[test]
fn saved_models_are_validated_on_load() {
    let model = UModel::new(paper()).expect("valid");
    let mut saved = SavedModel::from(&model);
    saved.parameters.pop();
    assert!(matches!(
        UModel::try_from(saved),
        Err(IdentError::Dimension { .. })
    ));
    let mut saved = SavedModel::from(&model);
    saved.parameters[0] = f64::NAN;
    assert!(matches!(
        UModel::try_from(saved),
        Err(IdentError::NonFinite { .. })
    ));
    let mut saved = SavedModel::from(&model);
    saved.parameters[3] = 1e300;
    assert_eq!(out_of_range(UModel::try_from(saved)), ("parameters", 1e300));
    // A sample period, when given, is finite and positive: zero (of either sign) is not.
    for h in [0.0, -0.0, -0.01, f64::NAN, f64::INFINITY] {
        let saved = SavedModel {
            sample_period_s: Some(h),
            ..SavedModel::from(&model)
        };
        let (what, value) = out_of_range(UModel::try_from(saved));
        assert_eq!((what, value.to_bits()), ("sample_period_s", h.to_bits()));
    }
    let saved = SavedModel {
        sample_period_s: Some(0.01),
        ..SavedModel::from(&model)
    };
    assert_eq!(UModel::try_from(saved).expect("a positive period"), model);
}

/// Every adaptation constant that must be finite and ≥ 0 (the projection radius: > 0) is
/// refused otherwise, naming its field with the value: ε of both normalised rules and each
/// robust setting.
#[test]
fn negative_or_non_finite_adaptation_constants_name_the_field() {
    let model = UModel::new(paper()).expect("valid");
    let rate = |learning_rate| Adaptation {
        learning_rate,
        robust: RobustAdaptation::default(),
    };
    let robust = |robust| Adaptation {
        learning_rate: LearningRate::paper(),
        robust,
    };
    for value in [-1e-3, f64::NAN, f64::INFINITY] {
        let cases = [
            (
                rate(LearningRate::Normalised {
                    rate: 0.3,
                    epsilon: value,
                }),
                "learning_rate.epsilon",
            ),
            (
                rate(LearningRate::Bounded {
                    fraction: 0.9,
                    epsilon: value,
                }),
                "learning_rate.epsilon",
            ),
            (
                robust(RobustAdaptation {
                    dead_zone: Some(value),
                    ..RobustAdaptation::default()
                }),
                "robust.dead_zone",
            ),
            (
                robust(RobustAdaptation {
                    leakage: Some(value),
                    ..RobustAdaptation::default()
                }),
                "robust.leakage",
            ),
            (
                robust(RobustAdaptation {
                    excitation_threshold: Some(value),
                    ..RobustAdaptation::default()
                }),
                "robust.excitation_threshold",
            ),
            (
                robust(RobustAdaptation {
                    hold_tolerance: Some(value),
                    ..RobustAdaptation::default()
                }),
                "robust.hold_tolerance",
            ),
            (
                robust(RobustAdaptation {
                    projection_radius: Some(value),
                    ..RobustAdaptation::default()
                }),
                "robust.projection_radius",
            ),
        ];
        for (adaptation, field) in cases {
            let (what, got) = out_of_range(Nlms::new(adaptation, &model));
            assert_eq!(what, field);
            assert_eq!(got.to_bits(), value.to_bits(), "{field}");
        }
    }
}

/// The field and value of an `OutOfRange` error.
fn out_of_range<T: std::fmt::Debug>(result: Result<T, IdentError>) -> (&'static str, f64) {
    match result {
        Err(IdentError::OutOfRange { what, value, .. }) => (what, value),
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

/// An edit of a saved model's configuration.
type Edit = dyn Fn(&mut UModelConfig);

/// Finite but absurd values in a saved model are refused on load, naming the field and
/// the value; the limits themselves (1e-9 and 1e9) load.
#[test]
fn saved_models_with_absurd_ranges_are_refused_naming_the_field() {
    let model = UModel::new(paper()).expect("valid");
    let saved = SavedModel::from(&model);
    let load = |edit: &Edit| {
        let mut copy = saved.clone();
        edit(&mut copy.config);
        UModel::try_from(copy)
    };
    let cases: [(&Edit, &str, f64); 6] = [
        (
            &|c| c.free_response.rbf.as_mut().expect("rbf").centres[0] = 1e308,
            "free_response.rbf.centres",
            1e308,
        ),
        (
            &|c| c.free_response.rbf.as_mut().expect("rbf").width = Some(1e-300),
            "free_response.rbf.width",
            1e-300,
        ),
        (
            &|c| c.input_scale = vec![1e-320, 1.0],
            "input_scale",
            1e-320,
        ),
        (&|c| c.output_scale = vec![1.0, 1e12], "output_scale", 1e12),
        (&|c| c.initial_parameter = -1e10, "initial_parameter", -1e10),
        (
            &|c| {
                c.free_response.linear = Some(LinearTerms {
                    lags: 0,
                    difference_scale: vec![1e-12, 1.0],
                    coupled: false,
                })
            },
            "free_response.linear.difference_scale",
            1e-12,
        ),
    ];
    for (edit, field, value) in cases {
        assert_eq!(out_of_range(load(edit)), (field, value));
    }
    let edges = load(&|c| {
        c.input_scale = vec![1e-9, 1e9];
        c.free_response.rbf.as_mut().expect("rbf").centres[4] = 1e9;
    });
    assert!(edges.is_ok(), "{edges:?}");
}
