"""The physics core of drill_sim_ros: numpy/scipy/numba only, no ROS import.

Compiled kernels are cached on disk by numba (``cache=True``). numba keys each cache entry on
its own source file only, so a kernel that calls kernels of other modules (the fused step, the
rig loop) would keep a stale compiled copy of them after they change. At import, the core
therefore hashes the sources of all kernel modules (those that use ``numba.njit``) and drops
the cached kernels when the hash differs from the one stored beside them.
"""

from __future__ import annotations

import hashlib
from pathlib import Path


def _refresh_kernel_cache() -> None:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha1()
    # Every module that defines a kernel (found, not listed: a new one cannot be forgotten).
    for path in sorted(here.glob("*.py")):
        source = path.read_bytes()
        if b"numba.njit" in source:
            digest.update(path.name.encode() + source)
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
