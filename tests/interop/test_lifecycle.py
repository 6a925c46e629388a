"""slam_node as a managed (lifecycle) node, driven from rclpy through the lifecycle_msgs
services: configure → activate → deactivate → cleanup → shutdown, with get_state after
each, the ~/transition_event steps, and the outputs gated: nothing on slam/pose, slam/state
or /tf while it is not active (the inputs fed meanwhile are counted on /diagnostics),
the estimate flowing while it is active."""
import random

from conftest import qos_reliable, wait_until
from feeder import T0_NS, Feed, World, odom_msg, scan_msg
from geometry import stamp_ns
from test_feed import START, STEPS, handshake, odom_pose, start_slam

NODE = "/slam_node"


_clients = {}


def call(peer, srv_type, name, request=None, timeout=15.0):
    """One call; the client is kept for the next (a new one waits for discovery again)."""
    client = _clients.get((id(peer), name))
    if client is None:
        client = _clients[(id(peer), name)] = peer.node.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=timeout), f"no service {name}"
    future = client.call_async(request if request is not None else srv_type.Request())
    wait_until(future.done, timeout, f"the response of {name}")
    return future.result()


def get_state(peer):
    from lifecycle_msgs.srv import GetState

    s = call(peer, GetState, f"{NODE}/get_state").current_state
    return s.id, s.label


def change_state(peer, transition_id=0, label=""):
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState

    req = ChangeState.Request(transition=Transition(id=transition_id, label=label))
    return call(peer, ChangeState, f"{NODE}/change_state", req).success


def available(peer):
    from lifecycle_msgs.srv import GetAvailableTransitions

    r = call(peer, GetAvailableTransitions, f"{NODE}/get_available_transitions")
    return [(d.transition.id, d.transition.label, d.goal_state.label)
            for d in r.available_transitions]


class Outputs:
    """How many messages slam_node has published on each gated output so far."""

    def __init__(self, feed):
        self.feed = feed

    def counts(self):
        map_odom = sum(1 for m in self.feed.tf.msgs for ts in m.transforms
                       if (ts.header.frame_id, ts.child_frame_id) == ("map", "odom"))
        return len(self.feed.pose), len(self.feed.state), map_odom


def inputs_status(diag):
    """The newest `/slam_node: inputs` status as a dict of its values, and its message."""
    for array in reversed(diag.msgs):
        for s in array.status:
            if s.name == "slam_node: inputs":
                return {kv.key: kv.value for kv in s.values}, s.message
    return None, ""


def wait_ignored(diag, state, at_least, launcher):
    """Waits until /diagnostics reports the lifecycle `state` and at least `at_least` inputs
    ignored while not active: the node has received (and dropped) what was fed."""
    def ok():
        values, _ = inputs_status(diag)
        return values and values.get("lifecycle state") == state and int(
            values["input messages ignored while not active"]) >= at_least

    wait_until(ok, 20, f"/diagnostics: {at_least} inputs ignored while {state}",
               check=launcher.assert_alive, on_timeout=lambda: repr(inputs_status(diag)))
    return int(inputs_status(diag)[0]["input messages ignored while not active"])


def feed_some(feed, world, t0_ns, n):
    """n odometry messages and a scan from t0_ns on (10 Hz); returns the messages sent."""
    dt_ns = round(world.dt_s * 1e9)
    rng = random.Random(3)
    for k in range(n):
        t = t0_ns + k * dt_ns
        pose = world.pose_at((t - T0_NS) / 1e9)
        feed.publish("odom", odom_msg(t, odom_pose(pose), world.v_mps, world.omega_radps))
    pose = world.pose_at((t0_ns - T0_NS) / 1e9)
    feed.publish("scan", scan_msg(t0_ns, world.scan(pose, rng), world))
    return n + 1


def test_lifecycle_from_rclpy(peer, launcher):
    from diagnostic_msgs.msg import DiagnosticArray
    from lifecycle_msgs.msg import State, Transition, TransitionEvent
    from lifecycle_msgs.srv import GetAvailableStates, GetAvailableTransitions

    world = World(start=START)
    slam = start_slam(launcher, "managed:=true", "input_reliability:=reliable",
                      "diagnostics_rate_hz:=5.0", "map_publish_rate_hz:=0")
    feed = Feed(peer)
    events = peer.record(TransitionEvent, f"{NODE}/transition_event", qos_reliable(10))
    diag = peer.record(DiagnosticArray, "/diagnostics", qos_reliable(10))
    out = Outputs(feed)
    feed.wait_matched(launcher)
    wait_until(lambda: peer.node.count_publishers(f"{NODE}/transition_event") > 0, 15,
               "the ~/transition_event publisher")

    assert get_state(peer) == (State.PRIMARY_STATE_UNCONFIGURED, "unconfigured")
    assert available(peer) == [(1, "configure", "configuring"), (5, "shutdown", "shuttingdown")]
    states = call(peer, GetAvailableStates, f"{NODE}/get_available_states").available_states
    assert {s.label for s in states} >= {"unconfigured", "inactive", "active", "finalized"}
    graph = call(peer, GetAvailableTransitions,
                 f"{NODE}/get_transition_graph").available_transitions
    assert (10, "configuring", "inactive") in [
        (d.transition.id, d.start_state.label, d.goal_state.label) for d in graph]

    # Invalid transitions are refused; the state stays.
    assert not change_state(peer, Transition.TRANSITION_ACTIVATE)
    assert not change_state(peer, label="no_such_transition")
    assert get_state(peer)[1] == "unconfigured"

    # Unconfigured: inputs are dropped (counted), nothing goes out.
    import time
    time.sleep(1.0)  # slam_node's side of the match (see test_feed.handshake)
    sent = feed_some(feed, world, T0_NS, 5)
    ignored = wait_ignored(diag, "unconfigured", sent, launcher)
    assert out.counts() == (0, 0, 0)

    assert change_state(peer, Transition.TRANSITION_CONFIGURE)
    assert get_state(peer) == (State.PRIMARY_STATE_INACTIVE, "inactive")
    wait_until(lambda: len(events) >= 2, 10, "the configure transition events")
    steps = [(e.transition.id, e.transition.label, e.start_state.label, e.goal_state.label)
             for e in events.msgs]
    assert steps == [(1, "configure", "unconfigured", "configuring"),
                     (10, "transition_success", "configuring", "inactive")], steps
    assert available(peer) == [(2, "cleanup", "cleaningup"), (3, "activate", "activating"),
                               (6, "shutdown", "shuttingdown")]

    # Inactive: the same.
    ignored = wait_ignored(diag, "inactive", ignored + feed_some(feed, world, T0_NS, 5),
                           launcher)
    assert out.counts() == (0, 0, 0), "slam_node published while inactive"
    _, message = inputs_status(diag)
    assert "inactive" in message and "nothing published" in message, message

    # Active: the estimate flows.
    assert change_state(peer, label="activate")
    assert get_state(peer)[1] == "active"
    handshake(feed, launcher, world)
    evs = world.events(STEPS // 4)
    for ev in evs[1:]:
        if ev[0] == "odom":
            _, t, pose, v, w = ev
            feed.publish("odom", odom_msg(t, odom_pose(pose), v, w))
        else:
            feed.publish("scan", scan_msg(ev[1], ev[2], world))
    final = evs[-1][1]
    wait_until(lambda: any(stamp_ns(m.header.stamp) == final for m in feed.pose.msgs), 30,
               "slam/pose at the final stamp", check=launcher.assert_alive)
    wait_until(lambda: out.counts()[2] > 0 and len(feed.state) > 0, 15,
               "map → odom on /tf and slam/state", check=launcher.assert_alive)

    # Deactivated: outputs stop although inputs keep coming (counted).
    assert change_state(peer, Transition.TRANSITION_DEACTIVATE)
    assert get_state(peer)[1] == "inactive"
    before = out.counts()
    dt_ns = round(world.dt_s * 1e9)
    ignored = wait_ignored(diag, "inactive",
                           ignored + feed_some(feed, world, final + dt_ns, 10), launcher)
    assert out.counts() == before, "slam_node published while inactive"

    assert change_state(peer, Transition.TRANSITION_CLEANUP)
    assert get_state(peer)[1] == "unconfigured"
    n_events = len(events)
    assert change_state(peer, label="shutdown")
    wait_until(lambda: not slam.alive(), 15, "slam_node to exit after shutdown")
    assert slam.proc.returncode == 0, slam.describe()
    wait_until(lambda: len(events) >= n_events + 2, 10, "the shutdown transition events")
    steps = [(e.transition.id, e.start_state.label, e.goal_state.label) for e in events.msgs]
    assert steps == [
        (1, "unconfigured", "configuring"), (10, "configuring", "inactive"),
        (3, "inactive", "activating"), (30, "activating", "active"),
        (4, "active", "deactivating"), (40, "deactivating", "inactive"),
        (2, "inactive", "cleaningup"), (20, "cleaningup", "unconfigured"),
        (5, "unconfigured", "shuttingdown"), (50, "shuttingdown", "finalized"),
    ], steps
    assert out.counts() == before, "slam_node published after deactivate"
