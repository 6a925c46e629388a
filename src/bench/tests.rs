use super::*;

#[test]
fn small_sizes_measure_and_serialize() {
    let plan = BenchPlan {
        sizes: vec![5, 10],
        scan_maps: vec![6],
        in_view: vec![2, 6, 7],
    };
    let report = run(&plan, &|_| {});
    assert_eq!(report.results.len(), 2);
    for r in &report.results {
        assert!(r.predict_us > 0.0 && r.update_us > 0.0 && r.reference_pass_us > 0.0);
    }
    // 7 landmarks in view of a map of 6 is skipped.
    let shapes: Vec<(usize, usize)> = report
        .scan_sizes
        .iter()
        .map(|r| (r.landmarks, r.in_view))
        .collect();
    assert_eq!(shapes, [(6, 2), (6, 6)]);
    for r in &report.scan_sizes {
        assert_eq!(r.state_dim, 15);
        assert_eq!(
            r.rows,
            2 * r.in_view,
            "both rows of every pairing are fused"
        );
        assert_eq!(r.flops, correction_flops(15, r.rows));
        assert!(
            r.reference_us > 0.0
                && r.fast_us > 0.0
                && r.fast_one_thread_us > 0.0
                && r.gemm_us > 0.0
        );
    }
    let json = serde_json::to_value(&report).unwrap();
    let keys: Vec<&str> = json["results"][0]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(
        keys,
        ["landmarks", "predict_us", "reference_pass_us", "update_us"]
    );
    let back: BenchReport = serde_json::from_value(json).unwrap();
    assert_eq!(back, report);
    let table = text_table(&report);
    assert!(
        table.contains("landmarks") && table.contains("% GEMM"),
        "{table}"
    );
}
