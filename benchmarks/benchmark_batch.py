"""Benchmark of `foldpath batch`: 250 perturbed starts of 1BDD with 1 and 2 local workers.

Prints wall time, starts per second and the parallel efficiency from 1 to 2 workers (target:
250 starts in ≤ 30 s on this 2-core machine). Asserts nothing.

    python benchmarks/benchmark_batch.py [--starts 250]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from foldpath.protein import FoldParams, apply_regions, load_chain
from foldpath.protein.batch import BatchSpec, run_batch
from foldpath.protein.fold import warm_up

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--starts", type=int, default=250)
    args = ap.parse_args()
    ch = apply_regions(load_chain(ROOT / "data" / "1BDD.pdb"), preset="thesis")
    spec = BatchSpec(starts=args.starts, seed=1, params=FoldParams(min_separation=2))
    warm_up()
    times = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_batch(ch, spec, Path(tmp) / "b", workers=workers, progress=False)
            times[workers] = time.perf_counter() - t0
        print(f"{args.starts} starts of 1BDD, {workers} worker(s): {times[workers]:6.2f} s wall, "
              f"{args.starts / times[workers]:7.1f} starts/s", flush=True)
    eff = times[1] / (2 * times[2])
    print(f"parallel efficiency 1 → 2 workers: {eff:.0%}  (target: 250 starts ≤ 30 s)")


if __name__ == "__main__":
    main()
