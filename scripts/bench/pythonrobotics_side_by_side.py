#!/usr/bin/env python3
"""PythonRobotics' EKF-SLAM (SLAM/EKFSLAM/ekf_slam.py) next to `ekf-slam run`, on the same
landmarks and trajectory, timed the same way, one right after the other.

    scripts/bench/pythonrobotics_side_by_side.py --pythonrobotics CHECKOUT \
        [--landmarks 50,200] [--steps 500] [--seed 50] [--ekf-slam BIN] [--out DIR] [--json]

CHECKOUT is a PythonRobotics checkout the user supplies (nothing is fetched; its imports
need numpy, scipy and matplotlib in the Python that runs this script). Its module is
imported as is, headless (matplotlib's Agg backend, `show_animation = False`); only its
inputs are set at run time:

* its own trajectory and noise: v = 1 m/s, ω = 0.1 rad/s, DT = 0.1 s (its `calc_input`,
  `observation`, `ekf_slam`), for --steps steps;
* landmarks drawn once from Python's random.Random(--seed), uniform in [-40, 40] × [-30, 50]
  (instead of its four hard-coded RFID tags), `MAX_RANGE = 30`;
* known IDs: its `search_correspond_landmark_id` (a nearest-neighbour search over the
  whole map) is replaced by a lookup of the observation's ID, which its `observation`
  puts in column 2 of z; its update code runs unchanged.

Our side runs config/scenarios/pythonrobotics.yaml (the same noise, trajectory, Euler
truth and 30 m, 360° sensor) with the same landmarks and duration written into a copy of
it. Both sides run as a child process, timed by this script from start to exit (whole
run / steps), and report their own filter-only time: PythonRobotics' `ekf_slam()` calls,
our `--filter-time` (predictions and updates). The noise realizations differ (each side
draws its own); the workload — map size, detections per step — is the same.
"""

import argparse
import contextlib
import io
import json
import os
import platform
import random
import re
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "config" / "scenarios" / "pythonrobotics.yaml"
DT = 0.1
X_RANGE = (-40.0, 40.0)
Y_RANGE = (-30.0, 50.0)
MAX_RANGE = 30.0


def landmarks(n, seed):
    """n landmarks [(x, y)], from Python's own generator so that writing the scenario
    needs no numpy (scripts/bench/mrpt_side_by_side.sh uses --scenario-only)."""
    rng = random.Random(seed)
    return [(rng.uniform(*X_RANGE), rng.uniform(*Y_RANGE)) for _ in range(n)]


def scenario_yaml(lms, steps, seed):
    """The shipped pythonrobotics scenario with these landmarks and this duration."""
    text = SCENARIO.read_text()
    block = "".join(
        f"    - {{ id: {i}, x_m: {x!r}, y_m: {y!r} }}\n" for i, (x, y) in enumerate(lms)
    )
    text, n = re.subn(
        r"(?ms)^  landmarks:\n.*?(?=^  initial_pose:)", "  landmarks:\n" + block, text
    )
    assert n == 1, "the landmarks block of pythonrobotics.yaml"
    text, n = re.subn(r"(?m)^  duration_s: .*$", f"  duration_s: {steps * DT!r}", text)
    assert n == 1, "duration_s of pythonrobotics.yaml"
    text, n = re.subn(r"(?m)^name: .*$", f"name: pythonrobotics_{len(lms)}", text)
    assert n == 1
    text, n = re.subn(r"(?m)^seed: .*$", f"seed: {seed}", text)
    assert n == 1
    text, n = re.subn(
        r"(?ms)^description: >-\n.*?(?=^seed:)",
        "description: >-\n  config/scenarios/pythonrobotics.yaml with "
        f"{len(lms)} landmarks uniform in [-40, 40] x [-30, 50] (Python's "
        f"random.Random({seed})) and {steps} steps, written by "
        "scripts/bench/pythonrobotics_side_by_side.py.\n",
        text,
    )
    assert n == 1
    return text


def child(args):
    """Runs PythonRobotics' filter in this process; prints one JSON line."""
    os.environ["MPLBACKEND"] = "Agg"
    root = Path(args.pythonrobotics).resolve()
    sys.path.insert(0, str(root / "SLAM" / "EKFSLAM"))
    sys.path.insert(0, str(root))
    import numpy as np
    import ekf_slam as pr

    pr.show_animation = False
    pr.MAX_RANGE = MAX_RANGE
    rfid = np.array(landmarks(args.n, args.seed))

    # Known IDs: the state slot of each landmark ID, in order of first sighting, which
    # is where its `ekf_slam` appends a landmark when the search returns "new".
    slot = {}
    pending = []

    def by_id(x_aug, p_aug, zi):
        lm_id = pending.pop(0)
        if lm_id not in slot:
            slot[lm_id] = pr.calc_n_lm(x_aug)
        return slot[lm_id]

    pr.search_correspond_landmark_id = by_id

    np.random.seed(args.seed)
    x_est = np.zeros((pr.STATE_SIZE, 1))
    x_true = np.zeros((pr.STATE_SIZE, 1))
    p_est = np.eye(pr.STATE_SIZE)
    x_dr = np.zeros((pr.STATE_SIZE, 1))
    filter_s = 0.0
    detections = 0
    with contextlib.redirect_stdout(io.StringIO()):  # its "New LM" lines
        for _ in range(args.steps):
            u = pr.calc_input()
            x_true, z, x_dr, ud = pr.observation(x_true, x_dr, u, rfid)
            pending[:] = [int(i) for i in z[:, 2]]
            detections += len(pending)
            t0 = time.perf_counter()
            x_est, p_est = pr.ekf_slam(x_est, p_est, ud, z)
            filter_s += time.perf_counter() - t0
    err = float(np.hypot(*(x_est[0:2, 0] - x_true[0:2, 0])))
    print(
        json.dumps(
            {
                "filter_time_s": filter_s,
                "steps": args.steps,
                "detections": detections,
                "landmarks_mapped": int(pr.calc_n_lm(x_est)),
                "final_position_error_m": err,
            }
        )
    )


def timed(cmd, **kw):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed:\n{p.stderr}")
    return wall, p


def last_json(text):
    return json.loads([l for l in text.splitlines() if l.startswith("{")][-1])


def machine():
    model = "unknown"
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            model = line.split(":", 1)[1].strip()
            break
    return {
        "cpu": model,
        "cores": os.cpu_count(),
        "load_average": list(os.getloadavg()),
        "python": platform.python_version(),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pythonrobotics", help="a PythonRobotics checkout")
    ap.add_argument("--landmarks", default="200", help="map sizes, comma separated")
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--seed", type=int, default=50)
    ap.add_argument("--ekf-slam", default=str(REPO / "target" / "release" / "ekf-slam"))
    ap.add_argument("--out", default=str(REPO / "out" / "bench" / "pythonrobotics"))
    ap.add_argument("--json", action="store_true", help="print JSON lines, no table")
    ap.add_argument("--scenario-only", action="store_true",
                    help="write the scenario YAMLs to --out and stop")
    ap.add_argument("--child", type=int, dest="n", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.n is not None:
        return child(args)

    if args.scenario_only:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        for n in [int(s) for s in args.landmarks.split(",")]:
            yaml = out / f"pythonrobotics_{n}.yaml"
            yaml.write_text(scenario_yaml(landmarks(n, args.seed), args.steps, args.seed))
            print(yaml)
        return
    pr_file = Path(args.pythonrobotics or ".") / "SLAM" / "EKFSLAM" / "ekf_slam.py"
    if args.pythonrobotics is None or not pr_file.is_file():
        sys.exit(f"{pr_file} not found: --pythonrobotics must be a PythonRobotics checkout")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for n in [int(s) for s in args.landmarks.split(",")]:
        yaml = out / f"pythonrobotics_{n}.yaml"
        yaml.write_text(scenario_yaml(landmarks(n, args.seed), args.steps, args.seed))
        load_before = os.getloadavg()[0]
        pr_wall, p = timed(
            [sys.executable, __file__, "--pythonrobotics", args.pythonrobotics,
             "--child", str(n), "--steps", str(args.steps), "--seed", str(args.seed)]
        )
        pr = last_json(p.stdout)
        ours_wall, p = timed(
            [args.ekf_slam, "run", str(yaml), "--filter-time", "--json",
             "--out", str(out / f"run_{n}")]
        )
        ours = last_json(p.stderr)
        report = json.loads(p.stdout)
        assert ours["steps"] == args.steps == pr["steps"], (ours, pr)
        row = {
            "landmarks": n,
            "steps": args.steps,
            "pythonrobotics_detections": pr["detections"],
            "pythonrobotics_wall_ms_per_step": 1e3 * pr_wall / args.steps,
            "pythonrobotics_filter_ms_per_step": 1e3 * pr["filter_time_s"] / args.steps,
            "ours_wall_ms_per_step": 1e3 * ours_wall / args.steps,
            "ours_filter_ms_per_step": ours["filter_us_per_step"] / 1e3,
            "load_average_1min_before": load_before,
        }
        row["ratio_wall"] = row["pythonrobotics_wall_ms_per_step"] / row["ours_wall_ms_per_step"]
        row["ratio_filter"] = (
            row["pythonrobotics_filter_ms_per_step"] / row["ours_filter_ms_per_step"]
        )
        row["pythonrobotics_final_position_error_m"] = pr["final_position_error_m"]
        row["report"] = report
        rows.append(row)
        if args.json:
            print(json.dumps({k: v for k, v in row.items() if k != "report"}), flush=True)
    m = machine()
    if args.json:
        print(json.dumps({"machine": m}))
        return
    print(f"machine: {m['cpu']}, {m['cores']} logical cores; load average "
          f"{' '.join(f'{x:.2f}' for x in m['load_average'])} (after the runs)")
    print("| landmarks | steps | detections (PythonRobotics) | PythonRobotics ms/step, "
          "whole run | ekf-slam ms/step, whole run | ratio | PythonRobotics ms/step, "
          "filter | ekf-slam ms/step, filter | ratio |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['landmarks']} | {r['steps']} | {r['pythonrobotics_detections']} | "
              f"{r['pythonrobotics_wall_ms_per_step']:.2f} | {r['ours_wall_ms_per_step']:.3f} | "
              f"{r['ratio_wall']:.0f}× | {r['pythonrobotics_filter_ms_per_step']:.2f} | "
              f"{r['ours_filter_ms_per_step']:.4f} | {r['ratio_filter']:.0f}× |")


if __name__ == "__main__":
    main()
