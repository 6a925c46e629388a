//! The offline runner on recorded data: the committed synthetic excerpt (MR.CLAM format,
//! with groundtruth) end to end, and every robot of the real Dataset 1 (committed in
//! data/mrclam1/) with known IDs.

use std::path::Path;
use std::process::Command;

use ekf_slam::dataset_run::report::DatasetReport;
use ekf_slam::dataset_run::{self, DatasetScenario};
use ekf_slam::runner::Method;

const EXCERPT: &str = "\
name: excerpt
description: the synthetic excerpt
dataset:
  format: mrclam
  dir: tests/data/mrclam_excerpt
  robot: 1
  calibration_end_s: 30
filter:
  motion_model: odometry
  motion_noise_scaling: per_sqrt_second
  motion_noise_std: { v_mps: 0.02, omega_radps: 0.05 }
  observation_noise_std: { range_m: 0.03, bearing_rad: 0.004 }
  range_noise_fraction: 0.02
  association: ASSOCIATION
  innovation_gate_probability: 0.999
";

fn excerpt(association: &str) -> DatasetScenario {
    let text = EXCERPT.replace("ASSOCIATION", association);
    DatasetScenario::from_yaml_str(Path::new("excerpt.yaml"), &text).unwrap()
}

fn report(association: &str) -> DatasetReport {
    DatasetReport::new(&dataset_run::run(&excerpt(association)).unwrap())
}

#[test]
fn excerpt_known_ids_maps_better_than_odometry_and_scores_against_groundtruth() {
    let r = report("known");
    let [slam, odo] = [&r.methods[0], &r.methods[1]];
    assert_eq!(slam.method, Method::EkfSlam);
    assert_eq!(odo.method, Method::OdometryOnly);
    let (s, o) = (slam.map_rms_m.unwrap(), odo.map_rms_m.unwrap());
    assert!(
        s.is_finite() && s < o,
        "EKF map RMS {s} vs odometry only {o}"
    );
    assert!(s < 0.1, "the excerpt's noise is small: {s}");
    assert_eq!(slam.landmarks_total, 15);
    assert_eq!(slam.landmark_errors.len() as f64, slam.map_size);
    // the excerpt carries groundtruth: pose scores are there
    // Scored in the frame of the true start pose, the pose is consistent with its covariance.
    let in_band = slam.nees_in_band_fraction.unwrap();
    assert!(
        in_band >= 0.9,
        "pose NEES in band on {in_band} of the steps"
    );
    let nis = slam.nis_mean.unwrap();
    assert!((0.3..3.0).contains(&nis), "NIS/dof {nis}");
    assert!(slam.nis_held_out_mean.is_some());
    assert!(slam.position_error_m.unwrap() < 0.3);
    // known IDs: nothing is fused into the wrong landmark
    assert_eq!(slam.wrong_associations, 0.0);
    assert!(slam.detections > 0);
    // bit for bit the same on a second run (wall-clock time aside)
    let mut again = report("known");
    for (a, b) in again.methods.iter_mut().zip(&r.methods) {
        a.run_time_s = b.run_time_s;
    }
    assert_eq!(again, r);
}

#[test]
fn excerpt_unknown_ids_map_every_landmark_they_see() {
    for association in ["nearest_neighbour", "jcbb"] {
        let r = report(association);
        let slam = &r.methods[0];
        assert!(slam.map_rms_m.unwrap() < 0.2, "{association}: {slam:?}");
        assert!(
            slam.association_precision.unwrap() > 0.95,
            "{association}: {slam:?}"
        );
    }
}

#[test]
fn run_command_dispatches_a_dataset_scenario() {
    let dir = std::env::temp_dir().join(format!("ekf_slam_dataset_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("excerpt.yaml");
    std::fs::write(&file, EXCERPT.replace("ASSOCIATION", "known")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ekf-slam"))
        .args(["run", file.to_str().unwrap(), "--json", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let m = &json["methods"][0];
    for key in ["map_rms_m", "nis_mean", "nis_in_band_fraction", "alignment"] {
        assert!(!m[key].is_null(), "{key} missing in {m}");
    }
    for key in ["x_m", "y_m", "theta_rad"] {
        assert!(m["alignment"][key].is_f64(), "{key}");
    }
    assert!(dir.join("out/map.svg").is_file());
    assert!(dir.join("out/report.json").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Aligned map RMS, m, of two references on Dataset 1, robots 1–5 (docs/real_data_notes.md,
/// `scripts/dataset/`): a plain numpy EKF-SLAM with fixed noise and a χ² gate, and the
/// batch optimum of the whole run (Levenberg–Marquardt, Huber kernel).
const PLAIN_EKF_MAP_RMS: [f64; 5] = [0.106, 0.045, 0.091, 0.124, 0.136];
const BATCH_MAP_RMS: [f64; 5] = [0.101, 0.050, 0.105, 0.121, 0.130];

/// The real Dataset 1: every robot with known IDs maps every landmark, better than odometry
/// only and than the plain EKF, and within 10 % of the batch optimum.
#[test]
fn real_dataset1_known_ids_beats_odometry_only_on_every_robot() {
    for robot in 1..=5 {
        let path = format!("config/datasets/mrclam1_robot{robot}.yaml");
        let s = DatasetScenario::load(Path::new(&path)).unwrap();
        let r = DatasetReport::new(&dataset_run::run(&s).unwrap());
        let (slam, odo) = (&r.methods[0], &r.methods[1]);
        let (a, b) = (slam.map_rms_m.unwrap(), odo.map_rms_m.unwrap());
        assert!(a < b, "robot {robot}: EKF {a} vs odometry only {b}");
        let i = robot - 1;
        assert!(
            a <= PLAIN_EKF_MAP_RMS[i],
            "robot {robot}: EKF map RMS {a} vs the plain EKF's {}",
            PLAIN_EKF_MAP_RMS[i]
        );
        assert!(
            a <= 1.1 * BATCH_MAP_RMS[i],
            "robot {robot}: EKF map RMS {a} vs the batch optimum {}",
            BATCH_MAP_RMS[i]
        );
        assert_eq!(slam.wrong_associations, 0.0, "robot {robot}");
        assert_eq!(slam.landmarks_missed, 0.0, "robot {robot}");
    }
}

/// `range_scale` multiplies every landmark range the filter sees, and only a positive
/// finite scale is accepted.
#[test]
fn range_scale_corrects_every_landmark_range() {
    let plain = excerpt("known");
    let mut scaled = plain.clone();
    scaled.dataset.range_scale = 1.5;
    let (a, b) = (
        dataset_run::DatasetInput::load(&plain.dataset).unwrap(),
        dataset_run::DatasetInput::load(&scaled.dataset).unwrap(),
    );
    let ranges = |i: &dataset_run::DatasetInput| -> Vec<f64> {
        i.log
            .scans
            .iter()
            .flat_map(|s| s.landmarks.iter().map(|d| d.range_m))
            .collect()
    };
    let (ra, rb) = (ranges(&a), ranges(&b));
    assert!(!ra.is_empty());
    for (x, y) in ra.iter().zip(&rb) {
        assert_eq!(*y, 1.5 * x);
    }
    for bad in [0.0, -1.0, f64::NAN] {
        scaled.dataset.range_scale = bad;
        assert!(
            dataset_run::DatasetInput::load(&scaled.dataset).is_err(),
            "{bad}"
        );
    }
}
