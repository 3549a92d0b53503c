"""The physics core of drill_sim_ros: numpy/scipy/numba only, no ROS import.

Compiled kernels are cached on disk by numba (``cache=True``). numba keys each cache entry on
its own source file only, so a kernel that calls kernels of other modules (the fused step)
would keep a stale compiled copy of them after they change. At import, the core therefore
hashes the sources of all kernel modules and drops the cached kernels when the hash differs
from the one stored beside them.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

_KERNEL_MODULES = (
    "banded.py",
    "contact.py",
    "delay_history.py",
    "fused_step.py",
    "integrator.py",
    "pdc_bit.py",
    "static_equilibrium.py",
    "statistics.py",
    "string_forces.py",
)


def _refresh_kernel_cache() -> None:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha1()
    for name in _KERNEL_MODULES:
        path = here / name
        if path.exists():
            digest.update(path.read_bytes())
    cache = here / "__pycache__"
    stamp = cache / "kernel_sources.sha1"
    token = digest.hexdigest()
    try:
        if stamp.exists() and stamp.read_text(encoding="ascii") == token:
            return
        cache.mkdir(exist_ok=True)
        for stale in (*cache.glob("*.nbi"), *cache.glob("*.nbc")):
            stale.unlink(missing_ok=True)
        stamp.write_text(token, encoding="ascii")
    except OSError:  # read-only install: numba then uses its own user cache directory
        return


_refresh_kernel_cache()
