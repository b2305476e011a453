"""The two-segment model with each contact's heavy-atom count read on side-chain atoms only,
against the unit order of the experiments files, beside the package's count (every heavy atom).

The model's contact energy is −e_ij (Miyazawa & Jernigan, a side-chain contact energy) times the
residue pair's heavy-atom pairs within 4.5 Å in the native (``Chain.atom_contacts``), which count
backbone atoms too. Readings (``--count``):

- ``all``: every heavy atom (the package's);
- ``side``: atom pairs of two side-chain atoms (not N, CA, C, O, OXT; C-beta counts as side chain);
- ``one``: atom pairs with at least one side-chain atom (backbone–backbone pairs left out).

The study replaces the loader's ``structure._heavy_atom_contacts`` in its own process. Prints
the model's score (its unit times) per protein and pooled, for each file. Asserts nothing.

    python benchmarks/study_side_chain_counts.py [--count all side one] [--experiments FILE ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from foldpath.comparison import experiment_targets
from foldpath.protein import load_chain, native_contacts, resolve
from foldpath.protein import structure
from foldpath.protein.energetics import model_energies
from foldpath.protein.experiments import agreement, read_experiments, unit_contacts
from foldpath.protein.segments import MAX_RESIDUES, segment_unit_times

ROOT = Path(__file__).resolve().parents[1]
BACKBONE = frozenset({"N", "CA", "C", "O", "OXT"})
PACKAGE_COUNTS = structure._heavy_atom_contacts


def counts(res, kind):
    """``structure._heavy_atom_contacts``' rows (i, j, count) for the ``kind`` of atom pairs."""
    if PACKAGE_COUNTS(res) is None:  # no side chains: the package's rule
        return None
    xyz, owner, backbone = [], [], []
    for i, r in enumerate(res):
        for atom in r:
            if atom.element in ("H", "D") or (kind == "side" and atom.get_id() in BACKBONE):
                continue
            xyz.append(atom.coord)
            owner.append(i)
            backbone.append(atom.get_id() in BACKBONE)
    owner, backbone = np.asarray(owner), np.asarray(backbone)
    pairs = cKDTree(np.asarray(xyz, dtype=float)).query_pairs(structure.ATOM_CONTACT,
                                                              output_type="ndarray")
    a, b = owner[pairs[:, 0]], owner[pairs[:, 1]]
    keep = a != b
    if kind == "one":
        keep &= ~(backbone[pairs[:, 0]] & backbone[pairs[:, 1]])
    n = len(res)
    key = np.minimum(a, b)[keep] * n + np.maximum(a, b)[keep]
    uniq, count = np.unique(key, return_counts=True)
    return np.stack([uniq // n, uniq % n, count], axis=1).astype(np.int64)


def score(path, kind):
    """(pooled score, pairs, per-protein scores) of the model on an experiments file."""
    structure._heavy_atom_contacts = (PACKAGE_COUNTS if kind == "all"
                                      else (lambda res: counts(res, kind)))
    units = read_experiments(path)
    total, pairs, rows = 0.0, 0, {}
    for pdb, chain in experiment_targets(units):
        us = [u for u in units if u.pdb == pdb and (u.chain or None) == chain]
        ch = load_chain(resolve(pdb), chain=chain)
        if ch.n_residues > MAX_RESIDUES:
            continue
        c = native_contacts(ch.coords, 7.0, 3)
        e = model_energies(ch.residue_names, c, ch.heavy_atom_counts(c))
        idx = [unit_contacts(ch.residue_ids, c, u) for u in us]
        t = segment_unit_times(ch.n_residues, np.sort(c, axis=1), e, idx)
        s, k = agreement(us, {u.name: (v, len(i)) for u, v, i in zip(us, t, idx)})
        if k:
            total, pairs = total + s * k, pairs + k
            rows[Path(str(pdb)).stem] = s
    structure._heavy_atom_contacts = PACKAGE_COUNTS
    return total / pairs, pairs, rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, nargs="+",
                    default=[ROOT / "data" / "experiments.csv", ROOT / "data" / "experiments_phi.csv"])
    ap.add_argument("--count", nargs="+", choices=("all", "side", "one"),
                    default=["all", "side", "one"])
    args = ap.parse_args()
    for path in args.experiments:
        for kind in args.count:
            s, k, rows = score(path, kind)
            print(f"{path.name} {kind:5s} {s:.2f} over {k} pairs")
            print("   " + " ".join(f"{p} {v:.2f}" for p, v in rows.items()))


if __name__ == "__main__":
    main()
