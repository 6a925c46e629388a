"""The lab view in a real browser: `ekf-slam demo --web` on lab_yard, driven from headless
Chromium through the DevTools protocol.

The page is stepped through the paused simulator, and the numbers it displays (model
time, step, position and heading error, map RMS, landmarks initialized) must be the
run's own numbers for that step: the per-step CSV the demo writes at the end
(steps_ekf_slam.csv, the same rows as `ekf-slam run lab_yard`). Also: a second page sees the
same frames, a second server on the same port fails with a clear message, and a
screenshot of the page is kept (WEB_VIEW_SCREENSHOT=path copies it, e.g. to
docs/web_view.png).

Needs the `chromium` Debian package (.ci/run installs it) and websocket-client (setup.sh).
"""
import csv
import json
import math
import os
import shutil
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

from conftest import BIN_DIR, CONFIG_DIR, REPO, wait_until

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
if os.environ.get("CI") == "true":
    # CI installs both (.ci/run, setup.sh): missing there is a failure, not a skip.
    import websocket
    assert CHROMIUM, "chromium is not installed (.ci/run installs the Debian package)"
else:
    websocket = pytest.importorskip("websocket")
    pytestmark = pytest.mark.skipif(CHROMIUM is None,
                                    reason="needs chromium (apt-get install chromium)")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def http_json(url, method="GET"):
    req = urllib.request.Request(url, method=method)
    with urllib.request.urlopen(req, timeout=5) as r:
        return json.loads(r.read().decode())


class Page:
    """One browser tab over the DevTools protocol."""

    def __init__(self, ws_url):
        self.ws = websocket.create_connection(ws_url, timeout=30, suppress_origin=True)
        self.n = 0

    def call(self, method, **params):
        self.n += 1
        self.ws.send(json.dumps({"id": self.n, "method": method, "params": params}))
        while True:
            m = json.loads(self.ws.recv())
            if m.get("id") == self.n:
                if "error" in m:
                    raise AssertionError(f"{method}: {m['error']}")
                return m["result"]

    def eval(self, expr):
        r = self.call("Runtime.evaluate", expression=expr, returnByValue=True)
        if "exceptionDetails" in r:
            raise AssertionError(f"{expr}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def close(self):
        self.ws.close()


class Browser:
    def __init__(self, tmp):
        self.port = free_port()
        self.log = open(tmp / "chromium.log", "wb")
        self.proc = subprocess.Popen(
            [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-dev-shm-usage", "--hide-scrollbars", "--window-size=1400,980",
             f"--user-data-dir={tmp / 'chromium-profile'}",
             f"--remote-debugging-port={self.port}", "about:blank"],
            stdout=self.log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            start_new_session=True)
        base = f"http://127.0.0.1:{self.port}"

        def targets():
            try:
                return [t for t in http_json(f"{base}/json/list") if t["type"] == "page"]
            except OSError:
                return None
        self.first = wait_until(targets, 60, "chromium's DevTools endpoint")[0]
        self.base = base

    def page(self, url):
        if self.first is not None:
            t, self.first = self.first, None
        else:
            t = http_json(f"{self.base}/json/new?about:blank", method="PUT")
        p = Page(t["webSocketDebuggerUrl"])
        p.target = t["id"]
        p.call("Page.enable")
        p.call("Emulation.setDeviceMetricsOverride", width=1400, height=980,
               deviceScaleFactor=1, mobile=False)
        p.call("Page.navigate", url=url)
        return p

    def close_page(self, page):
        page.close()
        urllib.request.urlopen(f"{self.base}/json/close/{page.target}", timeout=5).read()

    def close(self):
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        self.log.close()


READ = """(() => {
  // window.__view exists once app.js ran, that is once the whole page is parsed.
  if (!window.__view) return {seq: null, controls: false, status: '', time: null, viewers: null};
  const v = (id) => { const d = document.getElementById(id).dataset.value; return d === undefined ? null : Number(d); };
  const f = window.__view && window.__view.last;
  return {
    seq: f ? f.seq : null, viewers: f ? f.viewers : null,
    controls: !document.getElementById('controls').hidden,
    status: document.getElementById('status').textContent,
    time: v('time'), step: v('step'), stepText: document.getElementById('step').textContent,
    pos: v('pos-err'), posText: document.getElementById('pos-err').textContent,
    head: v('head-err'), rms: v('map-rms'), mapped: v('mapped'),
    mappedText: document.getElementById('mapped').textContent, evalT: v('eval-time'),
    rays: f ? f.sensor.rays.length : 0, update: !!(f && f.update),
    drawMs: window.__view ? window.__view.stats.drawMs.slice(-1)[0] : null,
    run: f && f.run ? f.run.id : null, seed: f && f.run ? f.run.seed : null,
    seedBox: !document.getElementById('seed-box').hidden,
    seedMsg: document.getElementById('seed-msg').textContent,
    seedBad: document.getElementById('seed-msg').classList.contains('bad'),
  };
})()"""


def start_demo_view(launcher, port, out):
    """Starts `ekf-slam demo lab_yard --web` and waits until its view offers the
    simulator's controls; returns the process and the page's URL."""
    demo = launcher.start("ekf-slam", args=["demo", "lab_yard", "--web", "--port", str(port),
                                            "--out", str(out), "--quiet", "--domain",
                                            str(launcher.domain_id)], name="demo")
    url = f"http://127.0.0.1:{port}/"

    def up():
        launcher.assert_alive()
        try:
            return http_json(url + "frame.json").get("controls", {}).get("available")
        except OSError:
            return None
    wait_until(up, 60, "the demo's view with the simulator's controls", check=launcher.assert_alive)
    return demo, url


def click(page, button):
    page.eval(f"document.getElementById('{button}').click()")


def step_once(page):
    before = page.eval(READ)["status"]
    click(page, "btn-step")
    return wait_until(
        lambda: (lambda r: r if r["status"] != before and r["status"].startswith("published") else None)(
            page.eval(READ)),
        20, "the simulator's answer to a step")


def settled(page, what):
    """Waits until the evaluator has caught up with the estimate the page shows and
    nothing changes any more."""
    def stable():
        a = page.eval(READ)
        if a["evalT"] is None or a["time"] is None:
            return None
        time.sleep(0.4)
        b = page.eval(READ)
        return b if a == b else None
    return wait_until(stable, 20, what)


def csv_rows(path):
    with open(path) as f:
        return {round(float(r["time_s"]) * 1e6): r for r in csv.DictReader(f)}


def check_against_run(shown, rows, dt):
    row = rows[round(shown["evalT"] * 1e6)]
    assert shown["step"] == round(shown["time"] / dt)
    assert shown["pos"] == pytest.approx(float(row["position_error_m"]), abs=1e-12), row
    assert abs(shown["head"]) == pytest.approx(abs(float(row["heading_error_deg"])), abs=1e-9), row
    assert shown["mapped"] == int(row["landmarks_initialized"]), row
    assert shown["mappedText"] == f"{row['landmarks_initialized']} / {row['landmarks_total']}"
    if shown["mapped"]:
        assert shown["rms"] == pytest.approx(float(row["map_rms_m"]), abs=1e-12), row
    # The formatted text is the same number.
    assert shown["posText"] == f"{float(row['position_error_m']):.3f} m"
    return row


@pytest.mark.timeout(240)
def test_lab_view_in_chromium_shows_the_runs_numbers(launcher, tmp_path):
    port = free_port()
    out = tmp_path / "out"
    demo, url = start_demo_view(launcher, port, out)

    # A second server on the same port: a clear error, no panic.
    clash = subprocess.run([str(BIN_DIR / "ekf-slam"), "view", "--port", str(port)],
                           capture_output=True, text=True, timeout=30,
                           env=launcher.env())
    assert clash.returncode != 0
    assert "already in use" in clash.stderr and "--port" in clash.stderr, clash.stderr
    assert "panicked" not in clash.stderr

    browser = Browser(tmp_path)
    try:
        page = browser.page(url)
        r = wait_until(lambda: (lambda r: r if r["controls"] and r["seq"] else None)(page.eval(READ)),
                       30, "the page's first frame with controls")
        assert r["step"] == 0 and r["stepText"] == "0 / 128"

        # Walk through the first scans one phase at a time (lab_yard: dt 0.25 s, a scan
        # every second); the fourth prediction is followed by the first observation.
        for _ in range(10):
            step_once(page)
        first = settled(page, "the evaluation of the stepped estimate")
        assert first["time"] == pytest.approx(2.0) or first["time"] > 1.0
        assert first["update"], "slam/update reached the inspection panel"

        # A second page sees the same frames.
        other = browser.page(url)
        r2 = wait_until(lambda: (lambda r: r if r["seq"] and r["viewers"] == 2 else None)(other.eval(READ)),
                        30, "the second page")
        assert r2["time"] == first["time"] and r2["pos"] == first["pos"]
        browser.close_page(other)
        wait_until(lambda: page.eval(READ)["viewers"] == 1, 10, "the closed page's slot to free")

        # Play at ×10 for a while, pause, and look again.
        page.eval("document.getElementById('speed').value = '10'")
        click(page, "btn-play")
        wait_until(lambda: page.eval(READ)["time"] >= 12.0, 60, "play to reach t = 12 s")
        click(page, "btn-pause")
        second = settled(page, "the paused page")
        assert second["time"] >= 12.0
        shot = page.call("Page.captureScreenshot", format="png")["data"]
        import base64
        png = tmp_path / "web_view.png"
        png.write_bytes(base64.b64decode(shot))
        if os.environ.get("WEB_VIEW_SCREENSHOT"):
            shutil.copy(png, os.environ["WEB_VIEW_SCREENSHOT"])

        # Run to the end so that the demo writes the run's CSV; the page stays up.
        click(page, "btn-resume")
        csv_path = out / "steps_ekf_slam.csv"
        wait_until(lambda: csv_path.exists() and csv_path.stat().st_size > 0, 120,
                   "the demo's per-step CSV", check=launcher.assert_alive)
        time.sleep(0.5)
        rows = csv_rows(csv_path)
        dt = 0.25
        check_against_run(first, rows, dt)
        check_against_run(second, rows, dt)
        final = settled(page, "the final frame")
        last = check_against_run(final, rows, dt)
        assert float(last["time_s"]) == pytest.approx(32.0)
        page.close()
    finally:
        browser.close()
    assert demo.alive(), "the demo keeps serving the view after the run"
    assert demo.stop() == 0
    log = demo.log_text()
    assert "panicked" not in log
    assert "not every estimate arrived exactly" not in log, log


def offline_rows(tmp_path, seed):
    """`ekf-slam run lab_yard --seed SEED`: the per-step rows of the offline run."""
    out = tmp_path / f"offline_{seed}"
    r = subprocess.run([str(BIN_DIR / "ekf-slam"), "run", "lab_yard", "--seed", str(seed),
                        "--out", str(out)], capture_output=True, text=True, timeout=120,
                       cwd=REPO)
    assert r.returncode == 0, r.stderr
    return csv_rows(out / "steps_ekf_slam.csv")


def submit_seed(page, text):
    page.eval(f"document.getElementById('seed').value = {json.dumps(text)}")
    click(page, "btn-seed")


@pytest.mark.timeout(240)
def test_a_new_seed_from_the_page_restarts_the_run_as_the_offline_run_of_that_seed(
        launcher, tmp_path):
    seed = 4242
    rows = offline_rows(tmp_path, seed)
    default_rows = offline_rows(tmp_path, 7)
    port = free_port()
    demo, url = start_demo_view(launcher, port, tmp_path / "out")
    browser = Browser(tmp_path)
    try:
        page = browser.page(url)
        r = wait_until(lambda: (lambda r: r if r["controls"] and r["seq"] else None)(page.eval(READ)),
                       30, "the page's first frame with controls")
        assert r["seedBox"] and r["run"] == 1, r
        first_seed = r["seed"]
        # The first run goes a little way, so that a restart has something to throw away.
        for _ in range(6):
            step_once(page)

        # Bad input: a clear message on the page, no request, no restart.
        for text, why in [("abc", "not a whole number"), ("", "enter a seed"),
                          ("-5", "not a whole number"),
                          ("9223372036854775808", "out of range"),
                          ("123456789012345678901234567890", "out of range")]:
            submit_seed(page, text)
            shown = page.eval(READ)
            assert why in shown["seedMsg"] and shown["seedBad"], (text, shown["seedMsg"])
        # A page that skips the checks (or a stale one) gets the server's answer.
        page.eval("send({cmd: 'restart', seed: '12x'})")
        wait_until(lambda: "not a whole number" in page.eval(READ)["seedMsg"], 10,
                   "the server's answer to a bad seed")
        time.sleep(0.5)
        launcher.assert_alive()
        assert page.eval(READ)["run"] == 1

        submit_seed(page, f" {seed} ")
        r = wait_until(
            lambda: (lambda r: r if r["run"] == 2 and r["controls"] and r["seedBox"] else None)(
                page.eval(READ)), 90, "the restarted run", check=launcher.assert_alive)
        assert r["seed"] == str(seed) and first_seed != r["seed"], r
        assert (r["time"] or 0.0) == 0.0, r
        assert f"seed {seed}" in page.eval("document.getElementById('source').textContent")
        # Nothing of the first run is left in the frame.
        f = page.eval("window.__view.last")
        assert len(f["belief"]["path"]) <= 1, f["belief"]["path"]
        assert all(t <= 1e-9 for t, *_ in f["nees"] + f["nis"]), (f["nees"], f["nis"])

        for _ in range(10):
            step_once(page)
        shown = settled(page, "the evaluation of the restarted run")
        row = check_against_run(shown, rows, 0.25)
        assert shown["time"] >= 2.0 and shown["mapped"] > 0, shown
        # The seed matters: the scenario's own seed gives other numbers at that step.
        other = default_rows[round(shown["evalT"] * 1e6)]
        assert float(other["position_error_m"]) != float(row["position_error_m"])
        # Stepping on still follows the offline run.
        for _ in range(6):
            step_once(page)
        later = settled(page, "the evaluation after more steps")
        assert later["evalT"] > shown["evalT"]
        check_against_run(later, rows, 0.25)
        page.close()
    finally:
        browser.close()
    assert demo.alive()
    # Ctrl-C in the middle of a run: the demo says it was interrupted, as without --web.
    assert demo.stop() == 1
    log = demo.log_text()
    assert "interrupted" in log and "restarting lab_yard with seed 4242 (run 2)" in log, log
    assert "panicked" not in log


@pytest.mark.timeout(60)
def test_view_without_a_simulator_hides_the_controls(launcher, tmp_path):
    port = free_port()
    launcher.start("ekf-slam", args=["view", "--port", str(port)], name="view")
    url = f"http://127.0.0.1:{port}/"

    def frame():
        launcher.assert_alive()
        try:
            return http_json(url + "frame.json").get("seq")
        except OSError:
            return None
    wait_until(frame, 30, "the view's first frame")
    f = http_json(url + "frame.json")
    assert f["controls"]["available"] is False and f["truth"] is None
    browser = Browser(tmp_path)
    try:
        page = browser.page(url)
        r = wait_until(lambda: (lambda r: r if r["seq"] else None)(page.eval(READ)), 30, "a frame")
        assert not r["controls"] and not r["seedBox"] and r["run"] is None
        assert not page.eval("document.getElementById('no-controls').hidden")
        # A command anyway (a stale page): answered, nothing breaks.
        page.eval("socket.send(JSON.stringify({cmd: 'step'}))")
        wait_until(lambda: "no simulator" in page.eval(READ)["status"] or
                   "no simulator" in http_json(url + "frame.json")["controls"]["status"],
                   10, "the answer to a step without a simulator")
        # A seed anyway: refused with a reason, nothing restarts.
        page.eval("socket.send(JSON.stringify({cmd: 'restart', seed: '3'}))")
        wait_until(lambda: "seed is fixed" in http_json(url + "frame.json")["controls"]["status"],
                   10, "the answer to a seed without a simulator")
        page.close()
    finally:
        browser.close()
    launcher.assert_alive()


@pytest.mark.timeout(180)
def test_view_attaches_to_the_node_binaries_and_steps_the_simulator(launcher, tmp_path):
    """`ekf-slam view` next to separate slam_node and sim_node processes (as `ros2 run`
    starts them): the controls appear once sim_node's services are found, Step and Play
    drive it, truth and belief both arrive."""
    port = free_port()
    url = f"http://127.0.0.1:{port}/"
    launcher.start("slam_node", ros_args=[
        "--params-file", CONFIG_DIR / "slam_node.yaml", "-p", "use_sim_time:=true",
        "-p", "input_reliability:=reliable"])
    launcher.start("ekf-slam", args=["view", "--port", str(port)], name="view")
    wait_until(lambda: launcher.assert_alive() or _frame(url), 30, "the view")
    launcher.start("sim_node", ros_args=[
        "--params-file", CONFIG_DIR / "sim_node.yaml", "-p", "scenario:=lab_yard",
        "-p", "start_paused:=true", "-p", "min_subscribers:=2"])
    browser = Browser(tmp_path)
    try:
        page = browser.page(url)
        wait_until(lambda: launcher.assert_alive() or page.eval(READ)["controls"], 60,
                   "the controls once sim_node is found")
        # Held at the time origin: nothing beyond t = 0 until the page steps.
        time.sleep(1.0)
        assert (page.eval(READ)["time"] or 0.0) == 0.0
        for _ in range(3):
            step_once(page)
        r = wait_until(lambda: (lambda r: r if r["time"] == 0.75 else None)(page.eval(READ)), 20,
                       "three predictions")
        assert r["step"] == 3, r
        page.eval("document.getElementById('speed').value = '5'")
        click(page, "btn-play")
        wait_until(lambda: page.eval(READ)["time"] >= 4.0, 60, "play at x5 to t = 4 s")
        click(page, "btn-pause")
        f = wait_until(lambda: (lambda f: f if f["controls"]["playing"] is None else None)(
            page.eval("window.__view.last")), 10, "the play to stop")
        assert f["truth"] is not None and len(f["truth"]["landmarks"]) == 4
        assert f["belief"]["landmarks"], "landmarks mapped by the first scans"
        held = f["time_s"]
        time.sleep(1.0)
        assert page.eval("window.__view.last")["time_s"] == held, "paused means paused"
        page.close()
    finally:
        browser.close()
    launcher.assert_alive()


def _frame(url):
    try:
        return http_json(url + "frame.json").get("seq")
    except OSError:
        return None
