#!/usr/bin/env python3
"""Accuracy of final SLAM estimates against the truth of an `ekf-slam run --inputs` file.

    scripts/bench/compare_estimates.py INPUTS LABEL=ESTIMATE [LABEL=ESTIMATE ...] [--json]

Each ESTIMATE is in the format of `ekf-slam run --estimate` (`pose x y θ`, then
`landmark id x y`). For each: the landmarks matched to truth by ID, the map RMS as
estimated (world frame, both filters start at the true initial pose) and after the
least-squares rigid alignment (rotation and translation, no scale) of the estimated map
onto the true one — the map's shape, free of the frame drift an EKF-SLAM cannot observe —
and the final pose error, raw and in the aligned frame. Standard library only.
"""

import json
import math
import sys


def read_inputs(path):
    truth, last_pose = {}, None
    with open(path) as f:
        for line in f:
            r = line.split()
            if not r or r[0].startswith("#"):
                continue
            if r[0] == "landmark":
                truth[int(r[1])] = (float(r[2]), float(r[3]))
            elif r[0] == "step":
                last_pose = tuple(float(v) for v in r[8:11])
    return truth, last_pose


def read_estimate(path):
    pose, lms = None, {}
    with open(path) as f:
        for line in f:
            r = line.split()
            if not r:
                continue
            if r[0] == "pose":
                pose = tuple(float(v) for v in r[1:4])
            elif r[0] == "landmark" and int(r[1]) >= 0:
                lms[int(r[1])] = (float(r[2]), float(r[3]))
    return pose, lms


def rigid_fit(src, dst):
    """(θ, tx, ty) minimising Σ |R(θ) s + t − d|² (2-D Procrustes, closed form)."""
    n = len(src)
    sx = sum(p[0] for p in src) / n
    sy = sum(p[1] for p in src) / n
    dx = sum(p[0] for p in dst) / n
    dy = sum(p[1] for p in dst) / n
    a = b = 0.0
    for (px, py), (qx, qy) in zip(src, dst):
        px, py, qx, qy = px - sx, py - sy, qx - dx, qy - dy
        a += px * qx + py * qy
        b += px * qy - py * qx
    th = math.atan2(b, a)
    c, s = math.cos(th), math.sin(th)
    return th, dx - (c * sx - s * sy), dy - (s * sx + c * sy)


def apply(T, p):
    th, tx, ty = T
    c, s = math.cos(th), math.sin(th)
    return (c * p[0] - s * p[1] + tx, s * p[0] + c * p[1] + ty)


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def score(truth, true_pose, pose, lms):
    ids = sorted(set(lms) & set(truth))
    est = [lms[i] for i in ids]
    tru = [truth[i] for i in ids]
    rms = lambda a, b: math.sqrt(
        sum((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 for p, q in zip(a, b)) / len(a)
    )
    T = rigid_fit(est, tru)
    aligned = [apply(T, p) for p in est]
    apose = apply(T, pose[:2])
    return {
        "landmarks": len(ids),
        "map_rms_m": rms(est, tru),
        "map_rms_aligned_m": rms(aligned, tru),
        "pose_error_m": math.dist(pose[:2], true_pose[:2]),
        "pose_error_aligned_m": math.dist(apose, true_pose[:2]),
        "heading_error_aligned_deg": math.degrees(abs(wrap(pose[2] + T[0] - true_pose[2]))),
    }


def main():
    argv = [a for a in sys.argv[1:] if a != "--json"]
    if len(argv) < 2:
        sys.exit(__doc__)
    truth, true_pose = read_inputs(argv[0])
    rows = {}
    for spec in argv[1:]:
        label, path = spec.split("=", 1)
        pose, lms = read_estimate(path)
        rows[label] = score(truth, true_pose, pose, lms)
    if "--json" in sys.argv:
        print(json.dumps(rows))
        return
    print("| estimator | landmarks | map RMS m | map RMS aligned m | pose error m | "
          "pose error aligned m | heading error aligned ° |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for label, r in rows.items():
        print(f"| {label} | {r['landmarks']} | {r['map_rms_m']:.3f} | "
              f"{r['map_rms_aligned_m']:.3f} | {r['pose_error_m']:.3f} | "
              f"{r['pose_error_aligned_m']:.3f} | {r['heading_error_aligned_deg']:.2f} |")


if __name__ == "__main__":
    main()
