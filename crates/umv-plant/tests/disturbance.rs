//! Current, sensor noise and payload-change settings.

use umv_plant::{
    Current, CurrentSettings, PayloadChange, PlantError, SensorNoise, SensorNoiseSettings,
};

#[test]
fn constant_current_points_where_it_flows() {
    let mut c = Current::constant(0.5, std::f64::consts::FRAC_PI_2).expect("valid");
    let v = c.velocity_ned();
    assert!(v.x.abs() < 1e-15 && (v.y - 0.5).abs() < 1e-15 && v.z == 0.0);
    // Zero variance: advancing changes nothing.
    for _ in 0..100 {
        assert_eq!(c.advance(0.01).expect("valid"), v);
    }
}

#[test]
fn gauss_markov_current_has_the_set_mean_spread_and_correlation() {
    // Sampled every τ_c, successive samples have correlation e⁻¹ and the stationary spread σ.
    let settings = CurrentSettings {
        speed_mps: 1.0,
        direction_rad: 0.3,
        speed_std_mps: 0.1,
        direction_std_rad: 0.05,
        time_constant_s: 20.0,
        seed: 7,
    };
    let mut c = Current::new(&settings).expect("valid");
    let n = 40_000;
    let mut speeds = Vec::with_capacity(n);
    let mut directions = Vec::with_capacity(n);
    for _ in 0..n {
        c.advance(settings.time_constant_s).expect("valid");
        let (s, d) = c.speed_and_direction();
        speeds.push(s);
        directions.push(d);
    }
    let stats = |x: &[f64]| {
        let len = x.len() as f64;
        let mean = x.iter().sum::<f64>() / len;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / len;
        let lag1 = x
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / ((len - 1.0) * var);
        (mean, var.sqrt(), lag1)
    };
    let (mean, std, rho) = stats(&speeds);
    // Standard errors: mean σ·√((1+ρ)/((1−ρ)n)) ≈ 0.0011; std and ρ ≈ 1/√n-scale ≈ 0.5–1 %.
    assert!((mean - 1.0).abs() < 0.005, "mean {mean}");
    assert!((std - 0.1).abs() < 0.005, "std {std}");
    assert!(
        (rho - (-1.0f64).exp()).abs() < 0.02,
        "lag-1 correlation {rho}"
    );
    let (mean_d, std_d, _) = stats(&directions);
    assert!((mean_d - 0.3).abs() < 0.0025 && (std_d - 0.05).abs() < 0.0025);

    // Same seed, same sequence; another seed, another one.
    let mut a = Current::new(&settings).expect("valid");
    let mut b = Current::new(&settings).expect("valid");
    let mut other = Current::new(&CurrentSettings {
        seed: 8,
        ..settings
    })
    .expect("valid");
    let (va, vb, vo) = (
        a.advance(1.0).expect("valid"),
        b.advance(1.0).expect("valid"),
        other.advance(1.0).expect("valid"),
    );
    assert_eq!(va, vb);
    assert_ne!(va, vo);
}

#[test]
fn sensor_noise_is_seeded_gaussian_per_channel() {
    let settings = SensorNoiseSettings {
        std_dev: vec![0.0, 0.5, 2.0],
        seed: 42,
    };
    let mut noise = SensorNoise::new(&settings).expect("valid");
    assert_eq!(noise.channels(), 3);
    let n = 50_000;
    let mut sums = [0.0; 3];
    let mut squares = [0.0; 3];
    for _ in 0..n {
        let mut y = [1.0, 2.0, 3.0];
        noise.apply(&mut y).expect("three channels");
        for i in 0..3 {
            let e = y[i] - [1.0, 2.0, 3.0][i];
            sums[i] += e;
            squares[i] += e * e;
        }
    }
    let nf = f64::from(n);
    assert_eq!(squares[0], 0.0, "σ = 0 adds nothing");
    for (i, sigma) in [(1usize, 0.5f64), (2, 2.0)] {
        let mean = sums[i] / nf;
        let std = (squares[i] / nf - mean * mean).sqrt();
        // 5 standard errors: σ/√n for the mean, σ/√(2n) for the spread.
        assert!(
            mean.abs() < 5.0 * sigma / nf.sqrt(),
            "channel {i} mean {mean}"
        );
        assert!(
            (std - sigma).abs() < 5.0 * sigma / (2.0 * nf).sqrt(),
            "channel {i} std {std}"
        );
    }
    let mut again = SensorNoise::new(&settings).expect("valid");
    let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
    SensorNoise::new(&settings)
        .expect("valid")
        .apply(&mut a)
        .expect("ok");
    again.apply(&mut b).expect("ok");
    assert_eq!(a, b);
    assert!(matches!(
        noise.apply(&mut [0.0; 2]),
        Err(PlantError::Dimension {
            expected: 3,
            got: 2,
            ..
        })
    ));
}

#[test]
fn payload_change_is_due_from_its_time() {
    let p = PayloadChange {
        time_s: 12.5,
        mass_kg: 5.0,
        buoyancy_n: 10.0,
        position_m: [0.0; 3],
    };
    assert!(!p.is_due(12.49));
    assert!(p.is_due(12.5) && p.is_due(100.0));
    assert!(p.validate().is_ok());
    assert!(
        PayloadChange {
            position_m: [0.0, f64::NAN, 0.0],
            ..p
        }
        .validate()
        .is_err()
    );
}

#[test]
fn bad_disturbance_settings_are_typed_errors() {
    let ok = CurrentSettings::default();
    assert!(Current::new(&ok).is_ok());
    for bad in [
        CurrentSettings {
            speed_mps: -0.1,
            ..ok
        },
        CurrentSettings {
            speed_std_mps: f64::NAN,
            ..ok
        },
        CurrentSettings {
            direction_std_rad: -1.0,
            ..ok
        },
        CurrentSettings {
            time_constant_s: 0.0,
            ..ok
        },
        CurrentSettings {
            direction_rad: f64::INFINITY,
            ..ok
        },
    ] {
        assert!(Current::new(&bad).is_err(), "{bad:?}");
    }
    let mut c = Current::new(&ok).expect("valid");
    assert!(c.advance(0.0).is_err() && c.advance(f64::NAN).is_err());
    assert!(
        SensorNoise::new(&SensorNoiseSettings {
            std_dev: vec![-1.0],
            seed: 0
        })
        .is_err()
    );
    assert!(
        SensorNoise::new(&SensorNoiseSettings {
            std_dev: vec![f64::NAN],
            seed: 0
        })
        .is_err()
    );
}
