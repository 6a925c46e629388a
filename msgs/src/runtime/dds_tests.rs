//! Tests that open DDS sockets. They only run when `EKF_SLAM_NETNS=1` is set, which `.ci/run`
//! does inside a private network namespace:
//!
//! ```text
//! unshare -n bash -c 'ip link set lo up; EKF_SLAM_NETNS=1 cargo test -p ekf_slam_msgs --offline'
//! ```
//!
//! Without the variable they print a note and pass without touching the network. With it,
//! they refuse (panic) if any interface other than `lo` is visible, and all contexts are
//! localhost-only anyway.

use std::time::Duration;

use futures::StreamExt;
use ros2_client::{NodeName, NodeOptions};
use serde::{Deserialize, Serialize};

use super::clock::{spawn_clock_follower, ClockPublisher, RosClock};
use super::pubsub::{
    create_publisher, create_subscription, wait_for_publisher, wait_for_subscriber,
};
use super::shutdown::close_node;
use super::{make_context, qos, ContextSettings, RosArgs};
use crate::builtin_interfaces::Time;
use crate::runtime::dds_tests_allowed as dds_allowed;

/// `std_msgs/msg/String`, defined here only for the tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct StdString {
    data: String,
}
impl ros2_client::Message for StdString {}
impl crate::RosMessage for StdString {
    const PACKAGE: &'static str = "std_msgs";
    const NAME: &'static str = "String";
}

fn msgs_time(t: ros2_client::ROSTime) -> Time {
    t.into()
}

const WAIT: Duration = Duration::from_secs(20);

fn node_options() -> NodeOptions {
    NodeOptions::new().enable_rosout(false)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn same_domain_contexts_round_trip() {
    if !dds_allowed("same_domain_contexts_round_trip") {
        return;
    }
    let settings = ContextSettings::localhost(61);
    let ctx_a = make_context(&settings).unwrap();
    let ctx_b = make_context(&settings).unwrap();
    assert_eq!(ctx_a.domain_id(), 61);
    let args = RosArgs::parse(["--ros-args", "-r", "chatter:=chat"]).unwrap();

    let mut talker = ctx_a
        .new_node(NodeName::new("/test", "talker").unwrap(), node_options())
        .unwrap();
    let talker_spin = tokio::spawn(talker.spinner().unwrap().spin());
    let mut listener = ctx_b
        .new_node(NodeName::new("/test", "listener").unwrap(), node_options())
        .unwrap();
    let listener_spin = tokio::spawn(listener.spinner().unwrap().spin());

    let (publisher, topic) =
        create_publisher::<StdString>(&mut talker, &args, "chatter", &qos::sensor_reliable(50))
            .unwrap();
    assert_eq!(topic, "/test/chat");
    let (subscription, sub_topic) = create_subscription::<StdString>(
        &mut listener,
        &args,
        "chatter",
        &qos::sensor_reliable(50),
    )
    .unwrap();
    assert_eq!(sub_topic, topic);

    wait_for_subscriber(&talker, &publisher, &topic, WAIT)
        .await
        .unwrap();
    wait_for_publisher(&listener, &subscription, &topic, WAIT)
        .await
        .unwrap();
    for i in 0..5 {
        publisher
            .async_publish(StdString {
                data: format!("hello {i}"),
            })
            .await
            .unwrap();
    }
    {
        let stream = subscription.async_stream();
        futures::pin_mut!(stream);
        for i in 0..5 {
            let (msg, _info) = tokio::time::timeout(WAIT, stream.next())
                .await
                .expect("message not received in time")
                .expect("stream ended")
                .expect("read error");
            assert_eq!(msg.data, format!("hello {i}"));
        }
    }

    drop(publisher);
    drop(subscription);
    assert!(close_node(talker, talker_spin, Duration::from_secs(5)).await);
    assert!(close_node(listener, listener_spin, Duration::from_secs(5)).await);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn different_domains_do_not_cross_talk() {
    if !dds_allowed("different_domains_do_not_cross_talk") {
        return;
    }
    let ctx_pub = make_context(&ContextSettings::localhost(62)).unwrap();
    let ctx_same = make_context(&ContextSettings::localhost(62)).unwrap();
    let ctx_other = make_context(&ContextSettings::localhost(63)).unwrap();
    let args = RosArgs::default();

    let mut talker = ctx_pub
        .new_node(NodeName::new("/", "talker").unwrap(), node_options())
        .unwrap();
    let talker_spin = tokio::spawn(talker.spinner().unwrap().spin());
    let mut same = ctx_same
        .new_node(NodeName::new("/", "same_domain").unwrap(), node_options())
        .unwrap();
    let same_spin = tokio::spawn(same.spinner().unwrap().spin());
    let mut other = ctx_other
        .new_node(NodeName::new("/", "other_domain").unwrap(), node_options())
        .unwrap();
    let other_spin = tokio::spawn(other.spinner().unwrap().spin());

    // Latched, so a subscriber that ever matched would certainly get the sample.
    let (publisher, topic) =
        create_publisher::<StdString>(&mut talker, &args, "isolation", &qos::latched()).unwrap();
    let (same_sub, _) =
        create_subscription::<StdString>(&mut same, &args, "isolation", &qos::latched()).unwrap();
    let (other_sub, _) =
        create_subscription::<StdString>(&mut other, &args, "isolation", &qos::latched()).unwrap();
    publisher
        .publish(StdString {
            data: "domain 62 only".into(),
        })
        .unwrap();

    // Positive control: discovery works at all.
    {
        let same_stream = same_sub.async_stream();
        futures::pin_mut!(same_stream);
        let (msg, _) = tokio::time::timeout(WAIT, same_stream.next())
            .await
            .expect("same-domain subscriber got nothing")
            .unwrap()
            .unwrap();
        assert_eq!(msg.data, "domain 62 only");
    }

    // The other domain sees neither the publisher nor the sample.
    let e = wait_for_publisher(&other, &other_sub, &topic, Duration::from_secs(3))
        .await
        .unwrap_err();
    assert!(e.to_string().contains("timed out"), "{e}");
    assert!(other_sub.take().unwrap().is_none());
    assert_eq!(other.publisher_count(&topic), 0);

    drop(publisher);
    drop(same_sub);
    drop(other_sub);
    close_node(talker, talker_spin, Duration::from_secs(5)).await;
    close_node(same, same_spin, Duration::from_secs(5)).await;
    close_node(other, other_spin, Duration::from_secs(5)).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn clock_round_trip_and_rosout() {
    if !dds_allowed("clock_round_trip_and_rosout") {
        return;
    }
    let ctx = make_context(&ContextSettings::localhost(64)).unwrap();
    let ctx_sim = make_context(&ContextSettings::localhost(64)).unwrap();
    let mut sim = ctx_sim
        .new_node(NodeName::new("/", "sim").unwrap(), node_options())
        .unwrap();
    let sim_spin = tokio::spawn(sim.spinner().unwrap().spin());
    let mut params = super::Params::new();
    let origin = super::ParamOrigin::CommandLine;
    params
        .set("filter.gate", 9.5.into(), origin.clone())
        .unwrap();
    params.set("use_sim_time", true.into(), origin).unwrap();
    let options = params.declare_on(NodeOptions::new());
    let clock = RosClock::from_params(&mut params).unwrap();
    let identity = super::NodeIdentity::new("slam", "/").unwrap();
    let mut node = super::context::create_node(&ctx, &identity, options).unwrap();
    assert_eq!(
        node.get_parameter("filter.gate"),
        Some(ros2_client::ParameterValue::Double(9.5))
    );
    let e = node
        .set_parameter("filter.gate", ros2_client::ParameterValue::Double(1.0))
        .unwrap_err();
    assert!(e.contains("read-only"), "{e}");
    let node_spin = tokio::spawn(node.spinner().unwrap().spin());

    assert!(clock.uses_sim_time());
    let follower = spawn_clock_follower(&mut node, &clock).unwrap().unwrap();
    assert!(spawn_clock_follower(&mut node, &RosClock::system())
        .unwrap()
        .is_none());
    let clock_pub = ClockPublisher::new(&mut sim).unwrap();
    wait_for_subscriber(&sim, clock_pub.publisher(), "/clock", WAIT)
        .await
        .unwrap();
    // Best effort: keep publishing until the follower has seen it.
    let target = Time {
        sec: 100,
        nanosec: 250,
    };
    let deadline = tokio::time::Instant::now() + WAIT;
    while clock.last_sim_time() != Some(target) {
        assert!(tokio::time::Instant::now() < deadline, "no /clock received");
        clock_pub.publish(target).unwrap();
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert_eq!(clock.now(), target);
    // ros2-client's spinner reads `/clock` as builtin_interfaces/Time; same bytes, matched by
    // topic name, so its (otherwise unused) simulated time follows too. `use_sim_time` was
    // declared true through `declare_on`.
    assert_eq!(
        node.get_parameter("use_sim_time"),
        Some(ros2_client::ParameterValue::Boolean(true))
    );
    let deadline = tokio::time::Instant::now() + WAIT;
    while msgs_time(node.time_now()) != target {
        assert!(
            tokio::time::Instant::now() < deadline,
            "spinner never saw /clock"
        );
        clock_pub.publish(target).unwrap();
        tokio::time::sleep(Duration::from_millis(50)).await;
    }

    assert_eq!(super::pubsub::node_identity(&node), identity);
    let rosout = super::Rosout::new(&node, &identity, None);
    rosout.info("runtime test: rosout works");
    let limiter = super::RateLimitedLog::per_second();
    assert!(limiter.warn_rosout(&rosout, "k", || "first".into()));
    assert!(!limiter.warn_rosout(&rosout, "k", || "second".into()));

    follower.abort();
    drop(clock_pub);
    close_node(node, node_spin, Duration::from_secs(5)).await;
    close_node(sim, sim_spin, Duration::from_secs(5)).await;
}
