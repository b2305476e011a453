"""A cold driver compile on two cores (foldpath/core/_split.py): the second process's cache files
are adopted, only where this process has none, and the driver compiled so runs the same path."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_adopt_adds_the_entries_this_cache_lacks_beside_its_own(tmp_path):
    from numba.core.caching import IndexDataCacheFile

    from foldpath.core._split import _adopt

    theirs, mine = tmp_path / "theirs", tmp_path / "mine"
    theirs.mkdir()
    mine.mkdir()
    stamp = (123.0, 456)
    t_f = IndexDataCacheFile(str(theirs), "f-3.py311", stamp)
    t_f.save("sig a", ("their code", "a"))
    t_f.save("sig b", ("their code", "b"))
    IndexDataCacheFile(str(theirs), "g-9.py311", stamp).save("sig c", ("their code", "c"))
    m_f = IndexDataCacheFile(str(mine), "f-3.py311", stamp)
    m_f.save("sig b", ("my code", "b"))  # this cache's own entry is kept
    m_f.save("sig z", ("my code", "z"))
    (theirs / "stray.txt").write_text("x")
    _adopt({"/src": str(theirs), "/elsewhere": str(theirs)}, {"/src": mine})
    m_f = IndexDataCacheFile(str(mine), "f-3.py311", stamp)
    m_g = IndexDataCacheFile(str(mine), "g-9.py311", stamp)
    assert [m_f.load(k) for k in ("sig a", "sig b", "sig z")] == [
        ("their code", "a"), ("my code", "b"), ("my code", "z")]
    assert m_g.load("sig c") == ("their code", "c")
    # three entries of f, three data files: the adopted one numbered beside this cache's two
    assert len(list(mine.glob("f-3.py311.*.nbc"))) == 3
    assert not (mine / "stray.txt").exists()


def test_no_second_process_for_a_kernel_already_compiled(monkeypatch):
    from foldpath.core import _driver, _split
    from foldpath.core.integrate import compile_drivers, tiny_driver_inputs

    compile_drivers(plain_only=True, blocks=False)
    args = _driver.drive_args(*tiny_driver_inputs())
    assert not _split.is_cold(_driver._drive, args)
    started = []
    monkeypatch.setattr(_split.subprocess, "Popen", lambda *a, **k: started.append(a))
    with _split.second_core(_driver._drive, args, [_driver._guarded_step], ["-c", "pass"]) as on:
        assert on is False
    assert started == []


_LOADS = """
import numpy as np
from foldpath.core import _pairs, _split
args = (np.zeros((6, 3)), np.ones(6), 2, 1.0, np.zeros((20, 2), dtype=np.int64))
print(_split.is_cold(_pairs.near_pairs, args))
"""


def test_the_second_process_cache_is_seeded_with_what_this_one_has(tmp_path):
    """What this process's cache holds for a callee, the second process (its NUMBA_CACHE_DIR a
    directory of its own) loads instead of compiling it again: so a driver compiled after
    another one (the blocks after the plain loop) compiles on the second core only what is new."""
    from foldpath.core import _pairs, _split

    x = np.array([[0.0, 0, 0], [3.8, 0, 0], [7.6, 0, 0], [11.4, 0, 0], [15.2, 0, 0], [19, 0, 0]])
    _pairs.near_pairs(x, np.ones(6), 2, 1.0, np.zeros((20, 2), dtype=np.int64))  # in its cache
    env = dict(os.environ, PYTHONPATH=str(ROOT))

    def cold_there(cache):
        out = subprocess.run([sys.executable, "-c", _LOADS], env=dict(env, NUMBA_CACHE_DIR=cache),
                             capture_output=True, text=True, check=True).stdout.split()
        return out[-1] == "True"

    unseeded, seeded = tmp_path / "unseeded", tmp_path / "seeded"
    unseeded.mkdir()
    seeded.mkdir()
    assert cold_there(str(unseeded))
    _split._seed(str(seeded), [_pairs.near_pairs, _pairs.near_pairs])
    assert not cold_there(str(seeded))


_COLD = """
import json, sys
import numpy as np
from foldpath.api import load
from foldpath.core import _driver
from foldpath.core.integrate import compile_drivers
from foldpath.protein.fold import FoldParams, fold
compile_drivers(plain_only=True, serial=True, blocks=False)  # on two cores
stats = {n: [sum(getattr(_driver, n).stats.cache_hits.values()),
             sum(getattr(_driver, n).stats.cache_misses.values())] for n in _driver.HALF}
r = fold(load(sys.argv[1]), FoldParams())
np.save(sys.argv[2], r.run.frames)
print(json.dumps(stats))
"""


@pytest.mark.integration
def test_cold_compiles_on_two_cores_load_the_second_process_kernels_and_fold_the_same(tmp_path):
    from foldpath.api import load
    from foldpath.protein.fold import FoldParams, fold

    cache = tmp_path / "numba"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), FOLDPATH_COMPILE_SPLIT="1",
               PYTHONPATH=str(ROOT))
    if len(os.sched_getaffinity(0)) < 2:
        pytest.skip("one core: no second process")
    out = subprocess.run([sys.executable, "-c", _COLD, str(ROOT / "data" / "1BDD.pdb"),
                          str(tmp_path / "frames.npy")], env=env, capture_output=True, text=True,
                         check=True)
    stats = json.loads(out.stdout.strip().splitlines()[-1])
    # each callee the second process compiled was loaded from its cache entries, none compiled here
    assert stats == {"_guarded_step": [1, 0], "_slide": [1, 0]}
    # the same pathway as this process's driver (compiled, or loaded, in one process)
    here = fold(load(str(ROOT / "data" / "1BDD.pdb")), FoldParams())
    assert np.array_equal(np.load(tmp_path / "frames.npy"), here.run.frames)


_MODULE = '''
import numba

@numba.njit(cache=True)
def g(x):
    return x * 2.0

@numba.njit(cache=True)
def f(x):
    return g(x) + 1.0
'''

_CHILD = """
import json, sys
sys.path.insert(0, sys.argv[1])
import {name} as mod
mod.g(1.0)  # compiled and saved in the cache NUMBA_CACHE_DIR names
print("noise")
print(json.dumps({{sys.argv[1]: mod.g._cache._cache_path}}))
"""


def _fresh_kernels(tmp_path, monkeypatch, name):
    """(module, its folder): two cached kernels (f calls g) new to this process, cached in
    tmp_path/mine, with a second process allowed; the module is forgotten after the test."""
    import importlib

    import numba

    from foldpath.core import _split

    src = tmp_path / "src"
    src.mkdir()
    (src / f"{name}.py").write_text(_MODULE)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "mine"))
    monkeypatch.delenv(_split.ENV, raising=False)
    monkeypatch.setattr(_split, "cores", lambda: 2)
    monkeypatch.syspath_prepend(str(src))
    mod = importlib.import_module(name)
    monkeypatch.setitem(sys.modules, name, mod)  # removed again when the test ends
    return mod, src.resolve()


@pytest.mark.parametrize("child", ["works", "fails"])
def test_a_callee_comes_from_the_second_process_or_is_compiled_here(tmp_path, monkeypatch, child):
    from foldpath.core import _split

    mod, src = _fresh_kernels(tmp_path, monkeypatch, f"splitmod_{child}")
    code = _CHILD.format(name=mod.__name__) if child == "works" else "import sys; sys.exit(3)"
    assert _split.is_cold(mod.f, (1.0,))
    with _split.second_core(mod.f, (1.0,), [mod.g], ["-c", code, str(src)]) as on:
        assert on
        assert mod.f(1.0) == 3.0
    hits = sum(mod.g.stats.cache_hits.values())
    misses = sum(mod.g.stats.cache_misses.values())
    assert (hits, misses) == ((1, 0) if child == "works" else (0, 1))
    assert not _split.is_cold(mod.f, (1.0,))
    # another signature, with g's index already in this cache: the second process's entry is
    # added beside the one there
    assert _split.is_cold(mod.f, (2,))
    with _split.second_core(mod.f, (2,), [mod.g],
                            ["-c", code.replace("g(1.0)", "g(2)"), str(src)]):
        assert mod.f(2) == 5.0
    hits = sum(mod.g.stats.cache_hits.values())
    misses = sum(mod.g.stats.cache_misses.values())
    assert (hits, misses) == ((2, 0) if child == "works" else (0, 2))


def test_a_second_process_that_hangs_is_given_up(tmp_path, monkeypatch):
    from foldpath.core import _split

    mod, _ = _fresh_kernels(tmp_path, monkeypatch, "hangmod")
    monkeypatch.setattr(_split, "TIMEOUT", 0.5)
    with _split.second_core(mod.f, (1.0,), [mod.g], ["-c", "import time; time.sleep(60)"]) as on:
        assert on
        assert mod.f(1.0) == 3.0  # compiled here after half a second
    assert sum(mod.g.stats.cache_misses.values()) == 1


def test_the_block_leaves_nothing_behind_and_a_failed_start_compiles_here(tmp_path, monkeypatch):
    from foldpath.core import _split

    mod, src = _fresh_kernels(tmp_path, monkeypatch, "leavemod")
    made = []
    real_mkdtemp = _split.tempfile.mkdtemp
    monkeypatch.setattr(_split.tempfile, "mkdtemp",
                        lambda **kw: made.append(real_mkdtemp(dir=tmp_path, **kw)) or made[-1])
    cache = mod.g._cache
    with _split.second_core(mod.f, (1.0,), [mod.g],
                            ["-c", _CHILD.format(name="leavemod"), str(src)]) as on:
        assert on and mod.g._cache is not cache
    assert mod.g._cache is cache  # restored before its callee was ever needed
    assert made and not Path(made[0]).exists()  # the second process's cache removed

    def no_process(*a, **k):
        raise OSError("no more processes")

    monkeypatch.setattr(_split.subprocess, "Popen", no_process)
    with _split.second_core(mod.f, (1.0,), [mod.g], ["-c", "pass"]) as on:
        assert on is False
        assert mod.f(1.0) == 3.0
    assert len(made) == 2 and not Path(made[1]).exists()


def _half_process(tmp_path, digest):
    from foldpath.core._split import DIGEST_ENV, TMP_PREFIX

    cache = tmp_path / f"{TMP_PREFIX}x"
    cache.mkdir()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT), **{DIGEST_ENV: digest})
    proc = subprocess.Popen([sys.executable, "-m", "foldpath.core._half", "{}"], env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL)
    return proc, cache


def test_the_second_process_refuses_other_kernel_sources_and_ends_without_the_first(tmp_path):
    from foldpath.core import _jit

    proc, cache = _half_process(tmp_path, "another digest")
    out = proc.stdout.read()  # stdin kept open: its end would end the process too
    assert proc.wait(timeout=120) == 2 and out == b""  # sources changed: it compiles nothing
    proc.stdin.close()
    proc.stdout.close()
    # the same sources, but the first process goes (its end of stdin): it stops compiling
    # and removes its cache directory
    (tmp_path / "b").mkdir()
    proc, cache = _half_process(tmp_path / "b", _jit.SOURCES)
    proc.stdin.close()
    assert proc.wait(timeout=120) == 3
    assert not cache.exists()
    proc.stdout.close()
