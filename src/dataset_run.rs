//! The offline loop on recorded data: a dataset log → EKF-SLAM and the odometry-only
//! baseline → metrics that need no robot groundtruth.
//!
//! Each step of [`sim_node::dataset::DatasetSource`] is one prediction over the step's
//! command (through [`adapter::motion_input`], as for the simulator) and, when a camera
//! frame ends the step, one scan update with its landmark detections. The map frame is
//! the robot's start (pose 0, covariance `filter.initial_pose_std`).
//!
//! Scoring (see [`metrics`]): the final map is laid onto the surveyed landmarks by the
//! closed-form SE(2) fit of [`sim_node::alignment`], each map landmark standing for the
//! surveyed one its first detection named (with known IDs, its ID). Innovation
//! consistency is the scan NIS against its χ² band; pose NEES and the final pose error
//! need the robot's groundtruth and are `None` without it.
//!
//! Reading the files is the only I/O; nothing here is async or talks DDS.

pub mod metrics;
pub mod report;
pub mod scenario;
pub mod track;

use std::collections::BTreeMap;

use sim_node::dataset::{DatasetError, DatasetSource, RobotFiles, RobotLog, TimeWindow};
use slam_node::filter::FilterError;
use slam_node::{EkfSlam, FilterConfig};

use crate::adapter;
use crate::runner::Method;
pub use scenario::{DatasetScenario, DatasetSection};
pub use track::{DetectionFate, ScanUpdate, TrackBuilder};

/// Why a dataset run failed.
#[derive(Debug, thiserror::Error)]
pub enum DatasetRunError {
    /// The dataset could not be read.
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    /// The filter rejected its configuration or an input.
    #[error("{method:?} filter at t = {time_s} s: {source}")]
    Filter {
        /// Which estimator.
        method: Method,
        /// Time of the failing call, s after the window's start.
        time_s: f64,
        /// The filter's error.
        source: FilterError,
    },
}

/// One robot's log, survey corrected, and how to replay it.
#[derive(Debug, Clone)]
pub struct DatasetInput {
    /// The log.
    pub log: RobotLog,
    /// The replayed window.
    pub window: TimeWindow,
    /// Detections beyond this `|bearing|` are dropped.
    pub max_abs_bearing_rad: Option<f64>,
    /// End of the calibration window, s after the window's start.
    pub calibration_end_s: Option<f64>,
}

impl DatasetInput {
    /// Reads the scenario's files and applies its survey corrections.
    pub fn load(section: &DatasetSection) -> Result<DatasetInput, DatasetError> {
        let files = RobotFiles::in_dir(&section.dir, section.robot)?;
        let mut log = RobotLog::load(&files)?;
        for &[a, b] in &section.swap_landmarks {
            log.swap_landmark_positions(a, b)?;
        }
        log.scale_ranges(section.range_scale)?;
        Ok(DatasetInput {
            log,
            window: TimeWindow {
                start_s: section.start_s,
                end_s: section.end_s,
            },
            max_abs_bearing_rad: section.max_abs_bearing_rad,
            calibration_end_s: section.calibration_end_s,
        })
    }
}

/// One scan update's innovation statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanInnovation {
    /// Time, s after the window's start.
    pub time_s: f64,
    /// Joint NIS of the fused batch.
    pub nis: f64,
    /// Its degrees of freedom.
    pub dof: usize,
    /// `ln det S`.
    pub log_det: f64,
}

/// A map landmark at the end of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MappedLandmark {
    /// The filter's ID.
    pub map_id: u32,
    /// The surveyed landmark its first detection named.
    pub truth_id: u32,
    /// Position in the map frame.
    pub position: [f64; 2],
    /// Its 2 × 2 covariance.
    pub covariance: [[f64; 2]; 2],
}

/// A pose estimate with the robot's groundtruth at the same instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseWithTruth {
    /// Estimate in the map frame.
    pub pose: [f64; 3],
    /// Its 3 × 3 covariance.
    pub covariance: [[f64; 3]; 3],
    /// Vicon pose.
    pub truth: [f64; 3],
}

/// Everything one estimator produced on a log.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetTrack {
    /// Which estimator.
    pub method: Method,
    /// Pose after every scan update (and the start), map frame.
    pub path: Vec<[f64; 3]>,
    /// Final map.
    pub final_map: Vec<MappedLandmark>,
    /// One entry per scan that fused something.
    pub innovations: Vec<ScanInnovation>,
    /// Rejected detections by reason.
    pub rejections: BTreeMap<String, u64>,
    /// Detections fused into a landmark whose first detection named the same one.
    pub correct_fusions: u64,
    /// Detections fused into a landmark whose first detection named another.
    pub wrong_fusions: u64,
    /// Detections of an already mapped landmark that were rejected or made a new one.
    pub missed_fusions: u64,
    /// Detections given to the filter.
    pub detections: u64,
    /// Detections dropped by the image-edge gate.
    pub edge_dropped: u64,
    /// Poses at scan updates where the groundtruth covers the instant.
    pub with_truth: Vec<PoseWithTruth>,
}

/// Runs one estimator over the log.
pub fn run_filter(
    input: &DatasetInput,
    config: &FilterConfig,
) -> Result<DatasetTrack, DatasetRunError> {
    run_filter_observed(input, config, |_| {})
}

/// [`run_filter`], showing `after_scan` the filter after each scan update (what a slam
/// node publishes on `slam/state` at that scan's stamp).
pub fn run_filter_observed(
    input: &DatasetInput,
    config: &FilterConfig,
    after_scan: impl FnMut(&EkfSlam),
) -> Result<DatasetTrack, DatasetRunError> {
    run_filter_final(input, config, after_scan).map(|(track, _)| track)
}

/// [`run_filter_observed`], returning the filter as it stands after the window's last
/// step too (the final joint state and covariance).
pub fn run_filter_final(
    input: &DatasetInput,
    config: &FilterConfig,
    mut after_scan: impl FnMut(&EkfSlam),
) -> Result<(DatasetTrack, EkfSlam), DatasetRunError> {
    let method = Method::of_config(config);
    let fail = |time_s: f64| {
        move |source: FilterError| DatasetRunError::Filter {
            method,
            time_s,
            source,
        }
    };
    let mut filter = EkfSlam::new(config, [0.0; 3]).map_err(fail(0.0))?;
    let mut track = TrackBuilder::new(method);
    for step in DatasetSource::new(&input.log, input.window)? {
        filter
            .predict(&adapter::motion_input(&step.odometry, config.motion_model))
            .map_err(fail(step.time_s))?;
        let Some((scan, dropped)) = step.usable_scan(input.max_abs_bearing_rad) else {
            continue;
        };
        track.edge_dropped(dropped);
        if scan.detections.is_empty() {
            continue;
        }
        let report = filter
            .update(&adapter::observations(&scan))
            .map_err(fail(step.time_s))?;
        let c = filter.pose_covariance();
        let update = ScanUpdate {
            fates: report.outcomes.iter().map(DetectionFate::from).collect(),
            innovation: report
                .nis
                .zip(report.innovation_log_det)
                .map(|(nis, log_det)| (nis, report.nis_dof, log_det)),
            pose: filter.pose(),
            pose_covariance: [0usize, 1, 2].map(|i| [0usize, 1, 2].map(|j| c[(i, j)])),
        };
        track.scan(&step, &scan, &update);
        after_scan(&filter);
    }
    let confirmed = filter.confirmed_landmarks().map(|l| {
        (
            l.id,
            [l.x_m, l.y_m],
            [
                [l.covariance[(0, 0)], l.covariance[(0, 1)]],
                [l.covariance[(1, 0)], l.covariance[(1, 1)]],
            ],
        )
    });
    let track = track.finish(filter.pose(), confirmed);
    Ok((track, filter))
}

/// EKF-SLAM and the odometry-only baseline on one dataset scenario.
#[derive(Debug, Clone)]
pub struct DatasetRun {
    /// Scenario name.
    pub scenario: String,
    /// The input (survey corrected).
    pub input: DatasetInput,
    /// `ekf_slam` then `odometry_only`, with the wall-clock time of each, s.
    pub tracks: Vec<(DatasetTrack, f64)>,
}

/// Loads the scenario's data and runs both estimators.
pub fn run(scenario: &DatasetScenario) -> Result<DatasetRun, DatasetRunError> {
    let input = DatasetInput::load(&scenario.dataset)?;
    run_on(scenario, input)
}

/// Runs both estimators on already loaded data.
pub fn run_on(
    scenario: &DatasetScenario,
    input: DatasetInput,
) -> Result<DatasetRun, DatasetRunError> {
    let mut tracks = Vec::new();
    for m in Method::ALL {
        let started = std::time::Instant::now();
        let track = run_filter(&input, &m.filter_config(&scenario.filter))?;
        tracks.push((track, started.elapsed().as_secs_f64()));
    }
    Ok(DatasetRun {
        scenario: scenario.name.clone(),
        input,
        tracks,
    })
}
