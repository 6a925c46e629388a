//! The offline runner on the lab yard: EKF-SLAM beats the odometry-only baseline on the
//! reference seed, and runs are deterministic.

use ekf_slam::monte_carlo;
use ekf_slam::report::RunReport;
use ekf_slam::runner::{self, Method};
use ekf_slam::scenario::Scenario;

fn lab_yard() -> Scenario {
    Scenario::load_arg("lab_yard").expect("the shipped lab yard loads")
}

#[test]
fn ekf_slam_beats_odometry_only_on_seed_7() {
    let s = lab_yard();
    assert_eq!(s.seed, 7);
    let run = runner::run(&s, 7).unwrap();
    let slam = &run.method(Method::EkfSlam).summary;
    let odo = &run.method(Method::OdometryOnly).summary;
    assert_eq!(slam.steps, 128);
    assert_eq!(slam.final_landmarks_initialized, 4);
    assert_eq!(odo.final_landmarks_initialized, 4);
    assert!(
        slam.final_position_error_m < odo.final_position_error_m,
        "position: EKF-SLAM {} vs odometry-only {}",
        slam.final_position_error_m,
        odo.final_position_error_m
    );
    let (sm, om) = (slam.final_map_rms_m.unwrap(), odo.final_map_rms_m.unwrap());
    assert!(sm < om, "map RMS: EKF-SLAM {sm} vs odometry-only {om}");
    assert_eq!(slam.wrong_associations, 0);
}

#[test]
fn both_filters_see_the_same_simulated_run() {
    let run = runner::run(&lab_yard(), 7).unwrap();
    let a = run.method(Method::EkfSlam);
    let b = run.method(Method::OdometryOnly);
    assert_eq!(a.steps.len(), b.steps.len());
    for (x, y) in a.steps.iter().zip(&b.steps) {
        assert_eq!(x.true_pose, y.true_pose);
        assert_eq!(x.metrics.time_s, y.metrics.time_s);
    }
    // the start is known exactly: first-step errors come from one prediction only
    assert!(a.steps[0].metrics.position_error_m < 0.1);
}

#[test]
fn same_seed_gives_identical_json() {
    let s = lab_yard();
    let json = |threads: usize, runs: usize| {
        let mc = monte_carlo::run(&s, 7, runs, threads, &|| {}).unwrap();
        RunReport::from_monte_carlo(&mc).to_json()
    };
    assert_eq!(json(1, 1), json(1, 1));
    // the Monte Carlo result does not depend on the number of worker threads
    assert_eq!(json(1, 6), json(3, 6));
    let first = runner::run(&s, 7).unwrap();
    let again = runner::run(&s, 7).unwrap();
    assert_eq!(
        serde_json::to_string(&first).unwrap(),
        serde_json::to_string(&again).unwrap()
    );
    let other = runner::run(&s, 8).unwrap();
    assert_ne!(first, other);
}

#[test]
fn monte_carlo_run_zero_is_the_single_run() {
    let s = lab_yard();
    let single = monte_carlo::run(&s, 7, 1, 1, &|| {}).unwrap();
    let many = monte_carlo::run(&s, 7, 4, 2, &|| {}).unwrap();
    assert_eq!(single.first_run, many.first_run);
    assert_eq!(many.method(Method::EkfSlam).finals.len(), 4);
    let seeds: Vec<u64> = many
        .method(Method::EkfSlam)
        .finals
        .iter()
        .map(|f| f.seed)
        .collect();
    assert_eq!(seeds, [7, 8, 9, 10]);
}
