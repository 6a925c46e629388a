"""The results table of docs/real_data.md: every robot of MR.CLAM Dataset 1 with the shipped
scenarios (known IDs, known IDs with the calibrated noise, nearest neighbour, JCBB) and the
odometry-only baseline, from `ekf-slam run FILE --json`.

    cargo build --release --bin ekf-slam
    python3 scripts/dataset/results_table.py
"""

import json
import os
import subprocess

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
BIN = os.environ.get("EKF_SLAM_BIN", os.path.join(ROOT, "target", "release", "ekf-slam"))


def run(name):
    out = subprocess.run([BIN, "run", f"config/datasets/{name}.yaml", "--json"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)["methods"]


def fmt(v, d=3):
    return "–" if v is None else f"{v:.{d}f}"


def main():
    print("| robot | estimator | map RMS m | max error m (landmark) | n/N | wrong | NIS/dof | "
          "NIS in band | held-out NIS/dof | rejected | scale | run time s |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in range(1, 6):
        known = run(f"mrclam1_robot{r}")
        rows = [("EKF-SLAM, known IDs", known[0]),
                ("known IDs, calibrated noise", run(f"mrclam1_robot{r}_calibrated")[0]),
                ("nearest neighbour", run(f"mrclam1_robot{r}_nn")[0]),
                ("JCBB", run(f"mrclam1_robot{r}_jcbb")[0]),
                ("odometry only", known[1])]
        for name, m in rows:
            errs = m["landmark_errors"]
            worst = max(errs, key=lambda e: e["error_m"]) if errs else None
            w = f"{worst['error_m']:.3f} ({worst['id']})" if worst else "–"
            wrong = "–" if m["wrong_associations"] is None else f"{m['wrong_associations']:.0f}"
            print(f"| {r} | {name} | {fmt(m['map_rms_m'])} | {w} | "
                  f"{m['map_size']:.0f}/{m['landmarks_total']:.0f} | {wrong} | "
                  f"{fmt(m['nis_mean'], 2)} | {fmt(m['nis_in_band_fraction'], 2)} | "
                  f"{fmt(m['nis_held_out_mean'], 2)} | {sum(m['rejections'].values())} | "
                  f"{fmt(m['similarity_scale'], 4)} | {fmt(m['run_time_s'], 2)} |")


if __name__ == "__main__":
    main()
