"""Readings of a unit's time in the two-segment model (``foldpath.protein.segments``), scored
against an experiments file beside size-first and burial-first. Asserts nothing.

    python benchmarks/study_model_readings.py [FILE ...]   # default: both shipped files

Readings of each unit's mean formed probability f_u(k) over k, the number of native residues:

- ``half``: the smallest k with f_u(k) ≥ ½ (the package's reading, ``segment_unit_times``);
- ``ts``: −f_u at the model's transition state (the k of the highest G between the unfolded and
  the native state), the experiments' own definition of early (structured in the transition
  state);
- ``area``: Σ_k (1 − f_u(k)), a threshold-free form of ``half``;
- ``ts, then half``: ``ts``, ties (every unit unformed at the top) broken by ``half``.

Also prints the k of each protein's transition state: at k = 1 the profile has no barrier and
``ts`` ties every unit.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from foldpath.comparison import experiment_targets
from foldpath.protein import load_chain, native_contacts, resolve
from foldpath.protein.energetics import model_energies
from foldpath.protein.experiments import agreement, baseline_times, read_experiments, unit_contacts
from foldpath.protein.segments import MAX_RESIDUES, segment_model

ROOT = Path(__file__).resolve().parents[1]
READINGS = ("half", "ts", "area", "ts, then half")


def _half(f):
    hit = np.flatnonzero(f >= 0.5)
    return float(hit[0]) if len(hit) else math.nan


def reading_times(model, units, idx, reading) -> dict:
    out = {}
    for u, f, ix in zip(units, model.units, idx):
        if not len(ix):
            out[u.name] = (math.nan, 0)
            continue
        t = {"half": lambda: _half(f), "ts": lambda: -float(f[model.top]),
             "area": lambda: float(np.sum(1.0 - f)),
             # a lexicographic key: f ≤ 1 and half ≤ n, so the scaled half breaks ties only
             "ts, then half": lambda: -float(f[model.top]) + _half(f) / (1e3 * len(f))}[reading]()
        out[u.name] = (t, len(ix))
    return out


def study(path: Path) -> None:
    units = read_experiments(path)
    names = ["size-first", "burial-first", *READINGS]
    pooled = {nm: [0.0, 0] for nm in names}
    print(f"\n{path.name}\n\n| protein | residues | top k | " + " | ".join(names) + " |")
    print("|---|---|---|" + "---|" * len(names))
    for pdb, chain in experiment_targets(units):
        us = [u for u in units if u.pdb == pdb and (u.chain or None) == chain]
        ch = load_chain(resolve(pdb), chain=chain)
        if ch.n_residues > MAX_RESIDUES:
            continue
        c = np.sort(native_contacts(ch.coords, 7.0, 3), axis=1)
        e = model_energies(ch.residue_names, c, ch.heavy_atom_counts(c))
        idx = [unit_contacts(ch.residue_ids, c, u) for u in us]
        model = segment_model(ch.n_residues, c, e, idx)
        scores = {nm: agreement(us, baseline_times(ch.residue_ids, c, us, kind, ch.residue_names))
                  for nm, kind in (("size-first", "size"), ("burial-first", "burial"))}
        scores.update({r: agreement(us, reading_times(model, us, idx, r)) for r in READINGS})
        for nm, (s, n) in scores.items():
            if n and math.isfinite(s):
                pooled[nm][0] += s * n
                pooled[nm][1] += n
        print(f"| {Path(str(pdb)).stem} | {ch.n_residues} | {model.top} | "
              + " | ".join(f"{scores[nm][0]:.2f}" for nm in names) + " |", flush=True)
    print("| pooled | | | " + " | ".join(f"{s / n:.3f} ({n})" for s, n in pooled.values()) + " |")


if __name__ == "__main__":
    for f in sys.argv[1:] or ["experiments.csv", "experiments_phi.csv"]:
        study(Path(f) if Path(f).exists() else ROOT / "data" / f)
