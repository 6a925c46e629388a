#!/usr/bin/env python3
"""Decodes slam_node's `slam/update` (ekf_slam_msgs/msg/UpdateDetails) with rclpy and checks
scan updates by hand, from nothing but the message and the sensor's mount and noise.

    source .interop/env.sh   # or a ROS 2 workspace with ekf_slam_msgs built
    python3 scripts/examples/check_update.py --ns /robot1 --count 5 \
        --sigma-range 0.1 --sigma-bearing 0.0349

For each message it recomputes, from the published prior mean and covariance over the rows
the update touched (robot, then each fused landmark):

* the predicted [r, b] = h(prior mean) and the innovation z - h;
* H by central differences of h (to 1e-6), then, with the published H and R,
  S = H P Hᵀ + R (each detection's 2×2 block), K = P Hᵀ S⁻¹ (robot and landmark rows), the
  NIS of each detection and of the batch (to 1e-9);
* R = diag(σr², σb²) when the sensor's σ are given;
* for a new landmark: its position g(x⁺, z), P_LL = Gr P_rr Grᵀ + Gz R Gzᵀ and P_Lr = Gr P_rr,
  and that x⁺ and P_rr are the robot's posterior after the batch: the Joseph form, and with
  `jacobians: invariant` (the default preset) the retraction and covariance transport.

`check_update(msg)` is importable (tests/interop/test_update.py uses it); `posterior(msg)`
gives the Joseph posterior over the prior rows for checks across messages.
"""
import argparse
import math
import sys

import numpy as np

TOL = 1e-9


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def block(arr, i, rows, cols):
    """Detection i's entry of a per-detection array of rows×cols entries, as a matrix."""
    k = rows * cols
    return np.asarray(arr[k * i:k * i + k], dtype=float).reshape(rows, cols)


def h(x, landmark, mount=(0.0, 0.0, 0.0)):
    """Range and bearing of `landmark` from the sensor at `mount` on a robot at `x`."""
    c, s = math.cos(x[2]), math.sin(x[2])
    sx = x[0] + c * mount[0] - s * mount[1]
    sy = x[1] + s * mount[0] + c * mount[1]
    dx, dy = landmark[0] - sx, landmark[1] - sy
    return np.array([math.hypot(dx, dy), wrap(math.atan2(dy, dx) - x[2] - mount[2])])


def numeric_jacobians(x, landmark, mount, eps=1e-6):
    hr, hl = np.zeros((2, 3)), np.zeros((2, 2))
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps
        diff = h(x + d, landmark, mount) - h(x - d, landmark, mount)
        diff[1] = wrap(diff[1])
        hr[:, j] = diff / (2 * eps)
    for j in range(2):
        d = np.zeros(2)
        d[j] = eps
        diff = h(x, landmark + d, mount) - h(x, landmark - d, mount)
        diff[1] = wrap(diff[1])
        hl[:, j] = diff / (2 * eps)
    return hr, hl


def g(x, z, mount=(0.0, 0.0, 0.0)):
    """Inverse observation: the landmark seen at range/bearing z."""
    c, s = math.cos(x[2]), math.sin(x[2])
    sx = x[0] + c * mount[0] - s * mount[1]
    sy = x[1] + s * mount[0] + c * mount[1]
    a = x[2] + mount[2] + z[1]
    return np.array([sx + z[0] * math.cos(a), sy + z[0] * math.sin(a)])


class Batch:
    """The fused batch of one message over the prior rows: H (m × n), R, ν, P, S, K."""

    def __init__(self, msg):
        from ekf_slam_msgs.msg import UpdateDetails

        rows = list(msg.prior_state_rows)
        n = len(rows)
        self.rows = rows
        self.mean = np.asarray(msg.prior_mean, dtype=float)
        self.p = np.asarray(msg.prior_covariance, dtype=float).reshape(n, n)
        self.fused = [i for i, o in enumerate(msg.outcomes) if o == UpdateDetails.UPDATED]
        # Detection i contributes the rows it fused (both, or one when the linearity test
        # kept only range or bearing).
        self.used = []
        for i in self.fused:
            bits = msg.fused_rows[i]
            self.used.append([q for q, bit in ((0, UpdateDetails.ROW_RANGE),
                                               (1, UpdateDetails.ROW_BEARING)) if bits & bit])
        m = sum(len(u) for u in self.used)
        self.h = np.zeros((m, n))
        self.r = np.zeros((m, m))
        self.nu = np.zeros(m)
        self.col = {}  # (detection, measurement row) -> batch column
        c = 0
        for i, used in zip(self.fused, self.used):
            li = rows.index(msg.state_indices[i])
            hr, hl = block(msg.h_robot, i, 2, 3), block(msg.h_landmark, i, 2, 2)
            rr = block(msg.measurement_noise, i, 2, 2)
            nu = block(msg.innovation, i, 1, 2)[0]
            for q in used:
                self.col[(i, q)] = c
                self.h[c, 0:3] = hr[q]
                self.h[c, li:li + 2] = hl[q]
                self.nu[c] = nu[q]
                for q2 in used:
                    self.r[c, c + used.index(q2) - used.index(q)] = rr[q, q2]
                c += 1
        self.s = self.h @ self.p @ self.h.T + self.r
        self.k = self.p @ self.h.T @ np.linalg.inv(self.s) if m else np.zeros((n, 0))

    def posterior(self, jacobians="standard"):
        """The posterior mean and covariance over the prior rows: the Joseph form, then for
        the invariant EKF the retraction of the mean on the group and the transport
        P⁺ = M P Mᵀ, M = I + u e_θᵀ, u = J (q⁺ − q̂) at each position (robot and landmark;
        slam_node/src/filter/invariant.rs). Only rows the update touched are needed: M is
        the identity but for the θ column, and θ is one of them."""
        n = len(self.rows)
        a = np.eye(n) - self.k @ self.h
        p = a @ self.p @ a.T + self.k @ self.r @ self.k.T
        dx = self.k @ self.nu
        mean = self.mean + dx
        mean[2] = wrap(mean[2])
        if not jacobians.startswith("invariant"):
            return mean, p
        phi = wrap(dx[2])
        if abs(phi) < 1e-4:
            sa, sb = 1.0 - phi * phi / 6.0, phi / 2.0 - phi ** 3 / 24.0
        else:
            sa, sb = math.sin(phi) / phi, (1.0 - math.cos(phi)) / phi
        c, s = math.cos(phi), math.sin(phi)
        u = np.zeros(n)
        for o in [0] + list(range(3, n, 2)):
            q, d = self.mean[o:o + 2], dx[o:o + 2]
            xi = (d[0] + phi * q[1], d[1] - phi * q[0])
            nxt = np.array([c * q[0] - s * q[1] + sa * xi[0] - sb * xi[1],
                            s * q[0] + c * q[1] + sb * xi[0] + sa * xi[1]])
            u[o], u[o + 1] = -(nxt[1] - q[1]), nxt[0] - q[0]
            mean[o:o + 2] = nxt
        if phi == 0.0:
            return mean, p
        m = np.eye(n)
        m[:, 2] += u
        return mean, m @ p @ m.T


def posterior(msg):
    """(rows, mean, covariance) after the message's correction, over its prior rows."""
    b = Batch(msg)
    mean, p = b.posterior(msg.jacobians)
    return b.rows, mean, p


def close(a, b, what, tol=TOL):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    err = np.max(np.abs(a - b)) if a.size else 0.0
    if not err <= tol:
        raise AssertionError(f"{what}: off by {err:.3g} (> {tol:g})\n{a}\nvs\n{b}")
    return err


def check_update(msg, mount=(0.0, 0.0, 0.0), sigma=None):
    """Checks one UpdateDetails by hand; returns {quantity: largest deviation} and raises
    AssertionError on the first mismatch."""
    from ekf_slam_msgs.msg import UpdateDetails

    worst = {}

    def note(name, err):
        worst[name] = max(worst.get(name, 0.0), err)

    d = len(msg.outcomes)
    for name, k in (("measured", 2), ("predicted", 2), ("innovation", 2),
                    ("innovation_covariance", 4), ("measurement_noise", 4), ("h_robot", 6),
                    ("gain_robot", 6), ("g_robot", 6), ("robot_covariance", 9)):
        assert len(getattr(msg, name)) == k * d, f"{name}: {len(getattr(msg, name))} for {d}"
    b = Batch(msg)
    assert b.rows[:3] == [0, 1, 2], b.rows
    note("prior pose", close(b.mean[:3], msg.prior_pose, "prior mean vs prior_pose", 0.0))
    x = b.mean[:3]
    for i in b.fused:
        li = b.rows.index(msg.state_indices[i])
        landmark = b.mean[li:li + 2]
        z = block(msg.measured, i, 1, 2)[0]
        pred = h(x, landmark, mount)
        used = b.used[b.fused.index(i)]
        got_pred = block(msg.predicted, i, 1, 2)[0]
        got_nu = block(msg.innovation, i, 1, 2)[0]
        for q in used:
            note("predicted", close(got_pred[q], pred[q], f"detection {i}: h(x)[{q}]"))
            nu = z[q] - pred[q] if q == 0 else wrap(z[q] - pred[q])
            note("innovation", close(got_nu[q], nu, f"detection {i}: innovation[{q}]"))
        hr, hl = numeric_jacobians(x, landmark, mount)
        for q in used:
            note("H", close(block(msg.h_robot, i, 2, 3)[q], hr[q], f"detection {i}: H_robot", 1e-6))
            note("H", close(block(msg.h_landmark, i, 2, 2)[q], hl[q], f"detection {i}: H_landmark",
                            1e-6))
        if sigma is not None:
            rr = block(msg.measurement_noise, i, 2, 2)
            want = np.diag([sigma[0] ** 2, sigma[1] ** 2])
            for q in used:
                for q2 in used:
                    note("R", close(rr[q, q2], want[q, q2], f"detection {i}: R"))
        s_pub = block(msg.innovation_covariance, i, 2, 2)
        k_robot = block(msg.gain_robot, i, 3, 2)
        k_lm = block(msg.gain_landmark, i, 2, 2)
        for q in used:
            c = b.col[(i, q)]
            for q2 in used:
                note("S", close(s_pub[q, q2], b.s[c, b.col[(i, q2)]], f"detection {i}: S"))
            note("K", close(k_robot[:, q], b.k[0:3, c], f"detection {i}: K robot rows"))
            note("K", close(k_lm[:, q], b.k[li:li + 2, c], f"detection {i}: K landmark rows"))
        cs = [b.col[(i, q)] for q in used]
        sub = b.s[np.ix_(cs, cs)]
        nis = b.nu[cs] @ np.linalg.solve(sub, b.nu[cs])
        note("NIS", close(msg.detection_nis[i], nis, f"detection {i}: NIS"))
    if b.fused:
        assert msg.nis_dof == len(b.nu), (msg.nis_dof, len(b.nu))
        note("NIS", close(msg.nis, b.nu @ np.linalg.solve(b.s, b.nu), "batch NIS"))
    else:
        assert msg.nis_dof == 0 and msg.nis == 0.0
    # New landmarks are placed from the corrected robot (the posterior is recomputed for
    # the standard and invariant EKF; an iterated or first-estimates update linearises
    # elsewhere than the prior, and its S and K above are checked against its own H).
    if "iterated" in msg.jacobians or msg.jacobians.startswith("first"):
        return worst
    x_post, p_post = b.posterior(msg.jacobians)
    for i, o in enumerate(msg.outcomes):
        if o != UpdateDetails.INITIALIZED:
            continue
        prr = block(msg.robot_covariance, i, 3, 3)
        note("P_rr", close(prr, p_post[:3, :3], f"detection {i}: P_rr vs the Joseph posterior"))
        gr, gz = block(msg.g_robot, i, 2, 3), block(msg.g_measurement, i, 2, 2)
        rr = block(msg.measurement_noise, i, 2, 2)
        z = block(msg.measured, i, 1, 2)[0]
        note("position", close(msg.landmark_position[2 * i:2 * i + 2], g(x_post[:3], z, mount),
                               f"detection {i}: g(x, z)"))
        note("P_LL", close(block(msg.landmark_covariance, i, 2, 2),
                           gr @ prr @ gr.T + gz @ rr @ gz.T, f"detection {i}: P_LL"))
        note("P_Lr", close(block(msg.landmark_robot_covariance, i, 2, 3), gr @ prr,
                           f"detection {i}: P_Lr"))
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ns", default="", help="slam_node's namespace, e.g. /robot1")
    ap.add_argument("--count", type=int, default=5, help="messages to check")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--sigma-range", type=float)
    ap.add_argument("--sigma-bearing", type=float)
    a = ap.parse_args()

    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from ekf_slam_msgs.msg import UpdateDetails

    rclpy.init()
    node = rclpy.create_node("check_update")
    got = []
    node.create_subscription(UpdateDetails, f"{a.ns}/slam/update", got.append,
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    sigma = (a.sigma_range, a.sigma_bearing) if a.sigma_range and a.sigma_bearing else None
    deadline = node.get_clock().now().nanoseconds + a.timeout * 1e9
    checked = 0
    while checked < a.count and node.get_clock().now().nanoseconds < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
        while got and checked < a.count:
            m = got.pop(0)
            worst = check_update(m, sigma=sigma)
            checked += 1
            t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
            print(f"t = {t:.3f} s: {len(m.outcomes)} detections, NIS {m.nis:.3f} "
                  f"({m.nis_dof} dof): " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    node.destroy_node()
    rclpy.shutdown()
    if checked < a.count:
        print(f"only {checked} of {a.count} updates within {a.timeout} s", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
