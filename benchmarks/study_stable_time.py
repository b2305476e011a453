"""A unit's time read as when it forms for good, measured against experiment.

The package times a unit by the mean first-formation step of its native contacts
(docs/experiments.md). A contact that closes early, opens again and closes later is then read
as early. This script folds every protein of an experiments file once from the extended start
(the defaults, or ``--set`` fields), every step kept, and reads each contact's *stable*
formation step as well: the first stored step after which it stays closed (C-alpha distance
below the cutoff) to the end of the path. Each unit is timed by the mean of either reading, and
both are scored against the file beside the native-only predictors on the same pairs. It
prints a Markdown table of readings × proteins, the overall score pooled over pairs, and how
many contacts opened again after first closing. It asserts nothing.

    python benchmarks/study_stable_time.py
    python benchmarks/study_stable_time.py --set angle_burial=0
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from foldpath.protein.experiments import (BASELINES, agreement, baseline_times, read_experiments,
                                          same_pairs, unit_times)
from foldpath.protein.fold import FoldParams
from study_attraction import parse_set
from study_unit_time import folded, print_readings

ROOT = Path(__file__).resolve().parents[1]


def stable_steps(res, cutoff: float) -> tuple[np.ndarray, int]:
    """(c,) the first stored step after which each native contact stays closed to the path's
    end (−1: open at the end), and how many contacts opened again after first closing."""
    c = res.contacts
    steps = np.asarray(res.run.frame_steps)
    last_open = np.full(len(c), -1, dtype=np.int64)  # frame index of the last open frame
    ever_closed = np.zeros(len(c), dtype=bool)
    reopened = np.zeros(len(c), dtype=bool)
    for f, x in enumerate(res.frames_superposed()):
        closed = np.linalg.norm(x[c[:, 0]] - x[c[:, 1]], axis=1) < cutoff
        reopened |= ever_closed & ~closed
        ever_closed |= closed
        last_open[~closed] = f
    out = np.full(len(c), -1, dtype=np.int64)
    n = len(steps)
    ok = last_open < n - 1  # closed at the last frame
    out[ok] = steps[last_open[ok] + 1]
    return out, int(reopened.sum())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--set", default="", help="FoldParams fields, field=v,field=v")
    args = ap.parse_args()
    base = replace(FoldParams(), **parse_set(args.set)) if args.set else FoldParams()
    params = replace(base, frame_stride=1)
    units = read_experiments(args.experiments)
    rows = {}
    for pdb, chain, res, mine in folded(units, params):
        ids = chain.residue_ids
        first = unit_times(ids, res.contacts, res.run.first_step, mine)
        stable, reopened = stable_steps(res, params.cutoff)
        row = {"first formation (the package's)": agreement(mine, first),
               "stable formation": agreement(mine, unit_times(ids, res.contacts, stable, mine))}
        for kind in BASELINES:
            row[f"*{kind}-first*"] = agreement(mine, same_pairs(
                baseline_times(ids, res.contacts, mine, kind, chain.residue_names), first))
        mark = "ᵘ" if res.route["kind"] != "forward" else ""
        rows[pdb + mark] = row
        print(f"{pdb}: {res.status}, {res.route['kind']}, {res.run.steps} steps, "
              f"{reopened} of {len(res.contacts)} contacts opened again", flush=True)
    print_readings(rows, list(next(iter(rows.values()))))


if __name__ == "__main__":
    main()
