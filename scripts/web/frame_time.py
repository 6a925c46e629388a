#!/usr/bin/env python3
"""Frame time of the lab view in headless Chromium, for docs/web_view.md.

Starts `ekf-slam demo SCENARIO --web`, opens the page in headless Chromium (DevTools
protocol, websocket-client), lets the simulator run free to the end, then reports the
frames the page drew during the run (draw time per frame, measured in the page with
performance.now around one render) and redraws the final frame 50 times. Run it inside a
private network namespace (the demo opens DDS sockets):

    python3 scripts/web/ring_1000.py > /tmp/ring_1000.yaml
    unshare -n bash -c 'ip link set lo up; python3 scripts/web/frame_time.py target/debug/ekf-slam /tmp/ring_1000.yaml'

`--speed S` runs the simulator at S simulated seconds per wall second (the demo's
`--speed`; 1 = real time) instead of as fast as the estimators go, and also reports
whether the page keeps up: frames the bridge built (the frames' `seq`) against frames the
page received and drew per second, and the lag of each drawn frame behind the simulator,
`(wall time since Run free) * S - frame time`, over the run (quarters: a lag that grows
from one quarter to the next is a page falling behind). With a release build and 10 scans
a second:

    python3 scripts/web/ring_1000.py --rate 10 > /tmp/ring_1000_10hz.yaml
    unshare -n bash -c 'ip link set lo up; python3 scripts/web/frame_time.py target/release/ekf-slam /tmp/ring_1000_10hz.yaml --speed 1'
"""
import argparse
import json
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

import websocket


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get(url, method="GET"):
    with urllib.request.urlopen(urllib.request.Request(url, method=method), timeout=5) as r:
        return r.read().decode()


def wait(pred, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            v = pred()
        except OSError:
            v = None
        if v:
            return v
        time.sleep(0.1)
    sys.exit(f"timed out waiting for {what}")


def pct(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))] if v else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("scenario")
    ap.add_argument("--speed", type=float, default=0.0)
    opts = ap.parse_args()
    binary, scenario = opts.binary, opts.scenario
    tmp = tempfile.mkdtemp()
    port, cdp = free_port(), free_port()
    demo = subprocess.Popen([binary, "demo", scenario, "--web", "--port", str(port), "--quiet",
                             "--speed", str(opts.speed),
                             "--out", f"{tmp}/out"], stdout=open(f"{tmp}/demo.out", "w"),
                            stderr=open(f"{tmp}/demo.log", "w"))
    chrome = subprocess.Popen([shutil.which("chromium"), "--headless=new", "--no-sandbox",
                               "--disable-gpu", "--no-first-run", "--window-size=1400,980",
                               f"--user-data-dir={tmp}/profile",
                               f"--remote-debugging-port={cdp}", "about:blank"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        url = f"http://127.0.0.1:{port}/"
        wait(lambda: json.loads(get(url + "frame.json")).get("controls", {}).get("available"),
             120, "the demo's view")
        target = wait(lambda: [t for t in json.loads(get(f"http://127.0.0.1:{cdp}/json/list"))
                               if t["type"] == "page"], 60, "chromium")[0]
        ws = websocket.create_connection(target["webSocketDebuggerUrl"], timeout=60,
                                         suppress_origin=True)
        n = [0]

        def call(method, **params):
            n[0] += 1
            ws.send(json.dumps({"id": n[0], "method": method, "params": params}))
            while True:
                m = json.loads(ws.recv())
                if m.get("id") == n[0]:
                    return m["result"]

        def ev(expr):
            return call("Runtime.evaluate", expression=expr, returnByValue=True)["result"].get("value")

        call("Emulation.setDeviceMetricsOverride", width=1400, height=980, deviceScaleFactor=1,
             mobile=False)
        call("Page.navigate", url=url)
        wait(lambda: ev("!!(window.__view && window.__view.last)"), 30, "the first frame")
        # Per drawn frame: draw ms, landmarks, arrival (ms since Run free), seq, frame time,
        # the truth's stamp (the simulator's newest time as the bridge saw it).
        ev("window.__times = []; window.__t0 = null; const r0 = render; render = (f) => {"
           " const t = performance.now(); r0(f); window.__times.push([performance.now() - t,"
           " f.belief.landmarks.length, window.__t0 === null ? null : t - window.__t0, f.seq,"
           " f.time_s, f.truth ? f.truth.stamp_s : null]); }")
        seq0 = ev("window.__view.last.seq")
        t0 = time.monotonic()
        ev("window.__t0 = performance.now(); document.getElementById('btn-resume').click()")
        total = json.loads(get(url + "frame.json"))["total_steps"]
        wait(lambda: ev("window.__view.last.step") == total, 600, "the end of the run")
        wall = time.monotonic() - t0
        times = ev("window.__times")
        seq1 = ev("window.__view.last.seq")
        big = [ms for ms, lm, *_ in times if lm >= 900]
        redraw = ev("(() => { const f = window.__view.last, out = [];"
                    " for (let i = 0; i < 50; i++) { const t = performance.now(); render(f);"
                    " out.push(performance.now() - t); } return out; })()")
        frame = get(url + "frame.json")
        f = json.loads(frame)
        extra = {}
        if opts.speed > 0:
            run = [t for t in times if t[2] is not None and t[2] >= 0]
            drawn = len(run)
            lag = [(at / 1000 * opts.speed - ft, at) for _, _, at, _, ft, _ in run if ft is not None]
            sim_lag = [at / 1000 * opts.speed - tr for _, _, at, _, _, tr in run if tr is not None]
            q = max(1, len(lag) // 4)
            quarters = [lag[i * q:(i + 1) * q] for i in range(4)]
            big_run = [ms for ms, lm, *_ in run if lm >= 900]
            sim_time = f["time_s"]
            extra = {
                "speed": opts.speed,
                "sim_time_s": sim_time,
                "sim_time_per_wall_s": round(sim_time / wall, 3),
                "frames_built": seq1 - seq0,
                "frames_built_per_s": round((seq1 - seq0) / wall, 1),
                "frames_drawn_in_run": drawn,
                "frames_drawn_per_s_in_run": round(drawn / wall, 1),
                "draw_ms_median_run": round(statistics.median(t for t, *_ in run), 2),
                "draw_ms_p90_run": round(pct([t for t, *_ in run], 0.9), 2),
                "draw_ms_median_run_900plus": round(statistics.median(big_run), 2) if big_run else None,
                "draw_ms_p90_run_900plus": round(pct(big_run, 0.9), 2) if big_run else None,
                "lag_s_median": round(statistics.median(l for l, _ in lag), 3),
                "lag_s_p90": round(pct([l for l, _ in lag], 0.9), 3),
                "lag_s_max": round(max(l for l, _ in lag), 3),
                "lag_s_max_by_quarter": [round(max(l for l, _ in qq), 3) for qq in quarters if qq],
                "lag_s_median_by_quarter": [round(statistics.median(l for l, _ in qq), 3)
                                            for qq in quarters if qq],
                "sim_lag_s_median": round(statistics.median(sim_lag), 3) if sim_lag else None,
                "sim_lag_s_max": round(max(sim_lag), 3) if sim_lag else None,
            }
        print(json.dumps({
            "landmarks_mapped": len(f["belief"]["landmarks"]),
            "frame_json_bytes": len(frame),
            "run_wall_s": round(wall, 1),
            "frames_drawn": len(times),
            "frames_per_s": round(len(times) / wall, 1),
            "draw_ms_median_all": round(statistics.median(t for t, *_ in times), 2),
            "draw_ms_median_900plus": round(statistics.median(big), 2) if big else None,
            "draw_ms_max_900plus": round(max(big), 2) if big else None,
            "redraw_final_ms_median": round(statistics.median(redraw), 2),
            "redraw_final_ms_p90": round(sorted(redraw)[int(0.9 * len(redraw))], 2),
            **extra,
        }, indent=1))
    finally:
        chrome.terminate()
        demo.send_signal(2)
        try:
            demo.wait(15)
        except subprocess.TimeoutExpired:
            demo.kill()


if __name__ == "__main__":
    main()
