#!/usr/bin/env bash
# MRPT's CRangeBearingKFSLAM2D (kfEKFNaive and kfEKFAlaDavison) against `ekf-slam run` on
# identical data: one simulated run of the pythonrobotics scenario with N landmarks
# (scripts/bench/pythonrobotics_side_by_side.py --scenario-only) writes its estimator
# inputs (`--inputs`), which the MRPT driver (scripts/bench/mrpt/) reads. Per-step time is
# filter only on both sides (ours: `--filter-time`, predictions and updates with their
# input conversion; MRPT: the processActionObservation loop, its inputs built before the
# clock starts). The three run in turn, ROUNDS times, so that they share the machine's
# load; the median per implementation is printed. Then the maps' accuracy against truth.
#
#   [KERNEL=fast] scripts/bench/mrpt_side_by_side.sh [LANDMARKS] [ROUNDS] [OUT_DIR]
#
# KERNEL sets our filter's `kernel` key (default: the scenario's, i.e. `reference`).
# Needs Debian's libmrpt-dev (2.5.x), cmake, a C++17 compiler, and a release build of
# ekf-slam (cargo build --release -p ekf-slam --bin ekf-slam).
set -euo pipefail
n=${1:-200}
rounds=${2:-3}
here=$(cd "$(dirname "$0")/../.." && pwd)
out=${3:-$here/out/bench/mrpt}
bin=${EKF_SLAM:-$here/target/release/ekf-slam}
mkdir -p "$out"

cmake -S "$here/scripts/bench/mrpt" -B "$out/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$out/build" >/dev/null
driver=$out/build/mrpt_kfslam

yaml=$(python3 "$here/scripts/bench/pythonrobotics_side_by_side.py" --scenario-only \
    --landmarks "$n" --out "$out")
if [[ -n ${KERNEL:-} ]]; then
    # `filter:` is the scenario's last section, so an appended key lands in it.
    printf '  kernel: %s\n' "$KERNEL" >>"$yaml"
fi
inputs=$out/inputs_$n.txt

times=$out/times_$n.jsonl
: >"$times"
for r in $(seq 1 "$rounds"); do
    # Every round regenerates the same inputs (same scenario and seed).
    "$bin" run "$yaml" --inputs "$inputs" --estimate "$out/ours_$n.txt" --filter-time \
        --json --out "$out/run_$n" 2>"$out/ours_time.json" >/dev/null
    printf '{"impl":"ekf-slam",%s\n' "$(tail -1 "$out/ours_time.json" | cut -c2-)" >>"$times"
    for m in naive davison; do
        printf '{"impl":"mrpt %s",%s\n' "$m" \
            "$("$driver" "$inputs" "$m" "$out/mrpt_${m}_$n.txt" | cut -c2-)" >>"$times"
    done
done

echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) logical cores; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "data: $inputs ($(grep -c '^step' "$inputs") steps, $(grep -c '^obs' "$inputs") detections, $n landmarks)"
python3 - "$times" <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
med = {}
for impl in dict.fromkeys(r["impl"] for r in rows):
    us = [r["filter_us_per_step"] for r in rows if r["impl"] == impl]
    med[impl] = statistics.median(us)
    print(f"  {impl}: {', '.join(f'{u:.1f}' for u in us)} µs/step")
ours = med["ekf-slam"]
print("\n| implementation | filter µs/step (median) | MRPT / ekf-slam |")
print("|---|---:|---:|")
for impl, us in med.items():
    print(f"| {impl} | {us:.1f} | {us / ours:.2f} |")
PY
echo
python3 "$here/scripts/bench/compare_estimates.py" "$inputs" \
    "ekf-slam=$out/ours_$n.txt" "MRPT kfEKFNaive=$out/mrpt_naive_$n.txt" \
    "MRPT kfEKFAlaDavison=$out/mrpt_davison_$n.txt"
