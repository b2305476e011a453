"""Benchmark of `foldpath fold` on protein A (1BDD) from the extended start.

Prints, for the thesis's step rule and for the continuous rule (the default: 1 Å bead cap and the
swept guard) side by side: steps, wall and CPU time of the run after JIT warm-up (best of 50
rounds, the three run in turn in each round so that a slow moment of a shared machine falls on
all three; the median CPU time beside it), µs per step and the
largest bead move per step; then pair evaluations per second, the thesis rule in plain numpy
(tests/reference.py) and the ratio, and the end-to-end time of the command once the JIT cache is
warm. Asserts nothing: timings never fail CI.

    python benchmarks/benchmark_fold.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import reference  # noqa: E402

from foldpath.core import StepRule, run_chain  # noqa: E402
from foldpath.protein import FoldParams, extended_start, load_chain, native_contacts  # noqa: E402
from foldpath.protein.fold import warm_up  # noqa: E402


ROUNDS = 50  # interleaved rounds of the three rules: about 0.6 s


def best_of(fn, n):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def interleaved(fns, rounds):
    """Each of ``fns`` run once per round, in turn, ``rounds`` times: (wall, cpu, result) per
    name, the times in seconds of every round. Interleaved so that a slow moment of a shared
    machine falls on all of them alike, and the ratios between them hold."""
    wall = {k: [] for k in fns}
    cpu = {k: [] for k in fns}
    out = {}
    for _ in range(rounds):
        for k, fn in fns.items():
            t0, c0 = time.perf_counter(), time.process_time()
            out[k] = fn()
            cpu[k].append(time.process_time() - c0)
            wall[k].append(time.perf_counter() - t0)
    return wall, cpu, out


def main() -> None:
    ch = load_chain(ROOT / "data" / "1BDD.pdb")
    p = ch.n_residues
    w0, goal, radii = extended_start(ch), ch.torsions, np.full(p, 1.5)
    contacts = native_contacts(ch.coords, 7.0, 3)
    warm_up()
    run_chain(w0, goal, ch.lengths, radii, contacts=contacts)  # JIT warm-up
    print(f"1BDD (p = {p}, {ch.n_dof} DOF) from the extended start")
    print("  (thesis rule and continuous: γ alone; default: continuous, burial-weighted γ)")
    print(f"  {'':24s}{'thesis rule':>14s}{'continuous':>14s}{'default':>14s}")
    weights = FoldParams().gamma_weights(contacts, ch.coords)  # the default attraction's
    fns = {
        "thesis": lambda: run_chain(w0, goal, ch.lengths, radii, contacts=contacts),
        "continuous": lambda: run_chain(w0, goal, ch.lengths, radii, contacts=contacts,
                                        rule=StepRule(bead_cap=1.0)),
        "default": lambda: run_chain(w0, goal, ch.lengths, radii, contacts=contacts,
                                     rule=StepRule(bead_cap=1.0), angle_weights=weights),
    }
    wall, cpu, runs = interleaved(fns, ROUNDS)
    run, cont, dflt = runs["thesis"], runs["continuous"], runs["default"]
    t_run, t_cont, t_def = (min(wall[k]) for k in fns)
    print(f"  {'steps':24s}{run.steps:>14d}{cont.steps:>14d}{dflt.steps:>14d}")
    print(f"  {'run ms (target ≤ 10)':24s}" + "".join(f"{min(wall[k]) * 1e3:>14.2f}" for k in fns))
    print(f"  {'run ms CPU (≤ 5 cont.)':24s}" + "".join(f"{min(cpu[k]) * 1e3:>14.2f}" for k in fns))
    print(f"  {'median ms CPU':24s}" + "".join(f"{np.median(cpu[k]) * 1e3:>14.2f}" for k in fns))
    print(f"  {'per step µs':24s}{t_run / run.steps * 1e6:>14.1f}{t_cont / cont.steps * 1e6:>14.1f}"
          f"{t_def / dflt.steps * 1e6:>14.1f}")
    print(f"  {'largest bead move Å':24s}{np.nanmax(run.series['max_move']):>14.2f}"
          f"{np.nanmax(cont.series['max_move']):>14.2f}{np.nanmax(dflt.series['max_move']):>14.2f}")
    steps = run.steps
    pairs = (p - 1) * (p - 2) / 2  # pairs with j − i ≥ 2, one evaluation per step (guard included)
    print(f"  pair evaluations / s    {pairs * (steps + 1) / t_run:10.3e}  (thesis rule)")
    t_np, ref = best_of(lambda: reference.run(w0, goal, ch.lengths, radii), 1)
    print(f"  plain numpy, same path  {t_np * 1e3:8.1f} ms   ({ref[1]} steps, {ref[0]})")
    print(f"  numba speed-up          {t_np / t_run:8.1f} ×   (target ≥ 50 ×)")
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "foldpath.cli", "fold", str(ROOT / "data" / "1BDD.pdb"),
               "--out", tmp, "--quiet"]
        subprocess.run(cmd, check=True)  # warms the on-disk JIT cache
        t_cli, _ = best_of(lambda: subprocess.run(cmd, check=True), 5)
        t_help, _ = best_of(lambda: subprocess.run([sys.executable, "-m", "foldpath.cli", "--help"],
                                                   check=True, capture_output=True), 5)
    print(f"  `foldpath fold data/1BDD.pdb` end to end (warm cache) {t_cli:6.2f} s (target ≤ 3 s)")
    print(f"  `foldpath --help`                                     {t_help:6.2f} s")


if __name__ == "__main__":
    main()
