"""Harness of the interop suite: our node binaries as child processes, rclpy peers.

Run it through `scripts/interop/run_suite.sh`, which sets up the venv, builds the binaries
and starts pytest inside a private network namespace. Environment it reads:

  INTEROP_BIN_DIR         where `slam_node` and `sim_node` are (default: <repo>/target/release)
  INTEROP_DOMAIN_BASE     first ROS_DOMAIN_ID the suite uses (default 120); every test gets
                          its own domain (base + n), so a node left over from one test can
                          never feed the next
  INTEROP_TEST_TIMEOUT_S  hard limit per test (default 180)
  INTEROP_KEEP_LOGS       directory to copy the node logs to (default: pytest's tmp dirs)

Every DDS participant must stay on this machine: the session refuses to start unless the
only network interface it can see is `lo` (i.e. it runs inside `unshare -n`).
"""
import itertools
import os
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BIN_DIR = Path(os.environ.get("INTEROP_BIN_DIR", REPO / "target" / "release"))
CONFIG_DIR = REPO / "config"
DOMAIN_BASE = int(os.environ.get("INTEROP_DOMAIN_BASE", "120"))
TEST_TIMEOUT_S = float(os.environ.get("INTEROP_TEST_TIMEOUT_S", "180"))

_domains = itertools.count(DOMAIN_BASE)


# --------------------------------------------------------------------------- session guard
def visible_interfaces():
    """Network interfaces of this process's network namespace.

    (/proc/self/net/dev, not /sys/class/net: sysfs shows the namespace it was mounted in.)"""
    with open("/proc/self/net/dev") as f:
        return sorted(line.split(":", 1)[0].strip() for line in f.readlines()[2:])


def pytest_sessionstart(session):
    ifaces = visible_interfaces()
    if ifaces != ["lo"]:
        raise pytest.UsageError(
            f"interop suite: refusing to run DDS outside a private network namespace "
            f"(interfaces visible: {ifaces}); use scripts/interop/run_suite.sh"
        )
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")


@pytest.fixture(autouse=True)
def _hard_timeout(request):
    """Fails a test that runs longer than INTEROP_TEST_TIMEOUT_S (bounded suite time)."""
    limit = float(request.node.get_closest_marker("timeout").args[0]) if request.node.get_closest_marker("timeout") else TEST_TIMEOUT_S

    def on_alarm(signum, frame):
        raise TimeoutError(f"test exceeded its {limit:.0f} s limit")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def pytest_configure(config):
    config.addinivalue_line("markers", "timeout(seconds): per-test hard limit")
    config.addinivalue_line("markers", "known_issue_strict: a known issue run strictly")


def new_domain():
    """A ROS_DOMAIN_ID no other test of this session uses."""
    d = next(_domains)
    if d > 232:
        raise RuntimeError("interop suite: ran out of domain IDs")
    return d


# --------------------------------------------------------------------------- waiting
def wait_until(pred, timeout, what, poll=0.02, on_timeout=None, check=None):
    """Polls pred() until it is truthy (returns its value) or fails after `timeout` s.

    `check()` runs before every poll and may raise to fail early (e.g. a node died)."""
    deadline = time.monotonic() + timeout
    while True:
        if check:
            check()
        v = pred()
        if v:
            return v
        if time.monotonic() > deadline:
            extra = on_timeout() if on_timeout else ""
            raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}{extra}")
        time.sleep(poll)


# --------------------------------------------------------------------------- node processes
def _die_with_parent():
    """In the child before exec: SIGKILL it if pytest dies (even by SIGKILL or the suite's
    `timeout`), so no node outlives the suite."""
    import ctypes

    PR_SET_PDEATHSIG = 1
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


class NodeProcess:
    """One of our binaries, started as a user would, in its own process group."""

    def __init__(self, name, argv, env, log_path):
        self.name = name
        self.argv = [str(a) for a in argv]
        self.log_path = Path(log_path)
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(
            self.argv,
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=True,
            preexec_fn=_die_with_parent,
        )
        self.stop_returncode = None

    def alive(self):
        return self.proc.poll() is None

    def log_text(self):
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""

    def log_tail(self, n=40):
        lines = self.log_text().splitlines()
        return "\n".join(lines[-n:])

    def describe(self):
        state = "running" if self.alive() else f"exited with {self.proc.returncode}"
        return f"\n--- {self.name} ({state}): {' '.join(self.argv)}\n{self.log_tail()}\n---"

    def stop(self, timeout=10.0):
        """SIGINT (as Ctrl-C / launch does), then SIGTERM, then SIGKILL of the whole group.

        Returns the exit status after SIGINT (None if it had to be killed)."""
        if self.alive():
            self._signal(signal.SIGINT)
            try:
                self.stop_returncode = self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self._signal(signal.SIGTERM)
                try:
                    self.proc.wait(5)
                except subprocess.TimeoutExpired:
                    self._signal(signal.SIGKILL)
                    self.proc.wait(5)
        else:
            self.stop_returncode = self.proc.returncode
        # Anything the node may have forked stays in its group: make sure it is gone.
        self._signal(signal.SIGKILL)
        self._log.close()
        return self.stop_returncode

    def _signal(self, sig):
        import traceback

        with open(self.log_path.with_suffix(".signals"), "a") as f:
            f.write(f"{time.time():.3f} {signal.Signals(sig).name} alive={self.alive()}\n"
                    + "".join(traceback.format_stack(limit=6)))
        try:
            os.killpg(self.proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass


class Launcher:
    """Starts binaries with a test's domain and collects them for teardown."""

    def __init__(self, domain_id, log_dir):
        self.domain_id = domain_id
        self.log_dir = Path(log_dir)
        self.procs = []

    def env(self, extra=None):
        env = dict(os.environ)
        env["ROS_DOMAIN_ID"] = str(self.domain_id)
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        env.setdefault("RUST_BACKTRACE", "1")
        env.update(extra or {})
        return env

    def start(self, binary, ros_args=(), args=(), name=None, env=None):
        path = BIN_DIR / binary
        if not path.exists():
            pytest.fail(
                f"{path} does not exist: build it with `cargo build --release --bins` "
                f"(run_suite.sh does) or point INTEROP_BIN_DIR at it"
            )
        name = name or binary
        argv = [path, *args]
        if ros_args:
            argv += ["--ros-args", *ros_args]
        p = NodeProcess(name, argv, self.env(env), self.log_dir / f"{name}.log")
        self.procs.append(p)
        return p

    def describe(self):
        return "".join(p.describe() for p in self.procs)

    def assert_alive(self):
        dead = [p for p in self.procs if not p.alive()]
        assert not dead, "node process died:" + "".join(p.describe() for p in dead)

    def stop_all(self):
        codes = {}
        for p in reversed(self.procs):
            codes[p.name] = p.stop()
        keep = os.environ.get("INTEROP_KEEP_LOGS")
        if keep:
            dst = Path(keep) / self.log_dir.name
            shutil.copytree(self.log_dir, dst, dirs_exist_ok=True)
        return codes


# --------------------------------------------------------------------------- rclpy peer
class Recorder:
    """Every message of one subscription, with its arrival time (monotonic)."""

    def __init__(self, topic):
        self.topic = topic
        self._lock = threading.Lock()
        self._msgs = []

    def __call__(self, msg):
        with self._lock:
            self._msgs.append((time.monotonic(), msg))

    @property
    def msgs(self):
        with self._lock:
            return [m for _, m in self._msgs]

    def timed(self):
        with self._lock:
            return list(self._msgs)

    @property
    def last(self):
        with self._lock:
            return self._msgs[-1][1] if self._msgs else None

    def __len__(self):
        with self._lock:
            return len(self._msgs)

    def clear(self):
        with self._lock:
            self._msgs.clear()


class RosPeer:
    """An rclpy node (rmw_fastrtps_cpp) on its own context and domain, spun in a thread."""

    def __init__(self, domain_id, name="interop_peer"):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.domain_id = domain_id
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, name=f"spin-{name}", daemon=True)
        self._thread.start()

    def _spin(self):
        from rclpy.executors import ExternalShutdownException

        try:
            while self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except (ExternalShutdownException, Exception):  # context shut down under us
            pass

    def record(self, msg_type, topic, qos):
        rec = Recorder(topic)
        self.node.create_subscription(msg_type, topic, rec, qos)
        return rec

    def publisher(self, msg_type, topic, qos):
        return self.node.create_publisher(msg_type, topic, qos)

    def topic_types(self):
        return dict(self.node.get_topic_names_and_types())

    def wait_for_publishers(self, topic, count=1, timeout=30.0):
        return wait_until(
            lambda: self.node.count_publishers(topic) >= count, timeout,
            f"{count} publisher(s) on {topic} (graph: {sorted(self.topic_types())})")

    def wait_for_subscribers(self, publisher, count=1, timeout=30.0):
        return wait_until(
            lambda: publisher.get_subscription_count() >= count, timeout,
            f"{count} subscriber(s) on {publisher.topic_name}")

    def close(self):
        try:
            self.executor.shutdown(timeout_sec=1.0)
        except Exception:
            pass
        try:
            self.node.destroy_node()
        except Exception:
            pass
        if self.context.ok():
            self.context.try_shutdown()
        self._thread.join(timeout=5)


# --------------------------------------------------------------------------- QoS profiles
def qos_reliable(depth=1000):
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, DurabilityPolicy

    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def qos_best_effort(depth=1000):
    """A `SensorDataQoS`-style publisher: best effort, volatile."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, DurabilityPolicy

    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def qos_latched(depth=1):
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, DurabilityPolicy

    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def qos_clock():
    """What rclpy's TimeSource uses for /clock."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


def qos_rosout():
    """rcl's /rosout profile (Jazzy+): reliable, transient local, depth 1000."""
    return qos_latched(1000)


# --------------------------------------------------------------------------- fixtures
@pytest.fixture
def domain():
    return new_domain()


@pytest.fixture
def launcher(domain, tmp_path):
    lch = Launcher(domain, tmp_path)
    yield lch
    lch.stop_all()


@pytest.fixture
def peer(domain):
    p = RosPeer(domain)
    yield p
    p.close()


# --------------------------------------------------------------------------- known issues
STRICT = os.environ.get("INTEROP_STRICT", "0") == "1"


def known_issue(reason):
    """Marks a check that fails because of an interop problem already reported against our
    nodes: it runs, and shows as xfailed (XPASS once fixed). INTEROP_STRICT=1 makes it a
    plain test again, so that the problem fails the suite."""
    if STRICT:
        return pytest.mark.known_issue_strict
    return pytest.mark.xfail(reason=f"known interop issue: {reason}", strict=False)
