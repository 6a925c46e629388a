use crate::config::AssociationMode;
use crate::filter::test_support::{config, measure};
use crate::filter::{EkfSlam, ObservationOutcome};

#[test]
fn tentative_landmarks_are_confirmed_or_removed() {
    let mut c = config(AssociationMode::NearestNeighbour);
    c.confirm_count = 2;
    c.confirm_window_scans = Some(3);
    let mut f = EkfSlam::new(&c, [0.0, 0.0, 0.0]).unwrap();
    let real = [3.0, 1.0];
    let clutter = [-2.0, -4.0];
    let rep = f
        .update(&[
            measure([0.0; 3], real, None),
            measure([0.0; 3], clutter, None),
        ])
        .unwrap();
    let ids: Vec<u32> = rep
        .outcomes
        .iter()
        .filter_map(|o| o.landmark_id())
        .collect();
    assert_eq!(ids.len(), 2);
    assert!(f.is_tentative(ids[0]) && f.is_tentative(ids[1]));
    assert_eq!(f.map_events().tentative, ids);
    assert_eq!(f.confirmed_count(), 0);
    // Scan 2: the real landmark again → confirmed; the clutter spot is not re-detected.
    f.update(&[measure([0.0; 3], real, None)]).unwrap();
    assert_eq!(f.map_events().confirmed, vec![ids[0]]);
    assert!(!f.is_tentative(ids[0]) && f.is_tentative(ids[1]));
    assert_eq!(f.landmark_count(), 2);
    // Scan 3 closes the clutter landmark's window: removed, P shrinks to 3 + 2.
    f.update(&[]).unwrap();
    assert_eq!(f.map_events().removed, vec![ids[1]]);
    assert_eq!(f.landmark_count(), 1);
    assert_eq!(f.covariance_storage().dim(), 5);
    assert_eq!(f.landmark_ids().collect::<Vec<_>>(), vec![ids[0]]);
    assert_eq!(f.map_manager().totals().removed, 1);
    // A confirmed landmark is never removed.
    for _ in 0..5 {
        f.update(&[]).unwrap();
    }
    assert_eq!(f.landmark_count(), 1);
    // The index follows removals: the removed spot creates a fresh landmark again.
    let rep = f.update(&[measure([0.0; 3], clutter, None)]).unwrap();
    assert!(matches!(
        rep.outcomes[0],
        ObservationOutcome::Initialized { .. }
    ));
}

fn mapped_filter() -> EkfSlam {
    use crate::motion_model::MotionInput;
    let c = config(AssociationMode::Known);
    let mut f = EkfSlam::new(&c, [0.5, -0.2, 0.1]).unwrap();
    let marks = [[3.0, 1.0], [-2.0, 4.0], [1.0, -3.0]];
    for step in 0..4 {
        let obs: Vec<_> = marks
            .iter()
            .enumerate()
            .map(|(k, &m)| measure(f.pose(), m, Some(10 + 3 * k as u32)))
            .collect();
        f.update(&obs).unwrap();
        f.predict(&MotionInput::Velocity {
            v_mps: 0.5,
            omega_radps: 0.1 * step as f64,
            dt_s: 0.5,
        })
        .unwrap();
    }
    f
}

/// Save → YAML → load gives the same landmarks and landmark covariance, bit for bit; the
/// robot keeps the loading filter's pose, uncorrelated with the loaded map.
#[test]
fn saved_map_loads_bit_for_bit() {
    let f = mapped_filter();
    let saved = f.map_file("map");
    assert_eq!(saved.landmark_ids, vec![10, 13, 16]);
    let text = saved.to_yaml();
    let read = crate::map_file::MapFile::from_yaml(&text).unwrap();
    assert_eq!(read, saved);

    let c = config(AssociationMode::Known);
    let mut g = EkfSlam::new(&c, [0.0, 0.0, 0.0]).unwrap();
    let pose_cov = g.pose_covariance();
    assert_eq!(g.load_map(&read).unwrap(), 3);
    assert_eq!(g.pose(), [0.0, 0.0, 0.0]);
    assert_eq!(g.pose_covariance(), pose_cov);
    let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
    let pf = f.covariance_matrix();
    let pg = g.covariance_matrix();
    assert_eq!(pg.nrows(), pf.nrows());
    let n = pf.nrows();
    let block = |p: &nalgebra::DMatrix<f64>| {
        bits(
            (3..n)
                .flat_map(|i| (3..n).map(move |j| (i, j)))
                .map(|(i, j)| p[(i, j)])
                .collect(),
        )
    };
    assert_eq!(block(&pg), block(&pf));
    assert_eq!(bits(g.mean()[3..].to_vec()), bits(f.mean()[3..].to_vec()));
    for (a, b) in f.landmarks().zip(g.landmarks()) {
        assert_eq!(
            (a.id, a.x_m.to_bits(), a.y_m.to_bits()),
            (b.id, b.x_m.to_bits(), b.y_m.to_bits())
        );
        assert!(!g.is_tentative(b.id));
    }
    assert!((0..3).all(|i| (3..n).all(|j| pg[(i, j)] == 0.0)));
    assert_eq!(
        g.map_file("map").landmark_covariance,
        saved.landmark_covariance
    );

    // A bad map leaves the filter as it was.
    let mut bad = saved.clone();
    bad.landmark_ids[1] = 10;
    let before = g.mean().to_vec();
    assert!(g.load_map(&bad).is_err());
    assert_eq!(g.mean(), &before[..]);
}
