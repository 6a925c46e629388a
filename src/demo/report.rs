//! From what the evaluator nodes measured over DDS to the runner's result types, so that the
//! demo prints, plots and serializes exactly like `ekf-slam run`.

use sim_node::node::eval::EvaluatorOutcome;
use sim_node::stats::nees_band;
use sim_node::TrueLandmark;

use crate::monte_carlo::{FinalMetrics, MethodStats, MonteCarlo, StepStats, BAND_PROBABILITY};
use crate::runner::{MappedLandmark, Method, MethodRun, RunResult, StepRecord};

/// One method's run, as the evaluator node saw it.
pub fn method_run(method: Method, outcome: &EvaluatorOutcome) -> MethodRun {
    MethodRun {
        method,
        steps: outcome
            .steps
            .iter()
            .map(|s| StepRecord {
                true_pose: s.true_pose,
                estimated_pose: s.estimated_pose,
                metrics: s.row,
            })
            .collect(),
        summary: outcome.summary,
        final_map: outcome
            .final_map
            .iter()
            .map(|(estimate, truth_id)| MappedLandmark {
                estimate: *estimate,
                truth_id: *truth_id,
            })
            .collect(),
        // Needs the filter's per-detection outcomes, which are not on the wire.
        loop_closure: None,
    }
}

/// The run of both methods.
pub fn run_result(
    scenario: &str,
    seed: u64,
    initial_pose: [f64; 3],
    truth_landmarks: Vec<TrueLandmark>,
    slam: &EvaluatorOutcome,
    baseline: &EvaluatorOutcome,
) -> RunResult {
    RunResult {
        scenario: scenario.to_owned(),
        seed,
        initial_pose,
        truth_landmarks,
        methods: vec![
            method_run(Method::EkfSlam, slam),
            method_run(Method::OdometryOnly, baseline),
        ],
    }
}

/// The statistics of a single run, as [`crate::monte_carlo::run`] computes them with
/// `runs = 1` (an average over one run is the run's own value: a one-element `f64` sum is
/// that element, and dividing by 1 is exact).
///
/// This mirrors the Monte Carlo aggregation for one run because that module only
/// aggregates runs it makes itself; `tests/e2e_dds_offline.rs` checks that the report built
/// from it equals the offline one field for field.
fn single_run_stats(
    run: &MethodRun,
    seed: u64,
    landmarks_total: usize,
    band: (f64, f64),
) -> MethodStats {
    let steps: Vec<StepStats> = run
        .steps
        .iter()
        .map(|s| {
            let m = &s.metrics;
            StepStats {
                time_s: m.time_s,
                nees_mean: m.pose_nees,
                position_error_mean_m: m.position_error_m,
                heading_error_abs_mean_deg: m.heading_error_deg.abs(),
                position_sigma_mean_m: (m.sigma3_x_m.powi(2) + m.sigma3_y_m.powi(2)).sqrt() / 3.0,
                heading_sigma_mean_deg: (m.sigma3_theta_rad / 3.0).to_degrees(),
                map_rms_mean_m: m.map_rms_m,
            }
        })
        .collect();
    let defined: Vec<f64> = steps.iter().filter_map(|s| s.nees_mean).collect();
    let inside = defined
        .iter()
        .filter(|&&v| v >= band.0 && v <= band.1)
        .count();
    MethodStats {
        method: run.method,
        landmarks_total,
        nees_mean: (!defined.is_empty())
            .then(|| defined.iter().sum::<f64>() / defined.len() as f64),
        nees_in_band_fraction: (!defined.is_empty()).then(|| inside as f64 / defined.len() as f64),
        nees_steps: defined.len(),
        finals: vec![FinalMetrics::of(run, seed)],
        first_run_closure: run.loop_closure,
        steps,
    }
}

/// A one-run "Monte Carlo" of `run` (what `ekf-slam run` without `--runs` reports).
pub fn single_run_monte_carlo(run: RunResult) -> MonteCarlo {
    let band = nees_band(3, 1, BAND_PROBABILITY);
    let total = run.truth_landmarks.len();
    let methods = run
        .methods
        .iter()
        .map(|m| single_run_stats(m, run.seed, total, band))
        .collect();
    MonteCarlo {
        scenario: run.scenario.clone(),
        runs: 1,
        base_seed: run.seed,
        nees_band: band,
        methods,
        first_run: run,
    }
}
