"""The cores this process may use: its CPU-affinity mask, narrowed by a cgroup CPU quota.

``os.cpu_count()`` counts the machine's processors, not what a container or a ``taskset`` lets
this process run on; a pool sized by it on a 64-processor host limited to two cores would start
64 workers. Both the worker pools (``executor``) and the compile split (``_split``) size
themselves by :func:`cores`.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cores", "cgroup_cpu_quota"]


def cores(cgroup_root: str | Path = "/sys/fs/cgroup",
          proc_cgroup: str | Path = "/proc/self/cgroup") -> int:
    """The cores this process may run on: its CPU-affinity mask, less when a cgroup CPU quota
    (a container's ``--cpus``) allows fewer whole cores."""
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        n = os.cpu_count() or 1
    quota = cgroup_cpu_quota(cgroup_root, proc_cgroup)
    if quota is not None:
        n = min(n, max(1, int(quota)))
    return n


def cgroup_cpu_quota(cgroup_root: str | Path = "/sys/fs/cgroup",
                     proc_cgroup: str | Path = "/proc/self/cgroup") -> float | None:
    """The CPU quota (cores, quota / period) of this process's cgroup and its ancestors, the
    smallest of them; None when none is set or it cannot be read. cgroup v2 reads ``cpu.max``
    ("max 100000" or "150000 100000"), v1 ``cpu/cpu.cfs_quota_us`` over ``cpu.cfs_period_us``
    (−1: none)."""
    root = Path(cgroup_root)
    try:
        lines = Path(proc_cgroup).read_text().splitlines()
    except OSError:
        return None
    found = []
    for line in lines:
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _, controllers, rel = parts
        rel = rel.strip().lstrip("/")
        if controllers == "":  # v2: one unified hierarchy
            found += _quotas(root, rel, _v2_quota)
        elif "cpu" in controllers.split(","):
            base = next((root / d for d in ("cpu", "cpu,cpuacct", "cpuacct,cpu")
                         if (root / d).is_dir()), None)
            if base is not None:
                found += _quotas(base, rel, _v1_quota)
    return min(found) if found else None


def _quotas(base: Path, rel: str, read) -> list[float]:
    """Every quota set from the cgroup ``base/rel`` up to ``base`` (a parent's limit applies
    to its children too)."""
    out = []
    here = base / rel if rel else base
    while True:
        q = read(here)
        if q is not None:
            out.append(q)
        if here == base or base not in here.parents:
            return out
        here = here.parent


def _v2_quota(d: Path) -> float | None:
    try:
        quota, period = (d / "cpu.max").read_text().split()[:2]
        return None if quota == "max" else float(quota) / float(period)
    except (OSError, ValueError, ZeroDivisionError):
        return None


def _v1_quota(d: Path) -> float | None:
    try:
        quota = float((d / "cpu.cfs_quota_us").read_text())
        period = float((d / "cpu.cfs_period_us").read_text())
    except (OSError, ValueError):
        return None
    return quota / period if quota > 0 and period > 0 else None
