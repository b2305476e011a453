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


def test_adopt_copies_only_the_functions_this_process_has_no_index_for(tmp_path):
    from foldpath.core._split import _adopt

    theirs, mine = tmp_path / "theirs", tmp_path / "mine"
    theirs.mkdir()
    mine.mkdir()
    for name, data in [("f-3.py311.nbi", b"f index"), ("f-3.py311.1.nbc", b"f code"),
                       ("f-3.py311.2.nbc", b"f code 2"), ("g-9.py311.nbi", b"their g index"),
                       ("g-9.py311.1.nbc", b"their g code"), ("stray.txt", b"x")]:
        (theirs / name).write_bytes(data)
    (mine / "g-9.py311.nbi").write_bytes(b"my g index")
    (mine / "g-9.py311.1.nbc").write_bytes(b"my g code")
    _adopt({"/src": str(theirs), "/elsewhere": str(theirs)}, {"/src": mine})
    got = {p.name: p.read_bytes() for p in mine.iterdir()}
    assert got == {"f-3.py311.nbi": b"f index", "f-3.py311.1.nbc": b"f code",
                   "f-3.py311.2.nbc": b"f code 2", "g-9.py311.nbi": b"my g index",
                   "g-9.py311.1.nbc": b"my g code"}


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


_COLD = """
import json, sys
import numpy as np
from foldpath.api import load
from foldpath.core import _driver
from foldpath.protein.fold import FoldParams, fold
r = fold(load(sys.argv[1]), FoldParams())
stats = {n: [sum(getattr(_driver, n).stats.cache_hits.values()),
             sum(getattr(_driver, n).stats.cache_misses.values())] for n in _driver.HALF}
np.save(sys.argv[2], r.run.frames)
print(json.dumps(stats))
"""


@pytest.mark.integration
def test_a_cold_compile_on_two_cores_loads_the_second_process_kernels_and_folds_the_same(tmp_path):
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
    # each callee the second process compiled was loaded from its cache files, none compiled here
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

_CHILD = '''
import json, sys
sys.path.insert(0, sys.argv[1])
import splitmod
splitmod.g(1.0)  # compiled and saved in the cache NUMBA_CACHE_DIR names
print("noise")
print(json.dumps({sys.argv[1]: splitmod.g._cache._cache_path}))
'''


@pytest.mark.parametrize("child", ["works", "fails"])
def test_a_callee_comes_from_the_second_process_or_is_compiled_here(tmp_path, monkeypatch, child):
    from foldpath.core import _split

    src = tmp_path / "src"
    src.mkdir()
    (src / "splitmod.py").write_text(_MODULE)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    monkeypatch.delenv(_split.ENV, raising=False)
    monkeypatch.setattr(_split, "cores", lambda: 2)
    monkeypatch.syspath_prepend(str(src))
    code = _CHILD if child == "works" else "import sys; sys.exit(3)"
    import numba

    with monkeypatch.context() as m:
        m.setattr(numba.config, "CACHE_DIR", str(tmp_path / "mine"))
        import splitmod

        assert _split.is_cold(splitmod.f, (1.0,))
        with _split.second_core(splitmod.f, (1.0,), [splitmod.g],
                                ["-c", code, str(src.resolve())]) as on:
            assert on
            assert splitmod.f(1.0) == 3.0
        hits = sum(splitmod.g.stats.cache_hits.values())
        misses = sum(splitmod.g.stats.cache_misses.values())
        assert (hits, misses) == ((1, 0) if child == "works" else (0, 1))
        assert not _split.is_cold(splitmod.f, (1.0,))
    sys.modules.pop("splitmod", None)


def test_a_second_process_that_hangs_is_given_up(tmp_path, monkeypatch):
    from foldpath.core import _split

    src = tmp_path / "src"
    src.mkdir()
    (src / "hangmod.py").write_text(_MODULE)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    monkeypatch.delenv(_split.ENV, raising=False)
    monkeypatch.setattr(_split, "cores", lambda: 2)
    monkeypatch.setattr(_split, "TIMEOUT", 0.5)
    monkeypatch.syspath_prepend(str(src))
    import numba

    with monkeypatch.context() as m:
        m.setattr(numba.config, "CACHE_DIR", str(tmp_path / "mine"))
        import hangmod

        with _split.second_core(hangmod.f, (1.0,), [hangmod.g],
                                ["-c", "import time; time.sleep(60)"]) as on:
            assert on
            assert hangmod.f(1.0) == 3.0  # compiled here after half a second
        assert sum(hangmod.g.stats.cache_misses.values()) == 1
    sys.modules.pop("hangmod", None)
