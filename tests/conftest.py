import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
sys.path.insert(0, str(Path(__file__).resolve().parent))

SHIPPED = sorted(p.stem for p in DATA.glob("*.pdb"))

# a script's lines (after `import numba.core.event as ev`) from which on every function numba
# compiles is named in `seen`: for the checks that a warm-up left nothing to compile
COMPILE_LISTENER = """
seen = []
class Seen(ev.Listener):
    def on_start(self, event):
        seen.append(getattr(getattr(event.data["dispatcher"], "py_func", None), "__name__", "?"))
    def on_end(self, event):
        pass
ev.register("numba:compile", Seen())
"""


@pytest.fixture(scope="session")
def data_dir():
    return DATA


@pytest.fixture(scope="session")
def chains():
    from foldpath.protein import load_chain

    cache = {}

    def get(pid):
        if pid not in cache:
            cache[pid] = load_chain(DATA / f"{pid}.pdb")
        return cache[pid]

    return get


@pytest.fixture(scope="session")
def install_cache(request, tmp_path_factory):
    """A numba cache holding exactly what the editable install compiles (``foldpath._build``'s
    child process, run into an empty ``NUMBA_CACHE_DIR``), built once per test session and
    shared by the pytest-xdist workers (under a file lock in the session's common temporary
    folder). Tests copy it (``copy_install_cache``), never write into it."""
    import fcntl

    from foldpath import _build

    shared = hasattr(request.config, "workerinput")
    root = tmp_path_factory.getbasetemp().parent if shared else tmp_path_factory.mktemp("shared")
    cache, done = root / "install-numba-cache", root / "install-numba-cache.done"
    with open(root / "install-numba-cache.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            shutil.rmtree(cache, ignore_errors=True)
            env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=os.pathsep.join(
                filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
            subprocess.run([sys.executable, "-c", _build.CHILD], env=env, check=True,
                           cwd=root, capture_output=True)
            done.touch()
    return cache


@pytest.fixture
def copy_install_cache(install_cache, tmp_path):
    """A private copy of ``install_cache`` under this test's temporary folder."""
    def copy(name="numba"):
        return Path(shutil.copytree(install_cache, tmp_path / name))
    return copy
