"""The two-segment model with energies from the native's heavy-atom contacts, against the unit
order of the experiments files and the shipped Φ-values, beside the first reading (the
Miyazawa–Jernigan energies −e_ij of its C-alpha contacts alone) and size-first.

Structure-based Ising models of the Muñoz–Eaton kind weigh a residue pair by the number of its
heavy atoms in contact in the native (``Chain.atom_contacts``: within 4.5 Å, counted once per
atom pair). Rows:

- ``mj``: the first reading (C-alpha contacts < 7 Å, |i − j| ≥ 3, energies −e_ij in RT);
- ``atoms``: the same contacts, each weighing its heavy-atom pair count (0 for a C-alpha contact
  without one), scaled so the total equals the MJ total (the same stability scale);
- ``mj·atoms``: −e_ij times the count, scaled the same way (the package's reading,
  ``energetics.model_energies``);
- ``atom set``: the residue pairs with at least one heavy-atom contact (|i − j| ≥ 3) as the
  model's contacts, each weighing its count, scaled the same way; the units' contacts read on
  that set;
- ``mj·atom set``: that set, each pair weighing −e_ij times its count (``model_energies``).
Each at ``--scale`` times that total. Φ: a residue's probability of being native at the top (as
``Pathway.phi_correlation`` reads it), and the energy share of its contacts formed there
(Σ_j ε_ij P_ij / Σ_j ε_ij). Prints the per-protein scores and the pooled rows. Asserts nothing.

    python benchmarks/study_atom_contacts.py [--experiments FILE ...] [--scale 0.5 1 2]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy import stats

from foldpath.comparison import experiment_targets
from foldpath.protein import load_chain, native_contacts, resolve
from foldpath.protein.energetics import contact_energies, model_energies
from foldpath.protein.experiments import agreement, baseline_times, read_experiments, unit_contacts
from foldpath.protein.segments import segment_model, segment_unit_times

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study_two_segments import phi_points, score_table  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
KINDS = ("mj", "atoms", "mj·atoms", "atom set", "mj·atom set")


def setups(ch):
    """{kind: (contacts, energies)} for every kind of ``KINDS``."""
    c = native_contacts(ch.coords, 7.0, 3)
    mj = np.asarray(contact_energies(ch.residue_names, c), dtype=float)
    out = {"mj": (c, mj)}
    at = ch.heavy_atom_counts(c).astype(float)
    out["atoms"] = (c, at * mj.sum() / at.sum())
    out["mj·atoms"] = (c, model_energies(ch.residue_names, c, at))
    a = np.asarray(ch.atom_contacts)
    a = a[a[:, 1] - a[:, 0] >= 3]
    out["atom set"] = (a[:, :2].copy(), a[:, 2] * mj.sum() / a[:, 2].sum())
    out["mj·atom set"] = (a[:, :2].copy(), model_energies(ch.residue_names, a[:, :2], a[:, 2]))
    return out


def order_rows(files, scales):
    names = ["size-first"] + [f"{k} ×{s:g}" for k in KINDS for s in scales]
    pooled = {}
    for f in files:
        units = read_experiments(f)
        scores = {nm: {} for nm in names}
        for pdb, chain in experiment_targets(units):
            us = [u for u in units if u.pdb == pdb and (u.chain or None) == chain]
            path = resolve(pdb)
            ch = load_chain(path, chain=chain)
            c = native_contacts(ch.coords, 7.0, 3)
            scores["size-first"][pdb] = agreement(us, baseline_times(ch.residue_ids, c, us, "size",
                                                                     ch.residue_names))
            for kind, (cc, w) in setups(ch).items():
                idx = [unit_contacts(ch.residue_ids, cc, u) for u in us]
                for s in scales:
                    times = segment_unit_times(ch.n_residues, cc, s * w, idx)
                    scores[f"{kind} ×{s:g}"][pdb] = agreement(
                        us, {u.name: (t, len(ix)) for u, t, ix in zip(us, times, idx)})
            print(f.name, pdb, " ".join(f"{scores[nm][pdb][0]:.2f}" for nm in names), flush=True)
        print(f"\n{f.name}")
        for nm, cell in score_table(scores, names).items():
            pooled.setdefault(nm, []).append(cell)
    print("\n| predictor | " + " | ".join(f.name for f in files) + " |")
    print("|---|" + "---|" * len(files))
    for nm, cells in pooled.items():
        print(f"| {nm} | " + " | ".join(cells) + " |")


def phi_rows(scales):
    cols = ["contact count"] + [f"{k} ×{s:g} {r}" for k in KINDS for s in scales
                                for r in ("P_native", "energy share")]
    print("\n| Φ file | n | " + " | ".join(cols) + " |")
    print("|---|---|" + "---|" * len(cols))
    rows = []
    for path in sorted((ROOT / "data" / "phi").glob("*.csv")):
        ch, _, ii, vv, rho_count = phi_points(path)
        row = [rho_count]
        for kind, (cc, w) in setups(ch).items():
            for s in scales:
                m = segment_model(ch.n_residues, cc, s * w, (), at_top=True)
                e = np.zeros((ch.n_residues, ch.n_residues))
                e[cc[:, 0], cc[:, 1]] = s * w
                e = e + e.T
                pr = m.pairs + m.pairs.T
                share = (e * pr).sum(1) / np.maximum(e.sum(1), 1e-12)
                row += [stats.spearmanr(m.residues[ii], vv)[0], stats.spearmanr(share[ii], vv)[0]]
        rows.append(row)
        print(f"| {path.stem} | {len(ii)} | " + " | ".join(f"{v:+.2f}" for v in row) + " |",
              flush=True)
    mean = np.nanmean(np.array(rows), axis=0)
    print("| mean | | " + " | ".join(f"{v:+.2f}" for v in mean) + " |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, nargs="*",
                    default=[ROOT / "data" / "experiments.csv", ROOT / "data" / "experiments_phi.csv"])
    ap.add_argument("--scale", type=float, nargs="*", default=[1.0])
    ap.add_argument("--no-phi", action="store_true")
    args = ap.parse_args()
    order_rows(args.experiments, args.scale)
    if not args.no_phi:
        phi_rows(args.scale)


if __name__ == "__main__":
    main()
