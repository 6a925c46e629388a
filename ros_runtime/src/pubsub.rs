//! Creating publishers, subscriptions and service servers with ROS 2 name resolution, and
//! waiting for matches.
//!
//! With reliable + volatile QoS, samples published before the subscriber has matched are
//! simply not delivered. Publishers of one-shot or start-up data should either use a
//! transient-local preset ([`crate::qos::latched`]) or wait with
//! [`wait_for_subscriber`] before the first publish.
//!
//! The waits use ros2-client's match tracking, which is maintained by the node's `Spinner`:
//! spawn `node.spinner()?.spin()` right after creating the node (ros2-client issue #58), or
//! the waits fail with [`RuntimeError::NoSpinner`].

use std::time::Duration;

use ros2_client::{Node, Publisher, QosProfile, Server, ServiceMapping, Subscription};
use serde::{de::DeserializeOwned, Serialize};

use crate::names::{to_ros2_name, NodeIdentity};
use crate::ros_args::RosArgs;
use crate::RuntimeError;
use msgs::{RosMessage, RosService};

/// How often a wait re-checks the match state even without a discovery event (ros2-client
/// delivers discovery events through a small bounded channel that can drop events).
const RECHECK: Duration = Duration::from_millis(200);

/// The identity (name + namespace) of an existing ros2-client node.
pub fn node_identity(node: &Node) -> NodeIdentity {
    let fqn = node.fully_qualified_name();
    let name = fqn.rsplit('/').next().unwrap_or_default().to_owned();
    NodeIdentity {
        name,
        namespace: node.namespace().to_owned(),
    }
}

fn create_error(what: String) -> impl FnOnce(ros2_client::CreateError) -> RuntimeError {
    move |source| RuntimeError::Create { what, source }
}

/// Creates a publisher of `M` on the already absolute topic `topic`.
pub fn create_publisher_absolute<M: RosMessage + Serialize>(
    node: &mut Node,
    topic: &str,
    qos: &QosProfile,
) -> Result<Publisher<M>, RuntimeError> {
    let name = to_ros2_name(topic)?;
    let t = msgs::create_topic::<M>(node, &name, qos).map_err(create_error(format!(
        "creating topic {topic} ({})",
        M::ros_type_name()
    )))?;
    node.create_publisher(&t, None)
        .map_err(create_error(format!("creating the publisher on {topic}")))
}

/// Creates a subscription to `M` on the already absolute topic `topic`.
pub fn create_subscription_absolute<M: RosMessage + DeserializeOwned + 'static>(
    node: &mut Node,
    topic: &str,
    qos: &QosProfile,
) -> Result<Subscription<M>, RuntimeError> {
    let name = to_ros2_name(topic)?;
    let t = msgs::create_topic::<M>(node, &name, qos).map_err(create_error(format!(
        "creating topic {topic} ({})",
        M::ros_type_name()
    )))?;
    node.create_subscription(&t, None)
        .map_err(create_error(format!(
            "creating the subscription to {topic}"
        )))
}

/// Resolves `topic` for `node` (namespace, `~`, remaps from `args`) and creates a publisher.
/// Returns the resolved name too, for logs and waits.
pub fn create_publisher<M: RosMessage + Serialize>(
    node: &mut Node,
    args: &RosArgs,
    topic: &str,
    qos: &QosProfile,
) -> Result<(Publisher<M>, String), RuntimeError> {
    let resolved = args.resolve_topic(&node_identity(node), topic)?;
    let p = create_publisher_absolute(node, &resolved, qos)?;
    Ok((p, resolved))
}

/// Resolves `topic` for `node` (namespace, `~`, remaps from `args`) and subscribes to it.
/// Returns the resolved name too.
pub fn create_subscription<M: RosMessage + DeserializeOwned + 'static>(
    node: &mut Node,
    args: &RosArgs,
    topic: &str,
    qos: &QosProfile,
) -> Result<(Subscription<M>, String), RuntimeError> {
    let resolved = args.resolve_topic(&node_identity(node), topic)?;
    let s = create_subscription_absolute(node, &resolved, qos)?;
    Ok((s, resolved))
}

/// The server of the service type `S`.
pub type ServerOf<S> = Server<<S as RosService>::Request, <S as RosService>::Response>;

/// Resolves the service name `service` for `node` (namespace, `~`, remaps from `args`) and
/// creates its server, with the request-reply mapping rmw_fastrtps and rmw_connextdds use
/// ("enhanced") and `rmw_qos_profile_services_default` (reliable, volatile, keep last 10).
/// Returns the resolved name too.
pub fn create_server<S: RosService>(
    node: &mut Node,
    args: &RosArgs,
    service: &str,
) -> Result<(ServerOf<S>, String), RuntimeError> {
    let resolved = args.resolve_topic(&node_identity(node), service)?;
    let name = to_ros2_name(&resolved)?;
    let qos = crate::qos::default_qos();
    let server = node
        .create_server(
            ServiceMapping::Enhanced,
            &name,
            &S::type_name(),
            qos.clone(),
            qos,
        )
        .map_err(create_error(format!(
            "creating the service {resolved} ({})",
            S::ros_type_name()
        )))?;
    Ok((server, resolved))
}

async fn wait_matched<F, Fut>(
    node: &Node,
    what: String,
    timeout: Duration,
    mut wait: F,
) -> Result<(), RuntimeError>
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = ()>,
{
    if !node.have_spinner() {
        return Err(RuntimeError::NoSpinner { what });
    }
    let deadline = tokio::time::Instant::now() + timeout;
    loop {
        let now = tokio::time::Instant::now();
        if now >= deadline {
            return Err(RuntimeError::Timeout { what, timeout });
        }
        let slice = RECHECK.min(deadline - now);
        if tokio::time::timeout(slice, wait()).await.is_ok() {
            return Ok(());
        }
    }
}

/// Waits until `publisher` (created by `node`) has matched at least one subscription.
/// `topic` is only used in the error message.
pub async fn wait_for_subscriber<M: Serialize>(
    node: &Node,
    publisher: &Publisher<M>,
    topic: &str,
    timeout: Duration,
) -> Result<(), RuntimeError> {
    wait_matched(node, format!("a subscriber on {topic}"), timeout, || {
        publisher.wait_for_subscription(node)
    })
    .await
}

/// Waits until `subscription` (created by `node`) has matched at least one publisher.
/// `topic` is only used in the error message.
pub async fn wait_for_publisher<M: 'static>(
    node: &Node,
    subscription: &Subscription<M>,
    topic: &str,
    timeout: Duration,
) -> Result<(), RuntimeError> {
    wait_matched(node, format!("a publisher on {topic}"), timeout, || {
        subscription.wait_for_publisher(node)
    })
    .await
}
