//! QoS presets, matching what rclcpp / rclpy / tf2_ros use for the same topics.
//!
//! Reliable publishers use ros2-client's default full-window behaviour
//! ([`WhenFull::DEFAULT`]: wait up to 100 ms for acknowledgements, then fail with
//! `WouldBlock`), so a stalled subscriber cannot block a node forever.
//!
//! Volatile topics lose whatever is published before a subscriber has matched: publish only
//! after [`crate::pubsub::wait_for_subscriber`], or use a transient-local preset
//! ([`latched`], [`tf_static`]) for state that late joiners must see.

use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::QosProfile;

/// Keep last `depth` with these policies, everything else ros2-client's publisher default:
/// the base of every preset here, and the profile of a replayed topic (whose recorded QoS
/// names the policies).
pub fn keep_last(reliability: Reliability, durability: Durability, depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability(reliability)
        .durability(durability)
        .history(History::KeepLast { depth })
}

/// Reliable with ros2-client's default full-window behaviour (see the module documentation).
pub const RELIABLE: Reliability = Reliability::Reliable {
    when_full: WhenFull::DEFAULT,
};

/// `rmw_qos_profile_default`: reliable, volatile, keep last 10 (what `rclcpp::QoS(10)` or a
/// plain depth of 10 in rclpy's `create_publisher`/`create_subscription` give).
pub fn default_qos() -> QosProfile {
    keep_last(RELIABLE, Durability::Volatile, 10)
}

/// Reliable, volatile, keep last `depth`: for odometry/scans that the estimator must not
/// miss. Choose `depth` larger than the number of messages that can pile up while the
/// consumer is busy (e.g. rate × worst processing stall); 100 is ample at 10–50 Hz.
pub fn sensor_reliable(depth: usize) -> QosProfile {
    keep_last(RELIABLE, Durability::Volatile, depth.max(1))
}

/// A sensor input: volatile, keep last `depth`, best effort or reliable.
///
/// A best-effort subscription matches best-effort publishers (`SensorDataQoS` drivers, a
/// bag of one replayed) and reliable ones alike, at the price of whatever the network
/// drops; a reliable one matches reliable publishers only, and loses nothing they deliver.
pub fn sensor_input(reliable: bool, depth: usize) -> QosProfile {
    let reliability = if reliable {
        RELIABLE
    } else {
        Reliability::BestEffort
    };
    keep_last(reliability, Durability::Volatile, depth.max(1))
}

/// "Latched": reliable, transient local, keep last 1 — late subscribers get the last sample
/// (map, configuration, final reports). Subscribers must also be transient local to get it.
pub fn latched() -> QosProfile {
    transient_local(1)
}

/// Reliable, transient local, keep last `depth`.
pub fn transient_local(depth: usize) -> QosProfile {
    keep_last(RELIABLE, Durability::TransientLocal, depth.max(1))
}

/// `/clock`: best effort, volatile, keep last 1.
///
/// rclcpp's `ClockQoS` is `rmw_qos_profile_sensor_data` (best effort, volatile) with depth 1
/// (rclcpp/src/rclcpp/qos.cpp, `ClockQoS::ClockQoS`), and rclpy's `TimeSource` subscribes
/// `/clock` with `QoSProfile(depth=1, reliability=BEST_EFFORT)` (rclpy/rclpy/time_source.py,
/// `_subscribe_to_clock_topic`). A best-effort subscriber also matches reliable publishers
/// (e.g. Gazebo bridges), so this is the right subscriber profile everywhere, and using it for
/// our own publisher keeps every ROS 2 `/clock` subscriber compatible.
pub fn clock() -> QosProfile {
    keep_last(Reliability::BestEffort, Durability::Volatile, 1)
}

/// `/tf`: reliable, volatile, keep last 100 — tf2_ros `DynamicBroadcasterQoS` /
/// `DynamicListenerQoS` are `rclcpp::QoS(100)` (tf2_ros/include/tf2_ros/qos.hpp).
pub fn tf() -> QosProfile {
    keep_last(RELIABLE, Durability::Volatile, 100)
}

/// `/tf` subscriber: best effort, volatile, keep last 100 — tf2_ros listens reliably, but a
/// reliable reader makes every `/tf` broadcaster keep each sample until it is acknowledged,
/// and a broadcaster writing faster than the acknowledgements arrive (a log replayed as
/// fast as the estimators go; several broadcasters on one machine) blocks in `write`. A
/// transform listener loses nothing it needs by missing a sample, since lookups
/// interpolate, and a best-effort reader matches reliable and best-effort broadcasters
/// alike.
pub fn tf_listener() -> QosProfile {
    keep_last(Reliability::BestEffort, Durability::Volatile, 100)
}

/// `/tf_static` publisher: reliable, transient local, keep last 1 — tf2_ros
/// `StaticBroadcasterQoS` is `rclcpp::QoS(1).transient_local()`. The broadcaster must put
/// all static transforms into one `TFMessage`, since only the last one is kept.
pub fn tf_static() -> QosProfile {
    transient_local(1)
}

/// `/tf_static` subscriber: reliable, transient local, keep last 100 — tf2_ros
/// `StaticListenerQoS` is `rclcpp::QoS(100).transient_local()`.
pub fn tf_static_listener() -> QosProfile {
    transient_local(100)
}

/// `/diagnostics`: reliable, volatile, keep last 1 — diagnostic_updater's `Updater`
/// publishes with `create_publisher<DiagnosticArray>(…, "/diagnostics", 1)`
/// (diagnostic_updater/include/diagnostic_updater/diagnostic_updater.hpp): the default
/// policies with depth 1.
pub fn diagnostics() -> QosProfile {
    keep_last(RELIABLE, Durability::Volatile, 1)
}

pub mod compat;

#[cfg(test)]
mod tests;
