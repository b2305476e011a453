"""The first fold's wall time in an empty numba cache, with the compile on two cores and on one.

Each run is a fresh process (`foldpath fold data/1BDD.pdb` through the API, its own empty
NUMBA_CACHE_DIR), the settings alternating; prints each run's wall and CPU (user + sys of the
process and its children) and the best of each setting. ``--light`` compares instead the
driver's final module optimised by one LLVM pipeline (the default, ``core/_finalopt.py``) and by
numba's two (``FOLDPATH_LIGHT_DRIVER=0``), both on two cores. ``--install`` times what a new
user meets: a fresh clone of this checkout's HEAD, a fresh venv, ``pip install -e .`` (which
compiles a fold's kernels, ``foldpath/_build.py``), then ``foldpath fold data/1BDD.pdb``, a batch
of 4 starts of it and a robot sweep (``robots independent --runs 3``), each timed, beside the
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


FIRST_RUNS = (("first fold", ["fold", "data/1BDD.pdb"]),
              ("first batch", ["batch", "data/1BDD.pdb", "--starts", "4", "--out", "b"]),
              ("first robot sweep", ["robots", "independent", "--runs", "3", "--out", "r"]))


def installed(settings: dict) -> tuple[float, list]:
    """(install s, [wall s of each of FIRST_RUNS, in order]) of a fresh clone of HEAD in a fresh
    venv, ``settings`` added to the install's environment."""
    with tempfile.TemporaryDirectory(prefix="foldpath-install-") as tmp:
        clone = Path(tmp) / "foldpath"
        subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
        subprocess.run([sys.executable, "-m", "venv", str(clone / ".venv")], check=True)
        env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
        t0 = time.perf_counter()
        subprocess.run([str(clone / ".venv/bin/pip"), "install", "-q", "-e", "."], cwd=clone,
                       env=dict(env, **settings), check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        inst, runs = time.perf_counter() - t0, []
        for _, argv in FIRST_RUNS:
            t1 = time.perf_counter()
            subprocess.run([str(clone / ".venv/bin/foldpath"), *argv, "--quiet"], cwd=clone,
                           env=env, check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
            runs.append(time.perf_counter() - t1)
        return inst, runs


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
                inst, runs = installed(env)
                firsts = ", ".join(f"{name} {t:5.1f} s" for (name, _), t in zip(FIRST_RUNS, runs))
                print(f"run {r + 1}, {label:23s}: install {inst:5.1f} s, {firsts}; install and "
                      f"first fold {inst + runs[0]:5.1f} s", flush=True)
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
