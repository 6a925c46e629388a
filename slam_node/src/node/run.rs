//! [`run_slam_node`]: creates the node, its subscriptions and publishers, and moves
//! messages between DDS and the node's core until shutdown.

use std::future::Future;
use std::time::{Duration, Instant};

use futures::{FutureExt, StreamExt};
use ros2_client::{Context, NodeOptions};
use serde::Serialize;
use serde_yaml_ng::Value;

use msgs::diagnostic_msgs::DiagnosticArray;
use msgs::ekf_slam_msgs::{Associations, SlamState, UpdateDetails};
use msgs::geometry_msgs::PoseWithCovarianceStamped;
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::{Odometry, Path};
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::MarkerArray;
use ros_runtime::params::services::ParamServices;
use ros_runtime::qos::compat::QosWatch;
use ros_runtime::{clock, pubsub, qos, RateLimitedLog, RosClock, Rosout, RuntimeError};

use super::core::Core;
use super::diagnostics::status::StatusWindow;
use super::diagnostics::Counters;
use super::input_queue::OdometrySource;
use super::lifecycle::{Lifecycle, State, Transition};
use super::managed::ManagedServices;
use super::params::runtime::RuntimeParams;
use super::record::NodeRecorder;
use super::services::{self, Services};
use super::shell::{Outputs, Shell, Throttle};
use super::{params, topics};
use super::{SlamNodeError, SlamNodeOptions, SlamNodeSummary, SlamNodeTopics, SlamProgress};
use params::SlamNodeSettings;

/// A parameter value as it is written in a params file (`odometry_only`, `pose_delta`).
fn param_text<T: Serialize>(v: &T) -> String {
    match serde_yaml_ng::to_value(v) {
        Ok(Value::String(s)) => s,
        Ok(other) => format!("{other:?}"),
        Err(e) => format!("<{e}>"),
    }
}

/// What a managed node does in each transition (in its transition state, between the two
/// `~/transition_event`s); `false` fails the transition. `settings` reads the parameters.
fn on_transition(
    shell: &mut Shell<'_>,
    t: Transition,
    settings: impl FnOnce() -> Result<SlamNodeSettings, String>,
) -> bool {
    let rebuilt = |shell: &Shell<'_>, s: SlamNodeSettings| {
        shell
            .core
            .rebuilt(s)
            .map_err(|e| format!("building the filter failed: {e}"))
    };
    match t {
        Transition::Configure => match settings().and_then(|s| rebuilt(shell, s)) {
            Ok(core) => {
                shell.core = core;
                true
            }
            Err(e) => {
                shell.rosout.warn(&format!("configure: {e}"));
                false
            }
        },
        Transition::Cleanup => match rebuilt(shell, shell.core.settings.clone()) {
            // The filter, its map and the queued inputs go; the next configure builds the
            // filter the parameters then describe.
            Ok(core) => {
                shell.core = core;
                true
            }
            Err(e) => {
                shell.rosout.warn(&format!("cleanup: {e}"));
                false
            }
        },
        Transition::Activate => {
            shell.active = true;
            true
        }
        Transition::Deactivate => {
            shell.active = false;
            true
        }
        Transition::UnconfiguredShutdown
        | Transition::InactiveShutdown
        | Transition::ActiveShutdown => {
            // The latched outputs end with the final estimate, as at a plain node's exit.
            shell.publish(true);
            shell.active = false;
            true
        }
    }
}

/// Runs the node on `context` until `shutdown` completes; returns the final state.
///
/// The parameters come from the built-in defaults, [`SlamNodeOptions::params`], then
/// `options.args` (params files, `-p`); the name and namespace from
/// `options.default_node_name` / `default_namespace` after `__node` / `__ns` remaps. The
/// node is dropped (and its spinner awaited) before this returns; the context stays the
/// caller's.
pub async fn run_slam_node(
    context: &Context,
    options: SlamNodeOptions,
    shutdown: impl Future<Output = ()>,
) -> Result<SlamNodeSummary, SlamNodeError> {
    let args = &options.args;
    let identity = args.node_identity(&options.default_node_name, &options.default_namespace)?;
    let fqn = identity.fully_qualified_name();
    let (settings, all_params) = params::resolve_settings(args, &fqn, &options.params)?;
    let all_params = super::params::runtime::floats_as_floats(all_params);
    let warnings = params::settings_warnings(&settings);
    let core = Core::new(settings.clone(), options.events.clone())?;
    let n = &settings.node;

    let node_options =
        all_params.declare_runtime_on(NodeOptions::new().enable_rosout(options.enable_rosout));
    let mut node = context
        .new_node(identity.to_node_name()?, node_options)
        .map_err(|e| RuntimeError::Node {
            node: fqn.clone(),
            reason: format!("{e:?}"),
        })?;
    let spinner = tokio::spawn(
        node.spinner()
            .map_err(|source| RuntimeError::Create {
                what: "the node's spinner".into(),
                source,
            })?
            .spin(),
    );
    let clock = RosClock::new(settings.use_sim_time);
    let clock_task = clock::spawn_clock_follower(&mut node, &clock)?;

    let reliable_input = n.input_reliability.is_reliable();
    let odom_qos = qos::sensor_input(reliable_input, n.odom_qos_depth);
    let det_qos = qos::sensor_input(reliable_input, n.detections_qos_depth);
    let (odom_sub, odom_topic) =
        pubsub::create_subscription::<Odometry>(&mut node, args, topics::ODOM, &odom_qos)?;
    let (det_sub, det_topic) = pubsub::create_subscription::<ObservationRangeBearing>(
        &mut node,
        args,
        topics::DETECTIONS,
        &det_qos,
    )?;
    // The pose of a detection's frame in base_frame: tf2_ros's static listener QoS, and a
    // best-effort dynamic listener that never holds a broadcaster back.
    let (tf_static_qos, tf_listen_qos) = (qos::tf_static_listener(), qos::tf_listener());
    // TF carries the sensor mounts and, with `odometry_source: tf`, the odometry.
    let tf_subs = if n.use_tf_for_detections || n.odometry_source == OdometrySource::Tf {
        Some((
            pubsub::create_subscription::<TFMessage>(
                &mut node,
                args,
                topics::TF_STATIC,
                &tf_static_qos,
            )?,
            pubsub::create_subscription::<TFMessage>(&mut node, args, topics::TF, &tf_listen_qos)?,
        ))
    } else {
        None
    };
    let (pose_qos, path_qos, tf_qos, associations_qos) = (
        qos::sensor_reliable(1000),
        qos::default_qos(),
        qos::tf(),
        qos::sensor_reliable(1000),
    );
    let (pose, pose_topic) = pubsub::create_publisher::<PoseWithCovarianceStamped>(
        &mut node,
        args,
        topics::POSE,
        &pose_qos,
    )?;
    let (path, path_topic) =
        pubsub::create_publisher::<Path>(&mut node, args, topics::PATH, &path_qos)?;
    let (landmarks, landmarks_topic) = pubsub::create_publisher::<MarkerArray>(
        &mut node,
        args,
        topics::LANDMARKS,
        &qos::latched(),
    )?;
    let (state, state_topic) =
        pubsub::create_publisher::<SlamState>(&mut node, args, topics::STATE, &qos::latched())?;
    let (tf, tf_topic) =
        pubsub::create_publisher::<TFMessage>(&mut node, args, topics::TF, &tf_qos)?;
    let (associations, associations_topic) = pubsub::create_publisher::<Associations>(
        &mut node,
        args,
        topics::ASSOCIATIONS,
        &associations_qos,
    )?;
    let (update, update_topic) = pubsub::create_publisher::<UpdateDetails>(
        &mut node,
        args,
        topics::UPDATE,
        &associations_qos,
    )?;
    let services = Services::create(&mut node, args)?;
    let managed = if n.managed {
        Some(ManagedServices::create(&mut node, args)?)
    } else {
        None
    };
    let mut lifecycle = Lifecycle::new();
    let param_services = ParamServices::create(&mut node)?;
    let mut runtime_params = RuntimeParams::new(all_params, settings.clone());
    // As RViz's "2D Pose Estimate" and Nav2's AMCL have it: relative, reliable.
    let (initialpose_sub, initialpose_topic) =
        pubsub::create_subscription::<PoseWithCovarianceStamped>(
            &mut node,
            args,
            topics::INITIALPOSE,
            &qos::default_qos(),
        )?;
    let diagnostics_qos = qos::diagnostics();
    let (diagnostics, diagnostics_topic) = if n.diagnostics_rate_hz > 0.0 {
        let (p, t) = pubsub::create_publisher::<DiagnosticArray>(
            &mut node,
            args,
            topics::DIAGNOSTICS,
            &diagnostics_qos,
        )?;
        (Some(p), t)
    } else {
        (None, String::new())
    };
    let topics = SlamNodeTopics {
        odom: odom_topic,
        detections: det_topic,
        pose: pose_topic,
        path: path_topic,
        landmarks: landmarks_topic,
        state: state_topic,
        tf: tf_topic,
        associations: associations_topic,
        update: update_topic,
        diagnostics: diagnostics_topic,
    };

    // What a mismatched peer must change: on the inputs, this node's parameter; on the
    // volatile outputs, the subscriber (they keep no history for late joiners).
    let mut qos_watch = QosWatch::new();
    let input_hint = if reliable_input {
        "Set input_reliability: best_effort on this node to take it."
    } else {
        ""
    };
    qos_watch.subscription(&topics.odom, &odom_qos, input_hint);
    qos_watch.subscription(&topics.detections, &det_qos, input_hint);
    if let Some(((_, tf_static_topic), (_, tf_topic))) = &tf_subs {
        qos_watch.subscription(tf_static_topic, &tf_static_qos, "");
        qos_watch.subscription(tf_topic, &tf_listen_qos, "");
    }
    let volatile_hint = "Subscribe volatile: this topic keeps no history for late joiners.";
    for (topic, q) in [
        (&topics.pose, &pose_qos),
        (&topics.path, &path_qos),
        (&topics.tf, &tf_qos),
        (&topics.associations, &associations_qos),
        (&topics.update, &associations_qos),
    ] {
        qos_watch.publication(topic, q, volatile_hint);
    }
    if diagnostics.is_some() {
        qos_watch.publication(&topics.diagnostics, &diagnostics_qos, volatile_hint);
    }

    let recorder = if n.record_bag.is_empty() {
        None
    } else {
        Some(
            NodeRecorder::create(
                std::path::Path::new(&n.record_bag),
                &topics,
                (n.odom_qos_depth, n.detections_qos_depth),
                reliable_input,
                n.publish_tf,
            )
            .map_err(|e| RuntimeError::Node {
                node: fqn.clone(),
                reason: format!("record_bag {}: {e}", n.record_bag),
            })?,
        )
    };
    let rosout = Rosout::new(&node, &identity, args.log_level);
    for w in &warnings {
        rosout.warn(w);
    }
    rosout.info(&format!(
        "{fqn}: {} filter ({} model, {} association), odometry from {} on {}, \
         detections on {}, publishing {}, {}, {}, {}{}",
        param_text(&settings.filter.mode),
        param_text(&settings.filter.motion_model),
        param_text(&settings.filter.association),
        param_text(&n.odometry_source),
        topics.odom,
        topics.detections,
        topics.pose,
        topics.path,
        topics.landmarks,
        topics.state,
        if n.publish_tf {
            format!(" and {} ({} → {})", topics.tf, n.map_frame, n.odom_frame)
        } else {
            String::new()
        }
    ));

    let base_progress = SlamProgress {
        ready: true,
        node: fqn.clone(),
        topics: topics.clone(),
        ..SlamProgress::default()
    };
    let mut shell = Shell {
        node: &node,
        topics: topics.clone(),
        core,
        out: Outputs {
            pose,
            path,
            landmarks,
            state,
            tf,
            associations,
            update,
            diagnostics,
        },
        rosout,
        limiter: RateLimitedLog::per_second(),
        clock,
        start: Instant::now(),
        path_throttle: Throttle::new(n.path_publish_rate_hz),
        map_throttle: Throttle::new(n.map_publish_rate_hz),
        diag_period: (n.diagnostics_period_s > 0.0)
            .then(|| Duration::from_secs_f64(n.diagnostics_period_s)),
        last_diag: Instant::now(),
        last_diag_counters: Counters::default(),
        status: StatusWindow::new(&fqn, n.diagnostics_rate_hz, 0.0),
        progress: options.progress,
        base_progress,
        published_state_ns: None,
        recorder,
        qos_watch,
        participant: context.domain_participant(),
        last_qos_check: None,
        publish_failures: std::cell::Cell::new(0),
        active: !n.managed,
        lifecycle: n.managed.then(|| lifecycle.state().label()),
    };
    shell.report_progress();

    {
        let odom_stream = odom_sub.async_stream();
        let det_stream = det_sub.async_stream();
        let requests = services.requests();
        let param_requests = param_services.requests();
        let managed_requests = match &managed {
            Some(m) => m.requests().left_stream(),
            None => futures::stream::pending().right_stream(),
        };
        let initialpose_stream = initialpose_sub.async_stream();
        // Without TF subscriptions, streams that never yield keep the loop below uniform.
        let (tf_static_stream, tf_stream) = match &tf_subs {
            Some(((s, _), (d, _))) => (
                s.async_stream().left_stream(),
                d.async_stream().left_stream(),
            ),
            None => (
                futures::stream::pending().right_stream(),
                futures::stream::pending().right_stream(),
            ),
        };
        futures::pin_mut!(
            odom_stream,
            det_stream,
            requests,
            param_requests,
            managed_requests,
            initialpose_stream,
            shutdown,
            tf_static_stream,
            tf_stream
        );
        let mut tick = tokio::time::interval(Duration::from_millis(50));
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        loop {
            tokio::select! {
                _ = &mut shutdown => break,
                Some(r) = odom_stream.next() => shell.on_odometry_sample(r),
                Some(r) = det_stream.next() => {
                    // Everything the reader holds joins the backlog, where the overload
                    // rule (see `core`) bounds it with counted drops.
                    shell.on_detections_sample(r);
                    while let Some(Some(r)) = det_stream.next().now_or_never() {
                        shell.on_detections_sample(r);
                    }
                }
                // One backlogged update per turn, so that services, ticks and odometry get
                // theirs; all odometry that has arrived goes in first.
                _ = std::future::ready(()), if shell.core.backlog() > 0 => {
                    // The detections stream is polled here as well: while this branch is
                    // ready, the select above may not get to it for many turns, and what
                    // the reader holds beyond its history depth would be overwritten.
                    while let Some(Some(r)) = det_stream.next().now_or_never() {
                        shell.on_detections_sample(r);
                    }
                    while let Some(Some(r)) = odom_stream.next().now_or_never() {
                        shell.on_odometry_sample(r);
                    }
                    shell.apply_backlogged();
                }
                Some(r) = initialpose_stream.next() => {
                    if !shell.active {
                        shell.core.counters.ignored_while_inactive += 1;
                        continue;
                    }
                    match r {
                        Ok((msg, _)) => {
                            let result = shell.core.set_pose(&msg);
                            services::log(&initialpose_topic, &result, &shell.rosout);
                        }
                        Err(e) => shell.core.on_undecodable(&initialpose_topic, format!("{e:?}")),
                    }
                    shell.after_input();
                }
                Some(r) = tf_static_stream.next() => {
                    match r {
                        Ok((msg, _)) => shell.core.on_tf(&msg, true),
                        Err(e) => shell.core.on_undecodable(topics::TF_STATIC, format!("{e:?}")),
                    }
                    shell.after_input();
                }
                Some(r) = tf_stream.next() => {
                    if !shell.active {
                        shell.core.counters.ignored_while_inactive += 1;
                        continue;
                    }
                    match r {
                        Ok((msg, _)) => shell.core.on_tf(&msg, false),
                        Err(e) => shell.core.on_undecodable(topics::TF, format!("{e:?}")),
                    }
                    shell.after_input();
                }
                Some(request) = requests.next() => {
                    services.serve(request, &mut shell.core, &shell.rosout);
                    shell.after_input();
                }
                Some(request) = managed_requests.next() => {
                    let Some(m) = &managed else { continue };
                    let now_ns = u64::try_from(shell.clock.now().to_nanos()).unwrap_or(0);
                    let log = m.serve(request, &mut lifecycle, now_ns, |t| {
                        on_transition(&mut shell, t, || Ok(runtime_params.settings().clone()))
                    });
                    for line in log {
                        match line {
                            Ok(m) => shell.rosout.info(&m),
                            Err(m) => shell.rosout.warn(&m),
                        }
                    }
                    shell.lifecycle = Some(lifecycle.state().label());
                    if lifecycle.state() == State::Finalized {
                        break;
                    }
                    shell.after_input();
                }
                Some(request) = param_requests.next() => {
                    match param_services.serve(request, &node, &mut runtime_params) {
                        Ok(taken) => {
                            for (name, value) in taken {
                                shell.rosout.info(&format!("parameter {name} set to {value:?}"));
                            }
                        }
                        Err(e) => shell.rosout.warn(&e),
                    }
                    if let Some(s) = runtime_params.take_changed() {
                        shell.apply_settings(s);
                    }
                }
                _ = tick.tick() => {
                    let now = shell.now_s();
                    if shell.active {
                        shell.core.on_tick(now);
                    }
                    shell.after_input();
                    shell.diagnostics();
                    shell.publish_status();
                }
            }
        }
    }

    // Final publication: the latched outputs end with the final estimate (a managed node
    // that was not active publishes nothing; its shutdown transition did this from active).
    shell.publish(true);
    shell.report_progress();
    let c = &shell.core;
    let pending = c.queue.pending();
    shell.rosout.info(&format!(
        "{fqn} shutting down: {} landmarks, pose {:?}; {}{}",
        c.filter.landmark_count(),
        c.filter.pose(),
        c.counters.summary_line(),
        if pending > 0 {
            format!("; {pending} detection messages still waited for odometry")
        } else {
            String::new()
        }
    ));
    let summary_core = shell.core;
    let summary = SlamNodeSummary {
        node: fqn,
        topics,
        last_odometry_ns: summary_core.queue.last_odometry().map(|o| o.stamp_ns),
        applied_ns: summary_core.queue.applied_ns(),
        pending_at_shutdown: pending,
        counters: summary_core.counters,
        publish_failures: shell.publish_failures.get(),
        rejected_by_filter: summary_core.rejected_by_filter,
        filter: summary_core.filter,
        settings,
        clean_shutdown: false,
    };
    if let Some(task) = clock_task {
        task.abort();
    }
    if let Some(r) = shell.recorder.take() {
        if let Err(e) = r.finish() {
            shell
                .rosout
                .warn(&format!("record_bag: closing the bag failed: {e}"));
        }
    }
    drop(shell.out);
    drop(shell.rosout);
    drop((odom_sub, det_sub, initialpose_sub, services, tf_subs));
    let clean = ros_runtime::shutdown::close_node(node, spinner, Duration::from_secs(2)).await;
    Ok(SlamNodeSummary {
        clean_shutdown: clean,
        ..summary
    })
}
