"""The ament package ros2/ekf_slam: colcon (from PyPI) builds and installs it, and the ament
index finds the executables, parameter files, RViz configuration and launch files where
`ros2 run` and `ros2 launch` look.

launch and launch_ros are not on PyPI, so the launch files are run against a recorder of
the few launch classes they use: every Node they start must name an installed executable
of an installed package, and every file they pass must exist."""
import os
import subprocess
import sys
import types
from pathlib import Path

import pytest

from conftest import BIN_DIR, REPO

PACKAGE = "ekf_slam"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    ws = tmp_path_factory.mktemp("colcon_ws")
    (ws / "src").mkdir()
    (ws / "src" / PACKAGE).symlink_to(REPO / "ros2" / PACKAGE)
    venv_bin = Path(sys.executable).parent
    env = dict(os.environ, PATH=f"{venv_bin}:{os.environ['PATH']}")
    env["CMAKE_PREFIX_PATH"] = env.get("AMENT_PREFIX_PATH", "")
    # The binaries the suite tests (already built): the package's cargo build is skipped.
    cmd = [str(venv_bin / "colcon"), "build", "--base-paths", "src",
           "--event-handlers", "console_direct-",
           "--cmake-args", f"-DEKF_SLAM_BIN_DIR={BIN_DIR}", "-DBUILD_TESTING=OFF",
           f"-DPython3_EXECUTABLE={sys.executable}"]
    res = subprocess.run(cmd, cwd=ws, env=env, capture_output=True, text=True, timeout=300)
    if res.returncode != 0:
        log = ws / "log" / "latest_build" / PACKAGE / "stdout_stderr.log"
        detail = log.read_text()[-4000:] if log.exists() else res.stdout[-4000:]
        pytest.fail(f"colcon build failed:\n{detail}\n{res.stderr[-2000:]}")
    return ws / "install"


def ament_lookup(install, code):
    """Runs `code` in a Python that sees the installed package (as after
    `source install/setup.bash`) and returns its stdout."""
    env = dict(os.environ)
    env["AMENT_PREFIX_PATH"] = f"{install / PACKAGE}:{env.get('AMENT_PREFIX_PATH', '')}"
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return res.stdout.strip()


def test_ament_index_lists_the_package_and_its_executables(installed):
    prefix = Path(ament_lookup(installed, (
        "from ament_index_python.packages import get_package_prefix as p; "
        f"print(p('{PACKAGE}'))")))
    assert prefix == installed / PACKAGE
    for exe in ("slam_node", "sim_node"):
        path = prefix / "lib" / PACKAGE / exe
        assert path.is_file() and os.access(path, os.X_OK), f"{path} is not an executable"
        assert path.read_bytes() == (BIN_DIR / exe).read_bytes(), f"{exe} is not the built one"
    share = Path(ament_lookup(installed, (
        "from ament_index_python.packages import get_package_share_directory as s; "
        f"print(s('{PACKAGE}'))")))
    for f in ("package.xml", "config/slam_node.yaml", "config/sim_node.yaml",
              "config/ekf_slam.rviz", "launch/slam.launch.py", "launch/demo.launch.py",
              "config/scenarios/lab_yard.yaml"):
        assert (share / f).is_file(), f"share/{PACKAGE}/{f} is missing"
    assert (share / "config" / "slam_node.yaml").read_text() == (
        REPO / "config" / "slam_node.yaml").read_text()


# ------------------------------------------------------------------ the launch files
class _Recorded:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


def _launch_modules(share_of):
    """The launch / launch_ros names the launch files import, as recorders; substitutions
    evaluate the way launch would, with launch arguments at their defaults."""
    defaults = {}

    class DeclareLaunchArgument(_Recorded):
        def __init__(self, name, default_value=None, **kw):
            super().__init__(name, default_value=default_value, **kw)
            defaults[name] = default_value

    class LaunchConfiguration(_Recorded):
        def value(self):
            return evaluate(defaults[self.args[0]])

    class FindPackageShare(_Recorded):
        def value(self):
            return share_of(self.args[0])

    class PathJoinSubstitution(_Recorded):
        def value(self):
            return os.path.join(*[evaluate(p) for p in self.args[0]])

    def evaluate(x):
        return x.value() if hasattr(x, "value") else x

    mods = {
        "launch": {"LaunchDescription": _Recorded},
        "launch.actions": {"DeclareLaunchArgument": DeclareLaunchArgument},
        "launch.conditions": {"IfCondition": _Recorded},
        "launch.substitutions": {"LaunchConfiguration": LaunchConfiguration,
                                 "PathJoinSubstitution": PathJoinSubstitution},
        "launch_ros.actions": {"Node": type("Node", (_Recorded,), {})},
        "launch_ros.substitutions": {"FindPackageShare": FindPackageShare},
    }
    out = {}
    for name, attrs in mods.items():
        m = types.ModuleType(name)
        m.__dict__.update(attrs)
        out[name] = m
    return out, evaluate


@pytest.mark.parametrize("launch_file", ["slam.launch.py", "demo.launch.py"])
def test_launch_files_start_installed_executables_with_existing_files(installed, launch_file,
                                                                      monkeypatch):
    share = installed / PACKAGE / "share" / PACKAGE
    known = {PACKAGE: share}
    modules, evaluate = _launch_modules(lambda pkg: str(known[pkg]))
    for name, m in modules.items():
        monkeypatch.setitem(sys.modules, name, m)
    code = (share / "launch" / launch_file).read_text()
    scope = {"__name__": "launch_file"}
    exec(compile(code, launch_file, "exec"), scope)
    description = scope["generate_launch_description"]()
    nodes = [a for a in description.args[0] if type(a).__name__ == "Node"]
    ours = [n for n in nodes if n.kwargs["package"] == PACKAGE]
    assert ours, f"{launch_file} starts none of our nodes"
    for node in ours:
        exe = installed / PACKAGE / "lib" / PACKAGE / node.kwargs["executable"]
        assert exe.is_file(), f"{launch_file}: {exe} is not installed"
        for p in node.kwargs.get("parameters", []):
            if not isinstance(p, dict):
                path = Path(evaluate(p))
                assert path.is_file(), f"{launch_file}: parameter file {path} does not exist"
                # The params file keys on the node name the launch file gives.
                assert f"{node.kwargs['name']}:" in path.read_text()
