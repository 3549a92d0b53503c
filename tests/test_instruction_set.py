"""The instruction-set baseline (drill_sim_ros/core/instruction_set.py): the kernels' machine
code, and so the trajectory, does not depend on which CPU of the class the host is.

Each check compiles a fastmath kernel of the solver (``banded.band_matvec2``, the K0 product:
a reduction LLVM vectorises to the target's width) in a fresh process whose host CPU is made to
read as another one — a Haswell without AVX-512, an AVX-512 Skylake server, this machine — with
its own empty numba cache, and compares the machine code and the result's bytes. The control:
compiled for the host (``DRILL_SIM_ISA=host``) the code follows the CPU.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from drill_sim_ros.core.instruction_set import V2_FEATURES, V3_FEATURES, baseline_for

_SCRIPT = r"""
import hashlib, json, re, sys
import llvmlite.binding as llvm

name, keep_avx512 = sys.argv[1], sys.argv[2] == "1"
if name != "real":
    real = llvm.get_host_cpu_features()
    fake = llvm.FeatureMap()
    for key, value in real.items():
        fake[key] = bool(value) and (keep_avx512 or not key.startswith("avx512"))
    llvm.get_host_cpu_name = lambda: name
    llvm.get_host_cpu_features = lambda: fake

import drill_sim_ros  # noqa: F401  (fixes the baseline, as every entry point does)
import numpy as np
from drill_sim_ros.core.banded import band_matvec2

rng = np.random.default_rng(5)
a, b = rng.standard_normal((2, 997, 23))
xa, xb = rng.standard_normal((2, 997))
y = np.zeros(997)
band_matvec2(a, xa, b, xb, y)
asm = band_matvec2.inspect_asm(band_matvec2.signatures[0])
# the instructions, symbol names left out (their mangling carries the compile flags' text)
code = "\n".join(
    re.sub(r"_ZN\w+", "SYM", line) for line in asm.splitlines()
    if line.startswith("\t") and not line.startswith("\t.")
)
print(json.dumps({"asm": hashlib.sha1(code.encode()).hexdigest(),
                  "y": hashlib.sha1(y.tobytes()).hexdigest()}))
"""


def _compiled(tmp_path: Path, host: str, avx512: bool, *, isa: str | None = None) -> dict[str, str]:
    env = dict(os.environ)
    env["NUMBA_CACHE_DIR"] = str(tmp_path / f"cache_{host}_{avx512}_{isa}")
    for key in ("NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES", "DRILL_SIM_ISA"):
        env.pop(key, None)
    if isa is not None:
        env["DRILL_SIM_ISA"] = isa
    done = subprocess.run(
        [sys.executable, "-c", _SCRIPT, host, "1" if avx512 else "0"],
        env=env, capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    result: dict[str, str] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def _host_has_v3() -> bool:
    import platform

    import llvmlite.binding as llvm

    features = {k: bool(v) for k, v in llvm.get_host_cpu_features().items()}
    return baseline_for(platform.machine(), features) == "x86-64-v3"


@pytest.mark.skipif(not _host_has_v3(), reason="the x86-64-v3 baseline needs an x86-64-v3 CPU")
def test_the_kernels_machine_code_does_not_depend_on_the_host_cpu(tmp_path: Path) -> None:
    real = _compiled(tmp_path, "real", True)
    assert _compiled(tmp_path, "haswell", False) == real
    assert _compiled(tmp_path, "skylake-avx512", True) == real
    # the control: for the host, an AVX-512 server and a Haswell get other code
    server = _compiled(tmp_path, "skylake-avx512", True, isa="host")
    assert _compiled(tmp_path, "haswell", False, isa="host")["asm"] != server["asm"]


def test_the_baseline_is_the_highest_level_the_cpu_has() -> None:
    v3 = dict.fromkeys(V3_FEATURES, True)
    assert baseline_for("x86_64", v3) == "x86-64-v3"
    assert baseline_for("AMD64", {**v3, "avx512f": True}) == "x86-64-v3"
    assert baseline_for("x86_64", {**v3, "fma": False}) == "x86-64-v2"
    assert baseline_for("x86_64", dict.fromkeys(V2_FEATURES, True)) == "x86-64-v2"
    assert baseline_for("x86_64", {"sse2": True}) is None  # x86-64 v1: the host's code
    assert baseline_for("aarch64", v3) is None


def test_the_version_names_the_target(capsys: pytest.CaptureFixture[str]) -> None:
    from drill_sim_ros.cli import main

    assert main(["--version"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("drill-sim ") and "solver target: " in out
    if _host_has_v3() and os.environ.get("DRILL_SIM_ISA", "") != "host":
        # numpy loaded after the package (tests/conftest.py): its dispatch capped too
        assert "numba x86-64-v3 numpy X86_V3 " in out
