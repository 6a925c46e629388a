//! Robust association (issue 5) on the simulated long dense loop: loop closure with
//! clutter and missed detections (nearest neighbour against JCBB), and known IDs with 5 %
//! wrong IDs behind the innovation gate. Each run takes well under a second in the test
//! profile (opt-level 2); the whole file takes some tens of seconds on 2 cores.

use ekf_slam::association_report::{
    aggregate, map_within_tolerance, mean_map_rms, nees_in_band, run_one, run_seeds,
    MAP_SPURIOUS_TOLERANCE,
};
use ekf_slam::monte_carlo;
use ekf_slam::scenario::Scenario;

const SEEDS: usize = 10;

fn load(name: &str) -> Scenario {
    Scenario::load_arg(name).unwrap()
}

/// On the shipped configuration (M_DIST_TH = 6, create-new gate 25, tentative 3-in-5):
/// JCBB makes no more loop-closure mistakes than nearest neighbour on any seed, none on
/// the scenario's own seed, and its map holds the true number of landmarks within the
/// stated tolerance (every landmark, at most `MAP_SPURIOUS_TOLERANCE` confirmed clutter).
#[test]
fn loop_closure_with_clutter_and_missed_detections() {
    let nn = load("q5_long_loop_dense_nn");
    let jc = load("q5_long_loop_dense_jcbb");
    let runs = run_seeds(&[nn, jc.clone()], SEEDS, 2).unwrap();
    let (a, b) = (aggregate(&runs[0]), aggregate(&runs[1]));
    for (x, y) in runs[0].iter().zip(&runs[1]) {
        assert!(
            y.loop_closure.real_wrong <= x.loop_closure.real_wrong,
            "seed {}: JCBB {} vs NN {} wrong at loop closure",
            x.seed,
            y.loop_closure.real_wrong,
            x.loop_closure.real_wrong
        );
        assert!(x.loop_closure_s.is_some(), "the run closes the loop");
    }
    let own = &runs[1][0];
    assert_eq!(own.seed, jc.seed);
    assert_eq!(own.loop_closure.real_wrong, 0, "{:?}", own.loop_closure);
    assert!(
        map_within_tolerance(own),
        "JCBB map: {} confirmed, {} of {} matched, {} spurious (tolerance {})",
        own.confirmed_map,
        own.summary.final_landmarks_initialized,
        own.landmarks_total,
        own.summary.final_spurious_landmarks,
        MAP_SPURIOUS_TOLERANCE
    );
    // The search never hit its node bound here, and stayed far below it.
    assert_eq!(b.truncated_runs, 0);
    assert!(b.max_nodes < 2_000, "{}", b.max_nodes);
    // Both see the same clutter; neither fuses more than a few dozen clutter detections
    // per run (of ≈ 2000 clutter points).
    assert!(a.clutter_fused < 60 * SEEDS && b.clutter_fused < 60 * SEEDS);
}

/// A loop closure where nearest neighbour goes wrong and JCBB does not: seed 3 with the
/// handout's M_DIST_TH = 9 and the create-new gate equal to it. A landmark and a close duplicate take
/// turns; greedy NN pairs a detection with the one JCBB's joint test rejects, and at the
/// loop closure NN fuses real detections into the wrong landmarks.
#[test]
fn jcbb_avoids_a_loop_closure_error_that_nearest_neighbour_makes() {
    let mut nn = load("q5_long_loop_dense_nn");
    let mut jc = load("q5_long_loop_dense_jcbb");
    for s in [&mut nn, &mut jc] {
        s.filter.mahalanobis_threshold = 9.0;
        s.filter.new_landmark_threshold = None;
    }
    let a = run_one(&nn, 3).unwrap();
    let b = run_one(&jc, 3).unwrap();
    assert!(
        a.loop_closure.real_wrong > 0,
        "NN: {:?}, position error {}",
        a.loop_closure,
        a.summary.final_position_error_m
    );
    assert_eq!(b.loop_closure.real_wrong, 0, "JCBB: {:?}", b.loop_closure);
    assert!(b.summary.final_position_error_m < a.summary.final_position_error_m);
}

/// Known IDs, 5 % wrong IDs: the gate keeps the 30-run average NEES inside the 95 % band
/// (`nees_band(3, 30, 0.95)`) for at least 90 % of the steps, and the map RMS within
/// 1.5× of the same filter on the fault-free run.
#[test]
fn gating_keeps_wrong_ids_out() {
    let gated = load("q5_long_loop_dense_wrong_ids");
    let mut clean = gated.clone();
    clean.simulation.faults.wrong_id_fraction = 0.0;
    let g = monte_carlo::run(&gated, gated.seed, 30, 2, &|| {}).unwrap();
    let c = monte_carlo::run(&clean, clean.seed, 30, 2, &|| {}).unwrap();
    assert_eq!(g.nees_band, sim_node::stats::nees_band(3, 30, 0.95));
    let in_band = nees_in_band(&g);
    assert!(in_band >= 0.9, "gated: {in_band}");
    let ratio = mean_map_rms(&g) / mean_map_rms(&c);
    assert!(ratio <= 1.5, "map RMS ratio {ratio}");
    // Every wrong ID was rejected or kept tentative: none reached the map.
    let wrong = g
        .method(ekf_slam::runner::Method::EkfSlam)
        .mean(|f| f.wrong_associations as f64);
    assert_eq!(wrong, 0.0);
}
