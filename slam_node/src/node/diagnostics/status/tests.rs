use super::*;

fn state<'a>(counters: &'a Counters, rejected: &'a BTreeMap<&'static str, u64>) -> NodeState<'a> {
    NodeState {
        now: Time::from_nanos(12_500_000_000),
        counters,
        newest_odometry_ns: None,
        newest_detections_ns: None,
        pending_detections: 0,
        max_pending_detections: 100,
        max_detection_backlog: 100,
        paused: false,
        lifecycle: None,
        landmarks: 0,
        update_times: UpdateTimes::default(),
        nis_test: None,
        rejected_by_filter: rejected,
    }
}

fn value<'a>(s: &'a DiagnosticStatus, key: &str) -> &'a str {
    s.values
        .iter()
        .find(|kv| kv.key == key)
        .unwrap_or_else(|| panic!("{}: no key `{key}` in {:?}", s.name, s.values))
        .value
        .as_str()
}

fn area<'a>(a: &'a DiagnosticArray, area: &str) -> &'a DiagnosticStatus {
    a.status
        .iter()
        .find(|s| s.name.ends_with(&format!(": {area}")))
        .unwrap_or_else(|| panic!("no status {area}"))
}

#[test]
fn rate_zero_is_off_and_the_period_is_one_over_the_rate() {
    assert!(StatusWindow::new("/slam_node", 0.0, 0.0).is_none());
    let w = StatusWindow::new("/slam_node", 2.0, 10.0).unwrap();
    assert!(!w.due(10.4));
    assert!(w.due(10.5));
}

#[test]
fn names_levels_and_keys_of_a_quiet_start() {
    let (c, r) = (Counters::default(), BTreeMap::new());
    let mut w = StatusWindow::new("/robot1/slam_node", 1.0, 0.0).unwrap();
    let a = w.build(&state(&c, &r), 1.0);
    assert_eq!(a.header.stamp, Time::from_nanos(12_500_000_000));
    let names: Vec<&str> = a.status.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "robot1/slam_node: inputs",
            "robot1/slam_node: drops",
            "robot1/slam_node: filter"
        ]
    );
    assert!(a.status.iter().all(|s| s.hardware_id.is_empty()));
    assert!(a.status.iter().all(|s| s.level == DiagnosticStatus::OK));
    let inputs = area(&a, "inputs");
    assert_eq!(inputs.message, "no odometry yet");
    assert_eq!(value(inputs, "odometry stamp lag (s)"), "none yet");
    assert_eq!(value(inputs, "max_pending_detections"), "100");
    let drops = area(&a, "drops");
    for r in DropReason::ALL {
        assert_eq!(value(drops, r.as_str()), "0");
    }
    assert_eq!(
        drops.message,
        "nothing dropped in the last 1.0 s (0 in total)"
    );
    let filter = area(&a, "filter");
    assert_eq!(filter.message, "NIS window: nothing fused yet");
    assert_eq!(value(filter, "NIS window"), "nothing fused yet");
    assert_eq!(value(filter, "updates in window"), "0");
}

#[test]
fn inputs_give_rates_and_lags_and_warn_when_odometry_stops() {
    let r = BTreeMap::new();
    let mut c = Counters::default();
    let mut w = StatusWindow::new("/slam_node", 0.5, 0.0).unwrap();
    c.odometry_received = 20;
    c.detection_messages_received = 4;
    w.observe(&c, 1.5);
    let mut s = state(&c, &r);
    s.newest_odometry_ns = Some(12_000_000_000);
    s.newest_detections_ns = Some(11_750_000_000);
    s.pending_detections = 3;
    let a = w.build(&s, 2.0);
    let inputs = area(&a, "inputs");
    assert_eq!(inputs.level, DiagnosticStatus::OK);
    assert_eq!(value(inputs, "odometry rate (Hz)"), "10.00");
    assert_eq!(value(inputs, "detections rate (Hz)"), "2.00");
    assert_eq!(value(inputs, "odometry stamp lag (s)"), "0.500");
    assert_eq!(value(inputs, "detections stamp lag (s)"), "0.750");
    assert_eq!(value(inputs, "pending detections"), "3");
    assert_eq!(inputs.message, "odometry 10.0 Hz, detections 2.0 Hz");

    // No odometry in the next window: WARN, counting from its last arrival.
    let a = w.build(&state(&c, &r), 4.0);
    let inputs = area(&a, "inputs");
    assert_eq!(inputs.level, DiagnosticStatus::WARN);
    assert_eq!(inputs.message, "no odometry for 2.5 s");
    assert_eq!(value(inputs, "odometry rate (Hz)"), "0.00");

    // It comes back.
    c.odometry_received += 5;
    let a = w.build(&state(&c, &r), 6.0);
    assert_eq!(area(&a, "inputs").level, DiagnosticStatus::OK);
    assert_eq!(value(area(&a, "inputs"), "paused"), "false");

    // Paused: said first, with the ignored messages counted.
    c.odometry_received += 5;
    c.ignored_while_paused = 2;
    let mut s = state(&c, &r);
    s.paused = true;
    let a = w.build(&s, 8.0);
    let inputs = area(&a, "inputs");
    assert_eq!(inputs.level, DiagnosticStatus::OK);
    assert!(
        inputs.message.starts_with("mapping paused"),
        "{}",
        inputs.message
    );
    assert_eq!(value(inputs, "paused"), "true");
    assert_eq!(
        value(inputs, "detection messages ignored while paused"),
        "2"
    );
}

#[test]
fn drops_warn_on_a_rise_in_the_window_and_keep_the_totals() {
    let r = BTreeMap::new();
    let mut c = Counters::default();
    let mut w = StatusWindow::new("/slam_node", 1.0, 0.0).unwrap();
    c.drop_n(DropReason::DuplicateId, 2);
    c.drop(DropReason::TooManyDetections);
    let a = w.build(&state(&c, &r), 1.0);
    let drops = area(&a, "drops");
    assert_eq!(drops.level, DiagnosticStatus::WARN);
    assert_eq!(
        drops.message,
        "dropped in the last 1.0 s: too_many_detections=1, duplicate_id=2"
    );
    assert_eq!(value(drops, "duplicate_id"), "2");
    assert_eq!(value(drops, "too_many_detections"), "1");
    assert_eq!(value(drops, "negative_range"), "0");
    assert_eq!(value(drops, "total"), "3");
    assert_eq!(value(drops, "in window"), "3");

    // Nothing new: OK, the cumulative counts stay.
    let a = w.build(&state(&c, &r), 2.0);
    let drops = area(&a, "drops");
    assert_eq!(drops.level, DiagnosticStatus::OK);
    assert_eq!(
        drops.message,
        "nothing dropped in the last 1.0 s (3 in total)"
    );
    assert_eq!(value(drops, "duplicate_id"), "2");
    assert_eq!(value(drops, "in window"), "0");

    c.drop(DropReason::DuplicateId);
    let a = w.build(&state(&c, &r), 3.0);
    let drops = area(&a, "drops");
    assert_eq!(drops.level, DiagnosticStatus::WARN);
    assert_eq!(drops.message, "dropped in the last 1.0 s: duplicate_id=1");
    assert_eq!(value(drops, "duplicate_id"), "3");
}

fn nis(verdict: NisVerdict, nis_sum: f64) -> NisTest {
    NisTest {
        verdict,
        scans: 30,
        nis_sum,
        dof: 60,
        lower: 35.5,
        upper: 91.95,
    }
}

#[test]
fn filter_follows_the_nis_test_and_errors_on_refused_inputs() {
    let c = Counters::default();
    let mut r = BTreeMap::new();
    r.insert("innovation_gate", 4);
    let mut w = StatusWindow::new("/slam_node", 1.0, 0.0).unwrap();
    let mut times = UpdateTimes::default();
    times.record(Duration::from_micros(1500));
    times.record(Duration::from_micros(500));

    let consistent = nis(NisVerdict::Consistent, 60.0);
    let mut s = state(&c, &r);
    s.landmarks = 7;
    s.update_times = times;
    s.nis_test = Some(&consistent);
    let a = w.build(&s, 1.0);
    let filter = area(&a, "filter");
    assert_eq!(filter.level, DiagnosticStatus::OK);
    assert_eq!(filter.message, nis_test_line(Some(&consistent)));
    assert_eq!(value(filter, "landmarks"), "7");
    assert_eq!(value(filter, "updates in window"), "2");
    assert_eq!(value(filter, "update time mean (ms)"), "1.000");
    assert_eq!(value(filter, "update time max (ms)"), "1.500");
    assert_eq!(value(filter, "NIS window"), "consistent");
    assert_eq!(value(filter, "NIS upper bound"), "91.95");
    assert_eq!(value(filter, "rejected innovation_gate"), "4");

    for (verdict, sum, words) in [
        (
            NisVerdict::Overconfident,
            312.4,
            "overconfident (Σ NIS 312.4 > 92.0",
        ),
        (
            NisVerdict::Pessimistic,
            10.0,
            "pessimistic (Σ NIS 10.0 < 35.5",
        ),
    ] {
        let t = nis(verdict, sum);
        let mut s = state(&c, &r);
        s.nis_test = Some(&t);
        let a = w.build(&s, 2.0);
        let filter = area(&a, "filter");
        assert_eq!(filter.level, DiagnosticStatus::WARN);
        assert!(filter.message.contains(words), "{}", filter.message);
    }

    // A numerical failure in the window outranks the NIS test; the next window is clean.
    let mut failed = Counters::default();
    failed.drop(DropReason::FilterError);
    let t = nis(NisVerdict::Overconfident, 312.4);
    let mut s = state(&failed, &r);
    s.nis_test = Some(&t);
    let a = w.build(&s, 3.0);
    let filter = area(&a, "filter");
    assert_eq!(filter.level, DiagnosticStatus::ERROR);
    assert!(
        filter.message.starts_with("the filter refused 1 inputs"),
        "{}",
        filter.message
    );
    assert_eq!(value(filter, "filter errors"), "1");
    assert_eq!(value(filter, "filter errors in window"), "1");
    let a = w.build(&state(&failed, &r), 4.0);
    assert_eq!(area(&a, "filter").level, DiagnosticStatus::OK);
    assert_eq!(value(area(&a, "filter"), "filter errors"), "1");
}

#[test]
fn update_times_take_starts_a_new_window() {
    let mut t = UpdateTimes::default();
    t.record(Duration::from_millis(3));
    t.record(Duration::from_millis(1));
    let first = t.take();
    assert_eq!(first.count, 2);
    assert_eq!(first.max, Duration::from_millis(3));
    assert_eq!(first.total, Duration::from_millis(4));
    assert_eq!(t, UpdateTimes::default());
}

#[test]
fn a_managed_node_reports_its_state_and_the_inputs_it_ignored() {
    let (mut c, r) = (Counters::default(), BTreeMap::new());
    c.ignored_while_inactive = 7;
    let mut w = StatusWindow::new("/slam_node", 1.0, 0.0).unwrap();
    let plain = w.build(&state(&c, &r), 1.0);
    assert!(area(&plain, "inputs")
        .values
        .iter()
        .all(|kv| kv.key != "lifecycle state"));
    let s = NodeState {
        lifecycle: Some("inactive"),
        ..state(&c, &r)
    };
    let a = w.build(&s, 2.0);
    let inputs = area(&a, "inputs");
    assert_eq!(value(inputs, "lifecycle state"), "inactive");
    assert_eq!(
        value(inputs, "input messages ignored while not active"),
        "7"
    );
    assert!(
        inputs
            .message
            .starts_with("lifecycle state inactive: inputs dropped (7 so far), nothing published"),
        "{}",
        inputs.message
    );
    let active = NodeState {
        lifecycle: Some("active"),
        ..state(&c, &r)
    };
    let a = w.build(&active, 3.0);
    assert!(!area(&a, "inputs").message.contains("lifecycle"));
}
