"""The first fold's wall time in an empty numba cache, with the compile on two cores and on one.

Each run is a fresh process (`foldpath fold data/1BDD.pdb` through the API, its own empty
NUMBA_CACHE_DIR), the settings alternating; prints each run's wall and CPU (user + sys of the
process and its children) and the best of each setting. ``--light`` compares instead the
driver's final module optimised by one LLVM pipeline (the default, ``core/_finalopt.py``) and by
numba's two (``FOLDPATH_LIGHT_DRIVER=0``), both on two cores. ``--install`` times what a new
user meets: a fresh clone of this checkout's HEAD, a fresh venv, ``pip install -e .`` (which
compiles a fold's kernels, ``foldpath/_build.py``) and ``foldpath fold data/1BDD.pdb``, beside the
same with ``FOLDPATH_PRECOMPILE=0`` (the kernels compiled by the first fold).

    python benchmarks/benchmark_first_fold.py --repeats 3 [--light | --install]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLD = ("from foldpath.api import load; from foldpath.protein.fold import FoldParams, fold; "
        "r = fold(load(%r), FoldParams()); assert r.status == 'converged', r.status")


def one(settings: dict, pdb: Path) -> tuple[float, float]:
    """(wall s, CPU s) of a fold in a fresh process and an empty cache, ``settings`` added to
    its environment."""
    with tempfile.TemporaryDirectory(prefix="foldpath-first-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, **settings,
                   PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT),
                                                            os.environ.get("PYTHONPATH")])))
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", FOLD % str(pdb)], env=env, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def installed(settings: dict) -> tuple[float, float]:
    """(install s, first fold s), wall, of a fresh clone of HEAD in a fresh venv, ``settings``
    added to the install's environment."""
    with tempfile.TemporaryDirectory(prefix="foldpath-install-") as tmp:
        clone = Path(tmp) / "foldpath"
        subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
        subprocess.run([sys.executable, "-m", "venv", str(clone / ".venv")], check=True)
        env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
        t0 = time.perf_counter()
        subprocess.run([str(clone / ".venv/bin/pip"), "install", "-q", "-e", "."], cwd=clone,
                       env=dict(env, **settings), check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        t1 = time.perf_counter()
        subprocess.run([str(clone / ".venv/bin/foldpath"), "fold", "data/1BDD.pdb"], cwd=clone,
                       env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return t1 - t0, time.perf_counter() - t1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--pdb", type=Path, default=ROOT / "data" / "1BDD.pdb")
    ap.add_argument("--light", action="store_true",
                    help="one LLVM pipeline for the driver against numba's two, on two cores")
    ap.add_argument("--install", action="store_true",
                    help="fresh clone, venv, pip install -e . and the first fold; with and "
                         "without the install's compile")
    args = ap.parse_args(argv)
    if args.install:
        for r in range(args.repeats):
            for label, env in (("compiled by the install", {}),
                               ("FOLDPATH_PRECOMPILE=0", {"FOLDPATH_PRECOMPILE": "0"})):
                inst, first = installed(env)
                print(f"run {r + 1}, {label:23s}: install {inst:5.1f} s, first fold "
                      f"{first:5.1f} s, together {inst + first:5.1f} s", flush=True)
        return 0
    if args.light:
        settings = (("one pipeline", {"FOLDPATH_COMPILE_SPLIT": "1"}),
                    ("two pipelines", {"FOLDPATH_COMPILE_SPLIT": "1",
                                       "FOLDPATH_LIGHT_DRIVER": "0"}))
    else:
        settings = (("two cores", {"FOLDPATH_COMPILE_SPLIT": "1"}),
                    ("one core", {"FOLDPATH_COMPILE_SPLIT": "0"}))
    best = {}
    for r in range(args.repeats):
        for label, env in settings:
            wall, cpu = one(env, args.pdb)
            best[label] = min(best.get(label, wall), wall)
            print(f"run {r + 1}, {label:13s}: {wall:5.1f} s wall, {cpu:5.1f} s CPU", flush=True)
    print("best: " + ", ".join(f"{k} {v:.1f} s" for k, v in best.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
