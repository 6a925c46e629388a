#!/usr/bin/env python3
"""Frame time of the lab view in headless Chromium, for docs/web_view.md.

Starts `ekf-slam demo SCENARIO --web`, opens the page in headless Chromium (DevTools
protocol, websocket-client), lets the simulator run free to the end, then reports the
frames the page drew during the run (draw time per frame, measured in the page with
performance.now around one render) and redraws the final frame 50 times. Run it inside a
private network namespace (the demo opens DDS sockets):

    python3 scripts/web/ring_1000.py > /tmp/ring_1000.yaml
    unshare -n bash -c 'ip link set lo up; python3 scripts/web/frame_time.py target/debug/ekf-slam /tmp/ring_1000.yaml'
"""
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


def main():
    binary, scenario = sys.argv[1], sys.argv[2]
    tmp = tempfile.mkdtemp()
    port, cdp = free_port(), free_port()
    demo = subprocess.Popen([binary, "demo", scenario, "--web", "--port", str(port), "--quiet",
                             "--out", f"{tmp}/out"], stdout=subprocess.DEVNULL,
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
        ev("window.__times = []; const r0 = render; render = (f) => { const t = performance.now();"
           " r0(f); window.__times.push([performance.now() - t, f.belief.landmarks.length]); }")
        t0 = time.monotonic()
        ev("document.getElementById('btn-resume').click()")
        total = json.loads(get(url + "frame.json"))["total_steps"]
        wait(lambda: ev("window.__view.last.step") == total, 600, "the end of the run")
        wall = time.monotonic() - t0
        times = ev("window.__times")
        big = [ms for ms, lm in times if lm >= 900]
        redraw = ev("(() => { const f = window.__view.last, out = [];"
                    " for (let i = 0; i < 50; i++) { const t = performance.now(); render(f);"
                    " out.push(performance.now() - t); } return out; })()")
        frame = get(url + "frame.json")
        f = json.loads(frame)
        print(json.dumps({
            "landmarks_mapped": len(f["belief"]["landmarks"]),
            "frame_json_bytes": len(frame),
            "run_wall_s": round(wall, 1),
            "frames_drawn": len(times),
            "frames_per_s": round(len(times) / wall, 1),
            "draw_ms_median_all": round(statistics.median(t for t, _ in times), 2),
            "draw_ms_median_900plus": round(statistics.median(big), 2) if big else None,
            "draw_ms_max_900plus": round(max(big), 2) if big else None,
            "redraw_final_ms_median": round(statistics.median(redraw), 2),
            "redraw_final_ms_p90": round(sorted(redraw)[int(0.9 * len(redraw))], 2),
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
