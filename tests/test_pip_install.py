"""ROS packaging without ROS: a pip install gives what ``ros2 run drill_sim_ros drill_sim_node``
looks for — the ament index marker and an executable ``<prefix>/lib/drill_sim_ros/drill_sim_node``
(a launcher that hands over to pip's console script in ``<prefix>/bin``).

``ros2 run`` itself cannot be installed here (no ROS CLI on PyPI): the test checks the files it
needs, and runs the launcher the way ``ros2 run`` does (the file itself, executed).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "drill_sim_ros"

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("wheel") is None,
    reason="the offline wheel build needs the 'wheel' package (test extra)",
)


@pytest.fixture(scope="module")
def pip_prefix(tmp_path_factory: pytest.TempPathFactory, copy_package: Callable[..., Path]) -> Path:
    """pip install (no dependencies, offline, no build isolation) of a copy into a new prefix."""
    # the wheel build also reads pyproject.toml, and ships the ros2 run launcher
    src = copy_package(tmp_path_factory.mktemp("src") / PACKAGE, ("pyproject.toml", "launchers"))
    prefix = tmp_path_factory.mktemp("prefix")
    result = subprocess.run(
        [
            sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index",
            "--no-build-isolation", "--disable-pip-version-check", "--prefix", str(prefix),
            # without it pip first uninstalls the copy this environment runs (the tests' own)
            "--ignore-installed",
            str(src),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    # The environment the tests run in still has its own install (pip --prefix would have
    # uninstalled it, and every later test that starts a console script would fail).
    still = subprocess.run(
        [sys.executable, "-c", f"import {PACKAGE}"], cwd=prefix, capture_output=True, timeout=60
    )
    assert still.returncode == 0, still.stderr
    return prefix


def test_pip_install_has_the_ros2_run_layout(pip_prefix: Path) -> None:
    launcher = pip_prefix / "lib" / PACKAGE / "drill_sim_node"
    assert launcher.is_file()
    assert os.access(launcher, os.X_OK)
    marker = pip_prefix / "share" / "ament_index" / "resource_index" / "packages" / PACKAGE
    assert marker.is_file()
    assert (pip_prefix / "share" / PACKAGE / "package.xml").is_file()
    assert (pip_prefix / "bin" / "drill_sim_node").is_file()


def test_ros2_run_launcher_starts_the_node(pip_prefix: Path) -> None:
    # What `ros2 run drill_sim_ros drill_sim_node --help` executes: the launcher itself.
    site = next((pip_prefix / "lib").glob("python3*/site-packages"))
    env = dict(os.environ)
    env["PYTHONPATH"] = f"{site}{os.pathsep}{env.get('PYTHONPATH', '')}"
    env["AMENT_PREFIX_PATH"] = str(pip_prefix)
    result = subprocess.run(
        [str(pip_prefix / "lib" / PACKAGE / "drill_sim_node"), "--help"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "real_time_factor" in result.stdout
