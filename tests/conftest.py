import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
sys.path.insert(0, str(Path(__file__).resolve().parent))

SHIPPED = sorted(p.stem for p in DATA.glob("*.pdb"))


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
