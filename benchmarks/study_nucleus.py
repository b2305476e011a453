"""Pathways whose attraction comes from the two-segment model's transition state
(``foldpath.protein.segments``, the contacts' MJ energies in RT): readings outside the package,
from the extended start, beside the cheap predictors, on every protein of an experiments file.

The model gives at its transition state each residue's probability of being native, P_r, and
each native contact's probability of being formed, P_c.
Readings of the forward flow's weights in γ (mean 1; the fallback's unfolding takes their
reciprocals, as for the package's weights):

* ``residue^a``: c_i = (1 + P_i / mean P)^a, P_i of the bead the angle turns about (θ) or the
  mean of the two beads of its bond (φ), as the burial count is read;
* ``span^b``: c_i = (1 + Σ P_c over the contacts whose distance the angle changes)^b (the
  span count of method §11, each contact counted by how formed the transition state has it);
* ``tier^s`` (with ``--scale λ --range r``): the default's γ, and the contact tier of method
  §11 over the native contacts with ε_c ∝ P_c^s: the transition state's contacts pulled towards
  their native distances, whatever the angles of the loop between them.

    python benchmarks/study_nucleus.py [--default] [--read residue=1 --read span=1 --read tier=1 ...]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from foldpath.comparison import compare_proteins, experiment_targets, overall_agreement
from foldpath.protein.energetics import contact_energies
from foldpath.protein.experiments import BASELINE_LABELS, read_experiments
from foldpath.protein import params as P
from foldpath.protein.fold import FoldParams
from foldpath.protein.segments import segment_model

ROOT = Path(__file__).resolve().parents[1]
_CACHE = {}


def transition_state(contacts, p, residue_names):
    """(P_r (p,), P_c (c,)) of the model at its top, cached per chain."""
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    key = (p, contacts.tobytes(), tuple(residue_names))
    if key not in _CACHE:
        e = np.asarray(contact_energies(residue_names, contacts), dtype=float)
        m = segment_model(p, contacts, e, at_top=True)
        _CACHE[key] = (m.residues, m.pairs[contacts[:, 0], contacts[:, 1]])
    return _CACHE[key]


def weights(contacts, coords, residue_names, kind, power):
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    p = len(coords)
    res, pc = transition_state(contacts, p, residue_names)
    if kind == "residue":
        r = res / max(res.mean(), 1e-300)
        v = np.concatenate([r[1:p - 1], 0.5 * (r[1:p - 2] + r[2:p - 1])])
        c = (1.0 + v) ** power
    else:
        lo, hi = contacts.min(axis=1), contacts.max(axis=1)
        spn = np.concatenate([_weighted_intervals(lo, hi - 2, pc, p - 2),
                              _weighted_intervals(lo, hi - 3, pc, p - 3)])
        c = (1.0 + spn) ** power
    return c * (len(c) / c.sum())


def _weighted_intervals(first, last, w, n):
    keep = first <= last
    d = np.zeros(n + 1)
    np.add.at(d, np.clip(first[keep], 0, n), w[keep])
    np.add.at(d, np.clip(last[keep] + 1, 0, n), -w[keep])
    return np.cumsum(d[:n])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--read", action="append", default=[], metavar="KIND=POWER")
    ap.add_argument("--default", action="store_true", help="also the package's default")
    ap.add_argument("--scale", type=float, default=10.0, help="λ of the tier readings")
    ap.add_argument("--range", type=float, default=1.0, help="r (Å) of the tier readings")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    units = read_experiments(args.experiments)
    targets = experiment_targets(units)
    reads = [(r.split("=")[0], float(r.split("=")[1])) for r in args.read] or [("residue", 1.0)]
    original, original_cw = FoldParams.gamma_weights, P.contact_weights
    rows_by = {}
    if args.default:
        with tempfile.TemporaryDirectory() as tmp:
            rows_by["the default (burial^1)"] = compare_proteins(targets, FoldParams(),
                                                                 out=Path(tmp), units=units)
    for kind, power in reads:
        t0 = time.time()

        def patched(self, contacts, coords, residue_names=None, kind=kind, power=power):
            if len(contacts) == 0:
                return None
            return weights(contacts, coords, residue_names, kind, power)

        def tier_weights(contacts, p, scheme, residue_names=None, power=power):
            w = transition_state(contacts, p, residue_names)[1] ** power
            return w * (len(w) / max(w.sum(), 1e-300))

        params = FoldParams()
        if kind == "tier":
            P.contact_weights = tier_weights
            params = replace(params, contact_scale=args.scale, contact_range=args.range)
            name = f"default γ + TS tier^{power:g}, λ {args.scale:g}, r {args.range:g}"
        else:
            FoldParams.gamma_weights = patched
            name = f"TS {kind}^{power:g}"
        try:
            with tempfile.TemporaryDirectory() as tmp:
                rows_by[name] = compare_proteins(targets, params, out=Path(tmp), units=units)
        finally:
            FoldParams.gamma_weights = original
            P.contact_weights = original_cw
        print(f"<!-- {kind}^{power:g}: {time.time() - t0:.0f} s -->", flush=True)
    rows = next(iter(rows_by.values()))
    scored = [r.pdb for r in rows if r.exp_pairs]
    print("| reading | " + " | ".join(scored) + " | overall | forward paths |")
    print("|---|" + "---|" * (len(scored) + 2))
    for name, rs in rows_by.items():
        cells = [(f"{r.exp_score:.2f}" + ("" if r.route == "forward" else "ᵘ"))
                 if math.isfinite(r.exp_score) else "" for r in rs if r.pdb in scored]
        fwd = sum(1 for r in rs if r.pdb in scored and r.route == "forward"
                  and r.status == "converged")
        print(f"| {name} | " + " | ".join(cells)
              + f" | {overall_agreement(rs)[0]:.2f} | {fwd}/{len(scored)} |")
    for kind, label in BASELINE_LABELS.items():
        field = f"exp_{kind}"
        cells = [f"{getattr(r, field):.2f}" for r in rows if r.pdb in scored]
        print(f"| *{label}* | " + " | ".join(cells) + f" | {overall_agreement(rows, field)[0]:.2f} | |")


if __name__ == "__main__":
    main()
