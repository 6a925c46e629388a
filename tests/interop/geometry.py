"""Plain math for the interop checks: quaternions, rigid transforms, covariance layout.

No ROS imports: every function takes and returns numbers, tuples and numpy arrays, so the
checks read the same whatever produced the message.
"""
import math

import numpy as np

# Index of x, y and rotZ (yaw) in the 6×6 row-major covariance of geometry_msgs
# PoseWithCovariance (order x, y, z, rotX, rotY, rotZ).
POSE_XY_YAW = (0, 1, 5)
POSE_Z_ROLL_PITCH = (2, 3, 4)


def wrap(a):
    """Angle wrapped to (−π, π]."""
    w = math.fmod(a + math.pi, 2.0 * math.pi)
    if w <= 0.0:
        w += 2.0 * math.pi
    return w - math.pi


def quat_from_yaw(yaw):
    """(x, y, z, w) of a rotation by `yaw` about z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_conj(q):
    return (-q[0], -q[1], -q[2], q[3])


def quat_norm(q):
    return math.sqrt(sum(c * c for c in q))


def quat_rotate(q, v):
    """Rotates the 3-vector v by the unit quaternion q."""
    p = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), quat_conj(q))
    return (p[0], p[1], p[2])


def yaw_of(q):
    """Yaw (rotation about z) of a quaternion (x, y, z, w)."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def tilt_of(q):
    """Rotation angle away from a pure yaw: 0 for q = (0, 0, z, w) (numerically exact)."""
    n = quat_norm(q)
    return 2.0 * math.asin(min(1.0, math.hypot(q[0], q[1]) / n)) if n > 0 else math.pi


class Transform:
    """A rigid transform parent → child: p_parent = R·p_child + t."""

    __slots__ = ("t", "q")

    def __init__(self, t, q):
        self.t = tuple(float(c) for c in t)
        self.q = tuple(float(c) for c in q)

    @staticmethod
    def from_xy_yaw(x, y, yaw):
        return Transform((x, y, 0.0), quat_from_yaw(yaw))

    def __mul__(self, other):
        """self ∘ other: (a → b) * (b → c) = (a → c)."""
        r = quat_rotate(self.q, other.t)
        return Transform(
            (self.t[0] + r[0], self.t[1] + r[1], self.t[2] + r[2]), quat_mul(self.q, other.q)
        )

    def inverse(self):
        qi = quat_conj(self.q)
        r = quat_rotate(qi, self.t)
        return Transform((-r[0], -r[1], -r[2]), qi)

    def xy_yaw(self):
        return (self.t[0], self.t[1], yaw_of(self.q))

    def __repr__(self):
        x, y, yaw = self.xy_yaw()
        return f"Transform(x={x:.4f}, y={y:.4f}, z={self.t[2]:.4f}, yaw={yaw:.4f})"


def pose_error(a, b):
    """(distance, |wrapped yaw difference|) between two (x, y, yaw)."""
    return math.hypot(a[0] - b[0], a[1] - b[1]), abs(wrap(a[2] - b[2]))


def is_psd(m, rel_tol=1e-9):
    """True if the symmetric matrix m has no eigenvalue below −rel_tol·(largest |entry|)."""
    m = np.asarray(m, dtype=float)
    scale = max(1.0, float(np.max(np.abs(m)))) if m.size else 1.0
    return bool(np.all(np.linalg.eigvalsh(m) >= -rel_tol * scale))


def asymmetry(m):
    """Largest |m_ij − m_ji| relative to the largest |entry| (0 for a symmetric matrix)."""
    m = np.asarray(m, dtype=float)
    scale = max(1e-300, float(np.max(np.abs(m)))) if m.size else 1.0
    return float(np.max(np.abs(m - m.T))) / scale if m.size else 0.0


def pose_cov_blocks(cov36):
    """(full 6×6, the 3×3 [x y θ] block at rows/cols 0, 1, 5) of a row-major covariance."""
    c = np.asarray(cov36, dtype=float).reshape(6, 6)
    idx = np.array(POSE_XY_YAW)
    return c, c[np.ix_(idx, idx)]


def slam_state_covariance(layout, covariance, n_landmarks):
    """Dense joint covariance from a SlamState (NaN where the block layout omits entries).

    layout 0 (FULL): row-major dim×dim. layout 1 (BLOCKS): robot 3×3, then per landmark its
    2×2 marginal followed by its 3×2 robot–landmark block, all row-major.
    """
    dim = 3 + 2 * n_landmarks
    c = np.asarray(covariance, dtype=float)
    if layout == 0:
        if c.size != dim * dim:
            raise ValueError(f"FULL layout with {n_landmarks} landmarks needs {dim * dim} values, got {c.size}")
        return c.reshape(dim, dim)
    if layout == 1:
        need = 9 + 10 * n_landmarks
        if c.size != need:
            raise ValueError(f"BLOCKS layout with {n_landmarks} landmarks needs {need} values, got {c.size}")
        p = np.full((dim, dim), np.nan)
        p[:3, :3] = c[:9].reshape(3, 3)
        for l in range(n_landmarks):
            base = 9 + 10 * l
            i = 3 + 2 * l
            p[i:i + 2, i:i + 2] = c[base:base + 4].reshape(2, 2)
            rl = c[base + 4:base + 10].reshape(3, 2)
            p[:3, i:i + 2] = rl
            p[i:i + 2, :3] = rl.T
        return p
    raise ValueError(f"unknown covariance_layout {layout}")


def stamp_ns(stamp):
    """builtin_interfaces/Time → integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
