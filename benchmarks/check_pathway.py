"""A long pathway checked by the independent path checker (tests/pathcheck.py), step by step.

The checker shares no code with the kernels: for consecutive frames it measures the largest
C-alpha move after its own Kabsch superposition, and the closest approach of two C-alphas while
the chain moves along the straight torsion-space segment between them, rebuilt by its own NeRF.
Prints the figures; asserts nothing.

    python benchmarks/check_pathway.py OUT_DIR            # a fold written with --frames 1
    python benchmarks/check_pathway.py --fold FILE.pdb    # fold now, every step kept in memory
    python benchmarks/check_pathway.py --fold 6MSM.pdb --sample 1500   # swept check on a sample

With ``--sample N`` the move is still checked on every step (it is cheap) and the swept approach
on N steps drawn with ``--seed``; the sweep of one step of 1181 beads takes ~0.3 s.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from pathcheck import check_path, kabsch_max_move, read_models  # noqa: E402


def frames_of(args) -> tuple[str, list]:
    """(label, list of (p, 3) C-alpha frames, one per step)."""
    if args.fold:
        from foldpath.protein import FoldParams, fold, load_chain

        ch = load_chain(args.fold)
        t0 = time.perf_counter()
        res = fold(ch, FoldParams(frame_stride=1, seed=args.seed))
        print(f"{ch.pdb_id}: {res.status}, {res.steps} steps, route {res.route['kind']}, "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
        if res.frame_stride != 1:
            raise SystemExit("the fold kept only every few steps; nothing to check step by step")
        return ch.pdb_id, [res.frame_coords(f) for f in range(len(res.run.frames))]
    folder = Path(args.folder)
    return folder.name, read_models(folder / "trajectory.pdb")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folder", nargs="?", help="a fold's output folder (trajectory.pdb)")
    ap.add_argument("--fold", metavar="FILE", help="fold this structure (defaults) and check it")
    ap.add_argument("--sample", type=int, default=0,
                    help="sweep only this many steps, drawn with --seed (default: every step)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if not (args.folder or args.fold):
        ap.error("give an output folder or --fold FILE")
    label, models = frames_of(args)
    steps = len(models) - 1
    t0 = time.perf_counter()
    move = max(kabsch_max_move(models[k], models[k + 1]) for k in range(steps))
    print(f"{label}: {steps} steps; largest move (checker's Kabsch, every step) {move:.4f} Å "
          f"({time.perf_counter() - t0:.0f} s)", flush=True)
    t0 = time.perf_counter()
    if args.sample and args.sample < steps:
        ks = np.sort(np.random.default_rng(args.seed).choice(steps, args.sample, replace=False))
        closest = min(float(check_path([models[k], models[k + 1]])["closest"].min()) for k in ks)
        what = f"{args.sample} steps drawn with seed {args.seed}"
    else:
        closest = float(check_path(models)["closest"].min())
        what = "every step"
    print(f"{label}: closest swept approach ({what}) {closest:.4f} Å "
          f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
