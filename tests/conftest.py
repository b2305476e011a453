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
