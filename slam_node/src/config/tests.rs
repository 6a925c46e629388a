use super::*;

fn base() -> FilterConfig {
    FilterConfig {
        association: AssociationMode::Jcbb,
        ..FilterConfig::new(
            MotionModelKind::Odometry,
            MotionNoiseStd {
                v_mps: 0.1,
                omega_radps: 0.05,
            },
            ObservationNoiseStd {
                range_m: 0.1,
                bearing_rad: 0.02,
            },
        )
    }
}

#[test]
fn new_holds_the_serde_defaults() {
    let json = r#"{
        "motion_model": "odometry",
        "motion_noise_std": {"v_mps": 0.1, "omega_radps": 0.05},
        "observation_noise_std": {"range_m": 0.1, "bearing_rad": 0.02}
    }"#;
    let parsed: FilterConfig = serde_json::from_str(json).unwrap();
    let built = FilterConfig {
        association: AssociationMode::Known,
        ..base()
    };
    assert_eq!(parsed, built);
    assert_eq!(built.validate(), Ok(()));
}

#[test]
fn kernel_keys_read_and_default_to_fast_on_every_core() {
    let json = r#"{
        "motion_model": "odometry",
        "motion_noise_std": {"v_mps": 0.1, "omega_radps": 0.05},
        "observation_noise_std": {"range_m": 0.1, "bearing_rad": 0.02},
        "kernel": "fast",
        "kernel_threads": 1
    }"#;
    let parsed: FilterConfig = serde_json::from_str(json).unwrap();
    assert_eq!(parsed.kernel, Kernel::Fast);
    assert_eq!(parsed.dense_kernel().threads, 1);
    let back: FilterConfig =
        serde_json::from_value(serde_json::to_value(&parsed).unwrap()).unwrap();
    assert_eq!(back, parsed);
    assert_eq!(base().kernel, Kernel::Reference);
    assert_eq!(base().kernel_threads, 0);
}

#[test]
fn bad_parameters_are_named() {
    let err = |f: &dyn Fn(&mut FilterConfig)| {
        let mut c = base();
        f(&mut c);
        c.validate().unwrap_err()
    };
    for p in [0.0, 1.0, 1.5, -0.1, f64::NAN] {
        let e = err(&|c| c.innovation_gate_probability = Some(p));
        assert!(
            e.contains("innovation_gate_probability") && e.contains("(0, 1)"),
            "{e}"
        );
    }
    let e = err(&|c| c.confirm_count = 0);
    assert!(
        e.contains("filter.confirm_count") && e.contains("≥ 1"),
        "{e}"
    );
    let e = err(&|c| {
        c.confirm_count = 3;
        c.confirm_window_scans = Some(2)
    });
    assert!(e.contains("confirm_window_scans"), "{e}");
    let e = err(&|c| c.new_landmark_threshold = Some(4.0));
    assert!(e.contains("new_landmark_threshold"), "{e}");
    let e = err(&|c| c.jcbb_max_nodes = 0);
    assert!(e.contains("jcbb_max_nodes"), "{e}");
    let e = err(&|c| c.kernel_threads = MAX_KERNEL_THREADS + 1);
    assert!(e.contains("filter.kernel_threads"), "{e}");
    let mut c = base();
    c.kernel_threads = MAX_KERNEL_THREADS;
    assert_eq!(c.validate(), Ok(()));
    let e = err(&|c| c.jcbb_max_nodes = 0);
    assert!(e.contains("jcbb_max_nodes"), "{e}");
    let e = err(&|c| c.loop_closure_min_support = 0);
    assert!(
        e.contains("filter.loop_closure_min_support") && e.contains("≥ 1"),
        "{e}"
    );
    for r in [0.5, f64::NAN, f64::INFINITY] {
        let e = err(&|c| c.loop_closure_innovation_ratio = r);
        assert!(e.contains("filter.loop_closure_innovation_ratio"), "{e}");
    }
    let e = err(&|c| {
        c.association = AssociationMode::Known;
        c.loop_closure_min_support = 3
    });
    assert!(
        e.contains("loop_closure_min_support") && e.contains("unknown-ID"),
        "{e}"
    );
}

#[test]
fn per_sqrt_second_motion_noise_does_not_depend_on_how_a_period_is_split() {
    use crate::motion_model::{propagate, MotionInput};
    use nalgebra::Vector3;
    let mut c = base();
    c.motion_noise_scaling = MotionNoiseScaling::PerSqrtSecond;
    let var_ds = |dt: f64| {
        let n = c.motion_noise_over(dt);
        let step = propagate(
            &Vector3::zeros(),
            &MotionInput::Odometry {
                ds_m: 0.0,
                dtheta_rad: 0.0,
                dt_s: dt,
            },
            &n,
        );
        (step.q_pose[(0, 0)], step.q_pose[(2, 2)])
    };
    // Var = σ²·dt: one 0.3 s step carries what 0.1 s + 0.2 s carry together
    let (whole, parts) = (var_ds(0.3), (var_ds(0.1), var_ds(0.2)));
    assert!((whole.0 - (parts.0 .0 + parts.1 .0)).abs() < 1e-15);
    assert!((whole.1 - (parts.0 .1 + parts.1 .1)).abs() < 1e-15);
    assert!((whole.0 - 0.1f64.powi(2) * 0.3).abs() < 1e-15);
    assert!((whole.1 - 0.05f64.powi(2) * 0.3).abs() < 1e-15);
    assert_eq!(c.motion_noise_over(0.0).v_mps, 0.0);
}

#[test]
fn default_motion_noise_is_the_per_second_sigma_unchanged() {
    let c = base();
    assert_eq!(c.motion_noise_scaling, MotionNoiseScaling::PerSecond);
    assert_eq!(c.motion_noise_over(0.013), c.motion_noise());
    assert_eq!(c.range_noise_fraction, 0.0);
    // the new keys are left out of a default configuration's YAML/JSON
    let json = serde_json::to_string(&c).unwrap();
    assert!(!json.contains("motion_noise_scaling") && !json.contains("range_noise_fraction"));
}

#[test]
fn range_noise_fraction_must_be_a_finite_non_negative_number() {
    let mut c = base();
    c.range_noise_fraction = -0.01;
    assert!(c.validate().unwrap_err().contains("range_noise_fraction"));
    c.range_noise_fraction = 0.02;
    c.validate().unwrap();
}

#[test]
fn a_usable_sigma_is_finite_positive_and_squares_to_a_normal_float() {
    for s in [0.1, 1e-150, 1e150] {
        assert!(usable_std(s), "{s}");
    }
    for s in [0.0, -0.1, f64::NAN, f64::INFINITY, 1e-170, 5e-324, 1e160] {
        assert!(!usable_std(s), "{s}");
    }
}
