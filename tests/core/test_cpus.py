"""The cores a process may use (foldpath/core/cpus.py): the affinity mask, capped by a cgroup
CPU quota read from fake v1 and v2 trees."""

import os

import pytest


def _cgroup(tmp_path, proc_lines, files):
    """A fake cgroup tree: ``files`` maps paths under the root to their text."""
    root = tmp_path / "cgroup"
    for rel, text in files.items():
        f = root / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(text)
    root.mkdir(exist_ok=True)
    proc = tmp_path / "proc_cgroup"
    proc.write_text("\n".join(proc_lines) + "\n")
    return root, proc


@pytest.mark.parametrize("proc_lines, files, quota", [
    (["0::/"], {"cpu.max": "max 100000\n"}, None),  # v2, no limit
    (["0::/"], {"cpu.max": "150000 100000\n"}, 1.5),  # v2, docker --cpus 1.5
    # v2, the limit set on a parent of the process's own cgroup
    (["0::/job/step"], {"job/cpu.max": "100000 100000\n", "job/step/cpu.max": "max 100000\n"},
     1.0),
    # v2, both set: the smaller applies
    (["0::/job/step"], {"job/cpu.max": "300000 100000\n", "job/step/cpu.max": "50000 100000\n"},
     0.5),
    # v1, cpu and cpuacct mounted together
    (["4:memory:/x", "2:cpu,cpuacct:/"], {"cpu,cpuacct/cpu.cfs_quota_us": "200000\n",
                                           "cpu,cpuacct/cpu.cfs_period_us": "100000\n"}, 2.0),
    (["1:cpu:/"], {"cpu/cpu.cfs_quota_us": "-1\n", "cpu/cpu.cfs_period_us": "100000\n"}, None),
    (["0::/"], {"cpu.max": "garbage\n"}, None),  # unreadable: no quota, not an error
])
def test_the_cgroup_cpu_quota_is_read_from_v1_and_v2_files(tmp_path, proc_lines, files, quota):
    from foldpath.core.cpus import cgroup_cpu_quota

    root, proc = _cgroup(tmp_path, proc_lines, files)
    assert cgroup_cpu_quota(root, proc) == quota


def test_cores_is_the_affinity_mask_capped_by_the_quota(tmp_path):
    from foldpath.core.cpus import cores

    mask = len(os.sched_getaffinity(0))
    root, proc = _cgroup(tmp_path, ["0::/"], {"cpu.max": "max 100000\n"})
    assert cores(root, proc) == mask
    root, proc = _cgroup(tmp_path / "b", ["0::/"], {"cpu.max": "150000 100000\n"})
    assert cores(root, proc) == 1  # 1.5 cores of quota: one whole core for a second process
    root, proc = _cgroup(tmp_path / "c", ["0::/"], {"cpu.max": "20000 100000\n"})
    assert cores(root, proc) == 1
    assert cores(tmp_path / "none", tmp_path / "missing") == mask
