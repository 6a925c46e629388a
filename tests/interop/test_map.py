"""slam_node's ~/save_map and ~/load_map (ekf_slam_msgs/srv/SaveMap, LoadMap) from rclpy:
a map saved by one slam_node and loaded by a fresh one gives the same landmarks, means and
landmark covariance on slam/state, bit for bit; a file that does not exist is refused with
the reason and the node keeps running."""
from conftest import qos_reliable, wait_until
from feeder import T0_NS, World
from geometry import stamp_ns
from test_feed import START, check_pose, final_msgs, run_feed, start_slam


def call(peer, srv, name, filename, timeout=15.0):
    client = peer.node.create_client(srv, name)
    try:
        assert client.wait_for_service(timeout_sec=timeout), f"no service {name}"
        future = client.call_async(srv.Request(filename=str(filename)))
        wait_until(future.done, timeout, f"the response of {name}")
        return future.result()
    finally:
        peer.node.destroy_client(client)


def landmark_block(state):
    """Landmark IDs, landmark means and the landmark-landmark covariance block of a full
    layout slam/state."""
    n = 3 + 2 * len(state.landmark_ids)
    assert len(state.covariance) == n * n, "full covariance layout expected"
    cov = [state.covariance[i * n + j] for i in range(3, n) for j in range(3, n)]
    return list(state.landmark_ids), list(state.mean[3:]), cov


def test_save_then_load_in_a_fresh_node(peer, launcher, tmp_path):
    from ekf_slam_msgs.msg import SlamState
    from ekf_slam_msgs.srv import LoadMap, SaveMap

    world = World(start=START)
    first = start_slam(launcher)
    feed, final = run_feed(peer, launcher, world)
    state = final_msgs(feed, final)[0]
    saved = landmark_block(state)
    assert len(saved[0]) > 0
    path = tmp_path / "map.yaml"
    r = call(peer, SaveMap, "/slam_node/save_map", path)
    assert r.success and f"saved {len(saved[0])} landmarks" in r.message, r.message
    text = path.read_text()
    assert "format: ekf_slam_map" in text and "version: 1" in text
    assert first.stop() == 0
    launcher.procs.remove(first)  # stopped on purpose: not a death for assert_alive

    # In another namespace: rclpy's graph may still list the first node's services.
    second = start_slam(launcher, ns="/fresh")
    states = peer.record(SlamState, "/fresh/slam/state", qos_reliable(1000))
    r = call(peer, LoadMap, "/fresh/slam_node/load_map", tmp_path / "no_such.yaml")
    assert not r.success and "cannot read" in r.message and "no_such.yaml" in r.message, \
        r.message
    r = call(peer, SaveMap, "/fresh/slam_node/save_map", tmp_path / "no_dir" / "x.yaml")
    assert not r.success and "cannot write" in r.message, r.message
    assert second.alive()

    r = call(peer, LoadMap, "/fresh/slam_node/load_map", path)
    assert r.success and f"loaded {len(saved[0])} landmarks" in r.message, r.message
    wait_until(lambda: any(len(m.landmark_ids) == len(saved[0]) for m in states.msgs), 15,
               "slam/state with the loaded map", check=launcher.assert_alive)
    loaded = [m for m in states.msgs if len(m.landmark_ids) == len(saved[0])][-1]
    ids, mean, cov = landmark_block(loaded)
    assert ids == saved[0]
    assert mean == saved[1]
    assert cov == saved[2]
    assert second.alive()

    # Localization only in the saved map: the same data fed to a third node, which loads the
    # map first, moves the robot along and never moves, adds or removes a landmark.
    third = start_slam(launcher, "localization_only:=true", ns="/loc")
    r = call(peer, LoadMap, "/loc/slam_node/load_map", path)
    assert r.success, r.message
    # (The map is in place once the service has answered.)
    feed, final = run_feed(peer, launcher, World(start=START), ns="/loc")
    _, pose = final_msgs(feed, final)
    # The newest state of the data (the one sent at the load is stamped with the clock).
    state = max((m for m in feed.state.msgs if stamp_ns(m.header.stamp) <= final),
                key=lambda m: stamp_ns(m.header.stamp))
    assert stamp_ns(state.header.stamp) > T0_NS, "a state of the localization run"
    ids, mean, cov = landmark_block(state)
    assert ids == saved[0]
    assert mean == saved[1], "the fixed map's means never move"
    check_pose(World(start=START), pose, final)
    assert third.alive()
