"""slam/update (ekf_slam_msgs/UpdateDetails) decoded by rclpy and checked by hand.

One short run of sim_node + slam_node (lab_yard, known IDs, at 8× real time) with rclpy
subscribed to slam/update, slam/state, slam/associations and the detections. Every update
is checked with scripts/examples/check_update.py (h, H, S = H P Hᵀ + R, K = P Hᵀ S⁻¹, NIS,
and the placement of new landmarks, from the message's own prior), R against the σ the
detections message carried, and the published prior against the filter's other outputs:

* the landmark blocks of update k's prior are the Joseph posterior of update k−1 recomputed
  here (prediction leaves landmark–landmark blocks alone), or the block update k−1 created;
* the final slam/state's landmark blocks are the posterior of the last update.

The node runs the default preset, the invariant EKF: the posterior is the Joseph form,
retracted on the group and transported (check_update.Batch.posterior).
"""
import importlib.util
import time

import numpy as np
import pytest
import yaml

from conftest import (CONFIG_DIR, REPO, Launcher, RosPeer, new_domain, qos_latched,
                      qos_reliable, wait_until)
from geometry import slam_state_covariance, stamp_ns

NS = "/inspect"
SCENARIO = "lab_yard"
SPEED = 8.0
TOL = 1e-9

spec = importlib.util.spec_from_file_location(
    "check_update", REPO / "scripts" / "examples" / "check_update.py")
check = importlib.util.module_from_spec(spec)
spec.loader.exec_module(check)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    from ekf_slam_msgs.msg import Associations, SlamState, UpdateDetails
    from mrpt_msgs.msg import ObservationRangeBearing
    from nav_msgs.msg import Odometry

    tmp = tmp_path_factory.mktemp("update")
    with open(CONFIG_DIR / "scenarios" / f"{SCENARIO}.yaml") as f:
        scenario = yaml.safe_load(f)
    sim = scenario["simulation"]
    final_ns = round(sim["duration_s"] / sim["dt_s"]) * round(sim["dt_s"] * 1e9)
    domain = new_domain()
    launcher = Launcher(domain, tmp)
    peer = RosPeer(domain, "update_observer")
    try:
        rec = {
            "update": peer.record(UpdateDetails, f"{NS}/slam/update", qos_reliable(1000)),
            "assoc": peer.record(Associations, f"{NS}/slam/associations", qos_reliable(1000)),
            "state": peer.record(SlamState, f"{NS}/slam/state", qos_latched(1)),
            "det": peer.record(ObservationRangeBearing, f"{NS}/landmark_detections",
                               qos_reliable(1000)),
            # The simulator waits for two subscribers on odom and on the detections.
            "odom": peer.record(Odometry, f"{NS}/odom", qos_reliable(1000)),
        }
        params = dict(scenario["filter"])
        ip = sim["initial_pose"]
        params["initial_pose"] = [ip["x_m"], ip["y_m"], ip["theta_rad"]]
        params_file = tmp / "slam.yaml"
        params_file.write_text(yaml.safe_dump({f"{NS}/slam_node": {"ros__parameters": params}}))
        launcher.start("slam_node", ros_args=[
            "-r", f"__ns:={NS}", "--params-file", CONFIG_DIR / "slam_node.yaml",
            "--params-file", params_file, "-p", "use_sim_time:=true",
            "-p", "input_reliability:=reliable"])
        for t in ("slam/update", "slam/state", "slam/associations"):
            wait_until(lambda: launcher.assert_alive() or
                       peer.node.count_publishers(f"{NS}/{t}") > 0, 30, f"{NS}/{t}")
        # slam_node inspects once it has seen this reader; give discovery a moment.
        time.sleep(1.0)
        launcher.start("sim_node", ros_args=[
            "-r", f"__ns:={NS}", "--params-file", CONFIG_DIR / "sim_node.yaml",
            "-p", f"scenario:={SCENARIO}", "-p", f"speed:={SPEED}", "-p", "min_subscribers:=2"])
        wait_until(lambda: launcher.assert_alive() or (
            rec["state"].last is not None and stamp_ns(rec["state"].last.header.stamp) >= final_ns
            and rec["update"].msgs
            and stamp_ns(rec["update"].msgs[-1].header.stamp)
            == max(stamp_ns(m.header.stamp) for m in rec["det"].msgs)),
            60 + sim["duration_s"] / SPEED, "the run up to the final slam/state", poll=0.1,
            on_timeout=launcher.describe)
        time.sleep(0.5)
        yield {k: r.msgs for k, r in rec.items()}
    finally:
        launcher.stop_all()
        peer.close()


def test_one_update_per_applied_scan(run):
    """While subscribed, every applied scan has its slam/update, at the detections' stamp,
    with the same decisions as slam/associations."""
    ups, assoc = run["update"], {stamp_ns(a.header.stamp): a for a in run["assoc"]}
    assert len(ups) >= 10, f"only {len(ups)} slam/update messages"
    stamps = [stamp_ns(u.header.stamp) for u in ups]
    assert stamps == sorted(set(stamps))
    # From the first one on, none is missing.
    assert stamps == sorted(s for s in assoc if s >= stamps[0]), "a scan without slam/update"
    for u in ups:
        a = assoc[stamp_ns(u.header.stamp)]
        assert u.header.frame_id == "map"
        assert list(u.outcomes) == list(a.outcomes)
        assert list(u.landmark_ids) == list(a.landmark_ids)
        assert u.nis_dof == a.nis_dof and abs(u.nis - a.nis) <= TOL * max(1.0, a.nis)


def test_every_update_checks_by_hand(run):
    """S, K, NIS, h, H and the placement of new landmarks, recomputed from each message's
    prior (check_update.py), with R = diag(σ²) of the detections message."""
    dets = {stamp_ns(d.header.stamp): d for d in run["det"]}
    fused = created = 0
    worst = {}
    for u in run["update"]:
        d = dets[stamp_ns(u.header.stamp)]
        m = d.sensor_pose_on_robot
        assert (m.position.x, m.position.y, m.orientation.z) == (0.0, 0.0, 0.0), "mount"
        w = check.check_update(u, sigma=(d.sensor_std_range, d.sensor_std_yaw))
        for k, v in w.items():
            worst[k] = max(worst.get(k, 0.0), v)
        fused += list(u.outcomes).count(0)
        created += list(u.outcomes).count(1)
    assert fused >= 20 and created >= 3, (fused, created)
    assert {"S", "K", "NIS", "P_LL", "P_Lr", "P_rr"} <= set(worst), worst
    print(f"{fused} fused, {created} placed; largest deviations: {worst}")


def landmark_blocks(u, rows):
    """{landmark id: its index in rows} for the fused landmarks of update u."""
    out = {}
    for i, o in enumerate(u.outcomes):
        if o == 0:
            out[u.landmark_ids[i]] = rows.index(u.state_indices[i])
    return out


def after(u):
    """{landmark id: 2×2 covariance} of the landmarks update u touched, after it, and
    {(id, id'): 2×2 cross block} of the fused ones."""
    rows, _, p = check.posterior(u)
    where = landmark_blocks(u, rows)
    blocks = {a: p[i:i + 2, i:i + 2] for a, i in where.items()}
    cross = {(a, b): p[i:i + 2, j:j + 2] for a, i in where.items() for b, j in where.items()}
    for i, o in enumerate(u.outcomes):
        if o == 1:
            blocks[u.landmark_ids[i]] = check.block(u.landmark_covariance, i, 2, 2)
    return blocks, cross


def test_prior_is_the_last_posterior(run):
    """Update k's prior landmark blocks equal the Joseph posterior of update k−1 computed
    here (or the block it created): the prior is the filter's own, and the correction is
    what the message says."""
    ups = run["update"]
    compared = 0
    for prev, cur in zip(ups, ups[1:]):
        blocks, cross = after(prev)
        rows = list(cur.prior_state_rows)
        p = np.asarray(cur.prior_covariance).reshape(len(rows), len(rows))
        where = landmark_blocks(cur, rows)
        for a, i in where.items():
            if a in blocks:
                check.close(p[i:i + 2, i:i + 2], blocks[a], f"landmark {a} prior vs posterior")
                compared += 1
            for b, j in where.items():
                if (a, b) in cross:
                    check.close(p[i:i + 2, j:j + 2], cross[(a, b)], f"P_{a}{b} prior vs posterior")
    assert compared >= 10, compared


def test_final_state_is_the_last_posterior(run):
    """slam/state is the posterior: in the final one, the landmark blocks of the last
    update's landmarks are those recomputed here from its message (later predictions move
    only the robot's rows; an earlier update's are not comparable under the invariant EKF,
    whose every update transports the whole map)."""
    state = run["state"][-1]
    last = run["update"][-1]
    assert stamp_ns(state.header.stamp) >= stamp_ns(last.header.stamp)
    ids = list(state.landmark_ids)
    p = slam_state_covariance(state.covariance_layout, state.covariance, len(ids))
    blocks, cross = after(last)
    assert blocks, "the last update touched no landmark"
    for a, want in blocks.items():
        i = 3 + 2 * ids.index(a)
        check.close(p[i:i + 2, i:i + 2], want, f"landmark {a} in the final slam/state")
    for (a, b), want in cross.items():
        i, j = 3 + 2 * ids.index(a), 3 + 2 * ids.index(b)
        if not np.isnan(p[i, j]):
            check.close(p[i:i + 2, j:j + 2], want, f"P_{a}{b} in the final slam/state")
