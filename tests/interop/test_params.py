"""slam_node's parameters from rclpy's parameter client (what `ros2 param` uses): list,
describe (descriptions, ranges, read_only), get, and set at run time: a parameter that may
change takes effect and is announced on /parameter_events; one fixed at start, or a value
out of its range, is refused with the reason."""
from conftest import qos_reliable, wait_until
from test_feed import start_slam


def result(future, what):
    wait_until(future.done, 15, what)
    return future.result()


def test_parameters_from_rclpy(peer, launcher):
    from rcl_interfaces.msg import ParameterEvent, ParameterType
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    slam = start_slam(launcher, "map_publish_rate_hz:=0")
    events = peer.record(ParameterEvent, "/parameter_events", qos_reliable(1000))
    client = AsyncParameterClient(peer.node, "/slam_node")
    assert client.wait_for_services(timeout_sec=30), "slam_node's parameter services"

    names = result(client.list_parameters(), "list_parameters").result.names
    for n in ("mahalanobis_threshold", "motion_noise_std.v_mps", "map_publish_rate_hz",
              "input_reliability", "managed", "use_sim_time"):
        assert n in names, (n, names)

    gate, depth, unknown = result(client.describe_parameters(
        ["mahalanobis_threshold", "odom_qos_depth", "no_such_parameter"]),
        "describe_parameters").descriptors
    assert gate.type == ParameterType.PARAMETER_DOUBLE and not gate.read_only
    assert "Mahalanobis" in gate.description, gate.description
    assert len(gate.floating_point_range) == 1 and gate.floating_point_range[0].from_value > 0
    assert depth.type == ParameterType.PARAMETER_INTEGER and depth.read_only
    assert depth.integer_range[0].from_value == 1
    assert unknown.type == ParameterType.PARAMETER_NOT_SET

    def get(name):
        return result(client.get_parameters([name]), "get_parameters").values[0]

    def set_one(name, value):
        return result(client.set_parameters([Parameter(name, value=value)]),
                      "set_parameters").results[0]

    assert get("mahalanobis_threshold").double_value != 4.5
    r = set_one("mahalanobis_threshold", 4.5)
    assert r.successful, r.reason
    assert get("mahalanobis_threshold").double_value == 4.5
    wait_until(lambda: any(e.node == "/slam_node" and any(
        p.name == "mahalanobis_threshold" and p.value.double_value == 4.5
        for p in e.changed_parameters) for e in events.msgs), 15,
        "the change on /parameter_events")

    r = set_one("input_reliability", "reliable")
    assert not r.successful and "read-only at run time" in r.reason, r.reason
    assert get("input_reliability").string_value == "best_effort"

    r = set_one("map_publish_rate_hz", -1.0)
    assert not r.successful and "map_publish_rate_hz must be finite and ≥ 0" in r.reason, r.reason
    assert get("map_publish_rate_hz").double_value == 0.0

    # `ros2 param set slam_node map_publish_rate_hz 2` sends an integer: taken as 2.0.
    r = set_one("map_publish_rate_hz", 2)
    assert r.successful, r.reason
    assert get("map_publish_rate_hz").type == ParameterType.PARAMETER_DOUBLE
    assert get("map_publish_rate_hz").double_value == 2.0
    r = set_one("mahalanobis_threshold", "high")
    assert not r.successful and "is of type {double}" in r.reason, r.reason
    assert get("mahalanobis_threshold").double_value == 4.5

    r = set_one("motion_noise_std.omega_radps", 0.1)
    assert r.successful, r.reason
    assert slam.alive()
    wait_until(lambda: "parameter mahalanobis_threshold set" in slam.log_text(), 10,
               "the change in slam_node's log")
