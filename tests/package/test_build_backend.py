"""The build backend (foldpath/_build.py): an editable install compiles what a small fold uses."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("setuptools")
from foldpath import _build  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def test_editable_build_requires_numba_unless_switched_off(monkeypatch):
    # setuptools' own list read from pyproject.toml needs a setuptools as recent as the build's
    monkeypatch.setattr(_build._setuptools, "get_requires_for_build_editable",
                        lambda config_settings=None: ["wheel"])
    monkeypatch.delenv(_build.ENV, raising=False)
    got = _build.get_requires_for_build_editable()
    assert got[0] == "wheel" and {r.split(">")[0] for r in got[1:]} == {"numpy", "numba"}
    monkeypatch.setenv(_build.ENV, "0")
    assert _build.get_requires_for_build_editable() == ["wheel"]


def test_build_editable_compiles_after_the_wheel_unless_switched_off(monkeypatch):
    calls = []
    monkeypatch.setattr(_build._setuptools, "build_editable",
                        lambda *a, **k: calls.append("wheel") or "foldpath.whl")
    monkeypatch.setattr(_build, "precompile", lambda: calls.append("compile") or True)
    monkeypatch.delenv(_build.ENV, raising=False)
    assert _build.build_editable("dist") == "foldpath.whl"
    assert calls == ["wheel", "compile"]
    monkeypatch.setenv(_build.ENV, "0")
    calls.clear()
    _build.build_editable("dist")
    assert calls == ["wheel"]


def _cache_files(d: Path) -> dict:
    return {f.name: (f.stat().st_size, f.stat().st_mtime_ns) for f in d.rglob("*")
            if f.suffix in (".nbi", ".nbc")}


@pytest.mark.integration
def test_the_install_compile_is_all_a_small_fold_compiles(copy_install_cache, tmp_path):
    """The install's child process, then a fold of protein A, in one numba cache that was empty
    before the child ran: the fold converges and adds or rewrites no cache file (it compiled
    nothing)."""
    cache = copy_install_cache()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache),
               PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    before = _cache_files(cache)
    assert before
    fold = ("from foldpath.api import load; from foldpath.protein.fold import FoldParams, fold; "
            f"r = fold(load({str(ROOT / 'data' / '1BDD.pdb')!r}), FoldParams()); "
            "assert r.status == 'converged', r.status")
    subprocess.run([sys.executable, "-c", fold], env=env, check=True, cwd=tmp_path,
                   capture_output=True)
    assert _cache_files(cache) == before


def test_the_compile_runs_with_the_target_environments_numba_when_it_has_one(monkeypatch):
    """Inside pip's build environment (its packages first through PYTHONPATH and
    PYTHONNOUSERSITE) the child leaves those out when the interpreter's own environment has
    numba and numpy, so it compiles with the versions the package will run with; otherwise it
    keeps them. A NUMBA_CACHE_DIR of the user's is kept (their folds read it)."""
    monkeypatch.setenv("PYTHONPATH", "/pip-build-env/site")
    monkeypatch.setenv("PYTHONNOUSERSITE", "1")
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/somewhere/numba")
    env = _build.compile_env()  # this test's interpreter has numba and numpy
    assert env["PYTHONPATH"] == str(_build.ROOT) and "PYTHONNOUSERSITE" not in env
    assert env["NUMBA_CACHE_DIR"] == "/somewhere/numba"
    real_run = subprocess.run

    def no_numba(cmd, **kw):
        return real_run([sys.executable, "-c", "raise SystemExit(1)"], **kw)

    monkeypatch.setattr(_build.subprocess, "run", no_numba)
    env = _build.compile_env()
    assert env["PYTHONPATH"].split(os.pathsep) == [str(_build.ROOT), "/pip-build-env/site"]
    assert env["PYTHONNOUSERSITE"] == "1"
