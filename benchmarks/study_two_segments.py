"""The two-segment model (``foldpath.protein.segments``: at most two native segments joined by
a disordered loop, so a contact can form before the chain between its residues) against the
unit order of an experiments file and the shipped Φ-values, beside size-first and burial-first.

Rows: the model with the contacts' Miyazawa–Jernigan energies −e_ij in RT alone, as their table
gives them (the package now also weighs each by its heavy-atom contacts:
``benchmarks/study_atom_contacts.py``), and the same with every contact's energy ε (``count``) or ε · (−e_ij scaled to mean
1) (``mj``) for each ``--eps``, to show how the order depends on the energy scale. A unit's time
is the number of native residues at which its contacts' mean formed probability reaches ½
(``segment_unit_times``); the predicted Φ of a residue is its probability of being native at the
top of the model's free-energy profile. Prints per protein the agreement scores, the table
pooled over pairs, and for each Φ file the Spearman correlations beside the contact count's.
Asserts nothing.

    python benchmarks/study_two_segments.py [--experiments FILE] [--eps 1 4] [--closure 0 3] [--no-phi]
"""


from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy import stats

from foldpath.comparison import experiment_targets
from foldpath.protein import load_chain, native_contacts, resolve
from foldpath.protein.energetics import contact_energies
from foldpath.protein.experiments import agreement, baseline_times, read_experiments, unit_contacts
from foldpath.protein.segments import LOOP_CLOSURE, segment_model, segment_unit_times

ROOT = Path(__file__).resolve().parents[1]


def model(n, c, w, unit_idx, eps, closure=LOOP_CLOSURE):
    """The model (``foldpath.protein.segments``) with energies ε·w, at its top."""
    return segment_model(n, c, eps * np.asarray(w, dtype=float), unit_idx, closure=closure,
                         at_top=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--eps", type=float, nargs="*", default=[1.0, 4.0])
    ap.add_argument("--closure", type=float, nargs="*", default=[],
                    help="other loop-closure costs (kT per ln loop length; the model's is 1.5)")
    ap.add_argument("--no-phi", action="store_true")
    args = ap.parse_args()
    units = read_experiments(args.experiments)
    models = [("MJ energies in RT", "mj RT", 1.0, LOOP_CLOSURE)]
    models += [(f"the same, loop closure {c:g} kT per ln l", "mj RT", 1.0, c)
               for c in args.closure]
    models += [(f"{wk}, mean 1, ε {e:g}", wk, e, LOOP_CLOSURE) for wk in ("count", "mj")
               for e in args.eps]
    names = ["size-first", "burial-first"] + [m[0] for m in models]
    scores = {nm: {} for nm in names}
    for pdb, chain in experiment_targets(units):
        us = [u for u in units if u.pdb == pdb and (u.chain or None) == chain]
        ch = load_chain(resolve(pdb), chain=chain)
        c = native_contacts(ch.coords, 7.0, 3)
        mj = np.asarray(contact_energies(ch.residue_names, c), dtype=float)
        weights = {"count": np.ones(len(c)), "mj": mj / mj.mean(), "mj RT": mj}
        idx = [unit_contacts(ch.residue_ids, c, u) for u in us]
        for kind, nm in (("size", "size-first"), ("burial", "burial-first")):
            scores[nm][pdb] = agreement(us, baseline_times(ch.residue_ids, c, us, kind,
                                                           ch.residue_names))
        for nm, wk, e, cl in models:
            times = segment_unit_times(ch.n_residues, c, e * weights[wk], idx, cl)
            t = {u.name: (tm, len(ix)) for u, tm, ix in zip(us, times, idx)}
            scores[nm][pdb] = agreement(us, t)
        print(pdb, " ".join(f"{scores[nm][pdb][0]:.2f}" for nm in names), flush=True)
    print()
    score_table(scores, names)
    if not args.no_phi:
        phi_table(models)


def score_table(scores, names) -> dict:
    """Print the per-protein table of ``scores`` ({name: {pdb: (score, pairs)}}, the proteins
    with pairs under size-first) with each row's score pooled over pairs; returns
    {name: "pooled (pairs)"}."""
    proteins = [p for p, (_, k) in scores["size-first"].items() if k]
    print("| predictor | " + " | ".join(proteins) + " | overall |")
    print("|---|" + "---|" * (len(proteins) + 1))
    pooled = {}
    for nm in names:
        num = sum(s * k for s, k in scores[nm].values() if k)
        den = sum(k for _, k in scores[nm].values() if k)
        cells = [f"{scores[nm][p][0]:.2f}" for p in proteins]
        pooled[nm] = f"{num / den:.2f} ({den})"
        print(f"| {nm} | " + " | ".join(cells) + f" | {pooled[nm]} |")
    return pooled


def phi_points(path):
    """A shipped Φ file's chain, its native contacts, the chain indices and Φ-values of its
    residues with a finite Φ, and the contact count's Spearman correlation with them."""
    from foldpath.api import read_phi

    phi = read_phi(path)
    ch = load_chain(resolve(path.stem))
    c = native_contacts(ch.coords, 7.0, 3)
    where = {r: i for i, r in enumerate(ch.residue_ids)}
    have = [(where[r], v) for r, v in zip(phi["residue"], phi["phi"])
            if r in where and np.isfinite(v)]
    ii = np.array([h[0] for h in have])
    vv = np.array([h[1] for h in have])
    nb = np.bincount(c.ravel(), minlength=ch.n_residues).astype(float)
    return ch, c, ii, vv, stats.spearmanr(nb[ii], vv)[0]


def phi_table(models) -> None:
    print("\n| Φ file | n | contact count | " + " | ".join(m[0] for m in models) + " |")
    print("|---|---|---|" + "---|" * len(models))
    rows = []
    for path in sorted((ROOT / "data" / "phi").glob("*.csv")):
        pdb = path.stem
        ch, c, ii, vv, rho_count = phi_points(path)
        mj = np.asarray(contact_energies(ch.residue_names, c), dtype=float)
        weights = {"count": np.ones(len(c)), "mj": mj / mj.mean(), "mj RT": mj}
        row = [rho_count]
        for _, wk, e, cl in models:
            row.append(stats.spearmanr(model(ch.n_residues, c, weights[wk], [], e, cl).residues[ii],
                                       vv)[0])
        rows.append(row)
        print(f"| {pdb} | {len(ii)} | " + " | ".join(f"{v:+.2f}" for v in row) + " |", flush=True)
    mean = np.nanmean(np.array(rows), axis=0)
    print("| mean | | " + " | ".join(f"{v:+.2f}" for v in mean) + " |")


if __name__ == "__main__":
    main()
