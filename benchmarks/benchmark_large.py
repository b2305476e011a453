"""`foldpath fold` of every structure file given, each in a fresh process: wall time, CPU time,
peak memory, route and steps, for one or several values of --unfold-alongside (the pathway is
the same for every value; only the time differs). Run it on an idle machine: wall time is the
figure, and a second job on a 2-core machine halves what the two threads can gain.

    python benchmarks/benchmark_large.py DIR_OR_FILES... [--alongside -1 0 10000] [--extra ARGS]

Each fold writes into a temporary folder, removed afterwards. Peak memory is the fold process's
largest resident set (its own ru_maxrss, from wait4).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def structures(paths):
    for p in map(Path, paths):
        if p.is_dir():
            yield from sorted(q for q in p.iterdir() if q.suffix.lower() in (".pdb", ".cif", ".ent"))
        else:
            yield p


def fold_once(path: Path, alongside: int, extra: list[str]) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "fold"  # a new folder: foldpath refuses one holding files it did not write
        cmd = [sys.executable, "-m", "foldpath.cli", "fold", str(path), "--out", str(out),
               "--unfold-alongside", str(alongside), *extra]
        err = Path(tmp) / "stderr.txt"
        with open(err, "w") as fh:
            t0 = time.perf_counter()
            child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=fh)
            _, status, usage = os.wait4(child.pid, 0)  # this child's own resource use
            wall = time.perf_counter() - t0
        child.returncode = os.waitstatus_to_exitcode(status)
        if child.returncode != 0:
            lines = err.read_text().strip().splitlines()
            return {"error": lines[-1] if lines else f"exit {child.returncode}"}
        summary = json.loads(next(out.rglob("summary.json")).read_text())
    return {
        "wall": wall,
        "cpu": usage.ru_utime + usage.ru_stime,
        "peak_gb": usage.ru_maxrss / 1024 ** 2,  # kB → GB
        "status": summary["status"],
        "route": summary["route"]["kind"],
        "steps": summary["steps"],
        "work": summary["work_steps"],
        "p": summary["n_residues"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("paths", nargs="+", help="structure files or folders of them")
    ap.add_argument("--alongside", type=int, nargs="+", default=[-1, 10000],
                    help="values of --unfold-alongside to time (default -1 10000)")
    ap.add_argument("--extra", nargs=argparse.REMAINDER, default=[],
                    help="further options of foldpath fold (everything after --extra)")
    args = ap.parse_args()
    print("structure    p  alongside  wall s   CPU s  peak GB  status     route               steps   work")
    for path in structures(args.paths):
        for a in args.alongside:
            r = fold_once(path, a, args.extra)
            if "error" in r:
                print(f"{path.stem:8s}  {a:>9}  error: {r['error']}")
                continue
            print(f"{path.stem:8s} {r['p']:5d}  {a:>9}  {r['wall']:6.1f}  {r['cpu']:6.1f}  "
                  f"{r['peak_gb']:7.2f}  {r['status']:9s}  {r['route']:18s} {r['steps']:6d} "
                  f"{r['work']:6d}", flush=True)


if __name__ == "__main__":
    main()
