//! `sim_node` and `slam_node` on two hosts: two network namespaces made by the test,
//! joined by a veth pair (10.77.0.1/24 and 10.77.0.2/24), one node process in each. They
//! find each other by multicast over the link (`ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`),
//! and the lab yard run over the link ends with exactly the evaluation of the same two
//! processes on one host, which is the offline runner's. On a link without multicast they
//! do not find each other, unless each names the other in `ROS_STATIC_PEERS` (unicast
//! discovery); then the run is the same again.
//!
//! The namespaces are children of the test's own private one (`scripts/test.sh`); their
//! only non-loopback interfaces are the veth ends made here, and they vanish with the
//! processes holding them. The veth pair is created inside the first namespace, so the
//! test's namespace (shared with the other tests of this binary) never shows it. DDS
//! domains 190, 191 and 194–197.

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use ekf_slam::demo::slam_node_options;
use ekf_slam::monte_carlo;
use ekf_slam::runner::Method;
use ekf_slam::scenario::Scenario;
use ros_runtime::dds_test_support::require_private_netns;
use ros_runtime::RosArgs;

/// A binary of the workspace. `slam_node` and `sim_node` belong to other packages, so
/// cargo builds them next to this package's binaries when it builds the workspace's tests
/// (`scripts/test.sh`), not for this test target alone.
fn binary(name: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_BIN_EXE_ekf-slam")).with_file_name(name);
    assert!(
        p.is_file(),
        "{} is missing: cargo build -p slam_node -p sim_node --bins",
        p.display()
    );
    p
}

fn run(cmd: &mut Command) {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A network namespace of its own, held by a `cat` that ends (and takes the namespace
/// with it) when this is dropped or the test process dies and closes its stdin.
struct Host {
    holder: Child,
    address: &'static str,
}

impl Host {
    fn new(address: &'static str) -> Host {
        let holder = Command::new("unshare")
            .args(["--net", "cat"])
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .expect("unshare --net cat");
        // unshare execs `cat` once the namespace exists; until then /proc shows the same
        // namespace as ours.
        let ours = std::fs::read_link("/proc/self/ns/net").unwrap();
        let theirs = format!("/proc/{}/ns/net", holder.id());
        let start = Instant::now();
        while std::fs::read_link(&theirs).ok().as_ref() == Some(&ours)
            || std::fs::read_link(&theirs).is_err()
        {
            assert!(start.elapsed() < Duration::from_secs(10), "unshare --net");
            std::thread::sleep(Duration::from_millis(10));
        }
        let host = Host { holder, address };
        run(host.cmd("ip").args(["link", "set", "lo", "up"]));
        host
    }

    /// `program` run inside this host's network namespace.
    fn cmd(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new("nsenter");
        c.args(["-t", &self.holder.id().to_string(), "-n", "--"])
            .arg(program);
        c
    }

    /// Gives `dev` (already in this namespace) the host's address in 10.77.0.0/24 and, with
    /// `multicast`, the route for multicast discovery (there is no default route). Without,
    /// the link has its multicast flag off and no route covers multicast groups, so a
    /// multicast send fails (no route to the group) and nothing joins a group on it.
    fn configure(&self, dev: &str, multicast: bool) {
        run(self
            .cmd("ip")
            .args(["addr", "add", &format!("{}/24", self.address), "dev", dev]));
        let flag = if multicast { "on" } else { "off" };
        run(self
            .cmd("ip")
            .args(["link", "set", dev, "multicast", flag, "up"]));
        if multicast {
            run(self
                .cmd("ip")
                .args(["route", "add", "224.0.0.0/4", "dev", dev]));
        }
    }
}

impl Drop for Host {
    fn drop(&mut self) {
        let _ = self.holder.kill();
        let _ = self.holder.wait();
    }
}

/// Two hosts joined by a veth pair (`va` in `a`, `vb` in `b`), with or without multicast
/// on the link.
fn two_hosts(multicast: bool) -> (Host, Host) {
    let (a, b) = (Host::new("10.77.0.1"), Host::new("10.77.0.2"));
    run(a.cmd("ip").args([
        "link",
        "add",
        "va",
        "type",
        "veth",
        "peer",
        "name",
        "vb",
        "netns",
        &b.holder.id().to_string(),
    ]));
    a.configure("va", multicast);
    b.configure("vb", multicast);
    (a, b)
}

/// Where the node processes run and how they are told to find each other.
struct Placement<'a> {
    sim: &'a Host,
    slam: &'a Host,
    sim_env: Vec<(&'static str, String)>,
    slam_env: Vec<(&'static str, String)>,
}

/// The lab yard's slam node as the demo runs it, as a parameters file.
fn slam_params_file(dir: &Path) -> PathBuf {
    let s = Scenario::load_arg("lab_yard").unwrap();
    let p = s.simulation.initial_pose;
    let options = slam_node_options(
        &s,
        Method::EkfSlam,
        [p.x_m, p.y_m, p.theta_rad],
        RosArgs::default(),
        true,
    )
    .unwrap();
    let mut params = serde_yaml_ng::Mapping::new();
    for (k, v) in options.params {
        params.insert(k.into(), v);
    }
    let mut section = serde_yaml_ng::Mapping::new();
    section.insert("ros__parameters".into(), params.into());
    let mut doc = serde_yaml_ng::Mapping::new();
    doc.insert("/**".into(), section.into());
    let path = dir.join("slam_lab_yard.yaml");
    std::fs::write(&path, serde_yaml_ng::to_string(&doc).unwrap()).unwrap();
    path
}

/// Waits for `child` (killing it after `timeout`); its success and output.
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
    let _ = child.stdout.take().unwrap().read_to_string(&mut out);
    let _ = child.stderr.take().unwrap().read_to_string(&mut err);
    (status.is_some_and(|s| s.success()), out, err)
}

/// Starts `bin` on `host` in `domain`, with `env` on top of an environment without any
/// discovery settings.
fn spawn_node(
    host: &Host,
    bin: &str,
    args: &[String],
    env: &[(&'static str, String)],
    domain: u16,
) -> Child {
    let mut c = host.cmd(binary(bin));
    c.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env_remove("ROS_STATIC_PEERS")
        .env_remove("ROS_LOCALHOST_ONLY")
        .env_remove("ROS_AUTOMATIC_DISCOVERY_RANGE")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (k, v) in env {
        c.env(k, v);
    }
    c.spawn().unwrap_or_else(|e| panic!("{bin}: {e}"))
}

/// Runs the lab yard with the two nodes placed as `p` says; the evaluator's line and the
/// slam node's shutdown summary.
fn lab_yard(p: &Placement, domain: u16, tag: &str) -> (String, String) {
    let dir = std::env::temp_dir().join(format!("two_hosts_{}_{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spawn = |host, bin, args: &[String], env| spawn_node(host, bin, args, env, domain);
    let slam_args = [
        "--ros-args".to_owned(),
        "--params-file".into(),
        slam_params_file(&dir).display().to_string(),
    ];
    let slam = spawn(p.slam, "slam_node", &slam_args, &p.slam_env);
    // The simulator waits for its subscribers (the slam node) and paces on slam/pose and
    // slam/state; its evaluator scores what the slam node publishes.
    // Discovery by unicast to static peers can find the slam node's outputs after its
    // inputs: the simulator waits for both before it starts.
    let sim_args = [
        "--speed",
        "0",
        "--exit-when-done",
        "--ros-args",
        "-p",
        "linger_s:=0.5",
        "-p",
        "flow_control.wait_for_publishers:=true",
    ]
    .map(String::from);
    let started = Instant::now();
    let sim = spawn(p.sim, "sim_node", &sim_args, &p.sim_env);
    let (ok, out, err) = finish(sim, Duration::from_secs(240));
    // Printed, not asserted: how long discovery plus the run took (docs/reliability.md).
    let sim_wall = started.elapsed();
    let kill_int = |c: &Child| {
        let _ = Command::new("kill")
            .args(["-INT", &c.id().to_string()])
            .status();
    };
    kill_int(&slam);
    let (slam_ok, _, slam_err) = finish(slam, Duration::from_secs(30));
    assert!(
        ok,
        "sim_node ({tag}) failed:\n{out}\n{err}\nslam_node:\n{slam_err}"
    );
    assert!(slam_ok, "slam_node ({tag}) failed:\n{slam_err}");
    let _ = std::fs::remove_dir_all(&dir);
    let line = out
        .lines()
        .find(|l| l.starts_with("slam: "))
        .unwrap_or_else(|| panic!("no evaluation line ({tag}):\n{out}\n{err}"))
        .to_owned();
    // Without the log line's wall-clock stamp.
    let summary = slam_err
        .lines()
        .find_map(|l| l.split_once("shutting down:"))
        .unwrap_or_else(|| panic!("slam_node summary ({tag}):\n{slam_err}"))
        .1
        .to_owned();
    eprintln!("{tag}: sim_node ran {sim_wall:.1?}\n  {line}\n  {summary}");
    (line, summary)
}

/// The offline runner's lab yard: the evaluator's line and the final pose estimate.
struct Offline {
    line: String,
    final_pose: [f64; 3],
}

fn offline() -> Offline {
    let s = Scenario::load_arg("lab_yard").unwrap();
    let mc = monte_carlo::run(&s, s.seed, 1, 1, &|| {}).unwrap();
    let run = mc.first_run.method(Method::EkfSlam);
    Offline {
        line: sim_node::node::eval::summary_text("slam", &run.summary),
        final_pose: run.steps.last().unwrap().estimated_pose,
    }
}

/// The evaluator's line up to the mean pose NEES: that one averages over the steps the
/// evaluator saw a pose for, and the evaluator (a participant of its own in sim_node)
/// can match slam/pose after the first steps went out; the final errors and the map come
/// from the final state, which it always gets.
fn final_part(line: &str) -> &str {
    line.split(", mean pose NEES").next().unwrap()
}

/// The run is the offline one: the slam node's final pose bit for bit (its shutdown line
/// prints it in full precision), every input applied once, the same final evaluation.
fn assert_offline(line: &str, summary: &str, off: &Offline, tag: &str) {
    assert!(
        summary.contains(&format!("pose {:?};", off.final_pose)),
        "{tag}: final pose {:?} expected: {summary}",
        off.final_pose
    );
    assert!(
        summary.contains("odometry 129/129 accepted, detection messages 32/32 applied"),
        "{tag}: {summary}"
    );
    assert!(summary.contains("nothing dropped"), "{tag}: {summary}");
    assert_eq!(final_part(line), final_part(&off.line), "{tag} vs offline");
}

fn env(pairs: &[(&'static str, &str)]) -> Vec<(&'static str, String)> {
    pairs.iter().map(|&(k, v)| (k, v.to_owned())).collect()
}

/// Both nodes in one namespace (loopback only): the line and the slam node's summary.
fn one_host_run(domain: u16) -> (String, String) {
    let host = Host::new("10.77.0.1");
    let local = env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")]);
    let (line, summary) = lab_yard(
        &Placement {
            sim: &host,
            slam: &host,
            sim_env: local.clone(),
            slam_env: local,
        },
        domain,
        "one_host",
    );
    (line, summary)
}

#[test]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
fn two_hosts_by_multicast_equal_one_host() {
    require_private_netns();
    let off = offline();
    let (one_line, one) = one_host_run(190);
    assert_offline(&one_line, &one, &off, "one host");
    let (a, b) = two_hosts(true);
    let subnet = env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")]);
    let (two, summary) = lab_yard(
        &Placement {
            sim: &a,
            slam: &b,
            sim_env: subnet.clone(),
            slam_env: subnet,
        },
        191,
        "subnet",
    );
    assert_offline(&two, &summary, &off, "two hosts (SUBNET)");
    assert_eq!(summary, one, "two hosts (SUBNET) vs one host");
}

/// Placed as `p` says, the simulator does not find the slam node within `timeout_s`: it
/// gives up waiting for its subscribers.
fn assert_no_discovery(p: &Placement, domain: u16, timeout_s: u32, tag: &str) {
    let slam = spawn_node(p.slam, "slam_node", &[], &p.slam_env, domain);
    let sim_args = [
        "--speed".to_owned(),
        "0".into(),
        "--exit-when-done".into(),
        "--ros-args".into(),
        "-p".into(),
        format!("match_timeout_s:={timeout_s}.0"),
    ];
    let sim = spawn_node(p.sim, "sim_node", &sim_args, &p.sim_env, domain);
    let (ok, out, err) = finish(sim, Duration::from_secs(u64::from(timeout_s) + 60));
    let _ = Command::new("kill")
        .args(["-INT", &slam.id().to_string()])
        .status();
    let _ = finish(slam, Duration::from_secs(30));
    assert!(!ok, "{tag}: the nodes found each other:\n{out}\n{err}");
    assert!(
        err.contains("timed out") && err.contains("waiting for a subscriber on /odom"),
        "{tag}: sim_node failed otherwise:\n{err}"
    );
}

#[test]
#[ignore = "needs a private network namespace: run scripts/test.sh"]
fn two_hosts_by_static_peers_without_multicast_equal_one_host() {
    require_private_netns();
    let off = offline();
    let (one_line, one) = one_host_run(194);
    assert_offline(&one_line, &one, &off, "one host");
    let (a, b) = two_hosts(false);
    // Negative control: on this link, multicast discovery finds nothing (30 s are three
    // periods of RustDDS' participant announcements; over a link with multicast the nodes
    // match in well under one).
    let subnet = env(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")]);
    assert_no_discovery(
        &Placement {
            sim: &a,
            slam: &b,
            sim_env: subnet.clone(),
            slam_env: subnet,
        },
        195,
        30,
        "no multicast, no static peers",
    );
    let peer = |other: &Host| {
        env(&[
            ("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET"),
            ("ROS_STATIC_PEERS", other.address),
        ])
    };
    let (two, summary) = lab_yard(
        &Placement {
            sim: &a,
            slam: &b,
            sim_env: peer(&b),
            slam_env: peer(&a),
        },
        196,
        "static_peers",
    );
    assert_offline(&two, &summary, &off, "two hosts (static peers)");
    assert_eq!(summary, one, "two hosts (static peers) vs one host");
    // As in ROS 2's discovery table, a LOCALHOST node still reaches its static peers (it
    // advertises the address it reaches them from, not only loopback).
    let (two, summary) = lab_yard(
        &Placement {
            sim: &a,
            slam: &b,
            sim_env: peer(&b),
            slam_env: env(&[
                ("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"),
                ("ROS_STATIC_PEERS", a.address),
            ]),
        },
        197,
        "static_peers_localhost",
    );
    assert_offline(&two, &summary, &off, "two hosts (LOCALHOST, static peers)");
    assert_eq!(
        summary, one,
        "two hosts (LOCALHOST, static peers) vs one host"
    );
}
