"""Where the model-stages route loses pairs: each (early, late) pair of an experiments file
classed by the held stages its two units fall in. Asserts nothing.

    python benchmarks/study_stage_pairs.py [--experiments FILE]

A unit's stage is the first of the route's nested residue sets (``segments.nested_native_sets``,
the smallest first; the route holds the smallest longest, so it forms first) that holds at least
half of the unit's native contacts. A unit that no set holds gets the stage after the last. For
each class of pair (the early unit's set earlier, later or the same as the late unit's), the
script prints:
- the number of pairs;
- the route's agreement (``--route model-stages``, extended start);
- the two-segment model's (its unit times, ``baseline_times(..., "segments")``);
- the score the stages' own order would give if the path followed it exactly (1 when the early
  unit's set comes first, 0 when it comes last, ½ for the same set).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from foldpath.comparison import experiment_targets
from foldpath.protein import FoldParams, fold, load_chain, resolve
from foldpath.protein.energetics import model_energies
from foldpath.protein.experiments import baseline_times, read_experiments, unit_contacts, unit_times
from foldpath.protein.segments import MAX_RESIDUES, nested_native_sets

ROOT = Path(__file__).resolve().parents[1]


def _order(a, b):
    return 1.0 if a < b else 0.5 if a == b else 0.0


def pairs_of(pdb, chain_id, units):
    """(early stage, late stage, route, model) for each scored pair of one protein."""
    ch = load_chain(resolve(pdb), chain=chain_id)
    if ch.n_residues > MAX_RESIDUES:
        return []
    params = FoldParams(route="model-stages", model_sets="residues", model_stages=3)
    res = fold(ch, params)
    c = res.contacts
    sets = nested_native_sets(ch.n_residues, c,
                              model_energies(ch.residue_names, c, ch.heavy_atom_counts(c)),
                              params.model_stages)
    path = unit_times(ch.residue_ids, c, res.run.first_step, units)
    model = baseline_times(ch.residue_ids, c, units, "segments", ch.residue_names,
                           ch.heavy_atom_counts(c))
    stage = {}
    for u in units:
        ix = unit_contacts(ch.residue_ids, c, u)
        if len(ix):
            held = [(s[c[ix, 0]] & s[c[ix, 1]]).mean() >= 0.5 for s in sets]
            stage[u.name] = held.index(True) if any(held) else len(sets)
    out = []
    for e in (u.name for u in units if u.stage == "early"):
        for lt in (u.name for u in units if u.stage == "late"):
            if e in stage and lt in stage and math.isfinite(path[e][0]) and \
                    math.isfinite(path[lt][0]):
                m = (_order(model[e][0], model[lt][0])
                     if math.isfinite(model[e][0]) and math.isfinite(model[lt][0]) else math.nan)
                out.append((stage[e], stage[lt], _order(path[e][0], path[lt][0]), m))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    args = ap.parse_args()
    units = read_experiments(args.experiments)
    rows = []
    for pdb, chain_id in experiment_targets(units):
        rows += pairs_of(pdb, chain_id, [u for u in units if u.pdb == pdb
                                         and (u.chain or None) == chain_id])
    classes = [("the early unit's set first", lambda e, lt: e < lt),
               ("the late unit's set first", lambda e, lt: e > lt),
               ("the same set", lambda e, lt: e == lt), ("all", lambda e, lt: True)]
    print("| pairs whose units fall in | pairs | route | two-segment model | the sets' own order |")
    print("|---|---|---|---|---|")
    for name, keep in classes:
        sel = [r for r in rows if keep(r[0], r[1])]
        if not sel:
            continue
        ms = [r[3] for r in sel if math.isfinite(r[3])]
        own = sum(_order(r[0], r[1]) for r in sel) / len(sel)
        print(f"| {name} | {len(sel)} | {sum(r[2] for r in sel) / len(sel):.2f} | "
              f"{sum(ms) / len(ms):.2f} | {own:.2f} |")


if __name__ == "__main__":
    main()
