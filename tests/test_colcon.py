"""ROS packaging: ``colcon build`` of a copy of the package gives the ament_python layout that
``ros2 run drill_sim_ros drill_sim_node`` needs, and ament_index finds it."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from conftest import worker_ros_domain

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "drill_sim_ros"

colcon = shutil.which("colcon", path=str(Path(sys.executable).parent)) or shutil.which("colcon")
pytestmark = pytest.mark.skipif(colcon is None, reason="colcon is not installed")


@pytest.fixture(scope="module")
def install_prefix(
    tmp_path_factory: pytest.TempPathFactory, copy_package: Callable[..., Path]
) -> Path:
    ws = tmp_path_factory.mktemp("ws")
    copy_package(ws / "src" / PACKAGE)
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    assert colcon is not None
    result = subprocess.run(
        [colcon, "build", "--base-paths", "src"],
        cwd=ws,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    # colcon falls back to a plain python build when it cannot parse package.xml: the
    # package.xml run dependencies in colcon's package index show it was read.
    deps = ws / "install" / PACKAGE / "share" / "colcon-core" / "packages" / PACKAGE
    assert "rclpy" in deps.read_text().split(":"), deps.read_text()
    log = (ws / "log" / "latest_build" / "logger_all.log").read_text()
    assert "ament_python" in log
    return ws / "install" / PACKAGE


def test_layout(install_prefix: Path) -> None:
    executable = install_prefix / "lib" / PACKAGE / "drill_sim_node"
    assert executable.is_file()
    assert os.access(executable, os.X_OK)
    marker = install_prefix / "share" / "ament_index" / "resource_index" / "packages" / PACKAGE
    assert marker.is_file()
    share = install_prefix / "share" / PACKAGE
    assert (share / "package.xml").is_file()
    assert (share / "msg_configs" / "default.yaml").is_file()
    assert (share / "launch" / "drill_sim.launch.py").is_file()


def test_ament_index_finds_the_executable(install_prefix: Path) -> None:
    # What `ros2 run` does: get_package_prefix, then <prefix>/lib/<package>/<executable>.
    code = (
        "import os, sys\n"
        "from ament_index_python.packages import get_package_prefix, get_package_share_directory\n"
        f"prefix = get_package_prefix({PACKAGE!r})\n"
        f"exe = os.path.join(prefix, 'lib', {PACKAGE!r}, 'drill_sim_node')\n"
        "assert os.access(exe, os.X_OK), exe\n"
        f"share = get_package_share_directory({PACKAGE!r})\n"
        "assert os.path.isfile(os.path.join(share, 'msg_configs', 'default.yaml'))\n"
        "print(prefix)\n"
    )
    env = dict(os.environ)
    env["AMENT_PREFIX_PATH"] = str(install_prefix)
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert Path(result.stdout.strip()) == install_prefix


def test_installed_executable_runs(install_prefix: Path) -> None:
    site = next((install_prefix / "lib").glob("python3*/site-packages"))
    env = dict(os.environ)
    env["PYTHONPATH"] = f"{site}{os.pathsep}{env.get('PYTHONPATH', '')}"
    env["AMENT_PREFIX_PATH"] = str(install_prefix)
    result = subprocess.run(
        [sys.executable, str(install_prefix / "lib" / PACKAGE / "drill_sim_node"), "--help"],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    assert "real_time_factor" in result.stdout


@pytest.mark.ros
@pytest.mark.slow  # ≈ 55 s of JIT where the source tree has no compiled kernels to hand over
def _hand_over_kernel_cache(site: Path) -> None:
    """Give the installed copy the source tree's compiled kernels (a test's shortcut).

    numba keys a cached kernel on its source file's mtime and size, which the copy and the
    install keep, so the installed kernels load instead of compiling (≈ 55 s on 2 cores);
    where the stamps differ numba compiles as it would after any install."""
    source = ROOT / PACKAGE / "core" / "__pycache__"
    target = site / PACKAGE / "core" / "__pycache__"
    if not source.is_dir():
        return
    target.mkdir(exist_ok=True)
    for path in (*source.glob("*.nbi"), *source.glob("*.nbc"), source / "kernel_sources.sha1"):
        if path.is_file():
            shutil.copy2(path, target / path.name)


def test_installed_node_runs_with_the_installed_msg_config(install_prefix: Path) -> None:
    site = next((install_prefix / "lib").glob("python3*/site-packages"))
    _hand_over_kernel_cache(site)
    env = dict(os.environ)
    env["PYTHONPATH"] = f"{site}{os.pathsep}{env.get('PYTHONPATH', '')}"
    env["AMENT_PREFIX_PATH"] = str(install_prefix)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(worker_ros_domain(27))
    result = subprocess.run(
        [
            sys.executable,
            str(install_prefix / "lib" / PACKAGE / "drill_sim_node"),
            "--ros-args",
            "-p",
            "duration_s:=0.05",
            "-p",
            "real_time_factor:=0.0",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    expected = install_prefix / "share" / PACKAGE / "msg_configs" / "default.yaml"
    assert str(expected) in result.stderr
