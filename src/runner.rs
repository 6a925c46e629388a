//! The offline loop: simulator → filter → evaluator, with no DDS and no async.
//!
//! One simulated run feeds two estimators with the *same* data: full EKF-SLAM and the
//! odometry-only mapping baseline (`FilterConfig.mode = odometry_only`: first sightings
//! place landmarks, re-observations are ignored). Each step:
//!
//! 1. `predict` with [`adapter::motion_input`] of the step's odometry, for the scenario's
//!    `filter.motion_model`;
//! 2. if the sensor fired, `update` with [`adapter::observations`] of the scan;
//! 3. the evaluator scores the filter's pose, map and association records against the
//!    step's truth (known IDs: map ID = truth ID; unknown IDs: map landmark ↦ truth of the
//!    detection that initialized it).
//!
//! Both filters start at the simulation's initial pose (the start is known exactly; its
//! uncertainty is `filter.initial_pose_std`). The same scenario and seed give a
//! bit-identical result.
//!
//! The reports' runs go through the same simulation → filter path: [`association`]
//! (one EKF-SLAM track, every fused detection classified against the truth) and
//! [`bearing_only`] (the bearing-only filter with its hypotheses, timed per step).

pub mod association;
pub mod bag;
pub mod bearing_only;
pub mod inputs;
pub mod trace;

use std::collections::HashMap;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use sim_node::evaluator::{
    AssociationRecord, EstimateSnapshot, EvalError, Evaluator, LandmarkEstimate, ScanAssociations,
    StepRow, Summary,
};
use sim_node::{SimError, SimStep, Simulator, TrueLandmark};
use slam_node::config::FilterMode;
use slam_node::filter::{FilterError, NisTest, NisVerdict, UpdateStats};
use slam_node::{EkfSlam, FilterConfig};

use crate::adapter;
use crate::scenario::Scenario;

/// The two estimators compared on every run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Joint-state EKF-SLAM: re-observations correct pose and map.
    EkfSlam,
    /// Odometry-only mapping: landmarks placed at first sighting, never corrected.
    OdometryOnly,
}

impl Method {
    /// Both methods, in report order.
    pub const ALL: [Method; 2] = [Method::EkfSlam, Method::OdometryOnly];

    /// The JSON / file-name spelling (`ekf_slam`, `odometry_only`).
    pub fn as_str(self) -> &'static str {
        match self {
            Method::EkfSlam => "ekf_slam",
            Method::OdometryOnly => "odometry_only",
        }
    }

    /// Human-readable name for tables and plots.
    pub fn label(self) -> &'static str {
        match self {
            Method::EkfSlam => "EKF-SLAM",
            Method::OdometryOnly => "Odometry only",
        }
    }

    /// The scenario's filter configuration switched to this method.
    pub fn filter_config(self, base: &FilterConfig) -> FilterConfig {
        let mut c = base.clone();
        c.mode = match self {
            Method::EkfSlam => FilterMode::Slam,
            Method::OdometryOnly => FilterMode::OdometryOnly,
        };
        c
    }

    /// The method a filter configuration runs (the inverse of [`Method::filter_config`]).
    pub fn of_config(config: &FilterConfig) -> Method {
        match config.mode {
            FilterMode::Slam => Method::EkfSlam,
            FilterMode::OdometryOnly => Method::OdometryOnly,
        }
    }
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulator rejected its configuration.
    #[error("simulator: {0}")]
    Sim(#[from] SimError),
    /// The filter rejected its configuration or an input.
    #[error("{method:?} filter at t = {time_s} s: {source}")]
    Filter {
        /// Which estimator.
        method: Method,
        /// Simulation time of the failing call (0 for construction).
        time_s: f64,
        /// The filter's error.
        source: FilterError,
    },
    /// The evaluator got inconsistent input (a bug in the runner).
    #[error("evaluator: {0}")]
    Eval(#[from] EvalError),
}

/// One step of one estimator: poses and the evaluator's metrics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// True pose `[x_m, y_m, theta_rad]` (evaluator truth).
    pub true_pose: [f64; 3],
    /// Estimated pose `[x_m, y_m, theta_rad]`.
    pub estimated_pose: [f64; 3],
    /// The evaluator's row (errors, ±3σ, NEES, map RMS, associations).
    pub metrics: StepRow,
}

/// A re-observation of a mapped landmark after it was out of sight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Revisit {
    /// Time of the re-observation, s.
    pub time_s: f64,
    /// Map ID of the landmark.
    pub map_id: u32,
    /// Time since the landmark's previous detection, s.
    pub unseen_s: f64,
}

/// A landmark of the final map with the truth landmark the evaluator matched it to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MappedLandmark {
    /// The filter's estimate.
    pub estimate: LandmarkEstimate,
    /// Matched truth landmark ID (`None`: spurious).
    pub truth_id: Option<u32>,
}

/// The windowed NIS test over one run: how often each verdict was given.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NisWindowCounts {
    /// Scans with a test (from the first fused scan on).
    pub tested: usize,
    /// Verdict `consistent`.
    pub consistent: usize,
    /// Verdict `overconfident`.
    pub overconfident: usize,
    /// Verdict `pessimistic`.
    pub pessimistic: usize,
    /// The verdict after the last scan.
    pub last: Option<NisVerdict>,
}

impl NisWindowCounts {
    /// Books one scan's test.
    pub fn add(&mut self, test: &NisTest) {
        self.tested += 1;
        *self.count_mut(test.verdict) += 1;
        self.last = Some(test.verdict);
    }

    /// The number of scans with this verdict.
    pub fn count(&self, verdict: NisVerdict) -> usize {
        match verdict {
            NisVerdict::Consistent => self.consistent,
            NisVerdict::Overconfident => self.overconfident,
            NisVerdict::Pessimistic => self.pessimistic,
        }
    }

    fn count_mut(&mut self, verdict: NisVerdict) -> &mut usize {
        match verdict {
            NisVerdict::Consistent => &mut self.consistent,
            NisVerdict::Overconfident => &mut self.overconfident,
            NisVerdict::Pessimistic => &mut self.pessimistic,
        }
    }
}

/// The result of one estimator over one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodRun {
    /// Which estimator.
    pub method: Method,
    /// One record per simulator step.
    pub steps: Vec<StepRecord>,
    /// The evaluator's summary of the run.
    pub summary: Summary,
    /// The final map.
    pub final_map: Vec<MappedLandmark>,
    /// The loop closure found from the data: the earliest re-observation of a landmark
    /// after it was out of sight for at least half of the longest such interval of the
    /// run (in a loop scenario, the first sighting of the start area's landmarks again).
    pub loop_closure: Option<Revisit>,
    /// The filter's windowed NIS test, scan by scan (empty when the filter's reports were
    /// not available, as in the DDS demo).
    #[serde(default)]
    pub nis_window: NisWindowCounts,
    /// The filter's linearity-test counters at the end of the run.
    #[serde(default)]
    pub update_stats: UpdateStats,
}

/// One simulated run seen by both estimators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Scenario name.
    pub scenario: String,
    /// Seed of this run.
    pub seed: u64,
    /// Initial pose (true and told to the filters).
    pub initial_pose: [f64; 3],
    /// True landmarks.
    pub truth_landmarks: Vec<TrueLandmark>,
    /// EKF-SLAM, then odometry-only.
    pub methods: Vec<MethodRun>,
}

impl RunResult {
    /// The run of one method.
    pub fn method(&self, method: Method) -> &MethodRun {
        self.methods
            .iter()
            .find(|m| m.method == method)
            .expect("every run has both methods")
    }
}

/// One estimator and its evaluator, stepped along the simulation.
struct Track {
    filter: EkfSlam,
    scoring: Scoring,
    /// Wall time spent in the filter's predictions and updates (not the scoring).
    filter_time: Duration,
}

/// The evaluator of one estimator and what it recorded: scores a filter after each
/// simulator step, whoever made the filter calls (the runner here, the slam node's logic
/// for a recording in [`bag`]).
pub(crate) struct Scoring {
    method: Method,
    evaluator: Evaluator,
    steps: Vec<StepRecord>,
    last_seen_s: HashMap<u32, f64>,
    /// Re-observations after at least [`MIN_REVISIT_GAP_S`] out of sight.
    revisits: Vec<Revisit>,
    nis_window: NisWindowCounts,
}

/// Shortest time out of sight that counts as a revisit, s.
pub const MIN_REVISIT_GAP_S: f64 = 1.0;

impl Track {
    fn new(
        scenario: &Scenario,
        method: Method,
        initial_pose: [f64; 3],
        truth: &[TrueLandmark],
        steps: usize,
    ) -> Result<Self, RunError> {
        let config = method.filter_config(&scenario.filter);
        let filter = EkfSlam::new(&config, initial_pose).map_err(|source| RunError::Filter {
            method,
            time_s: 0.0,
            source,
        })?;
        Ok(Track {
            scoring: Scoring::new(method, &config, truth, steps),
            filter,
            filter_time: Duration::ZERO,
        })
    }

    /// Predicts, updates and scores one simulator step. `observe` sees the scoring, the
    /// step's association records and the evaluator's row once the step is scored, before
    /// landmarks removed by map management leave the evaluator's matching.
    fn step(
        &mut self,
        step: &SimStep,
        observe: impl FnOnce(&Scoring, &[AssociationRecord], &StepRow),
    ) -> Result<(), RunError> {
        let method = self.scoring.method;
        let err = |source| RunError::Filter {
            method,
            time_s: step.time_s,
            source,
        };
        let model = self.filter.config().motion_model;
        // Converting the inputs is timed too: another implementation timed on the same
        // data also has to bring them into its own types.
        let started = Instant::now();
        self.filter
            .predict(&adapter::motion_input(&step.odometry, model))
            .map_err(err)?;
        let report = match &step.scan {
            Some(scan) => Some(
                self.filter
                    .update(&adapter::observations(scan))
                    .map_err(err)?,
            ),
            None => None,
        };
        self.filter_time += started.elapsed();
        self.scoring
            .score(&self.filter, step, report.as_ref(), observe)
    }
}

impl Scoring {
    pub(crate) fn new(
        method: Method,
        config: &FilterConfig,
        truth: &[TrueLandmark],
        steps: usize,
    ) -> Scoring {
        Scoring {
            method,
            evaluator: Evaluator::new(truth, adapter::landmark_matching(config)),
            steps: Vec::with_capacity(steps),
            last_seen_s: HashMap::new(),
            revisits: Vec::new(),
            nis_window: NisWindowCounts::default(),
        }
    }

    /// Scores `filter` right after the filter calls of `step`; `report` is that of the
    /// step's scan update, if the step had one.
    pub(crate) fn score(
        &mut self,
        filter: &EkfSlam,
        step: &SimStep,
        report: Option<&slam_node::ScanReport>,
        observe: impl FnOnce(&Scoring, &[AssociationRecord], &StepRow),
    ) -> Result<(), RunError> {
        let mut records = Vec::new();
        let mut nis = None;
        if let Some(report) = report {
            records = adapter::map_association_records(report, filter);
            nis = adapter::nis(report);
            if let Some(t) = &report.nis_test {
                self.nis_window.add(t);
            }
            self.note_detections(step.time_s, report);
        }

        let pose = adapter::pose_estimate(filter);
        let landmarks = adapter::landmark_estimates(filter);
        let snapshot = EstimateSnapshot {
            pose: &pose,
            landmarks: &landmarks,
            scan: step.scan_truth.as_ref().map(|truth| ScanAssociations {
                records: &records,
                truth,
            }),
            nis,
        };
        let metrics = self.evaluator.evaluate(&step.truth, &snapshot)?;
        observe(self, &records, &metrics);
        if report.is_some() {
            // Tentative landmarks removed by map management leave the evaluator's
            // matching once their last scan has been scored.
            for &id in &filter.map_events().removed {
                self.evaluator.forget_landmark(id);
            }
        }
        self.steps.push(StepRecord {
            true_pose: step.truth.pose,
            estimated_pose: pose.pose,
            metrics,
        });
        Ok(())
    }

    /// Tracks when each map landmark was last detected, and the revisits.
    fn note_detections(&mut self, time_s: f64, report: &slam_node::ScanReport) {
        use slam_node::ObservationOutcome as O;
        for outcome in &report.outcomes {
            let (id, reobserved) = match *outcome {
                O::Initialized { landmark_id } => (landmark_id, false),
                O::Updated { landmark_id } | O::Ignored { landmark_id } => (landmark_id, true),
                _ => continue,
            };
            if let (true, Some(&last)) = (reobserved, self.last_seen_s.get(&id)) {
                let unseen_s = time_s - last;
                if unseen_s >= MIN_REVISIT_GAP_S {
                    self.revisits.push(Revisit {
                        time_s,
                        map_id: id,
                        unseen_s,
                    });
                }
            }
            self.last_seen_s.insert(id, time_s);
        }
    }

    /// See [`MethodRun::loop_closure`].
    fn loop_closure(&self) -> Option<Revisit> {
        let longest = self.revisits.iter().map(|r| r.unseen_s).fold(0.0, f64::max);
        self.revisits
            .iter()
            .find(|r| r.unseen_s >= 0.5 * longest)
            .copied()
    }

    /// The run, with `filter`'s final map.
    pub(crate) fn finish(self, filter: &EkfSlam) -> MethodRun {
        let loop_closure = self.loop_closure();
        let final_map = adapter::landmark_estimates(filter)
            .into_iter()
            .map(|estimate| MappedLandmark {
                truth_id: self.evaluator.truth_of(estimate.map_id),
                estimate,
            })
            .collect();
        MethodRun {
            method: self.method,
            summary: self.evaluator.summary(),
            steps: self.steps,
            final_map,
            loop_closure,
            nis_window: self.nis_window,
            update_stats: *filter.update_stats(),
        }
    }
}

/// Runs the scenario once with `seed`: one simulation, both estimators.
pub fn run(scenario: &Scenario, seed: u64) -> Result<RunResult, RunError> {
    run_probed(scenario, seed, &mut |_, _, _| {})
}

/// Looks at an estimator after each of its steps: `(method, step index, filter)`.
pub type StepProbe<'a> = dyn FnMut(Method, usize, &EkfSlam) + 'a;

/// Receives each scan update's inspection of the EKF-SLAM estimator (not the baseline):
/// `(time_s, inspection)`, for `ekf-slam run --trace` ([`trace`]).
pub type TraceSink<'a> = dyn FnMut(f64, &slam_node::filter::inspect::UpdateInspection) + 'a;

/// [`run`], calling `probe` after every step of every estimator with the filter's
/// state, for checks that need more than the evaluator's metrics (the stress suite's
/// finiteness and covariance checks). The probe cannot change the run.
pub fn run_probed(
    scenario: &Scenario,
    seed: u64,
    probe: &mut StepProbe<'_>,
) -> Result<RunResult, RunError> {
    run_with(scenario, seed, probe, None, None).map(|(r, _)| r)
}

/// [`run`], handing every scan update's inspection of EKF-SLAM to `trace` (inspection
/// changes nothing in the run).
pub fn run_traced(
    scenario: &Scenario,
    seed: u64,
    trace: &mut TraceSink<'_>,
) -> Result<RunResult, RunError> {
    run_with(scenario, seed, &mut |_, _, _| {}, Some(trace), None).map(|(r, _)| r)
}

/// Receives the header of a run's inputs file, then every simulator step
/// (`ekf-slam run --inputs`, [`inputs`]).
pub trait InputSink {
    /// The run's initial pose and true landmarks, before the first step.
    fn start(&mut self, initial_pose: [f64; 3], truth: &[TrueLandmark]);
    /// Simulator step `k` (0-based).
    fn step(&mut self, k: usize, step: &SimStep);
}

/// [`run`], also handing the simulator's output to `inputs` and returning the wall time
/// EKF-SLAM's filter calls took (its predictions and updates with their input
/// conversion; not the simulator, the baseline or the scoring).
pub fn run_timed(
    scenario: &Scenario,
    seed: u64,
    inputs: Option<&mut dyn InputSink>,
) -> Result<(RunResult, Duration), RunError> {
    run_with(scenario, seed, &mut |_, _, _| {}, None, inputs)
}

fn run_with(
    scenario: &Scenario,
    seed: u64,
    probe: &mut StepProbe<'_>,
    mut trace: Option<&mut TraceSink<'_>>,
    mut inputs: Option<&mut dyn InputSink>,
) -> Result<(RunResult, Duration), RunError> {
    let mut sim = Simulator::new(&scenario.simulation, seed)?;
    let initial_pose = sim.initial_pose();
    let truth = sim.landmarks().to_vec();
    if let Some(sink) = inputs.as_deref_mut() {
        sink.start(initial_pose, &truth);
    }
    let n = sim.total_steps() as usize;
    let mut tracks = Method::ALL
        .iter()
        .map(|&m| Track::new(scenario, m, initial_pose, &truth, n))
        .collect::<Result<Vec<_>, _>>()?;
    let traced = |t: &Track| t.scoring.method == Method::EkfSlam;
    if trace.is_some() {
        tracks
            .iter_mut()
            .filter(|t| traced(t))
            .for_each(|t| t.filter.set_inspection(true));
    }
    let mut k = 0;
    while let Some(step) = sim.step() {
        if let Some(sink) = inputs.as_deref_mut() {
            sink.step(k, &step);
        }
        for t in &mut tracks {
            t.step(&step, |_, _, _| {})?;
            if let (Some(sink), true) = (trace.as_deref_mut(), traced(t)) {
                if let Some(i) = t.filter.take_inspection() {
                    sink(step.time_s, &i);
                }
            }
            probe(t.scoring.method, k, &t.filter);
        }
        k += 1;
    }
    let filter_time = tracks
        .iter()
        .find(|t| traced(t))
        .map_or(Duration::ZERO, |t| t.filter_time);
    let result = RunResult {
        scenario: scenario.name.clone(),
        seed,
        initial_pose,
        truth_landmarks: truth,
        methods: tracks
            .into_iter()
            .map(|t| t.scoring.finish(&t.filter))
            .collect(),
    };
    Ok((result, filter_time))
}
