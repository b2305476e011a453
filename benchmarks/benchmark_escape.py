"""Local-minimum escapes compared on every structure in data/ (issue 9).

For each structure and strategy (none, random-walk, flip, auto) and seeds 0..S-1: success rate
(converged to RMSD < 0.5 Å), mean steps of the path, mean work steps (including rolled-back
attempts), mean escapes kept / attempted, mean wall time. Prints a table; asserts nothing.

    python benchmarks/benchmark_escape.py [--seeds 5]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from foldpath.protein import FoldParams, fold, load_chain
from foldpath.protein.fold import warm_up

ROOT = Path(__file__).resolve().parents[1]
STRATEGIES = ("none", "random-walk", "flip", "auto")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--ids", nargs="*")
    args = ap.parse_args()
    ids = args.ids or sorted(p.stem for p in (ROOT / "data").glob("*.pdb"))
    warm_up()
    print(f"{'pdb':5s} {'p':>4s} {'strategy':12s} {'success':>8s} {'steps':>7s} {'work':>7s} "
          f"{'kept':>5s} {'tried':>6s} {'RMSD':>6s} {'wall s':>7s}")
    for pid in ids:
        ch = load_chain(ROOT / "data" / f"{pid}.pdb")
        for strategy in STRATEGIES:
            rows = []
            for seed in range(1 if strategy == "none" else args.seeds):
                t0 = time.perf_counter()
                r = fold(ch, FoldParams(escape=strategy, seed=seed))
                rows.append((r.status == "converged" and r.final_rmsd < 0.5, r.steps, r.run.work_steps,
                             sum(e["accepted"] for e in r.run.escapes), len(r.run.escapes),
                             r.final_rmsd, time.perf_counter() - t0))
            a = np.array(rows, dtype=float)
            print(f"{pid:5s} {ch.n_residues:4d} {strategy:12s} {a[:, 0].mean():8.0%} {a[:, 1].mean():7.0f} "
                  f"{a[:, 2].mean():7.0f} {a[:, 3].mean():5.1f} {a[:, 4].mean():6.1f} {a[:, 5].mean():6.2f} "
                  f"{a[:, 6].mean():7.2f}", flush=True)


if __name__ == "__main__":
    main()
