"""Scale of the APF path (issue 7): per-step cost against p, serial and parallel pair loops,
fitted exponent, steps to converge and whole-run time. Prints a table; asserts nothing.

    python benchmarks/benchmark_scale.py [--sizes 60 120 250 500 1000 2000] [--fold [--check N]]
                                         [--shapes SEED,HELIX,LOOP ...] [--cli]

p = 60 and 108 are real chains (1BDD, 1A2P); the others are synthetic helix-bundle natives built
with the kinematics (foldpath.protein.synthetic; ``--shapes`` folds several bundles of each size:
seeds, helix and loop lengths). Per-step cost is timed over 40 steps from the
extended start with escapes off (the thesis's step rule). --fold also folds every size from the
extended start with `foldpath fold`'s defaults (continuous motion, auto escapes; --thesis-rule:
the thesis's rule with the k escape and a 20-step window) and reports the largest bead move per
step after superposing consecutive frames (median and max, Å; every step stored), the route
(forward, or the reversed unfolding when the forward flow jams) and the wall time of the fold;
--check N adds the independent path checker on N steps drawn with seed 0. --cli times
``foldpath fold`` end to end on the 1000-bead bundle written as a PDB file, with its peak memory.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numba
import numpy as np

from foldpath.core import EscapePolicy, StepRule, run_chain
from foldpath.core import geometry as G
from foldpath.errors import ParameterError
from foldpath.protein import FoldParams, extended_start, fold, load_chain
from foldpath.protein.fold import LONG_CHAIN_ESCAPE
from foldpath.protein.synthetic import helix_bundle

ROOT = Path(__file__).resolve().parents[1]
REAL = {60: "1BDD", 108: "1A2P"}


def chain_of(p, shape=(0, 18, 4)):
    """The real chain of size p, else the helix bundle of ``shape`` (seed, helix, loop)."""
    seed, helix, loop = shape
    return (load_chain(ROOT / "data" / f"{REAL[p]}.pdb") if p in REAL
            else helix_bundle(p, helix=helix, loop=loop, seed=seed))


def shape_of(text: str) -> tuple[int, int, int]:
    try:
        seed, helix, loop = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give seed,helix,loop (three whole numbers)")
    return seed, helix, loop


def per_step(ch, parallel, steps=40):
    args = (extended_start(ch), ch.torsions, ch.lengths, np.full(ch.n_residues, 1.5))
    kw = dict(rule=StepRule(max_steps=steps), escape=EscapePolicy(strategy="none"),
              frame_stride=steps, parallel=parallel)
    run_chain(*args, **{**kw, "rule": StepRule(max_steps=2)})
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        r = run_chain(*args, **kw)
        best = min(best, (time.perf_counter() - t0) / max(r.steps, 1))
    return best


def fold_row(ch, thesis_rule=False, check=0):
    """Fold with the defaults (`foldpath fold`'s), or the thesis's step rule with the k escape
    and a 20-step window (the long-chain settings of the thesis rule). Every step is stored, so
    the largest bead move is measured per step (superposed consecutive frames). With ``check``,
    the independent checker (tests/pathcheck.py: its own Kabsch and NeRF, each step walked in 10
    sub-steps) reads ``check`` steps drawn with seed 0 (every step if the path is shorter)."""
    params = FoldParams(bead_cap=0.0, **LONG_CHAIN_ESCAPE) if thesis_rule else FoldParams()
    t0 = time.perf_counter()
    r = fold(ch, replace(params, frame_stride=1))
    wall = time.perf_counter() - t0
    nt = ch.n_residues - 2
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # the fold's, before ours
    moves, a = [], None  # consecutive frames only: the measurement holds no (F, p, 3) array
    for w in r.run.frames:
        b = G.local_coords(ch.lengths, w[:nt], w[nt:])
        if a is not None:
            moves.append(np.linalg.norm(G.superpose(b, a) - a, axis=1).max())
        a = b
    mx = max(moves) if moves else 0.0
    route = "reversed" if r.route["kind"] == "reversed-unfolding" else "forward"
    line = (f"  {r.steps:5d}  {r.status:9s} {route:8s} {r.final_rmsd:6.2f} {wall:7.1f}"
            f" {len(r.run.escapes):4d} {np.median(moves) if moves else 0.0:9.2f} {mx:6.2f}"
            f"  fold peak {peak:.0f} MB")
    if check and len(r.run.frames) > 1:
        sys.path.insert(0, str(ROOT / "tests"))
        from pathcheck import check_path

        n = len(r.run.frames) - 1
        idx = np.arange(n) if n <= check else np.sort(
            np.random.default_rng(0).choice(n, size=check, replace=False))
        c = [check_path([r.frame_coords(i), r.frame_coords(i + 1)]) for i in idx]
        line += (f"  checked {len(idx)} steps: move ≤ {max(x['max_move'].max() for x in c):.2f} Å,"
                 f" closest {min(x['closest'].min() for x in c):.2f} Å")
    return line


def cli_row(p=1000, seed=0):
    with tempfile.TemporaryDirectory() as tmp:
        pdb = f"{tmp}/SYN{p}.pdb"
        subprocess.run([sys.executable, "-m", "foldpath.protein.synthetic", str(p), "--seed", str(seed),
                        "--out", pdb], check=True)
        cmd = ["foldpath", "fold", pdb, "--frames", "100", "--out", f"{tmp}/out", "--quiet"]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True)
        wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"CLI: foldpath fold SYN{p}.pdb --frames 100: {wall:.1f} s end to end, "
          f"peak memory {peak:.0f} MB")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[60, 120, 250, 500, 1000, 2000])
    ap.add_argument("--fold", action="store_true")
    ap.add_argument("--cli", action="store_true")
    ap.add_argument("--check", type=int, default=0, metavar="N",
                    help="with --fold: the independent checker on N sampled steps of each path")
    ap.add_argument("--thesis-rule", action="store_true",
                    help="fold with the thesis's step rule (k escape, 20-step window) instead")
    ap.add_argument("--shapes", type=shape_of, nargs="+", default=[(0, 18, 4)],
                    metavar="SEED,HELIX,LOOP",
                    help="the synthetic bundles folded at each size (default 0,18,4: seed 0, "
                         "helices of 18 residues, loops of 4); several give one row each")
    args = ap.parse_args()
    print(f"threads: {numba.get_num_threads()}")
    print(f"{'p':>5s} {'shape':>8s} {'serial µs/step':>15s} {'parallel µs/step':>17s} {'pairs/s (par)':>14s}"
          + ("  steps  status    route      RMSD  wall s  esc  move Å/step (median, max)" if args.fold else ""))
    rows = []
    for p in args.sizes:
        for shape in ([None] if p in REAL else args.shapes):
            try:
                ch = chain_of(p) if shape is None else chain_of(p, shape)
            except ParameterError as e:  # a shape the generator cannot build: its row says so
                print(f"{p:5d} {','.join(map(str, shape)):>8s}  not built: {e}", flush=True)
                continue
            ts = per_step(ch, False)
            tp = per_step(ch, True)
            pairs = (p - 1) * (p - 2) / 2
            label = REAL[p] if shape is None else ",".join(map(str, shape))
            line = f"{p:5d} {label:>8s} {ts * 1e6:15.1f} {tp * 1e6:17.1f} {pairs / tp:14.3e}"
            if args.fold:
                line += fold_row(ch, args.thesis_rule, args.check)
            print(line, flush=True)
            rows.append((p, ts, tp))
    a = np.array([(p, ts, tp) for p, ts, tp in rows if p >= 250])
    if len(a) and len(np.unique(a[:, 0])) >= 2:  # two sizes at least, not two shapes of one
        es = np.polyfit(np.log(a[:, 0]), np.log(a[:, 1]), 1)[0]
        ep = np.polyfit(np.log(a[:, 0]), np.log(a[:, 2]), 1)[0]
        print(f"fitted exponent of per-step time, p = 250 … {int(a[-1, 0])}: serial {es:.2f}, "
              f"parallel {ep:.2f} (target ≤ 2.2)")
    if args.cli:
        cli_row()
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
