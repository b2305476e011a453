"""The model-stages route with its held stages read on the chain's own structural units instead
of on residues or residue pairs, scored against an experiments file. Asserts nothing.

    python benchmarks/study_element_stages.py [--experiments FILE] [--reading half|ts-half]
                                              [--part I --parts K]

A unit is what a fold's formation table reports: an element (its internal native contacts) or a
pair of elements (the contacts between them). Each unit's time is read from the two-segment
model (``half``: the number of native residues at which its mean formed probability reaches ½;
``ts-half``: its formed probability at the model's transition state first, ties broken by
``half``; ``benchmarks/study_model_readings.py``). Stage j holds the native contacts of the units
whose time is at most the j-th of at most ``--model-stages`` thresholds among the distinct times
(the last time left out: its units are the ones released first anyway). Everything else is the
package's route (``FoldParams(route="model-stages", model_sets="pairs")``), whose contact sets
this script replaces. ``--part I --parts K`` folds every K-th protein from the I-th, for running
in parallel; prints one JSON line of per-protein scores.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

import foldpath.protein as P
from foldpath.comparison import compare_proteins, experiment_targets
from foldpath.protein import FoldParams
from foldpath.protein.contacts import element_of
from foldpath.protein.experiments import read_experiments
from foldpath.protein.segments import segment_model

ROOT = Path(__file__).resolve().parents[1]
FOLD = sys.modules["foldpath.protein.fold"]
CURRENT = {}


def unit_masks(chain, contacts) -> list[np.ndarray]:
    el = element_of(chain.n_residues, chain.sses)
    a, b = el[contacts[:, 0]], el[contacts[:, 1]]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    out = []
    for x in range(len(chain.sses)):
        for y in range(x, len(chain.sses)):
            m = (lo == x) & (hi == y) & (lo >= 0)
            if m.any():
                out.append(m)
    return out


def element_sets(p, contacts, energies, k):
    """Stand-in for ``segments.nested_contact_sets``: (stages, c) bool, nested."""
    chain, reading = CURRENT["chain"], CURRENT["reading"]
    units = unit_masks(chain, contacts)
    if not units:
        return np.zeros((0, len(contacts)), dtype=bool)
    model = segment_model(p, contacts, energies, [np.flatnonzero(m) for m in units])
    t = np.array([float(np.flatnonzero(f >= 0.5)[0]) if (f >= 0.5).any() else np.inf
                  for f in model.units])
    if reading == "ts-half":
        t = np.array([-float(f[model.top]) + h / (1e3 * (p + 1)) for f, h in zip(model.units, t)])
    thr = sorted(set(t[np.isfinite(t)]))
    if thr and thr[-1] == t.max():
        thr = thr[:-1]
    if len(thr) > k:
        thr = sorted({thr[round((j + 1) * len(thr) / (k + 1)) - 1] for j in range(k)})
    held = [np.any([m for m, tu in zip(units, t) if tu <= th], axis=0) for th in thr]
    return np.array(held, dtype=bool).reshape(len(held), len(contacts))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--reading", choices=("half", "ts-half"), default="half")
    ap.add_argument("--part", type=int, default=0)
    ap.add_argument("--parts", type=int, default=1)
    args = ap.parse_args()
    CURRENT["reading"] = args.reading
    FOLD.nested_contact_sets = element_sets
    fold = P.fold

    def with_chain(chain, params, **kw):
        CURRENT["chain"] = chain
        return fold(chain, params, **kw)

    P.fold = with_chain
    units = read_experiments(args.experiments)
    targets = experiment_targets(units)[args.part::args.parts]
    rows = compare_proteins(targets, FoldParams(route="model-stages", model_sets="pairs"),
                            units=units)
    print(json.dumps([dict(pdb=r.pdb, score=r.exp_score, pairs=r.exp_pairs, status=r.status)
                      for r in rows]))


if __name__ == "__main__":
    main()
