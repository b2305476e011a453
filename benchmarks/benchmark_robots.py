"""Benchmarks of the robot scenarios (issues 5 and 6). Prints figures; asserts nothing.

    python benchmarks/benchmark_robots.py [--sweep]

- one 50-robot run (tightness 5.485, complete information) after warm-up (target ≤ 0.5 s);
- per-step cost of independent robots against p = 10 … 400;
- one 15-robot chain run after warm-up (target ≤ 0.2 s);
- with --sweep: the full independent tightness sweep (5 × 100 runs) on all cores (target ≤ 10 min)
  and one 200-run chain sweep point (target ≤ 1 min).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from foldpath.core.integrate import run_free_bodies
from foldpath.robotics.independent import (
    ExperimentSpec, make_scenarios, packed_configuration, run_experiment, run_one, sphere_starts,
)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sweep", action="store_true")
    args = ap.parse_args()
    sc = make_scenarios(50, 5, seed=0)
    g = sc.goals[3]
    run_one(g, sc.starts[0], sc.radii, sc.workspace_radius)
    times, steps = [], []
    for k in range(5):
        t0 = time.perf_counter()
        m = run_one(g, sc.starts[k], sc.radii, sc.workspace_radius)
        times.append(time.perf_counter() - t0)
        steps.append(m["steps"])
    print(f"50 robots, tightness 5.485: {np.mean(times):.3f} s per run (mean of 5; {np.mean(steps):.0f} steps)"
          "  target ≤ 0.5 s")
    print(f"{'p':>5s} {'µs/step':>10s}")
    for p in (10, 25, 50, 100, 200, 400):
        goals = packed_configuration(p, 1.0, seed=p, fraction=0.05)
        start = sphere_starts(p, float(np.max(np.linalg.norm(goals, axis=1))) + 3, np.ones(p), 1, p)[0]
        rho0 = float(np.max(np.linalg.norm(start, axis=1))) + 4
        run_free_bodies(start, goals, np.ones(p), rho0, max_steps=2)
        t0 = time.perf_counter()
        r = run_free_bodies(start, goals, np.ones(p), rho0, max_steps=60, frame_stride=60)
        print(f"{p:5d} {(time.perf_counter() - t0) / max(r.steps, 1) * 1e6:10.1f}", flush=True)
    try:
        from foldpath.robotics.chain import bench_one_chain

        bench_one_chain()
    except ImportError:
        pass
    if args.sweep:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_experiment(ExperimentSpec(experiment="tightness", runs=100), Path(tmp) / "s", progress=False)
            print(f"independent tightness sweep, 5 × 100 runs: {time.perf_counter() - t0:.1f} s  target ≤ 600 s")
        try:
            from foldpath.robotics.chain import bench_chain_sweep

            bench_chain_sweep()
        except ImportError:
            pass


if __name__ == "__main__":
    main()
