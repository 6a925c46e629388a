//! DDS benchmark of the slam node (not a timed test): the latency from a detection message
//! being published to the `slam/pose` that includes it, and the sustained detection
//! throughput, over loopback, with the node and a stand-in robot driver in one process (two
//! DDS participants, as two processes would have).
//!
//! It opens sockets, so it refuses to run outside a private network namespace (one where
//! `lo` is the only interface):
//!
//! ```text
//! cargo bench --bench dds_latency --no-run
//! unshare -n bash -c 'ip link set lo up; cargo bench --bench dds_latency -- \
//!     [--samples 2000] [--landmarks 20] [--seconds 5] [--window 20] [--domain 178] \
//!     [--inspect] [--json]'
//! ```
//!
//! With `--inspect` the driver also subscribes to `slam/update` (the per-update inspection,
//! which the node computes and publishes only while someone subscribes) and counts what it
//! receives; run with and without it to see what inspection costs and that it costs
//! nothing otherwise.
//!
//! * **Latency**: one detection in flight at a time. For sample `i` the driver publishes the
//!   odometry at `t_i`, then the detections at `t_i` (`--landmarks` known-ID detections),
//!   and times from the detections to the `slam/pose` stamped `t_i`, which the node
//!   publishes once, after the update. Reported: median, p90, p99 and max over `--samples`
//!   samples.
//! * **Throughput**: detection messages published as fast as the node takes them, with at
//!   most `--window` not yet applied (the driver paces on the node's progress counters,
//!   since the node answers only the first message of a stamp with a `slam/pose`), for
//!   `--seconds`, all stamped at the last odometry (the filter is there already, so each is
//!   applied on arrival); reported as detection messages and single detections applied per
//!   second, with the node's drop counters (expected 0).
//!
//! The robot stands still (twist 0) among `--landmarks` landmarks on a 5 m circle, so
//! every message has the same size and the map stops growing after the first scan.

use std::time::{Duration, Instant};

use futures::StreamExt as _;
use msgs::builtin_interfaces::Time;
use msgs::ekf_slam_msgs::UpdateDetails;
use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::mrpt_msgs::{ObservationRangeBearing, SingleRangeBearingObservation};
use msgs::nav_msgs::Odometry;
use msgs::std_msgs::Header;
use ros2_client::{Publisher, Subscription};
use ros_runtime::dds_test_support::{
    localhost_context, next_message, private_netns_check, wait_progress, wait_publisher,
    wait_subscriber, TestNode,
};
use ros_runtime::{pubsub, qos, RosArgs};
use slam_node::node::{spawn_slam_node, SlamNodeOptions, SlamNodeSummary};

#[derive(Debug, Clone)]
struct Options {
    samples: usize,
    landmarks: usize,
    seconds: f64,
    window: u64,
    domain: u16,
    inspect: bool,
    json: bool,
}

fn parse_options() -> Result<Options, String> {
    let mut o = Options {
        samples: 2000,
        landmarks: 20,
        seconds: 5.0,
        window: 20,
        domain: 178,
        inspect: false,
        json: false,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or_else(|| format!("{name} needs a value"));
        match a.as_str() {
            "--bench" => {} // added by `cargo bench`
            "--samples" => {
                o.samples = value("--samples")?
                    .parse()
                    .map_err(|e| format!("--samples: {e}"))?
            }
            "--landmarks" => {
                o.landmarks = value("--landmarks")?
                    .parse()
                    .map_err(|e| format!("--landmarks: {e}"))?
            }
            "--seconds" => {
                o.seconds = value("--seconds")?
                    .parse()
                    .map_err(|e| format!("--seconds: {e}"))?
            }
            "--window" => {
                o.window = value("--window")?
                    .parse()
                    .map_err(|e| format!("--window: {e}"))?
            }
            "--domain" => {
                o.domain = value("--domain")?
                    .parse()
                    .map_err(|e| format!("--domain: {e}"))?
            }
            "--json" => o.json = true,
            "--inspect" => o.inspect = true,
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    if o.samples == 0 || o.landmarks == 0 || o.window == 0 || o.seconds.is_nan() || o.seconds <= 0.0
    {
        return Err("--samples, --landmarks, --window and --seconds must be > 0".into());
    }
    Ok(o)
}

/// CPU model, logical cores and kernel, for the record.
fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
        .map(|s| s.trim().to_owned())
        .unwrap_or_default();
    format!("{cpu}, {cores} logical cores, Linux {kernel}")
}

fn stamp(k: u64) -> Time {
    // 10 ms steps from an arbitrary epoch.
    Time::from_nanos(1_700_000_000_000_000_000 + k as i64 * 10_000_000)
}

fn odometry(k: u64) -> Odometry {
    Odometry {
        header: Header::new(stamp(k), "odom"),
        child_frame_id: "base_link".into(),
        ..Default::default()
    }
}

/// Detections of `n` landmarks on a 5 m circle around the (still) robot at the origin.
fn detections(k: u64, n: usize) -> ObservationRangeBearing {
    ObservationRangeBearing {
        header: Header::new(stamp(k), "base_link"),
        max_sensor_distance: 10.0,
        sensor_std_range: 0.1,
        sensor_std_yaw: 0.02,
        sensed_data: (0..n)
            .map(|i| {
                let a = -std::f64::consts::PI + std::f64::consts::TAU * (i as f64 + 0.5) / n as f64;
                SingleRangeBearingObservation {
                    range: 5.0 + 0.01 * ((k as f64 * 0.7 + i as f64).sin()),
                    yaw: a,
                    pitch: 0.0,
                    id: i as i32,
                }
            })
            .collect(),
        ..Default::default()
    }
}

struct Driver {
    node: TestNode,
    odom: Publisher<Odometry>,
    det: Publisher<ObservationRangeBearing>,
    pose: Subscription<PoseWithCovarianceStamped>,
}

async fn publish<M: serde::Serialize>(p: &Publisher<M>, mut m: M) {
    loop {
        match p.async_publish(m).await {
            Ok(()) => return,
            Err(ros2_client::WriteError::WouldBlock { data }) => {
                m = data;
                tokio::time::sleep(Duration::from_millis(1)).await;
            }
            Err(e) => panic!("publish failed: {e}"),
        }
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let i = ((p / 100.0) * (sorted.len() - 1) as f64).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let o = match parse_options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("dds_latency: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = private_netns_check() {
        eprintln!("dds_latency: {e}");
        std::process::exit(2);
    }
    ros_runtime::logging::init_logging(Some(ros_runtime::LogLevel::Warn));

    // The slam node, defaults except: twist odometry (the driver's poses stay put), reliable
    // input (a drop would be counted, not hidden), no periodic diagnostics and no
    // `/diagnostics`.
    let mut options = SlamNodeOptions::new(RosArgs::default())
        .with_param("odometry_source", "twist")
        .unwrap()
        .with_param("input_reliability", "reliable")
        .unwrap()
        .with_param("diagnostics_rate_hz", 0.0)
        .unwrap()
        .with_param("diagnostics_period_s", 0.0)
        .unwrap();
    options.enable_rosout = false;
    let domain = o.domain;
    let mut slam = spawn_slam_node(localhost_context(domain), options);
    let progress = &mut slam.progress;
    wait_progress(progress, |p| p.ready).await;

    let ctx = localhost_context(domain);
    let mut node = TestNode::new(&ctx, "bench_driver");
    let args = RosArgs::default();
    let depth = qos::sensor_reliable(1000);
    let (odom, t_odom) =
        pubsub::create_publisher::<Odometry>(&mut node, &args, "odom", &depth).unwrap();
    let (det, t_det) = pubsub::create_publisher::<ObservationRangeBearing>(
        &mut node,
        &args,
        "landmark_detections",
        &depth,
    )
    .unwrap();
    let (pose, t_pose) = pubsub::create_subscription::<PoseWithCovarianceStamped>(
        &mut node,
        &args,
        "slam/pose",
        &depth,
    )
    .unwrap();
    let inspected = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let inspector = if o.inspect {
        let (update, t_update) =
            pubsub::create_subscription::<UpdateDetails>(&mut node, &args, "slam/update", &depth)
                .unwrap();
        wait_publisher(&node, &update, &t_update).await;
        let count = inspected.clone();
        Some(tokio::spawn(async move {
            let stream = update.async_stream();
            futures::pin_mut!(stream);
            while let Some(m) = stream.next().await {
                if m.is_ok() {
                    count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                }
            }
        }))
    } else {
        None
    };
    wait_subscriber(&node, &odom, &t_odom).await;
    wait_subscriber(&node, &det, &t_det).await;
    wait_publisher(&node, &pose, &t_pose).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let d = Driver {
        node,
        odom,
        det,
        pose,
    };

    let (latencies, thr, summary) = {
        let stream = d.pose.async_stream();
        futures::pin_mut!(stream);
        macro_rules! next_pose {
            () => {
                next_message(&mut stream).await.header.stamp
            };
        }
        // Warm-up: time origin and the first scan (initializes the map).
        let mut k = 0u64;
        publish(&d.odom, odometry(k)).await;
        publish(&d.det, detections(k, o.landmarks)).await;
        while next_pose!() != stamp(k) {}

        // Latency: one detection in flight. The node publishes one slam/pose per stamp,
        // after the scan at it; the odometry goes first, so the detection is the last input.
        let mut latencies = Vec::with_capacity(o.samples);
        for _ in 0..o.samples {
            k += 1;
            publish(&d.odom, odometry(k)).await;
            let t0 = Instant::now();
            publish(&d.det, detections(k, o.landmarks)).await;
            while next_pose!() != stamp(k) {}
            latencies.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        // (The prediction alone would wait POSE_SETTLE_S = 20 ms for a same-stamp scan; the
        // detection follows its odometry within microseconds, so each timed pose is the
        // corrected one.) Every detection message was applied:
        wait_progress(progress, |p| {
            p.counters.detection_messages_applied == o.samples as u64 + 1
        })
        .await;

        // Throughput: detection messages pipelined with a window, all at the stamp of the
        // last odometry (the filter is already there, so each is applied on arrival). The
        // node answers only the first with a slam/pose (one per stamp), so the driver paces
        // on the node's applied-message counter instead.
        k += 1;
        publish(&d.odom, odometry(k)).await;
        publish(&d.det, detections(k, o.landmarks)).await;
        while next_pose!() != stamp(k) {}
        let start_counters = progress.borrow().counters.clone();
        let base = start_counters.detection_messages_applied;
        let started = Instant::now();
        let mut sent = 0u64;
        while started.elapsed().as_secs_f64() < o.seconds {
            if sent >= o.window {
                let need = base + sent - o.window;
                wait_progress(progress, |p| p.counters.detection_messages_applied >= need).await;
            }
            publish(&d.det, detections(k, o.landmarks)).await;
            sent += 1;
        }
        wait_progress(progress, |p| {
            p.counters.detection_messages_applied >= base + sent
        })
        .await;
        let elapsed = started.elapsed().as_secs_f64();
        wait_progress(progress, |p| {
            p.counters.detection_messages_received - start_counters.detection_messages_received
                == sent
        })
        .await;
        let end = progress.borrow().counters.clone();
        let applied = end.detection_messages_applied - start_counters.detection_messages_applied;
        (latencies, (sent, applied, elapsed), end)
    };
    // Everything applied was inspected (and sent) by now, up to what is still in flight.
    tokio::time::sleep(Duration::from_millis(200)).await;
    let inspected = inspected.load(std::sync::atomic::Ordering::Relaxed);
    if let Some(t) = inspector {
        t.abort();
    }
    let _ = slam.stop.send(());
    let summary_node: SlamNodeSummary = slam.task.await.unwrap().expect("slam node");
    drop((d.odom, d.det, d.pose));
    d.node.close().await;
    drop(ctx);

    let mut sorted = latencies.clone();
    sorted.sort_by(f64::total_cmp);
    let (sent, applied, elapsed) = thr;
    let msgs_per_s = applied as f64 / elapsed;
    let dets_per_s = msgs_per_s * o.landmarks as f64;
    let machine = machine();
    let dropped = summary.dropped_total();
    if o.json {
        println!(
            "{{\"machine\":{:?},\"landmarks\":{},\"latency_ms\":{{\"samples\":{},\"median\":{},\"p90\":{},\"p99\":{},\"max\":{}}},\"throughput\":{{\"seconds\":{elapsed},\"window\":{},\"messages_sent\":{sent},\"messages_applied\":{applied},\"messages_per_s\":{msgs_per_s},\"detections_per_s\":{dets_per_s},\"dropped\":{dropped}}},\"inspect\":{},\"updates_received\":{inspected}}}",
            machine,
            o.landmarks,
            sorted.len(),
            percentile(&sorted, 50.0),
            percentile(&sorted, 90.0),
            percentile(&sorted, 99.0),
            sorted[sorted.len() - 1],
            o.window,
            o.inspect,
        );
    } else {
        println!("DDS benchmark of slam_node over loopback ({machine})");
        println!(
            "detection published -> slam/pose including it, {} samples, {} detections per message:",
            sorted.len(),
            o.landmarks
        );
        println!(
            "  median {:.3} ms   p90 {:.3} ms   p99 {:.3} ms   max {:.3} ms",
            percentile(&sorted, 50.0),
            percentile(&sorted, 90.0),
            percentile(&sorted, 99.0),
            sorted[sorted.len() - 1]
        );
        println!(
            "sustained, window {} messages, {:.1} s: {applied}/{sent} detection messages applied = \
             {msgs_per_s:.0} messages/s = {dets_per_s:.0} detections/s; dropped {dropped}",
            o.window, elapsed
        );
        if o.inspect {
            println!("inspection on: {inspected} slam/update messages received");
        } else {
            println!("inspection off: nobody subscribes to slam/update");
        }
        println!(
            "slam node: {}, {} landmarks",
            summary_node.counters.summary_line(),
            summary_node.filter.landmark_count()
        );
    }
}
