//! Five robots of MR.CLAM Dataset 1 at once on one DDS domain, over a short window of each
//! robot's log (s 100–130, known IDs):
//!
//! * ten processes, the built binaries: per robot a `slam_node` and a `dataset_player
//!   --lockstep`, both in `/robotN` with `/tf` moved into the namespace and no `/clock`.
//!   Every slam node drops nothing, and its final `slam/state` (pose, map, full
//!   covariance) is bit for bit the offline filter's after the same window's last scan;
//! * the same five robots in one process (`ekf-slam demo` with five files,
//!   `ekf_slam::demo::fleet`): each robot's report equals its offline run.
//!
//! They open sockets: `scripts/test.sh` runs them inside a private network namespace
//! (`--include-ignored`). DDS domains 186 and 187.

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use ekf_slam::dataset_run::{self, DatasetInput, DatasetScenario};
use ekf_slam::demo::dataset::{slam_params_yaml, DatasetDemoConfig};
use ekf_slam::demo::fleet::{into_fleet, run_fleet_demo};
use ekf_slam::runner::Method;
use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::SlamState;
use ros_runtime::dds_test_support::{
    localhost_context, read_until, require_private_netns, TestNode,
};
use ros_runtime::{pubsub, qos};
use sim_node::dataset::DatasetSource;

const ROBOTS: [u32; 5] = [1, 2, 3, 4, 5];
const WINDOW_S: (f64, f64) = (100.0, 130.0);

/// Robot `n`'s shipped scenario on the short window.
fn scenario(n: u32) -> DatasetScenario {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut s = DatasetScenario::load(&root.join(format!("config/datasets/mrclam1_robot{n}.yaml")))
        .unwrap();
    s.name = format!("mrclam1_robot{n}_short");
    s.dataset.start_s = WINDOW_S.0;
    s.dataset.end_s = Some(WINDOW_S.1);
    s.dataset.calibration_end_s = None;
    s
}

/// A binary of the workspace. `slam_node` belongs to another package, so cargo builds it
/// next to this package's binaries when it builds the workspace's tests
/// (`scripts/test.sh`), not for this test target alone.
fn binary(name: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_BIN_EXE_dataset_player")).with_file_name(name);
    assert!(
        p.is_file(),
        "{} is missing: cargo build -p slam_node --bin slam_node",
        p.display()
    );
    p
}

/// The slam node of the demo as a parameters file (`dataset_player --print-slam-params`).
fn slam_params_file(s: &DatasetScenario, dir: &Path, n: u32) -> PathBuf {
    let path = dir.join(format!("slam_robot{n}.yaml"));
    std::fs::write(&path, slam_params_yaml(s).unwrap()).unwrap();
    path
}

/// The namespace arguments of robot `n`'s nodes.
fn ns_args(n: u32) -> Vec<String> {
    ekf_slam::demo::dataset::robot_ros_args(&format!("/robot{n}"))
}

fn spawn(bin: &Path, args: &[String], domain: u16) -> Child {
    Command::new(bin)
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{}: {e}", bin.display()))
}

/// Waits for `child` (killing it after `timeout`); its status and output.
fn finish(mut child: Child, timeout: Duration) -> (bool, String, String) {
    let deadline = Instant::now() + timeout;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if Instant::now() >= deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let (mut out, mut err) = (String::new(), String::new());
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut out)
        .unwrap();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (status.is_some_and(|s| s.success()), out, err)
}

/// SIGINT, as Ctrl-C or `ros2 launch` stop a node.
fn interrupt(child: &Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -INT {}", child.id());
}

/// The stamp of the window's last scan with usable detections.
fn last_scan_ns(input: &DatasetInput) -> i64 {
    DatasetSource::new(&input.log, input.window)
        .unwrap()
        .filter(|step| {
            step.usable_scan(input.max_abs_bearing_rad)
                .is_some_and(|(scan, _)| !scan.detections.is_empty())
        })
        .last()
        .expect("the window has scans")
        .stamp_ns
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn five_slam_node_and_player_processes_equal_the_offline_runs() {
    require_private_netns();
    let domain = 186;
    let dir = std::env::temp_dir().join(format!("five_robots_dds_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (slam_bin, player_bin) = (binary("slam_node"), binary("dataset_player"));

    let mut slam_nodes = Vec::new();
    let mut players = Vec::new();
    let mut expected = Vec::new();
    for n in ROBOTS {
        let s = scenario(n);
        let input = DatasetInput::load(&s.dataset).unwrap();
        let mut last = None;
        let filter = Method::EkfSlam.filter_config(&s.filter);
        dataset_run::run_filter_observed(&input, &filter, |f| {
            last = Some(slam_node::node::convert::slam_state(
                f,
                Time::ZERO,
                "map",
                50,
            ));
        })
        .unwrap();
        expected.push((n, last_scan_ns(&input), last.expect("a scan")));

        let mut args = vec!["--ros-args".to_owned(), "--log-level".into(), "info".into()];
        args.extend(ns_args(n));
        args.push("--params-file".into());
        args.push(slam_params_file(&s, &dir, n).display().to_string());
        slam_nodes.push(spawn(&slam_bin, &args, domain));

        let file = dir.join(format!("robot{n}.yaml"));
        std::fs::write(&file, serde_yaml_ng::to_string(&s).unwrap()).unwrap();
        let mut args: Vec<String> = [
            file.display().to_string(),
            "--speed".into(),
            "0".into(),
            "--lockstep".into(),
            "--exit-when-done".into(),
            "--ros-args".into(),
            "-p".into(),
            "publish_clock:=false".into(),
            "-p".into(),
            "linger_s:=0.5".into(),
        ]
        .into();
        args.extend(ns_args(n));
        players.push(spawn(&player_bin, &args, domain));
    }

    for (n, p) in ROBOTS.iter().zip(players) {
        let (ok, out, err) = finish(p, Duration::from_secs(300));
        assert!(ok, "robot {n}'s player failed:\n{out}\n{err}");
        assert!(
            out.contains(" 0 timeouts"),
            "robot {n}'s player paced on its slam node throughout: {out}"
        );
    }

    // Each robot's final state: the latched `slam/state` at the window's last scan.
    let context = localhost_context(domain);
    let mut node = TestNode::new(&context, "five_robots_check");
    for (n, stamp_ns, want) in &expected {
        let topic = format!("/robot{n}/slam/state");
        let sub =
            pubsub::create_subscription_absolute::<SlamState>(&mut node, &topic, &qos::latched())
                .unwrap();
        let (got, _) =
            read_until(&sub, |m: &SlamState| m.header.stamp.to_nanos() == *stamp_ns).await;
        assert_eq!(got.landmark_ids, want.landmark_ids, "robot {n}: landmarks");
        assert!(!got.landmark_ids.is_empty(), "robot {n} mapped something");
        assert_eq!(got.covariance_layout, SlamState::COVARIANCE_FULL);
        assert_eq!(got.mean, want.mean, "robot {n}: pose and map, bit for bit");
        assert_eq!(
            got.covariance, want.covariance,
            "robot {n}: covariance, bit for bit"
        );
    }
    node.close().await;
    drop(context);

    for (n, s) in ROBOTS.iter().zip(slam_nodes) {
        interrupt(&s);
        let (ok, out, err) = finish(s, Duration::from_secs(30));
        assert!(ok, "robot {n}'s slam_node failed:\n{out}\n{err}");
        let line = err
            .lines()
            .find(|l| l.contains("shutting down:"))
            .unwrap_or_else(|| panic!("robot {n}'s slam_node summary:\n{err}"));
        assert!(line.contains(&format!("/robot{n}/slam_node")), "{line}");
        assert!(line.contains("nothing dropped"), "robot {n}: {line}");
        assert!(line.contains(" 0 without odometry"), "robot {n}: {line}");
        assert!(!line.contains("still waited"), "robot {n}: {line}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
async fn five_robots_in_one_process_equal_their_offline_runs() {
    require_private_netns();
    let cfgs = ROBOTS
        .iter()
        .map(|&n| {
            let s = scenario(n);
            let input = DatasetInput::load(&s.dataset).unwrap();
            DatasetDemoConfig {
                scenario: s,
                input,
                speed: 0.0,
                domain_id: 187,
                log_level: ros_runtime::LogLevel::Warn,
                timeout: Duration::from_secs(300),
                namespace: "/".into(),
                baseline_over_dds: true,
            }
        })
        .collect();
    let fleet = run_fleet_demo(&into_fleet(cfgs).unwrap()).await.unwrap();
    assert_eq!(fleet.robots.len(), 5);
    for (n, r) in ROBOTS.iter().zip(&fleet.robots) {
        assert_eq!(r.namespace, format!("/robot{n}"));
        assert!(
            r.outcome.exact(),
            "robot {n}: {:?}",
            ekf_slam::demo::dataset::drops_lines(&r.outcome)
        );
        assert_eq!(r.outcome.slam_nodes.len(), 1, "the baseline runs offline");
        assert_eq!(r.outcome.slam_nodes[0].node, format!("/robot{n}/slam_node"));
        assert_eq!(
            r.outcome.slam_nodes[0].topics.odom,
            format!("/robot{n}/odom")
        );
        assert!(
            r.equal_to_offline(),
            "robot {n}'s report equals its offline run"
        );
    }
}
