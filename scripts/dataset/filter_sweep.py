"""Aligned map RMS of filter variants on the five robots of MR.CLAM Dataset 1.

Each variant is the shipped known-ID scenario config/datasets/mrclam1_robotN.yaml with some
`filter:` (or `dataset:`) keys overridden, run by `ekf-slam run FILE --json`. Prints one
markdown row per variant: map RMS (m) on robots 1-5, then the detections rejected.

    cargo build --release --bin ekf-slam
    python3 scripts/dataset/filter_sweep.py                 # needs PyYAML
    python3 scripts/dataset/filter_sweep.py --range-scale   # the shipped filter, ranges scaled

With --unknown: the unknown-ID scenarios (`_nn`, `_jcbb`) with association settings varied;
map RMS (m) / landmarks mapped / wrong associations per robot.

With --range-scale: for each range scale s (`dataset.range_scale`), map RMS / similarity
scale of the map fit / innovation log-likelihood per robot.
"""

import json
import os
import subprocess
import sys
import tempfile

import yaml

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
BIN = os.environ.get("EKF_SLAM_BIN", os.path.join(ROOT, "target", "release", "ekf-slam"))

# The configuration before the dataset files set their own filter: the default preset
# (invariant Jacobians, linearity test 0.3, one linearisation) with a 99.9 % gate.
OLD = {"jacobians": "invariant", "linearity_threshold": 0.3, "innovation_gate_probability": 0.999}
STD = {"jacobians": "standard", "linearity_threshold": None}
VARIANTS = [
    ("default preset, gate 0.999", OLD, {}),
    ("standard Jacobians, gate 0.999", {**OLD, "jacobians": "standard"}, {}),
    ("first estimates, gate 0.999", {**OLD, "jacobians": "first_estimates"}, {}),
    ("invariant, 3 iterations, gate 0.999", {**OLD, "update_iterations": 3}, {}),
    ("standard, no linearity test, gate 0.9999", {**STD, "innovation_gate_probability": 0.9999}, {}),
    ("standard, no linearity test, gate 0.999", {**STD, "innovation_gate_probability": 0.999}, {}),
    ("**standard, no linearity test, gate 0.99 (shipped)**", {**STD, "innovation_gate_probability": 0.99}, {}),
    ("standard, no linearity test, gate 0.98", {**STD, "innovation_gate_probability": 0.98}, {}),
    ("standard, no linearity test, gate 0.95", {**STD, "innovation_gate_probability": 0.95}, {}),
    ("invariant, linearity test, gate 0.99", {**OLD, "innovation_gate_probability": 0.99}, {}),
    ("invariant, no linearity test, gate 0.99", {**OLD, "linearity_threshold": None, "innovation_gate_probability": 0.99}, {}),
    ("shipped + image-edge gate 0.45 rad", {}, {"max_abs_bearing_rad": 0.45}),
]


def run(robot, filt, data, tmp, suffix=""):
    name = f"mrclam1_robot{robot}{suffix}.yaml"
    with open(os.path.join(ROOT, "config", "datasets", name)) as f:
        d = yaml.safe_load(f)
    d["filter"].update(filt)
    d["dataset"].update(data)
    d["dataset"]["dir"] = os.path.join(ROOT, d["dataset"]["dir"])
    path = os.path.join(tmp, f"r{robot}.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(d, f)
    out = subprocess.run([BIN, "run", path, "--json"], capture_output=True, text=True,
                         check=True, cwd=tmp).stdout
    return json.loads(out)["methods"][0]


SCALES = [0.98, 1.0, 1.01, 1.02, 1.03, 1.04]


def range_scale_table(tmp):
    print("| range scale | " + " | ".join(f"robot {r}" for r in range(1, 6)) + " |")
    print("|---:|" + "---|" * 5)
    for sc in SCALES:
        ms = [run(r, {}, {"range_scale": sc}, tmp) for r in range(1, 6)]
        cells = " | ".join(f"{m['map_rms_m']:.3f} / {m['similarity_scale']:.4f} / "
                           f"{m['innovation_log_likelihood']:.0f}" for m in ms)
        print(f"| {sc} | {cells} |")
        sys.stdout.flush()


UNKNOWN = [
    ("shipped (create gate 25, confirm 3 in 5, loop-closure support 3)", {}),
    ("loop-closure support 1", {"loop_closure_min_support": 1}),
    ("support 1, confirm 2 in 10", {"loop_closure_min_support": 1, "confirm_count": 2,
                                    "confirm_window_scans": 10}),
    ("support 2, confirm 2 in 10", {"loop_closure_min_support": 2, "confirm_count": 2,
                                    "confirm_window_scans": 10}),
    ("course preset (one gate, confirmed at once)", {"preset": "course",
                                                     "innovation_gate_probability": 0.99}),
]


def unknown_table(tmp):
    print("| association | settings | " + " | ".join(f"robot {r}" for r in range(1, 6)) + " |")
    print("|---|---|" + "---|" * 5)
    for suffix in ("_nn", "_jcbb"):
        for name, filt in UNKNOWN:
            ms = [run(r, filt, {}, tmp, suffix) for r in range(1, 6)]
            cells = " | ".join(
                ("–" if m["map_rms_m"] is None else f"{m['map_rms_m']:.2f}")
                + f" / {m['map_size']:.0f} / {m['wrong_associations']:.0f}" for m in ms)
            print(f"| {suffix[1:]} | {name} | {cells} |")
            sys.stdout.flush()


def main():
    if "--unknown" in sys.argv:
        with tempfile.TemporaryDirectory() as tmp:
            unknown_table(tmp)
        return
    if "--range-scale" in sys.argv:
        with tempfile.TemporaryDirectory() as tmp:
            range_scale_table(tmp)
        return
    print("| variant | robot 1 | robot 2 | robot 3 | robot 4 | robot 5 | rejected |")
    print("|---|---:|---:|---:|---:|---:|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, filt, data in VARIANTS:
            ms = [run(r, filt, data, tmp) for r in range(1, 6)]
            cells = " | ".join(f"{m['map_rms_m']:.3f}" for m in ms)
            rej = "/".join(str(sum(m["rejections"].values())) for m in ms)
            print(f"| {name} | {cells} | {rej} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
