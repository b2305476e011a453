"""Readings of a unit's time on one pathway, measured against experiment.

The package times a unit by the mean first-formation step of its native contacts
(docs/experiments.md). This script folds every protein of an experiments file once from the
extended start (the defaults, or ``--set`` fields) and scores each reading of the same path:
the mean (the package's), the median, the first contact (nucleation), the last (the unit
complete) and the quartiles. Prints a Markdown table, readings × proteins, overall pooled over
pairs. Asserts nothing.

    python benchmarks/study_unit_time.py
    python benchmarks/study_unit_time.py --set angle_span=1,angle_burial=0
"""

from __future__ import annotations

import argparse
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from foldpath.comparison import experiment_targets
from foldpath.protein import fold, load_chain, resolve
from foldpath.protein.experiments import agreement, read_experiments, unit_times
from foldpath.protein.fold import FoldParams
from study_attraction import parse_set

ROOT = Path(__file__).resolve().parents[1]
READINGS = {
    "mean (the package's)": np.mean,
    "median": np.median,
    "first contact": np.min,
    "last contact": np.max,
    "first quartile": lambda f: np.quantile(f, 0.25),
    "third quartile": lambda f: np.quantile(f, 0.75),
}


def scores(units, ids, contacts, first) -> dict:
    """{reading: (score, pairs)} of one protein's path."""
    return {label: agreement(units, unit_times(ids, contacts, first, units, reduce))
            for label, reduce in READINGS.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--set", default="", help="FoldParams fields, field=v,field=v")
    args = ap.parse_args()
    params = replace(FoldParams(), **parse_set(args.set)) if args.set else FoldParams()
    units = read_experiments(args.experiments)
    per = {}
    for pdb, chain, res, mine in folded(units, params):
        per[pdb] = scores(mine, chain.residue_ids, res.contacts, res.run.first_step)
        print(f"{pdb}: {res.status}, {res.route['kind']}, {res.run.steps} steps", flush=True)
    print_readings(per, list(READINGS))


def folded(units, params):
    """(pdb, chain, fold result, its units) for every protein of an experiments file, each
    folded once from the extended start with ``params``."""
    for pdb, chain_id in experiment_targets(units):
        chain = load_chain(resolve(pdb), chain=chain_id)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = fold(chain, params)
        yield pdb, chain, res, [u for u in units if u.pdb.upper() == pdb.upper()
                                and u.chain in ("", chain.chain_id)]


def print_readings(per: dict, labels: list) -> None:
    """A Markdown table, readings × proteins: ``per[protein][reading]`` is (score, pairs); the
    proteins with scored pairs under the first reading, and the score pooled over pairs."""
    names = [k for k, v in per.items() if v[labels[0]][1]]
    print("\n| reading | " + " | ".join(names) + " | overall |")
    print("|---|" + "---|" * (len(names) + 1))
    for label in labels:
        cells = [f"{per[k][label][0]:.2f}" for k in names]
        n = sum(per[k][label][1] for k in names)
        total = sum(per[k][label][0] * per[k][label][1] for k in names) / n
        print(f"| {label} | " + " | ".join(cells) + f" | {total:.2f} ({n} pairs) |")


if __name__ == "__main__":
    main()
