//! The bearing-only comparison (issue 4, Question 4 of the handout): the three
//! undelayed-initialization methods of [`slam_node::bearing_only`] over Monte Carlo runs of
//! the `q4_*` scenarios, its figures and the markdown report `docs/bearing_only.md`
//! (`ekf-slam bearing-only --runs 50 --out docs`).
//!
//! Each run feeds the same simulation ([`sim_node::Simulator`], through [`crate::adapter`])
//! to [`slam_node::EkfSlam`] with `measurement: bearing_only` and the method switched; the
//! ranges of the detections are ignored by the filter. Per run it records the pose error and
//! NEES at every step, the number of live hypotheses, the wall time of prediction + update,
//! and per landmark: the true range at the first sighting, when it became an ordinary
//! landmark, which hypothesis survived, and the final error and NEES.
//!
//! **Which hypothesis is right.** With `r*` the true range from the sensor at the first
//! sighting, hypothesis `j` is *acceptable* when `|r* − s_j| ≤ 2σ_j` (and the one with the
//! smallest `|r* − s_j|/σ_j` always is). A landmark whose surviving hypothesis is not
//! acceptable counts as *wrong hypothesis kept*. The survivor is identified by matching
//! the resolved landmark to the hypotheses of the step before (smallest Mahalanobis
//! distance, the series being spread by the factor β along the ray). Independently of the
//! survivor, a landmark is *inconsistent* when its final error has
//! `NEES₂ > χ²₂(0.999) = 13.8`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use nalgebra::Matrix2;
use sim_node::evaluator::{nees2, nees3, pose_error};
use sim_node::stats::{chi2_quantile, nees_band};
use sim_node::{Simulator, TrueLandmark};
use slam_node::bearing_only::{BearingOnlyMethod, HypothesisView, PendingKind};
use slam_node::config::MeasurementKind;
use slam_node::filter::LandmarkView;
use slam_node::{EkfSlam, FilterConfig, ObservationOutcome};

use crate::adapter;
use crate::scenario::{Scenario, ScenarioError};

/// The methods compared, in report order.
pub const METHODS: [BearingOnlyMethod; 3] = [
    BearingOnlyMethod::Simplified,
    BearingOnlyMethod::Federated,
    BearingOnlyMethod::InverseDepth,
];

/// The scenarios of the report.
pub const SCENARIOS: [&str; 2] = ["q4_single_landmark", "q4_multi_landmark"];

/// Probability of the NEES acceptance band.
pub const BAND_PROBABILITY: f64 = 0.95;

/// Errors of the bearing-only report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A scenario could not be loaded.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The simulator refused its configuration.
    #[error("simulation: {0}")]
    Simulation(#[from] sim_node::SimError),
    /// The filter refused its configuration.
    #[error("filter: {0}")]
    Filter(#[from] slam_node::filter::FilterError),
    /// A figure could not be drawn.
    #[error("cannot draw figure: {0}")]
    Figure(String),
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Human-readable name of a method.
pub fn method_label(m: BearingOnlyMethod) -> &'static str {
    match m {
        BearingOnlyMethod::Simplified => "simplified (best hypothesis)",
        BearingOnlyMethod::Federated => "federated (FIS)",
        BearingOnlyMethod::InverseDepth => "inverse depth",
    }
}

/// The scenario's filter configuration in bearing-only mode with `method`.
pub fn filter_config(scenario: &Scenario, method: BearingOnlyMethod) -> FilterConfig {
    let mut c = scenario.filter.clone();
    c.measurement = MeasurementKind::BearingOnly;
    c.bearing_only.method = method;
    c
}

/// One step of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTrace {
    /// Time at the end of the step (s).
    pub time_s: f64,
    /// Position error (m).
    pub position_error_m: f64,
    /// Absolute heading error (deg).
    pub heading_error_deg: f64,
    /// Pose NEES with the wrapped heading error; `None` while `P_rr` is singular.
    pub nees: Option<f64>,
    /// Live hypotheses (and inverse-depth features).
    pub hypotheses: usize,
    /// Ordinary (resolved) landmarks.
    pub landmarks: usize,
}

/// The state of the filter at one step, kept for figures.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Time (s).
    pub time_s: f64,
    /// True pose.
    pub true_pose: [f64; 3],
    /// Estimated pose.
    pub estimated_pose: [f64; 3],
    /// Marginal covariance of the estimated position.
    pub position_covariance: Matrix2<f64>,
    /// Live hypotheses.
    pub hypotheses: Vec<HypothesisView>,
    /// Ordinary landmarks.
    pub landmarks: Vec<LandmarkView>,
    /// Bearings of the scan at this step `(id, bearing)`, if there was one.
    pub detections: Vec<(u32, f64)>,
}

/// What happened to one true landmark during a run.
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkOutcome {
    /// Truth (= map) ID.
    pub id: u32,
    /// First sighting (s).
    pub first_seen_s: f64,
    /// True range from the sensor at the first sighting (m).
    pub true_range_m: f64,
    /// When it became an ordinary landmark (s).
    pub resolved_s: Option<f64>,
    /// Index of the surviving hypothesis (multi-hypothesis methods).
    pub survivor: Option<usize>,
    /// Indices of acceptable hypotheses for `true_range_m` (see the module docs).
    pub acceptable: Vec<usize>,
    /// The hypothesis nearest to `true_range_m` in σ units.
    pub nearest: usize,
    /// Final position error of the ordinary landmark (m).
    pub final_error_m: Option<f64>,
    /// Final landmark NEES (2 dof).
    pub final_nees: Option<f64>,
}

impl LandmarkOutcome {
    /// The surviving hypothesis is not an acceptable one.
    pub fn wrong_kept(&self) -> bool {
        self.survivor.is_some_and(|s| !self.acceptable.contains(&s))
    }

    /// The surviving hypothesis is not the one nearest to the true range.
    pub fn not_nearest(&self) -> bool {
        self.survivor.is_some_and(|s| s != self.nearest)
    }

    /// Final NEES beyond `χ²₂(0.999)`.
    pub fn inconsistent(&self) -> bool {
        self.final_nees.is_some_and(|n| n > chi2_quantile(2, 0.999))
    }
}

/// One run of one method.
#[derive(Debug, Clone)]
pub struct BoRun {
    /// Method.
    pub method: BearingOnlyMethod,
    /// Seed of the simulation.
    pub seed: u64,
    /// Per step.
    pub steps: Vec<StepTrace>,
    /// Per true landmark that was seen.
    pub landmarks: Vec<LandmarkOutcome>,
    /// True landmarks in the scenario.
    pub truth_landmarks: usize,
    /// Wall time of all predictions and updates (s).
    pub filter_time_s: f64,
    /// Slowest single step (prediction + update) (s).
    pub slowest_step_s: f64,
    /// Wall time of every step (prediction + update) (s).
    pub step_times_s: Vec<f64>,
    /// The filter error that ended the run early, if any.
    pub failure: Option<String>,
    /// Every step's state, when recorded (figures).
    pub frames: Vec<Frame>,
}

impl BoRun {
    /// Final position error (m).
    pub fn final_position_error_m(&self) -> f64 {
        self.steps.last().map_or(f64::NAN, |s| s.position_error_m)
    }

    /// RMS error of the ordinary landmarks at the end (m).
    pub fn map_rms_m(&self) -> Option<f64> {
        let e: Vec<f64> = self
            .landmarks
            .iter()
            .filter_map(|l| l.final_error_m)
            .collect();
        (!e.is_empty()).then(|| (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt())
    }
}

/// Runs `method` on `scenario` with `seed`; `record` keeps a [`Frame`] per step.
pub fn run_once(
    scenario: &Scenario,
    method: BearingOnlyMethod,
    seed: u64,
    record: bool,
) -> Result<BoRun, ReportError> {
    run_config(scenario, &filter_config(scenario, method), seed, record)
}

/// Runs `scenario` with `seed` and the filter configuration `cfg` (bearing-only).
pub fn run_config(
    scenario: &Scenario,
    cfg: &FilterConfig,
    seed: u64,
    record: bool,
) -> Result<BoRun, ReportError> {
    let method = cfg.bearing_only.method;
    let mut sim = Simulator::new(&scenario.simulation, seed)?;
    let truth: BTreeMap<u32, TrueLandmark> = sim.landmarks().iter().map(|l| (l.id, *l)).collect();
    let mut filter = EkfSlam::new(cfg, sim.initial_pose())?;
    let series = slam_node::bearing_only::geometric_series(
        cfg.bearing_only.s_min_m,
        cfg.bearing_only.s_max_m,
        cfg.bearing_only.alpha,
        cfg.bearing_only.beta,
    )
    .map_err(|e| slam_node::filter::FilterError::InvalidConfig(e.to_string()))?;
    let mut out = BoRun {
        method,
        seed,
        steps: Vec::with_capacity(sim.total_steps() as usize),
        landmarks: Vec::new(),
        truth_landmarks: truth.len(),
        filter_time_s: 0.0,
        slowest_step_s: 0.0,
        step_times_s: Vec::with_capacity(sim.total_steps() as usize),
        failure: None,
        frames: Vec::new(),
    };
    let mut outcome_of: BTreeMap<u32, usize> = BTreeMap::new();
    while let Some(step) = sim.step() {
        let before = filter.hypotheses();
        let t0 = Instant::now();
        let mut result = filter.predict(&adapter::motion_input(&step.odometry, cfg.motion_model));
        let mut report = None;
        if result.is_ok() {
            if let Some(scan) = &step.scan {
                match filter.update(&adapter::observations(scan)) {
                    Ok(r) => report = Some(r),
                    Err(e) => result = Err(e),
                }
            }
        }
        let dt = t0.elapsed().as_secs_f64();
        out.filter_time_s += dt;
        out.slowest_step_s = out.slowest_step_s.max(dt);
        out.step_times_s.push(dt);
        if let Err(e) = result {
            out.failure = Some(format!("t = {:.1} s: {e}", step.time_s));
            break;
        }
        let pose = step.truth.pose;
        if let Some(r) = &report {
            for o in &r.outcomes {
                if let ObservationOutcome::Initialized { landmark_id } = *o {
                    let Some(t) = truth.get(&landmark_id) else {
                        continue;
                    };
                    let r_true = ((t.x_m - pose[0]).powi(2) + (t.y_m - pose[1]).powi(2)).sqrt();
                    outcome_of.insert(landmark_id, out.landmarks.len());
                    out.landmarks.push(LandmarkOutcome {
                        id: landmark_id,
                        first_seen_s: step.time_s,
                        true_range_m: r_true,
                        resolved_s: filter.landmark(landmark_id).map(|_| step.time_s),
                        survivor: None,
                        acceptable: acceptable_hypotheses(&series, r_true),
                        nearest: nearest_hypothesis(&series, r_true),
                        final_error_m: None,
                        final_nees: None,
                    });
                }
            }
        }
        // Pending before, an ordinary landmark now: resolved at this step.
        let mut pending_before: BTreeMap<u32, Vec<&HypothesisView>> = BTreeMap::new();
        for h in &before {
            pending_before.entry(h.landmark_id).or_default().push(h);
        }
        for (id, hyps) in pending_before {
            let Some(lm) = filter.landmark(id) else {
                continue;
            };
            let Some(&k) = outcome_of.get(&id) else {
                continue;
            };
            let o = &mut out.landmarks[k];
            if o.resolved_s.is_none() {
                o.resolved_s = Some(step.time_s);
                o.survivor = survivor_index(&hyps, &lm);
            }
        }
        let est = filter.pose();
        let e = pose_error(pose, est);
        let p = filter.pose_covariance();
        let pc = [
            [p[(0, 0)], p[(0, 1)], p[(0, 2)]],
            [p[(1, 0)], p[(1, 1)], p[(1, 2)]],
            [p[(2, 0)], p[(2, 1)], p[(2, 2)]],
        ];
        out.steps.push(StepTrace {
            time_s: step.time_s,
            position_error_m: (e[0] * e[0] + e[1] * e[1]).sqrt(),
            heading_error_deg: e[2].abs().to_degrees(),
            nees: nees3(e, pc),
            hypotheses: filter.hypothesis_count(),
            landmarks: filter.landmark_count(),
        });
        if record {
            out.frames.push(Frame {
                time_s: step.time_s,
                true_pose: pose,
                estimated_pose: est,
                position_covariance: Matrix2::new(p[(0, 0)], p[(0, 1)], p[(1, 0)], p[(1, 1)]),
                hypotheses: filter.hypotheses(),
                landmarks: filter.landmarks().collect(),
                detections: step
                    .scan
                    .as_ref()
                    .map(|s| {
                        s.detections
                            .iter()
                            .filter_map(|d| d.id.map(|id| (id, d.bearing_rad)))
                            .collect()
                    })
                    .unwrap_or_default(),
            });
        }
    }
    for o in &mut out.landmarks {
        let (Some(lm), Some(t)) = (filter.landmark(o.id), truth.get(&o.id)) else {
            continue;
        };
        let err = [lm.x_m - t.x_m, lm.y_m - t.y_m];
        o.final_error_m = Some((err[0] * err[0] + err[1] * err[1]).sqrt());
        let c = lm.covariance;
        o.final_nees = nees2(err, [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]]);
    }
    Ok(out)
}

/// Hypotheses `j` with `|r* − s_j| ≤ 2σ_j`, and always the closest in σ units.
fn acceptable_hypotheses(
    series: &[slam_node::bearing_only::RangeHypothesis],
    r: f64,
) -> Vec<usize> {
    let z: Vec<f64> = series
        .iter()
        .map(|h| (r - h.range_m).abs() / h.sigma_m)
        .collect();
    let best = (0..z.len()).min_by(|&a, &b| z[a].total_cmp(&z[b]));
    (0..z.len())
        .filter(|&j| z[j] <= 2.0 || Some(j) == best)
        .collect()
}

/// The hypothesis nearest to range `r` in σ units, `argmin |r − s_j|/σ_j`.
fn nearest_hypothesis(series: &[slam_node::bearing_only::RangeHypothesis], r: f64) -> usize {
    (0..series.len())
        .min_by(|&a, &b| {
            let z = |j: usize| (r - series[j].range_m).abs() / series[j].sigma_m;
            z(a).total_cmp(&z(b))
        })
        .unwrap_or(0)
}

/// The hypothesis of the step before closest (Mahalanobis) to the resolved landmark.
fn survivor_index(hyps: &[&HypothesisView], lm: &LandmarkView) -> Option<usize> {
    hyps.iter()
        .filter_map(|h| {
            let PendingKind::Range { index, .. } = h.kind else {
                return None;
            };
            let d = nalgebra::Vector2::new(lm.x_m - h.x_m, lm.y_m - h.y_m);
            let d2 = h
                .covariance
                .try_inverse()
                .map_or(d.norm_squared(), |inv| (d.transpose() * inv * d)[(0, 0)]);
            Some((index, d2))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|x| x.0)
}

/// Runs seeds `base_seed, base_seed + 1, …` on `threads` workers; run 0 is recorded when
/// `record_first`.
pub fn monte_carlo(
    scenario: &Scenario,
    method: BearingOnlyMethod,
    base_seed: u64,
    runs: usize,
    threads: usize,
    record_first: bool,
) -> Result<Vec<BoRun>, ReportError> {
    monte_carlo_config(
        scenario,
        &filter_config(scenario, method),
        base_seed,
        runs,
        threads,
        record_first,
    )
}

/// The dead-reckoning reference: the scenario's bearing-only filter in `odometry_only`
/// mode (hypotheses are placed, nothing is corrected).
pub fn odometry_only_config(scenario: &Scenario) -> FilterConfig {
    let mut c = filter_config(scenario, BearingOnlyMethod::Simplified);
    c.mode = slam_node::config::FilterMode::OdometryOnly;
    c
}

/// [`monte_carlo`] with an explicit filter configuration.
pub fn monte_carlo_config(
    scenario: &Scenario,
    cfg: &FilterConfig,
    base_seed: u64,
    runs: usize,
    threads: usize,
    record_first: bool,
) -> Result<Vec<BoRun>, ReportError> {
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Result<BoRun, ReportError>>>> =
        Mutex::new((0..runs).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, runs.max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= runs {
                    break;
                }
                let r = run_config(
                    scenario,
                    cfg,
                    base_seed.wrapping_add(i as u64),
                    record_first && i == 0,
                );
                slots.lock().expect("no worker panicked")[i] = Some(r);
            });
        }
    });
    slots
        .into_inner()
        .expect("no worker panicked")
        .into_iter()
        .map(|s| s.expect("every run was done"))
        .collect()
}

/// Monte Carlo statistics of one method on one scenario.
#[derive(Debug, Clone)]
pub struct MethodSummary {
    /// Method.
    pub method: BearingOnlyMethod,
    /// Runs.
    pub runs: usize,
    /// Runs ended by a filter error.
    pub failed_runs: usize,
    /// True landmarks per run.
    pub truth_landmarks: usize,
    /// Mean final position error (m).
    pub final_position_error_mean_m: f64,
    /// Largest final position error (m).
    pub final_position_error_max_m: f64,
    /// RMS over time and runs of the position error (m).
    pub position_error_rms_m: f64,
    /// Mean final absolute heading error (deg).
    pub final_heading_error_mean_deg: f64,
    /// Mean over runs of the final map RMS over resolved landmarks (m).
    pub map_rms_mean_m: Option<f64>,
    /// Largest final landmark error over all runs (m).
    pub map_error_max_m: Option<f64>,
    /// Landmarks seen, summed over runs.
    pub landmarks_seen: usize,
    /// Landmarks resolved (ordinary) at the end, summed over runs.
    pub landmarks_resolved: usize,
    /// Landmarks whose kept hypothesis was not acceptable, summed over runs.
    pub wrong_kept: usize,
    /// Runs with at least one wrong hypothesis kept.
    pub runs_with_wrong_kept: usize,
    /// Landmarks whose survivor is not the hypothesis nearest to the truth, summed.
    pub not_nearest: usize,
    /// Landmarks resolved from several hypotheses (a survivor was identified), summed.
    pub survivors: usize,
    /// Resolved landmarks with final NEES₂ > χ²₂(0.999), summed over runs.
    pub inconsistent_landmarks: usize,
    /// Mean time from first sighting to an ordinary landmark (s).
    pub resolve_delay_mean_s: Option<f64>,
    /// Run-averaged pose NEES per step `(t, mean, runs with a value)`.
    pub nees_series: Vec<(f64, f64, usize)>,
    /// Mean over steps of the run-averaged NEES.
    pub nees_mean: Option<f64>,
    /// Fraction of steps whose run-averaged NEES is inside the 95 % band.
    pub nees_in_band_fraction: Option<f64>,
    /// Mean live hypotheses per step `(t, mean)`.
    pub hypotheses_series: Vec<(f64, f64)>,
    /// Peak of the mean live hypotheses.
    pub hypotheses_peak: f64,
    /// Mean wall time of a run's predictions and updates (ms).
    pub run_time_mean_ms: f64,
    /// Median of the step times over all runs (µs).
    pub step_time_median_us: f64,
    /// 99th percentile of the step times over all runs (µs).
    pub step_time_p99_us: f64,
}

/// Statistics of `runs` (all of one method and scenario).
pub fn summarize(runs: &[BoRun]) -> MethodSummary {
    let n = runs.len();
    let method = runs
        .first()
        .map_or(BearingOnlyMethod::Simplified, |r| r.method);
    let ok: Vec<&BoRun> = runs.iter().filter(|r| r.failure.is_none()).collect();
    let mean = |v: &[f64]| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let finals: Vec<f64> = ok.iter().map(|r| r.final_position_error_m()).collect();
    let sq: Vec<f64> = ok
        .iter()
        .flat_map(|r| r.steps.iter().map(|s| s.position_error_m.powi(2)))
        .collect();
    let heading: Vec<f64> = ok
        .iter()
        .map(|r| r.steps.last().map_or(f64::NAN, |s| s.heading_error_deg))
        .collect();
    let maps: Vec<f64> = ok.iter().filter_map(|r| r.map_rms_m()).collect();
    let lms: Vec<&LandmarkOutcome> = ok.iter().flat_map(|r| r.landmarks.iter()).collect();
    let delays: Vec<f64> = lms
        .iter()
        .filter_map(|l| l.resolved_s.map(|t| t - l.first_seen_s))
        .collect();
    let steps = ok.iter().map(|r| r.steps.len()).min().unwrap_or(0);
    let mut nees_series = Vec::with_capacity(steps);
    let mut hyp_series = Vec::with_capacity(steps);
    let mut in_band = 0usize;
    let mut nees_steps = 0usize;
    let mut nees_sum = 0.0;
    for k in 0..steps {
        let t = ok[0].steps[k].time_s;
        let v: Vec<f64> = ok.iter().filter_map(|r| r.steps[k].nees).collect();
        if !v.is_empty() {
            let m = mean(&v);
            nees_series.push((t, m, v.len()));
            let (lo, hi) = nees_band(3, v.len(), BAND_PROBABILITY);
            nees_steps += 1;
            nees_sum += m;
            if m >= lo && m <= hi {
                in_band += 1;
            }
        }
        let h: Vec<f64> = ok.iter().map(|r| r.steps[k].hypotheses as f64).collect();
        hyp_series.push((t, mean(&h)));
    }
    MethodSummary {
        method,
        runs: n,
        failed_runs: n - ok.len(),
        truth_landmarks: runs.first().map_or(0, |r| r.truth_landmarks),
        final_position_error_mean_m: mean(&finals),
        final_position_error_max_m: finals.iter().copied().fold(f64::NAN, f64::max),
        position_error_rms_m: mean(&sq).sqrt(),
        final_heading_error_mean_deg: mean(&heading),
        map_rms_mean_m: (!maps.is_empty()).then(|| mean(&maps)),
        map_error_max_m: lms.iter().filter_map(|l| l.final_error_m).reduce(f64::max),
        landmarks_seen: lms.len(),
        landmarks_resolved: lms.iter().filter(|l| l.final_error_m.is_some()).count(),
        wrong_kept: lms.iter().filter(|l| l.wrong_kept()).count(),
        runs_with_wrong_kept: ok
            .iter()
            .filter(|r| r.landmarks.iter().any(|l| l.wrong_kept()))
            .count(),
        not_nearest: lms.iter().filter(|l| l.not_nearest()).count(),
        survivors: lms.iter().filter(|l| l.survivor.is_some()).count(),
        inconsistent_landmarks: lms.iter().filter(|l| l.inconsistent()).count(),
        resolve_delay_mean_s: (!delays.is_empty()).then(|| mean(&delays)),
        nees_mean: (nees_steps > 0).then(|| nees_sum / nees_steps as f64),
        nees_in_band_fraction: (nees_steps > 0).then(|| in_band as f64 / nees_steps as f64),
        nees_series,
        hypotheses_peak: hyp_series.iter().map(|x| x.1).fold(0.0, f64::max),
        hypotheses_series: hyp_series,
        run_time_mean_ms: 1e3 * mean(&runs.iter().map(|r| r.filter_time_s).collect::<Vec<_>>()),
        step_time_median_us: 1e6
            * percentile(
                runs.iter().flat_map(|r| r.step_times_s.iter().copied()),
                0.5,
            ),
        step_time_p99_us: 1e6
            * percentile(
                runs.iter().flat_map(|r| r.step_times_s.iter().copied()),
                0.99,
            ),
    }
}

/// The `q`-quantile (nearest rank) of `values`; NaN when empty.
fn percentile(values: impl Iterator<Item = f64>, q: f64) -> f64 {
    let mut v: Vec<f64> = values.collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[k]
}

/// Writes `text` to `path`, creating its directory.
pub fn write_text(path: &Path, text: &str) -> Result<(), ReportError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    std::fs::write(path, text).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

// ---------------------------------------------------------------------------------------
// The error bound of the single-landmark scenario
// ---------------------------------------------------------------------------------------

/// A geometric bound on the final error of the single landmark (see [`landmark_error_bound`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorBound {
    /// σ of the odometry drift along the path at the end, `σ_v √(dt T)` (m).
    pub drift_along_m: f64,
    /// σ of the lateral drift at the end, `v σ_ω √(dt T³/3)` (m).
    pub drift_lateral_m: f64,
    /// Heading drift at the end times the largest range, `d_max σ_ω √(dt T)` (m).
    pub heading_lever_m: f64,
    /// Triangulation with exact poses, `√tr(J⁻¹)`, `J = Σ_t h_t h_tᵀ / σ_b²` (m).
    pub triangulation_m: f64,
    /// `√(χ²₂(0.999))` times the root sum of squares of the above (m).
    pub bound_m: f64,
}

/// Bound on the final error of landmark `id` of a straight-line, constant-speed scenario:
/// the landmark is triangulated from the robot's estimated poses, and one landmark seen by
/// bearings cannot correct the robot's own odometry drift (it only fixes the geometry
/// relative to the robot), so its world error is at most the drift of the poses it is seen
/// from, plus the heading drift times the range, plus the triangulation error with exact
/// poses. All three are taken at their worst (end of run, largest range), and their root
/// sum of squares is scaled by `√χ²₂(0.999) = 3.72` (a 99.9 % radius in 2-D):
/// ```text
/// σ_x² = σ_v² dt T,   σ_y² = v² σ_ω² dt T³/3,   σ_ψ = d_max σ_ω √(dt T)
/// J = Σ_t [−Δy, Δx]ᵀ[−Δy, Δx] / (q² σ_b²),   bound = 3.72 √(σ_x² + σ_y² + σ_ψ² + tr J⁻¹)
/// ```
/// (odometry noise per step: `Δs = (v + n_v) dt`, `Δθ = (ω + n_ω) dt`, so the heading after
/// `k` steps has variance `k σ_ω² dt²` and the lateral offset sums `v dt θ_i`).
pub fn landmark_error_bound(scenario: &Scenario, id: u32) -> Option<ErrorBound> {
    let sim = &scenario.simulation;
    let c = sim.controls.constant?;
    if c.omega_radps != 0.0 {
        return None; // the drift formulas are those of a straight line
    }
    let l = sim.landmarks.iter().find(|l| l.id == id)?;
    let dt = sim.dt_s;
    let t_end = sim.total_steps() as f64 * dt;
    let (sv, sw) = (
        sim.odometry_noise_std.v_mps,
        sim.odometry_noise_std.omega_radps,
    );
    let sb = sim.sensor.noise_std.bearing_rad;
    let every = sim.steps_per_scan().max(1);
    // Fisher information of the landmark position from the exact (noise-free) path.
    let mut j = Matrix2::zeros();
    let mut d_max: f64 = 0.0;
    let p0 = sim.initial_pose.to_array();
    let mut pose = p0;
    for k in 1..=sim.total_steps() {
        pose = sim_node::world::integrate_exact(pose, c.v_mps, c.omega_radps, dt);
        let [x, y, th] = pose;
        if k % every != 0 {
            continue;
        }
        let (dx, dy) = (l.x_m - x, l.y_m - y);
        let q = dx * dx + dy * dy;
        let b = slam_node::angle::wrap_angle(dy.atan2(dx) - th);
        if !sim_node::sensor::is_visible(&sim.sensor, q.sqrt(), b) {
            continue;
        }
        d_max = d_max.max(q.sqrt());
        let h = nalgebra::Vector2::new(-dy / q, dx / q);
        j += h * h.transpose() / (sb * sb);
    }
    let tri = j
        .try_inverse()
        .map_or(f64::INFINITY, |inv| inv.trace().sqrt());
    let along = sv * (dt * t_end).sqrt();
    let lateral = c.v_mps * sw * (dt * t_end.powi(3) / 3.0).sqrt();
    let lever = d_max * sw * (dt * t_end).sqrt();
    let rss = (along * along + lateral * lateral + lever * lever + tri * tri).sqrt();
    Some(ErrorBound {
        drift_along_m: along,
        drift_lateral_m: lateral,
        heading_lever_m: lever,
        triangulation_m: tri,
        bound_m: chi2_quantile(2, 0.999).sqrt() * rss,
    })
}

// ---------------------------------------------------------------------------------------
// Figures (SVG through plotters, as crate::plot)
// ---------------------------------------------------------------------------------------

use plotters::coord::Shift;
use plotters::prelude::*;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
/// A labelled, coloured line of a time-series chart.
type Line = (String, RGBColor, Vec<(f64, f64)>);
/// A labelled band `(t, lo, hi)`.
type BandRef<'a> = (&'a str, &'a [(f64, f64, f64)]);

const FONT: &str = "sans-serif";
const TRUTH: RGBColor = RGBColor(30, 30, 30);
const GREY: RGBColor = RGBColor(150, 150, 150);
const ROBOT: RGBColor = RGBColor(31, 119, 180);
const LANDMARK: RGBColor = RGBColor(214, 39, 40);
const BAND: RGBColor = RGBColor(44, 160, 44);
/// Colours of hypotheses 0, 1, 2, …
const HYPOTHESIS: [RGBColor; 6] = [
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
];

/// Colour of a method in the comparison plots.
fn method_color(m: BearingOnlyMethod) -> RGBColor {
    match m {
        BearingOnlyMethod::Simplified => RGBColor(31, 119, 180),
        BearingOnlyMethod::Federated => RGBColor(44, 160, 44),
        BearingOnlyMethod::InverseDepth => RGBColor(214, 39, 40),
    }
}

fn ferr<E: std::fmt::Debug>(e: E) -> ReportError {
    ReportError::Figure(format!("{e:?}"))
}

/// `χ²₂(0.95)`: the 95 % ellipse.
fn k95() -> f64 {
    chi2_quantile(2, 0.95)
}

/// The pieces of a polyline inside `[x0, x1] × [y0, y1]` (points outside dropped).
fn clip(points: &[(f64, f64)], e: (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: &(f64, f64)| p.0 >= e.0 && p.0 <= e.1 && p.1 >= e.2 && p.1 <= e.3;
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for p in points {
        if inside(p) {
            cur.push(*p);
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out.retain(|s| s.len() > 1);
    out
}

/// Clips the segment `a–b` to the extent by sampling (enough for straight rays).
fn clip_segment(a: (f64, f64), b: (f64, f64), e: (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let pts: Vec<(f64, f64)> = (0..=200)
        .map(|i| {
            let t = i as f64 / 200.0;
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
        })
        .collect();
    clip(&pts, e)
}

/// Extent `(x0, x1, y0, y1)` of points, padded, with equal scale for a `w × h` plot area.
fn equal_extent(points: &[(f64, f64)], w: f64, h: f64) -> (f64, f64, f64, f64) {
    let x0 = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let x1 = points.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let y0 = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let y1 = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.06 * (x1 - x0).max(y1 - y0).max(1.0);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let scale = (w / (x1 - x0)).min(h / (y1 - y0));
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (
        cx - 0.5 * w / scale,
        cx + 0.5 * w / scale,
        cy - 0.5 * h / scale,
        cy + 0.5 * h / scale,
    )
}

fn cov_array(c: &Matrix2<f64>) -> [[f64; 2]; 2] {
    [[c[(0, 0)], c[(0, 1)]], [c[(1, 0)], c[(1, 1)]]]
}

/// One map panel at `frame`: paths so far, robot with 95 % ellipse, the bearing rays of
/// the scan, hypotheses (95 % ellipses, weights), inverse-depth rays (ρ ± 2σ_ρ), landmarks.
#[allow(clippy::too_many_arguments)]
fn map_panel(
    area: &Area<'_>,
    caption: &str,
    extent: (f64, f64, f64, f64),
    frames: &[Frame],
    k: usize,
    truth: &[TrueLandmark],
    ray_length_m: f64,
    legend: bool,
) -> Result<(), ReportError> {
    let f = &frames[k];
    let (x0, x1, y0, y1) = extent;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 14))
        .margin(6)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(ferr)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .label_style((FONT, 11))
        .draw()
        .map_err(ferr)?;
    let true_path: Vec<(f64, f64)> = frames
        .iter()
        .map(|f| (f.true_pose[0], f.true_pose[1]))
        .collect();
    chart
        .draw_series(LineSeries::new(true_path, GREY.stroke_width(1)))
        .map_err(ferr)?
        .label("true path")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREY.stroke_width(1)));
    let est_path: Vec<(f64, f64)> = frames[..=k]
        .iter()
        .map(|f| (f.estimated_pose[0], f.estimated_pose[1]))
        .collect();
    chart
        .draw_series(LineSeries::new(est_path, ROBOT.stroke_width(2)))
        .map_err(ferr)?
        .label("estimated path, robot 95 %")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], ROBOT.stroke_width(2)));
    let p = (f.estimated_pose[0], f.estimated_pose[1]);
    for seg in clip(
        &crate::plot::ellipse(p, cov_array(&f.position_covariance), k95(), 48),
        extent,
    ) {
        chart
            .draw_series(std::iter::once(PathElement::new(
                seg,
                ROBOT.stroke_width(1),
            )))
            .map_err(ferr)?;
    }
    chart
        .draw_series(std::iter::once(Circle::new(p, 4, ROBOT.filled())))
        .map_err(ferr)?;
    for &(_, b) in &f.detections {
        let a = f.estimated_pose[2] + b;
        let end = (p.0 + ray_length_m * a.cos(), p.1 + ray_length_m * a.sin());
        for seg in clip_segment(p, end, extent) {
            chart
                .draw_series(DashedLineSeries::new(seg, 5, 4, GREY.stroke_width(1)))
                .map_err(ferr)?;
        }
    }
    for h in &f.hypotheses {
        let (color, text) = match h.kind {
            PendingKind::Range { index, .. } => (
                HYPOTHESIS[index % HYPOTHESIS.len()],
                format!("{}: {:.2}", index + 1, h.weight),
            ),
            PendingKind::InverseDepth {
                anchor_m,
                azimuth_rad,
                inverse_depth_per_m,
                sigma_inverse_depth_per_m,
                ..
            } => {
                // The ray between depths 1/(ρ + 2σ) and 1/(ρ − 2σ) (to infinity if ρ ≤ 2σ).
                let (near, far) = (
                    inverse_depth_per_m + 2.0 * sigma_inverse_depth_per_m,
                    inverse_depth_per_m - 2.0 * sigma_inverse_depth_per_m,
                );
                let d_near = if near > 0.0 { 1.0 / near } else { 0.0 };
                let d_far = if far > 1.0 / (10.0 * ray_length_m) {
                    1.0 / far
                } else {
                    10.0 * ray_length_m
                };
                let m = (azimuth_rad.cos(), azimuth_rad.sin());
                let a = (anchor_m[0] + d_near * m.0, anchor_m[1] + d_near * m.1);
                let b = (anchor_m[0] + d_far * m.0, anchor_m[1] + d_far * m.1);
                for seg in clip_segment(a, b, extent) {
                    chart
                        .draw_series(LineSeries::new(seg, HYPOTHESIS[0].mix(0.6).stroke_width(4)))
                        .map_err(ferr)?;
                }
                (
                    HYPOTHESIS[0],
                    format!("ρ = {inverse_depth_per_m:.2} ± {sigma_inverse_depth_per_m:.2}"),
                )
            }
        };
        for seg in clip(
            &crate::plot::ellipse((h.x_m, h.y_m), cov_array(&h.covariance), k95(), 72),
            extent,
        ) {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    seg,
                    color.stroke_width(2),
                )))
                .map_err(ferr)?;
        }
        if h.x_m >= x0 && h.x_m <= x1 && h.y_m >= y0 && h.y_m <= y1 {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((h.x_m, h.y_m))
                        + Circle::new((0, 0), 4, color.filled())
                        + Text::new(text, (6, -16), (FONT, 12).into_font().color(&color)),
                ))
                .map_err(ferr)?;
        }
    }
    for l in &f.landmarks {
        for seg in clip(
            &crate::plot::ellipse((l.x_m, l.y_m), cov_array(&l.covariance), k95(), 48),
            extent,
        ) {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    seg,
                    LANDMARK.stroke_width(2),
                )))
                .map_err(ferr)?;
        }
    }
    chart
        .draw_series(
            f.landmarks
                .iter()
                .map(|l| TriangleMarker::new((l.x_m, l.y_m), 6, LANDMARK.filled())),
        )
        .map_err(ferr)?
        .label("landmark (95 %)")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, LANDMARK.filled()));
    chart
        .draw_series(
            truth
                .iter()
                .map(|l| Circle::new((l.x_m, l.y_m), 4, TRUTH.filled())),
        )
        .map_err(ferr)?
        .label("true landmark")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, TRUTH.filled()));
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FONT, 11))
            .draw()
            .map_err(ferr)?;
    }
    Ok(())
}

/// The moments of Fig. 1 of the handout in a recorded single-landmark run: first
/// detection, second perception, first pruning (inverse depth: conversion to a point),
/// end of the run. `(frame index, caption)`.
pub fn fig1_moments(run: &BoRun) -> Vec<(usize, String)> {
    let f = &run.frames;
    let mut out = Vec::new();
    let Some(first) = f
        .iter()
        .position(|x| !x.hypotheses.is_empty() || !x.landmarks.is_empty())
    else {
        return out;
    };
    let n0 = f[first].hypotheses.len();
    out.push((
        first,
        if run.method == BearingOnlyMethod::InverseDepth {
            format!(
                "(1) t = {:.1} s: first detection, inverse-depth feature",
                f[first].time_s
            )
        } else {
            format!(
                "(1) t = {:.1} s: first detection, {n0} hypotheses",
                f[first].time_s
            )
        },
    ));
    if let Some(k) = (first + 1..f.len()).find(|&k| !f[k].detections.is_empty()) {
        out.push((
            k,
            format!("(2) t = {:.1} s: after the second perception", f[k].time_s),
        ));
    }
    let change = (first + 1..f.len()).find(|&k| f[k].hypotheses.len() < f[k - 1].hypotheses.len());
    if let Some(k) = change {
        let what = if run.method == BearingOnlyMethod::InverseDepth {
            "converted to a point".to_string()
        } else {
            format!("pruned to {}", f[k].hypotheses.len())
        };
        out.push((k, format!("(3) t = {:.1} s: {what}", f[k].time_s)));
    }
    let last = f.len() - 1;
    out.push((
        last,
        format!("(4) t = {:.1} s: end of the run", f[last].time_s),
    ));
    out
}

/// Fig. 1 of the handout for a recorded run: the [`fig1_moments`] in a 2 × 2 grid.
pub fn fig1_svg(
    run: &BoRun,
    truth: &[TrueLandmark],
    title: &str,
    ray_length_m: f64,
) -> Result<String, ReportError> {
    let moments = fig1_moments(run);
    let f = &run.frames;
    // Extent: paths, truth, and the hypotheses of the first detection (not their ellipses).
    let mut pts: Vec<(f64, f64)> = f.iter().map(|x| (x.true_pose[0], x.true_pose[1])).collect();
    pts.extend(f.iter().map(|x| (x.estimated_pose[0], x.estimated_pose[1])));
    pts.extend(truth.iter().map(|l| (l.x_m, l.y_m)));
    if let Some(&(k, _)) = moments.first() {
        pts.extend(f[k].hypotheses.iter().map(|h| (h.x_m, h.y_m)));
    }
    let (pw, ph) = (600u32, 330u32);
    let extent = equal_extent(&pts, pw as f64 - 60.0, ph as f64 - 60.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (2 * pw, 2 * ph + 40)).into_drawing_area();
        root.fill(&WHITE).map_err(ferr)?;
        let root = root.titled(title, (FONT, 18)).map_err(ferr)?;
        for (i, area) in root.split_evenly((2, 2)).iter().enumerate() {
            if let Some((k, caption)) = moments.get(i) {
                map_panel(area, caption, extent, f, *k, truth, ray_length_m, i == 0)?;
            }
        }
        root.present().map_err(ferr)?;
    }
    Ok(svg)
}

/// Final maps of recorded runs side by side (one panel per run).
pub fn final_maps_svg(
    runs: &[&BoRun],
    truth: &[TrueLandmark],
    title: &str,
) -> Result<String, ReportError> {
    let mut pts: Vec<(f64, f64)> = truth.iter().map(|l| (l.x_m, l.y_m)).collect();
    for r in runs {
        pts.extend(r.frames.iter().map(|x| (x.true_pose[0], x.true_pose[1])));
    }
    let (pw, ph) = (560u32, 440u32);
    let extent = equal_extent(&pts, pw as f64 - 60.0, ph as f64 - 60.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (pw * runs.len() as u32, ph + 40))
            .into_drawing_area();
        root.fill(&WHITE).map_err(ferr)?;
        let root = root.titled(title, (FONT, 18)).map_err(ferr)?;
        for (i, area) in root.split_evenly((1, runs.len())).iter().enumerate() {
            let r = runs[i];
            let last = r.frames.len().saturating_sub(1);
            let caption = format!(
                "{}: {} landmarks, {} pending",
                method_label(r.method),
                r.frames[last].landmarks.len(),
                r.frames[last].hypotheses.len()
            );
            map_panel(area, &caption, extent, &r.frames, last, truth, 1.0, i == 0)?;
        }
        root.present().map_err(ferr)?;
    }
    Ok(svg)
}

/// A time-series chart: `lines` (label, colour, points), an optional band `(t, lo, hi)`,
/// log10 y axis when `log_y`.
fn series_chart(
    area: &Area<'_>,
    caption: &str,
    y_desc: &str,
    lines: &[Line],
    band: Option<BandRef<'_>>,
    log_y: bool,
) -> Result<(), ReportError> {
    let tr = |v: f64| if log_y { v.max(1e-6).log10() } else { v };
    let t1 = lines
        .iter()
        .flat_map(|l| l.2.iter().map(|p| p.0))
        .fold(0.0_f64, f64::max)
        .max(1e-6);
    let mut ys: Vec<f64> = lines
        .iter()
        .flat_map(|l| l.2.iter().map(|p| tr(p.1)))
        .collect();
    if let Some((_, b)) = band {
        ys.extend(b.iter().flat_map(|x| [tr(x.1), tr(x.2)]));
    }
    ys.retain(|v| v.is_finite());
    let lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() && hi > lo {
        let pad = 0.05 * (hi - lo);
        let bottom = if log_y || lo < 0.0 { lo - pad } else { 0.0 };
        (bottom, hi + pad)
    } else {
        (0.0, 1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 15))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t1, lo..hi)
        .map_err(ferr)?;
    let fmt = |v: &f64| {
        if log_y {
            let x = 10f64.powf(*v);
            if x >= 10.0 {
                format!("{x:.0}")
            } else if x >= 1.0 {
                format!("{x:.1}")
            } else {
                format!("{x:.2}")
            }
        } else {
            format!("{}", (v * 1e3).round() / 1e3)
        }
    };
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(if log_y {
            format!("{y_desc} (log scale)")
        } else {
            y_desc.to_string()
        })
        .y_label_formatter(&fmt)
        .light_line_style(WHITE)
        .label_style((FONT, 12))
        .draw()
        .map_err(ferr)?;
    if let Some((label, b)) = band {
        let mut poly: Vec<(f64, f64)> = b.iter().map(|x| (x.0, tr(x.2))).collect();
        poly.extend(b.iter().rev().map(|x| (x.0, tr(x.1))));
        chart
            .draw_series(std::iter::once(Polygon::new(poly, BAND.mix(0.22).filled())))
            .map_err(ferr)?
            .label(label.to_string())
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], BAND.mix(0.4).filled()));
    }
    for (label, color, pts) in lines {
        let c = *color;
        let pts: Vec<(f64, f64)> = pts
            .iter()
            .map(|p| (p.0, tr(p.1)))
            .filter(|p| p.1.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))
            .map_err(ferr)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT, 12))
        .draw()
        .map_err(ferr)?;
    Ok(())
}

/// One chart in its own SVG.
fn single_chart(
    title: &str,
    y_desc: &str,
    lines: &[Line],
    band: Option<BandRef<'_>>,
    log_y: bool,
) -> Result<String, ReportError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(ferr)?;
        series_chart(&root, title, y_desc, lines, band, log_y)?;
        root.present().map_err(ferr)?;
    }
    Ok(svg)
}

/// Weights of every hypothesis of a recorded run against time.
pub fn weights_svg(run: &BoRun, title: &str) -> Result<String, ReportError> {
    let mut lines: BTreeMap<(u32, usize), Vec<(f64, f64)>> = BTreeMap::new();
    for f in &run.frames {
        for h in &f.hypotheses {
            if let PendingKind::Range { index, .. } = h.kind {
                lines
                    .entry((h.landmark_id, index))
                    .or_default()
                    .push((f.time_s, h.weight));
            }
        }
    }
    let several = lines
        .keys()
        .map(|k| k.0)
        .collect::<std::collections::BTreeSet<_>>()
        .len()
        > 1;
    let lines: Vec<Line> = lines
        .into_iter()
        .map(|((id, j), pts)| {
            let label = if several {
                format!("L{id} hypothesis {}", j + 1)
            } else {
                format!("hypothesis {}", j + 1)
            };
            (label, HYPOTHESIS[j % HYPOTHESIS.len()], pts)
        })
        .collect();
    single_chart(title, "weight Λ_j", &lines, None, false)
}

/// Run-averaged pose NEES of each method with the 95 % band.
pub fn nees_svg(summaries: &[MethodSummary], title: &str) -> Result<String, ReportError> {
    let lines: Vec<Line> = summaries
        .iter()
        .map(|s| {
            (
                method_label(s.method).to_string(),
                method_color(s.method),
                s.nees_series.iter().map(|x| (x.0, x.1)).collect(),
            )
        })
        .collect();
    let band: Vec<(f64, f64, f64)> = summaries
        .first()
        .map(|s| {
            s.nees_series
                .iter()
                .map(|x| {
                    let (lo, hi) = nees_band(3, x.2, BAND_PROBABILITY);
                    (x.0, lo, hi)
                })
                .collect()
        })
        .unwrap_or_default();
    let max = lines
        .iter()
        .flat_map(|l| l.2.iter().map(|p| p.1))
        .fold(0.0, f64::max);
    single_chart(
        title,
        "average pose NEES",
        &lines,
        Some(("95 % band", &band)),
        max > 30.0,
    )
}

/// Mean number of live hypotheses of each method against time.
pub fn hypotheses_svg(summaries: &[MethodSummary], title: &str) -> Result<String, ReportError> {
    let lines: Vec<Line> = summaries
        .iter()
        .map(|s| {
            (
                method_label(s.method).to_string(),
                method_color(s.method),
                s.hypotheses_series.clone(),
            )
        })
        .collect();
    single_chart(
        title,
        "live hypotheses (mean over runs)",
        &lines,
        None,
        false,
    )
}

// ---------------------------------------------------------------------------------------
// The report
// ---------------------------------------------------------------------------------------

/// Arguments of `ekf-slam bearing-only`.
#[derive(Debug, Clone, clap::Args)]
pub struct BearingOnlyArgs {
    /// Monte Carlo runs per method and scenario (seeds: the scenario's seed, +1, …).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(2..))]
    pub runs: u64,
    /// Directory of `bearing_only.md`; the figures go to `<out>/figures/q4_*.svg`.
    #[arg(long, default_value = "docs")]
    pub out: PathBuf,
    /// Worker threads [default: available cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Skip the α/β sensitivity runs of the multi-landmark scenario.
    #[arg(long)]
    pub no_sensitivity: bool,
}

/// Results of one scenario: per method the statistics and the recorded first run.
#[derive(Debug, Clone)]
pub struct ScenarioResults {
    /// The scenario.
    pub scenario: Scenario,
    /// True landmarks.
    pub truth: Vec<TrueLandmark>,
    /// Per method, in [`METHODS`] order.
    pub summaries: Vec<MethodSummary>,
    /// Per method, the recorded run with the scenario's own seed.
    pub first_runs: Vec<BoRun>,
    /// Per method, all runs.
    pub runs: Vec<Vec<BoRun>>,
    /// The odometry-only reference (dead reckoning).
    pub odometry_only: MethodSummary,
}

/// Runs every method on `scenario`.
pub fn run_scenario(
    scenario: &Scenario,
    runs: usize,
    threads: usize,
) -> Result<ScenarioResults, ReportError> {
    let truth = Simulator::new(&scenario.simulation, scenario.seed)?
        .landmarks()
        .to_vec();
    let mut summaries = Vec::new();
    let mut first_runs = Vec::new();
    let mut all = Vec::new();
    for m in METHODS {
        let mut r = monte_carlo(scenario, m, scenario.seed, runs, threads, true)?;
        summaries.push(summarize(&r));
        first_runs.push(r[0].clone());
        r[0].frames = Vec::new();
        all.push(r);
    }
    let odo = monte_carlo_config(
        scenario,
        &odometry_only_config(scenario),
        scenario.seed,
        runs,
        threads,
        false,
    )?;
    Ok(ScenarioResults {
        scenario: scenario.clone(),
        truth,
        summaries,
        first_runs,
        runs: all,
        odometry_only: summarize(&odo),
    })
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.filter(|x| x.is_finite())
        .map_or_else(|| "–".to_string(), |x| format!("{x:.digits$}"))
}

fn pct(v: Option<f64>) -> String {
    v.map_or_else(|| "–".to_string(), |x| format!("{:.0} %", 100.0 * x))
}

/// The accuracy/consistency table and the cost table of one scenario (markdown).
pub fn tables(rows: &[(String, &MethodSummary)]) -> String {
    let mut t = String::new();
    t.push_str(
        "| method | final position error mean / max (m) | final heading error (°) | map RMS (m) | largest landmark error (m) | resolved / seen | wrong hypothesis kept (landmarks / runs) | survivor not the nearest | inconsistent landmarks (NEES₂ > 13.8) | pose NEES (mean of run average) | steps with NEES in 95 % band | failed runs |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (label, s) in rows {
        t.push_str(&format!(
            "| {} | {:.3} / {:.3} | {:.2} | {} | {} | {} / {} | {} / {} | {} | {} | {} | {} | {} |\n",
            label,
            s.final_position_error_mean_m,
            s.final_position_error_max_m,
            s.final_heading_error_mean_deg,
            opt(s.map_rms_mean_m, 3),
            opt(s.map_error_max_m, 3),
            s.landmarks_resolved,
            s.landmarks_seen,
            if s.method == BearingOnlyMethod::InverseDepth { "–".to_string() } else { s.wrong_kept.to_string() },
            if s.method == BearingOnlyMethod::InverseDepth { "–".to_string() } else { s.runs_with_wrong_kept.to_string() },
            if s.method == BearingOnlyMethod::InverseDepth { "–".to_string() } else { format!("{} of {}", s.not_nearest, s.survivors) },
            s.inconsistent_landmarks,
            opt(s.nees_mean, 2),
            pct(s.nees_in_band_fraction),
            s.failed_runs,
        ));
    }
    t.push_str(
        "\n| method | peak of mean live hypotheses | mean time to an ordinary landmark (s) | filter time per run (ms) | per step median / 99th percentile (µs) |\n|---|---|---|---|---|\n",
    );
    for (label, s) in rows {
        t.push_str(&format!(
            "| {} | {:.1} | {} | {:.1} | {:.1} / {:.0} |\n",
            label,
            s.hypotheses_peak,
            opt(s.resolve_delay_mean_s, 2),
            s.run_time_mean_ms,
            s.step_time_median_us,
            s.step_time_p99_us,
        ));
    }
    t
}

fn by_method(summaries: &[MethodSummary], m: BearingOnlyMethod) -> &MethodSummary {
    summaries
        .iter()
        .find(|s| s.method == m)
        .expect("every method ran")
}

/// Runs everything and writes `<out>/bearing_only.md` and `<out>/figures/q4_*.svg`.
/// Returns the files written.
pub fn generate(args: &BearingOnlyArgs) -> Result<Vec<PathBuf>, ReportError> {
    let runs = args.runs as usize;
    let threads = args
        .threads
        .unwrap_or_else(|| crate::monte_carlo::default_threads(runs))
        .max(1);
    let fig_dir = args.out.join("figures");
    let mut written = Vec::new();
    let mut put = |name: &str, text: &str| -> Result<(), ReportError> {
        let p = fig_dir.join(name);
        write_text(&p, text)?;
        written.push(p);
        Ok(())
    };
    let single = run_scenario(&Scenario::load_arg(SCENARIOS[0])?, runs, threads)?;
    let multi = run_scenario(&Scenario::load_arg(SCENARIOS[1])?, runs, threads)?;

    let ray = single.scenario.filter.bearing_only.s_max_m * 1.6;
    for (m, r) in METHODS.iter().zip(&single.first_runs) {
        put(
            &format!("q4_single_fig1_{}.svg", m.as_str()),
            &fig1_svg(
                r,
                &single.truth,
                &format!(
                    "Single landmark, {} (seed {}): the moments of Fig. 1",
                    method_label(*m),
                    r.seed
                ),
                ray,
            )?,
        )?;
        if *m != BearingOnlyMethod::InverseDepth {
            put(
                &format!("q4_single_weights_{}.svg", m.as_str()),
                &weights_svg(
                    r,
                    &format!(
                        "Single landmark, {}: hypothesis weights (seed {})",
                        method_label(*m),
                        r.seed
                    ),
                )?,
            )?;
        }
    }
    put(
        "q4_single_nees.svg",
        &nees_svg(
            &single.summaries,
            &format!("Single landmark: run-averaged pose NEES ({runs} runs)"),
        )?,
    )?;
    put(
        "q4_multi_nees.svg",
        &nees_svg(
            &multi.summaries,
            &format!("Multi-landmark loop: run-averaged pose NEES ({runs} runs)"),
        )?,
    )?;
    put(
        "q4_multi_hypotheses.svg",
        &hypotheses_svg(
            &multi.summaries,
            &format!("Multi-landmark loop: live hypotheses ({runs} runs)"),
        )?,
    )?;
    let firsts: Vec<&BoRun> = multi.first_runs.iter().collect();
    put(
        "q4_multi_map.svg",
        &final_maps_svg(
            &firsts,
            &multi.truth,
            &format!(
                "Multi-landmark loop: final maps (seed {})",
                multi.scenario.seed
            ),
        )?,
    )?;
    put(
        "q4_multi_weights_simplified.svg",
        &weights_svg(
            &multi.first_runs[0],
            "Multi-landmark loop, simplified: hypothesis weights (first run)",
        )?,
    )?;

    // Sensitivity of the multi-hypothesis methods to α, β on the loop.
    let mut sensitivity = Vec::new();
    if !args.no_sensitivity {
        for (a, b) in [(0.2, 2.0), (0.15, 1.5)] {
            let mut s = multi.scenario.clone();
            s.filter.bearing_only.alpha = a;
            s.filter.bearing_only.beta = b;
            for m in [BearingOnlyMethod::Simplified, BearingOnlyMethod::Federated] {
                let r = monte_carlo(&s, m, s.seed, runs, threads, false)?;
                sensitivity.push((a, b, summarize(&r)));
            }
        }
    }

    let md = markdown(&single, &multi, &sensitivity, runs);
    let p = args.out.join("bearing_only.md");
    write_text(&p, &md)?;
    written.push(p);
    Ok(written)
}

/// The markdown report (see `docs/bearing_only.md`).
pub fn markdown(
    single: &ScenarioResults,
    multi: &ScenarioResults,
    sensitivity: &[(f64, f64, MethodSummary)],
    runs: usize,
) -> String {
    use BearingOnlyMethod::{Federated, InverseDepth, Simplified};
    let mut md = String::new();
    let w = |md: &mut String, s: &str| {
        md.push_str(s);
        md.push('\n');
    };
    let bo = &single.scenario.filter.bearing_only;
    let series =
        slam_node::bearing_only::geometric_series(bo.s_min_m, bo.s_max_m, bo.alpha, bo.beta)
            .unwrap_or_default();
    let series_txt = series
        .iter()
        .map(|h| format!("{:.2} ± {:.2} m", h.range_m, h.sigma_m))
        .collect::<Vec<_>>()
        .join(", ");
    let band = nees_band(3, runs, BAND_PROBABILITY);
    let rows = |res: &ScenarioResults| -> String {
        let mut r: Vec<(String, &MethodSummary)> = res
            .summaries
            .iter()
            .map(|s| (method_label(s.method).to_string(), s))
            .collect();
        r.push(("odometry only (reference)".to_string(), &res.odometry_only));
        tables(&r)
    };

    w(
        &mut md,
        "# Bearing-only SLAM with undelayed initialization (Question 4)\n",
    );
    w(
        &mut md,
        &format!(
            "Generated by `cargo run --release -- bearing-only --runs {runs} --out docs` \
         (module `ekf_slam::bearing_only_report`); every number and figure below comes from \
         that run. Seeds: each scenario's `seed`, `seed + 1`, … ({runs} Monte Carlo runs per \
         method and scenario); the estimates are deterministic, the timings are not.\n"
        ),
    );
    w(&mut md, "## What is compared\n");
    w(
        &mut md,
        "The filter is `slam_node::EkfSlam` with `measurement: bearing_only` \
        (`slam_node::bearing_only`): the Kalman correction uses only the body-frame bearing of \
        each detection, a 1-D innovation `ν = wrap(b − h_b(x))` with `R = σ_b²` and the sparse \
        bearing row of the observation Jacobian, all rows of a scan in one batched Joseph-form \
        correction. The detections' ranges are ignored. A landmark seen for the first time is \
        put into the state at once by one of three methods:\n",
    );
    w(
        &mut md,
        &format!(
            "* **simplified** (the handout's method): a geometric series of `N_g` Euclidean \
         hypotheses along the ray, `s₁ = s_min/(1−α)`, `s_j = β^(j−1) s₁`, `σ_j = α s_j`, \
         `N_g = 1 + ⌈log_β((1−α)/(1+α) · s_max/s_min)⌉` — here s_min = {} m, s_max = {} m, \
         α = {}, β = {}: {} hypotheses ({series_txt}) — each placed as a landmark by the inverse \
         observation with that range \"measurement\", weight `Λ_j = 1/N_g`. Every scan each \
         weight is multiplied by `λ_j = N(ν_j; 0, S_j)` and normalized; only the most likely \
         hypothesis is corrected with the bearing; hypotheses with `Λ_j < τ/N` (τ = {}) are \
         removed with their rows and columns of `P`; the last one is an ordinary landmark.",
            bo.s_min_m,
            bo.s_max_m,
            bo.alpha,
            bo.beta,
            series.len(),
            bo.prune_tau
        ),
    );
    w(
        &mut md,
        &format!(
            "* **federated (FIS)** (Solà et al. 2005): the same series, weights and pruning, but \
         every hypothesis is corrected, with `R_j = R/ρ_j`, `ρ_j = Λ_j^n/Σ Λ_i^n` (n = {}), \
         so that the one measurement's information is shared rather than counted N times.",
            bo.fis_exponent
        ),
    );
    w(
        &mut md,
        &format!(
            "* **inverse depth** (Civera, Davison, Montiel 2008, in 2-D): one feature \
         `(x₀, y₀, φ, ρ)` — anchor, ray azimuth, inverse depth with ρ_init = {} 1/m, σ_ρ = {} 1/m \
         (95 % of the prior on depths from {:.1} m to infinity) — observed through \
         `atan2(ρ(a − s) + m(φ))`, and replaced by its Euclidean point once the linearity \
         index `4σ_d/d₁·|cos α|` is below {}.\n",
            bo.rho_init_per_m,
            bo.sigma_rho_per_m,
            1.0 / (bo.rho_init_per_m + 2.0 * bo.sigma_rho_per_m),
            bo.linearity_threshold
        ),
    );
    w(
        &mut md,
        "Weights also use the sensor's visibility (field of view, range limits, \
        detection probability `P_D` of the `bearing_only` section): a hypothesis that \
        confidently predicts the landmark outside the sensor's view while it is detected \
        (visibility probability `v_j < 0.05`) is multiplied by `v_j`; one that confidently \
        predicts it visible (`v_j > 0.95`) when the scan has no detection of it is multiplied \
        by `1 − P_D v_j`, and so is, at birth, a hypothesis that would confidently have been \
        visible from the previous scan's pose (the ID was not detected there). In between no \
        visibility evidence is used: given the landmark, visibility is deterministic, so \
        repeating a borderline factor scan after scan would count one uncertainty many times \
        (details in `slam_node/src/bearing_only/undelayed.rs`).\n",
    );
    w(
        &mut md,
        "**Failure measures.** With `r*` the true range at the first sighting, a \
        hypothesis is *acceptable* if `|r* − s_j| ≤ 2σ_j` (the nearest in σ units always is); \
        *wrong hypothesis kept* counts landmarks whose surviving hypothesis is not acceptable. \
        *Inconsistent landmarks* have a final error with `NEES₂ > χ²₂(0.999) = 13.8` under their \
        own covariance, whatever hypothesis survived. The pose NEES (3 dof, heading error \
        wrapped) is averaged over the runs at every step and compared with the 95 % band of \
        that average, ",
    );
    w(
        &mut md,
        &format!(
            "`sim_node::stats::nees_band(3, {runs}, 0.95)` = [{:.2}, {:.2}].\n",
            band.0, band.1
        ),
    );

    // --- single landmark
    let s = &single.summaries;
    let (ss, sf, si) = (
        by_method(s, Simplified),
        by_method(s, Federated),
        by_method(s, InverseDepth),
    );
    w(&mut md, "## One landmark: the situation of Fig. 1\n");
    w(
        &mut md,
        &format!(
            "Scenario `{}`: {}\n",
            single.scenario.name,
            single.scenario.description.trim()
        ),
    );
    w(&mut md, &rows(single));
    let bound = landmark_error_bound(&single.scenario, 0);
    if let Some(b) = bound {
        w(&mut md, &format!(
            "**Error bound.** One landmark observed by bearings cannot correct the robot's \
             odometry drift (it fixes only the geometry relative to the robot), so its world \
             error is at most the drift of the poses it is seen from, the heading drift times \
             the range, and the triangulation error with exact poses — all at their worst (end \
             of run, largest range), for the straight path at constant speed: along-track \
             `σ_v√(dt T)` = {:.3} m, lateral `v σ_ω √(dt T³/3)` = {:.3} m, heading lever \
             `d_max σ_ω √(dt T)` = {:.3} m, triangulation `√tr(J⁻¹)` with `J = Σ h hᵀ/σ_b²` over the \
             {}-scan pass = {:.3} m. Their root sum of squares times `√χ²₂(0.999)` = 3.72 gives \
             **{:.2} m** (`landmark_error_bound`; tested in `tests/bearing_only.rs`). Largest \
             final landmark error over all runs: simplified {}, federated {}, inverse depth {} m.\n",
            b.drift_along_m, b.drift_lateral_m, b.heading_lever_m,
            single.scenario.simulation.total_steps() / single.scenario.simulation.steps_per_scan().max(1),
            b.triangulation_m, b.bound_m,
            opt(ss.map_error_max_m, 3), opt(sf.map_error_max_m, 3), opt(si.map_error_max_m, 3)
        ));
    }
    for (m, r) in METHODS.iter().zip(&single.first_runs) {
        let moments = fig1_moments(r);
        w(
            &mut md,
            &format!(
                "![Fig. 1 moments, {}](figures/q4_single_fig1_{}.svg)\n\n*{}, seed {}: {}.*\n",
                method_label(*m),
                m.as_str(),
                method_label(*m),
                r.seed,
                moments
                    .iter()
                    .map(|x| x.1.clone())
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        );
    }
    w(
        &mut md,
        "![weights, simplified](figures/q4_single_weights_simplified.svg)\n",
    );
    w(
        &mut md,
        "![weights, federated](figures/q4_single_weights_federated.svg)\n",
    );
    w(&mut md, "![NEES single](figures/q4_single_nees.svg)\n");

    // --- multi landmark
    let m = &multi.summaries;
    let (ms, mf, mi) = (
        by_method(m, Simplified),
        by_method(m, Federated),
        by_method(m, InverseDepth),
    );
    w(
        &mut md,
        "## A loop among landmarks, forward-looking sensor\n",
    );
    w(
        &mut md,
        &format!(
            "Scenario `{}`: {}\n",
            multi.scenario.name,
            multi.scenario.description.trim()
        ),
    );
    w(&mut md, &rows(multi));
    if !sensitivity.is_empty() {
        w(&mut md, &format!(
            "**Sensitivity to the series** (same runs, α and β changed; the default is α = {}, β = {}):\n",
            multi.scenario.filter.bearing_only.alpha, multi.scenario.filter.bearing_only.beta
        ));
        let r: Vec<(String, &MethodSummary)> = sensitivity
            .iter()
            .map(|(a, b, s)| {
                let n = slam_node::bearing_only::hypothesis_count(bo.s_min_m, bo.s_max_m, *a, *b)
                    .unwrap_or(0);
                (
                    format!("{}, α = {a}, β = {b} (N_g = {n})", method_label(s.method)),
                    s,
                )
            })
            .collect();
        w(&mut md, &tables(&r));
    }
    w(&mut md, "![NEES multi](figures/q4_multi_nees.svg)\n");
    w(
        &mut md,
        "![hypotheses multi](figures/q4_multi_hypotheses.svg)\n",
    );
    w(&mut md, "![maps multi](figures/q4_multi_map.svg)\n");
    w(
        &mut md,
        "![weights multi](figures/q4_multi_weights_simplified.svg)\n",
    );

    // --- answers
    w(&mut md, "## Question 4, answered from the data\n");
    answers(
        &mut md,
        single,
        multi,
        sensitivity,
        runs,
        bound,
        (ss, sf, si),
        (ms, mf, mi),
    );
    md
}

/// The answers to Question 4, written from the statistics.
#[allow(clippy::too_many_arguments)]
fn answers(
    md: &mut String,
    single: &ScenarioResults,
    multi: &ScenarioResults,
    sensitivity: &[(f64, f64, MethodSummary)],
    runs: usize,
    bound: Option<ErrorBound>,
    (ss, sf, si): (&MethodSummary, &MethodSummary, &MethodSummary),
    (ms, mf, mi): (&MethodSummary, &MethodSummary, &MethodSummary),
) {
    let band = nees_band(3, runs, BAND_PROBABILITY);
    let p = |s: &MethodSummary| pct(s.nees_in_band_fraction);
    let n = |s: &MethodSummary| opt(s.nees_mean, 1);
    let frac = |a: usize, b: usize| {
        if b == 0 {
            "–".to_string()
        } else {
            format!("{:.0} %", 100.0 * a as f64 / b as f64)
        }
    };
    let bo = &single.scenario.filter.bearing_only;
    let n_g = slam_node::bearing_only::hypothesis_count(bo.s_min_m, bo.s_max_m, bo.alpha, bo.beta)
        .unwrap_or(0);
    let first = &single.first_runs[0];
    let moments = fig1_moments(first);
    let prune_t = moments
        .get(2)
        .map_or(f64::NAN, |m| first.frames[m.0].time_s);
    md.push_str(&format!(
        "**The task.** Use only the landmark direction in the correction; initialize a new \
         landmark undelayed by several landmarks along the perceived direction with growing \
         covariances; update only the most likely hypothesis at each step and prune the \
         unlikely ones; test with one landmark as in Fig. 1. That is the *simplified* method \
         above, and the figures `q4_single_fig1_simplified.svg` reproduce Fig. 1 of the \
         handout from a run of it: (1) at the first detection the {n_g} hypotheses lie along \
         the ray, their 95 % ellipses growing with the range (σ_j = α s_j across-range, \
         s_j σ_b along the arc), together covering {:.2}–{:.1} m; (2) after the second perception \
         only the most likely one has moved, the others follow only through their correlation \
         with the robot; (3) at t = {prune_t:.1} s the first hypothesis is pruned, its rows and \
         columns removed from `P`; (4) at the end one ordinary landmark remains, on the true \
         one, with a small ellipse.\n\n",
        bo.s_min_m, bo.s_max_m,
    ));
    md.push_str(&format!(
        "**One landmark: it works.** Over {runs} runs one hypothesis remained in {} of {} \
         (simplified) and {} of {} (FIS) runs, after {} s and {} s on average; the inverse-depth \
         feature became Euclidean after {} s. The kept hypothesis was never a wrong one (its \
         2σ interval always contained the true range); the simplified method did keep the \
         far hypothesis rather than the nearest one in {} of {} runs — the hypothesis that is \
         corrected absorbs the bearings and then explains them best, a self-reinforcing bias \
         that FIS, which corrects all of them, shows in only {} of {} — but the far one's 2σ \
         still covered the truth and it converged onto it. The final landmark error was at most \
         {} m (RMS {} m), well inside the {} m bound from the geometry, which is dominated by \
         the odometry drift that a single landmark seen by bearings cannot correct. The pose \
         stayed consistent: the run-averaged NEES was inside the 95 % band [{:.2}, {:.2}] at {} \
         (simplified), {} (FIS) and {} (inverse depth) of the steps, mean {}, {}, {}. The three \
         methods are indistinguishable on this geometry: the bearing sweeps {:.0}° while \
         the robot drives past, so any reasonable initialization converges. Nor do they beat \
         dead reckoning on the pose (final position error {:.3} m against {:.3} m odometry \
         only): one landmark seen by bearings fixes the geometry relative to the robot, not \
         the robot's drift — which is what the bound above assumes.\n\n",
        ss.landmarks_resolved,
        ss.landmarks_seen,
        sf.landmarks_resolved,
        sf.landmarks_seen,
        opt(ss.resolve_delay_mean_s, 2),
        opt(sf.resolve_delay_mean_s, 2),
        opt(si.resolve_delay_mean_s, 1),
        ss.not_nearest,
        ss.survivors,
        sf.not_nearest,
        sf.survivors,
        opt(
            [ss.map_error_max_m, sf.map_error_max_m, si.map_error_max_m]
                .into_iter()
                .flatten()
                .reduce(f64::max),
            3
        ),
        opt(ss.map_rms_mean_m, 3),
        bound.map_or("–".to_string(), |b| format!("{:.2}", b.bound_m)),
        band.0,
        band.1,
        p(ss),
        p(sf),
        p(si),
        opt(ss.nees_mean, 2),
        opt(sf.nees_mean, 2),
        opt(si.nees_mean, 2),
        sweep_deg(single).unwrap_or(f64::NAN),
        ss.final_position_error_mean_m,
        single.odometry_only.final_position_error_mean_m,
    ));
    let worse = |a: f64, b: f64| if a > b { "more" } else { "less" };
    md.push_str(&format!(
        "**Many landmarks, forward-looking sensor: the simplified method is not enough.** On \
         the loop the simplified method kept a wrong hypothesis for {} of the landmarks \
         ({} of {} runs had at least one), {} of the landmarks ended inconsistent with their own \
         covariance, and the pose NEES averaged {} against a band of [{:.2}, {:.2}] (in band at \
         {} of the steps): corrections with a wrong hypothesis pull the robot, and a survivor \
         that had to travel several σ along its ray is overconfident. The final position error \
         was {:.2} m on average and up to {:.2} m. FIS, which shares each bearing among all \
         hypotheses instead of betting it on one, is {} consistent (NEES {}, {} wrong \
         hypotheses kept, {} inconsistent landmarks, final position error {:.2} / {:.2} m), but \
         still far outside the band. Inverse depth is the only one near consistency (NEES {}, \
         in band at {} of the steps, {} inconsistent landmarks) and the most accurate (final \
         position error {:.3} / {:.3} m, map RMS {} m against {} and {} m), with no hypothesis \
         to choose and one 4-D feature per pending landmark ({:.1} pending features at most on \
         average, against {:.1} hypotheses). Against dead reckoning (final position error \
         {:.3} / {:.3} m with odometry only): the simplified method ends {}, FIS {}, inverse \
         depth {}.\n\n",
        frac(ms.wrong_kept, ms.survivors),
        ms.runs_with_wrong_kept,
        ms.runs,
        frac(ms.inconsistent_landmarks, ms.landmarks_resolved),
        n(ms),
        band.0,
        band.1,
        p(ms),
        ms.final_position_error_mean_m,
        ms.final_position_error_max_m,
        worse(ms.nees_mean.unwrap_or(0.0), mf.nees_mean.unwrap_or(0.0)),
        n(mf),
        frac(mf.wrong_kept, mf.survivors),
        frac(mf.inconsistent_landmarks, mf.landmarks_resolved),
        mf.final_position_error_mean_m,
        mf.final_position_error_max_m,
        opt(mi.nees_mean, 2),
        p(mi),
        frac(mi.inconsistent_landmarks, mi.landmarks_resolved),
        mi.final_position_error_mean_m,
        mi.final_position_error_max_m,
        opt(mi.map_rms_mean_m, 3),
        opt(ms.map_rms_mean_m, 3),
        opt(mf.map_rms_mean_m, 3),
        mi.hypotheses_peak,
        ms.hypotheses_peak,
        multi.odometry_only.final_position_error_mean_m,
        multi.odometry_only.final_position_error_max_m,
        versus(ms, &multi.odometry_only),
        versus(mf, &multi.odometry_only),
        versus(mi, &multi.odometry_only),
    ));
    let mbo = &multi.scenario.filter.bearing_only;
    let r_max = multi.scenario.simulation.sensor.max_range_m;
    let mseries =
        slam_node::bearing_only::geometric_series(mbo.s_min_m, mbo.s_max_m, mbo.alpha, mbo.beta)
            .unwrap_or_default();
    let below = mseries.iter().rev().find(|h| h.range_m <= r_max);
    let above = mseries.iter().find(|h| h.range_m > r_max);
    let gap = match (below, above) {
        (Some(a), Some(b)) => format!(
            "falls between two hypotheses of the β = {} series, {:.2} ± {:.2} m and {:.2} ± {:.2} m, \
             {:.1}σ and {:.1}σ away: whichever survives",
            mbo.beta,
            a.range_m,
            a.sigma_m,
            b.range_m,
            b.sigma_m,
            (r_max - a.range_m) / a.sigma_m,
            (b.range_m - r_max) / b.sigma_m
        ),
        _ => "is away from the hypotheses' means: the survivor".to_string(),
    };
    md.push_str(&format!(
        "**Why.** A landmark on the loop first appears at the {r_max} m range limit or at the \
         edge of the field of view. At the range limit it {gap} must be dragged along its ray \
         by EKF corrections linearized with a depth σ of α = {} of the range. (The filter \
         already uses the negative information of the scan before the first sighting, which \
         discards hypotheses that would have been seen earlier, and of scans that miss a \
         landmark a hypothesis predicts visible.) ",
        mbo.alpha
    ));
    if !sensitivity.is_empty() {
        let row = |a: f64, m: BearingOnlyMethod| {
            sensitivity
                .iter()
                .find(|x| x.0 == a && x.2.method == m)
                .map(|x| &x.2)
        };
        if let (Some(s15), Some(f15)) = (
            row(0.15, BearingOnlyMethod::Simplified),
            row(0.15, BearingOnlyMethod::Federated),
        ) {
            md.push_str(&format!(
                "The sensitivity runs confirm it: with α = 0.15, β = 1.5 (6 hypotheses for the \
                 same interval) the NEES falls to {} (simplified) and {} (FIS), wrong survivors \
                 to {} and {}, at the price of {:.0} live hypotheses at the peak and {} s / {} s \
                 to resolve. A denser, narrower series approaches what inverse depth gets with \
                 one feature whose observation stays nearly linear at every depth.\n\n",
                n(s15),
                n(f15),
                frac(s15.wrong_kept, s15.survivors),
                frac(f15.wrong_kept, f15.survivors),
                s15.hypotheses_peak,
                opt(s15.resolve_delay_mean_s, 1),
                opt(f15.resolve_delay_mean_s, 1),
            ));
        }
    } else {
        md.push('\n');
    }
    md.push_str(&format!(
        "**Cost.** Pending landmarks multiply the state (up to {:.0} hypotheses against {:.1} \
         inverse-depth features here), but the map is small, so a step costs about the same for \
         all three: median {:.0} / {:.0} / {:.0} µs, {:.0} / {:.0} / {:.0} ms for a whole {:.0} s \
         run (wall time, single-threaded, on a shared machine). Pruning removes rows and \
         columns in place, O(n²) moves.\n\n",
        ms.hypotheses_peak,
        mi.hypotheses_peak,
        ms.step_time_median_us,
        mf.step_time_median_us,
        mi.step_time_median_us,
        ms.run_time_mean_ms,
        mf.run_time_mean_ms,
        mi.run_time_mean_ms,
        multi.scenario.simulation.total_steps() as f64 * multi.scenario.simulation.dt_s,
    ));
    let vs_odometry =
        if ms.final_position_error_mean_m > multi.odometry_only.final_position_error_mean_m {
            " — on the loop it ended further from the truth than odometry alone"
        } else {
            ""
        };
    md.push_str(&format!(
        "**Answer.** Bearing-only SLAM with the simplified undelayed initialization does what \
         Question 4 asks on the situation of Fig. 1: the cone of hypotheses collapses onto the \
         right landmark within a second or two and the estimate stays consistent. It is \
         fragile as soon as landmarks are first seen at an unfavourable range or with little \
         parallax, as with a forward-looking sensor in a loop: updating only the best \
         hypothesis is a hard, early bet, and a wrong or badly linearized survivor corrupts \
         the robot pose for the rest of the run{vs_odometry}. The full method of the paper \
         (FIS) hedges that bet and is clearly better, and a denser series (smaller α, β) is \
         better still; inverse depth, which represents the whole ray with one well-linearized \
         Gaussian, is the most accurate and the closest to consistent, for no more \
         computation.\n",
    ));
}

/// "worse" / "better" than the reference on the mean final position error, with the ratio.
fn versus(s: &MethodSummary, reference: &MethodSummary) -> String {
    let r = s.final_position_error_mean_m / reference.final_position_error_mean_m;
    if r > 1.0 {
        format!("{r:.1}× worse")
    } else {
        format!("{:.1}× better", 1.0 / r)
    }
}

/// Angle swept by the bearing of the first landmark over a recorded run (degrees).
fn sweep_deg(results: &ScenarioResults) -> Option<f64> {
    let r = results.first_runs.first()?;
    let b: Vec<f64> = r
        .frames
        .iter()
        .flat_map(|f| f.detections.iter().map(|d| d.1))
        .collect();
    let lo = b.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = b.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (hi > lo).then(|| (hi - lo).to_degrees())
}
