#!/usr/bin/env python3
"""Writes the scenario of the lab view's 1,000-landmark frame-time measurement
(docs/web_view.md): one loop of a 20 m circle in 128 s, 1,000 landmarks scattered in a
4 m wide band around the path (seeded, so the file is the same every time), a 2 m
sensor at 1 Hz that sees about 25 of them per scan, so that the whole map is built in
one loop at a filter cost a debug build manages.

    python3 scripts/web/ring_1000.py > /tmp/ring_1000.yaml
    ekf-slam demo /tmp/ring_1000.yaml --web

`--rate HZ` steps and scans HZ times a second instead (the same landmarks and loop): the
real-time measurement with a release build uses `--rate 10`, a scan every 0.1 s.
"""
import argparse
import math
import random

ap = argparse.ArgumentParser()
ap.add_argument("--rate", type=float, default=None,
                help="steps and scans per second (default: 4 steps and 1 scan per second)")
opts = ap.parse_args()
rng = random.Random(1000)
R, T = 20.0, 128.0
DT = 0.25 if opts.rate is None else 1.0 / opts.rate
PERIOD = 1.0 if opts.rate is None else DT
NAME = "ring_1000" if opts.rate is None else f"ring_1000_{opts.rate:g}hz"
v = 2 * math.pi * R / T
lines = []
for i in range(1000):
    r = R + rng.uniform(-2.0, 2.0)
    a = rng.uniform(0, 2 * math.pi)
    lines.append(f"    - {{ id: {i + 1}, x_m: {r * math.cos(a):.3f}, y_m: {r * math.sin(a):.3f} }}")
print(f"""name: {NAME}
description: >-
  1,000 landmarks in a 4 m band around one loop of a 20 m circle (scripts/web/ring_1000.py):
  the lab view's frame-time measurement.
seed: 7
simulation:
  landmarks:
{chr(10).join(lines)}
  initial_pose: {{ x_m: {R}, y_m: 0.0, theta_rad: {math.pi / 2!r} }}
  dt_s: {DT!r}
  duration_s: {T}
  controls:
    constant: {{ v_mps: {v!r}, omega_radps: {v / R!r} }}
  odometry_noise_std: {{ v_mps: 0.05, omega_radps: 0.01 }}
  sensor:
    period_s: {PERIOD!r}
    max_range_m: 2.0
    min_range_m: 0.0
    fov_rad: {2 * math.pi!r}
    noise_std: {{ range_m: 0.05, bearing_rad: 0.02 }}
    ids: supplied
filter:
  motion_model: odometry
  motion_noise_std: {{ v_mps: 0.05, omega_radps: 0.01 }}
  observation_noise_std: {{ range_m: 0.05, bearing_rad: 0.02 }}
  initial_pose_std: {{ x_m: 0.0, y_m: 0.0, theta_rad: 0.0 }}
  association: known
""")
