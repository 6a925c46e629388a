//! The `ekf-slam` binary: `run --json` prints one object with exactly the documented
//! keys, writes its files, and bad scenario files fail with the file and key named.

use std::collections::BTreeSet;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ekf-slam"))
}

fn tmp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ekf_slam_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Keys of the `--json` object: the list, plus the association metrics
/// documented in `ekf_slam::report`.
const METHOD_KEYS: [&str; 14] = [
    "method",
    "position_error_m",
    "heading_error_deg",
    "map_rms_m",
    "map_size",
    "landmarks_total",
    "nees_mean",
    "nees_in_band_fraction",
    "wrong_associations",
    "missed_associations",
    "association_precision",
    "association_recall",
    "spurious_landmarks",
    "landmarks_missed",
];

#[test]
fn run_json_has_exactly_the_documented_keys() {
    let out = tmp_dir("json");
    let o = bin()
        .args(["run", "lab_yard", "--runs", "3", "--json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1, "one JSON object: {text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let top: BTreeSet<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    assert_eq!(top, BTreeSet::from(["scenario", "runs", "methods"]));
    assert_eq!(v["scenario"], "lab_yard");
    assert_eq!(v["runs"], 3);
    let methods = v["methods"].as_array().unwrap();
    let names: Vec<&str> = methods
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["ekf_slam", "odometry_only"]);
    for m in methods {
        let keys: BTreeSet<&str> = m.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(keys, METHOD_KEYS.into_iter().collect::<BTreeSet<_>>());
        assert!(m["position_error_m"].is_f64());
        assert_eq!(m["landmarks_total"], 4);
    }
    // the same object is written to the output directory, with CSV and SVG files
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(saved, v);
    for f in [
        "steps_ekf_slam.csv",
        "steps_odometry_only.csv",
        "monte_carlo_ekf_slam.csv",
        "map.svg",
        "errors_ekf_slam.svg",
        "nees.svg",
        "error_sigma.svg",
    ] {
        let p = out.join(f);
        assert!(
            std::fs::metadata(&p).unwrap().len() > 100,
            "{}",
            p.display()
        );
    }
    let csv = std::fs::read_to_string(out.join("steps_ekf_slam.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 128);
    assert!(std::fs::read_to_string(out.join("map.svg"))
        .unwrap()
        .contains("<svg"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn run_table_has_the_comparison_columns() {
    let out = tmp_dir("table");
    let o = bin()
        .args(["run", "lab_yard", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let header = text.lines().next().unwrap();
    for col in [
        "Scenario",
        "Method",
        "Position m",
        "Heading °",
        "Map RMS m",
        "Map size n/N",
    ] {
        assert!(header.contains(col), "{header}");
    }
    assert!(
        text.contains("EKF-SLAM") && text.contains("Odometry only"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_scenario_names_file_and_key() {
    let dir = tmp_dir("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/scenarios/lab_yard.yaml"),
    )
    .unwrap();
    let cases = [
        (
            "missing",
            good.replace("    max_range_m: 5.0\n", ""),
            "simulation.sensor.max_range_m",
        ),
        (
            "unknown",
            good.replace("  dt_s: 0.25", "  dt_s: 0.25\n  dt_ms: 250"),
            "simulation.dt_ms",
        ),
        ("type", good.replace("seed: 7", "seed: seven"), "seed"),
    ];
    for (name, text, key) in cases {
        let path = dir.join(format!("{name}.yaml"));
        std::fs::write(&path, text).unwrap();
        let o = bin().arg("run").arg(&path).output().unwrap();
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&path.display().to_string()), "{err}");
        assert!(err.contains(&format!("`{key}`")), "{err}");
    }
    let o = bin().args(["run", "no_such_scenario"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no_such_scenario"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_json_has_the_documented_keys() {
    let o = bin()
        .args(["bench", "--landmarks", "5,10", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 2);
    assert_eq!(results[0]["landmarks"], 5);
    for r in results {
        let keys: BTreeSet<&str> = r.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(
            keys,
            BTreeSet::from(["landmarks", "predict_us", "update_us", "reference_pass_us"])
        );
    }
    assert!(v["machine"]["cores"].as_u64().unwrap() >= 1);
}
