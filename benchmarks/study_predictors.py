"""Native-only predictors of unit order × proteins: how well the native structure alone orders
the early and late units of an experiments file, scored as a pathway is (docs/experiments.md).

Each predictor gives every unit a "time" from its native contacts (C-alpha < 7 Å, |i − j| ≥ 3):
the four that `foldpath compare` prints (local-first, size-first, burial-first, energy-first)
and others tried beside them, among them one native segment growing along the chain (a
single-sequence-approximation model). Prints one Markdown table (a column per protein, the overall score
pooled over pairs). Asserts nothing. Its output is in docs/notes/2026-12-21-burial-first.md.

    python benchmarks/study_predictors.py [--experiments FILE]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from foldpath.comparison import experiment_targets
from foldpath.protein import load_chain, native_contacts, resolve
from foldpath.protein.energetics import contact_energies
from foldpath.protein.experiments import (BASELINE_LABELS, agreement, baseline_times,
                                          read_experiments, unit_contacts, unit_times)

ROOT = Path(__file__).resolve().parents[1]


def _sep(c, idx):
    return np.abs(c[idx, 1] - c[idx, 0]).astype(float)


# name: unit time from (contacts c, the unit's contact indices idx, −MJ energies e, per-residue
# contact counts nb); smaller is earlier
EXTRA = {
    "MJ energy-first (Σ −e of the unit's contacts)": lambda c, idx, e, nb: -e[idx].sum(),
    "contact-weighted burial (mean (n_i + n_j)/2 over contacts)":
        lambda c, idx, e, nb: -0.5 * (nb[c[idx, 0]] + nb[c[idx, 1]]).mean(),
    "residues-first (number of the unit's residues)":
        lambda c, idx, e, nb: -float(len(np.unique(c[idx].ravel()))),
    "size less loop entropy (n − 1.5 · mean ln(j − i))":
        lambda c, idx, e, nb: -(len(idx) - 1.5 * np.log(_sep(c, idx)).mean()),
    "MJ energy / √size": lambda c, idx, e, nb: -e[idx].sum() / math.sqrt(len(idx)),
}


def _segment_energy(n, c, w):
    """S[a, b]: the summed weight of the native contacts with both residues in a … b."""
    m = np.zeros((n, n))
    np.add.at(m, (c[:, 0], c[:, 1]), w)
    return m[::-1, :].cumsum(0)[::-1, :].cumsum(1)


def segment_growth_times(n, c, w):
    """A contact's time under one growing native segment (the single-sequence approximation of
    Muñoz-Eaton-type models, the torsion flow's own constraint made explicit: a contact is
    formed once every residue between its two is native). F(a, b) = s·(b − a + 1) − S[a, b],
    s set so that the native is at the midpoint (F(0, n − 1) = 0); the segment grows one
    residue at a time along the path of the lowest highest F from a single residue to the
    chain (a bottleneck path, by dynamic programming); a contact's time is the growth step at
    which the segment first holds both its residues."""
    big = _segment_energy(n, c, w)
    s = big[0, n - 1] / n
    f = s * (np.arange(n)[None, :] - np.arange(n)[:, None] + 1) - big
    best = np.full((n, n), np.inf)
    best[np.arange(n), np.arange(n)] = f[np.arange(n), np.arange(n)]
    for length in range(2, n + 1):
        for a in range(n - length + 1):
            b = a + length - 1
            best[a, b] = max(f[a, b], min(best[a + 1, b], best[a, b - 1]))
    path, a, b = [], 0, n - 1
    while a < b:
        path.append((a, b))
        a, b = (a + 1, b) if best[a + 1, b] <= best[a, b - 1] else (a, b - 1)
    path.append((a, b))
    t = np.full(len(c), np.nan)
    for k, (a, b) in enumerate(path[::-1]):
        t[np.isnan(t) & (c[:, 0] >= a) & (c[:, 1] <= b)] = k
    return t


def segment_thermal_times(n, c, w, beta_s=1.0):
    """A contact's time under the same segments in equilibrium: the smallest segment length L at
    which the Boltzmann weights exp(−β F) of the segments of length L (β·s = ``beta_s``) put half
    or more of their weight on segments holding the contact."""
    big = _segment_energy(n, c, w)
    s = big[0, n - 1] / n
    t = np.full(len(c), np.nan)
    for length in range(1, n + 1):
        a = np.arange(n - length + 1)
        lw = -beta_s * (s * length - big[a, a + length - 1]) / s
        cum = np.cumsum(np.exp(lw - lw.max()))
        cum /= cum[-1]
        for k in np.flatnonzero(np.isnan(t)):
            lo, hi = max(c[k, 1] - length + 1, 0), min(c[k, 0], n - length)
            if lo <= hi and cum[hi] - (cum[lo - 1] if lo else 0.0) >= 0.5:
                t[k] = length
    return t


# name: per-contact times from (n residues, contacts c, −MJ energies e); a unit's time is the
# mean over its contacts
SEGMENT = {
    "one native segment, bottleneck growth, contacts counted":
        lambda n, c, e: segment_growth_times(n, c, np.ones(len(c))),
    "one native segment, bottleneck growth, MJ energies":
        lambda n, c, e: segment_growth_times(n, c, e),
    **{f"one native segment in equilibrium, MJ energies, β·s = {b}":
       (lambda b: lambda n, c, e: segment_thermal_times(n, c, e, b))(b) for b in (0.3, 1.0, 3.0)},
}


def nested_pairs(residue_ids, contacts, units, pdb: str) -> list[str]:
    """The (early, late) pairs of ``units`` whose late unit is nested in the early one."""
    idx = {u.name: contacts[unit_contacts(residue_ids, contacts, u)] for u in units}
    out = []
    for e in [u for u in units if u.stage == "early" and len(idx[u.name])]:
        for lt in [u for u in units if u.stage == "late" and len(idx[u.name])]:
            outer = idx[e.name]
            inside = np.mean([np.mean((outer[:, 0] <= a) & (outer[:, 1] >= b)) >= 0.5
                              for a, b in idx[lt.name]])
            if inside >= 0.5:
                out.append(f"{pdb}: {lt.name} inside {e.name} ({inside:.2f} of its contacts)")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    args = ap.parse_args()
    units = read_experiments(args.experiments)
    names = list(BASELINE_LABELS.values()) + list(EXTRA) + list(SEGMENT)
    scores = {n: {} for n in names}
    nested = []
    for pdb, chain in experiment_targets(units):
        us = [u for u in units if u.pdb == pdb and (u.chain or None) == chain]
        ch = load_chain(resolve(pdb), chain=chain)
        c = native_contacts(ch.coords, 7.0, 3)
        e = contact_energies(ch.residue_names, c)
        nb = np.bincount(c.ravel(), minlength=ch.n_residues).astype(float)
        nested += nested_pairs(ch.residue_ids, c, us, pdb)
        for kind, n in BASELINE_LABELS.items():
            scores[n][pdb] = agreement(us, baseline_times(ch.residue_ids, c, us, kind,
                                                          ch.residue_names))
        for n, f in EXTRA.items():
            t = {}
            for u in us:
                idx = unit_contacts(ch.residue_ids, c, u)
                t[u.name] = (float(f(c, idx, e, nb)), len(idx)) if len(idx) else (math.nan, 0)
            scores[n][pdb] = agreement(us, t)
        for n, f in SEGMENT.items():
            per = f(ch.n_residues, c, np.asarray(e, dtype=float))  # ≥ 0, one per contact
            scores[n][pdb] = agreement(us, unit_times(ch.residue_ids, c, per, us))
    proteins = [p for p, (_, k) in scores["size-first"].items() if k]
    print("| predictor | " + " | ".join(proteins) + " | overall |")
    print("|---|" + "---|" * (len(proteins) + 1))
    for n in names:
        num = sum(s * k for s, k in scores[n].values() if k)
        den = sum(k for _, k in scores[n].values() if k)
        cells = [f"{scores[n][p][0]:.2f}" for p in proteins]
        print(f"| {n} | " + " | ".join(cells) + f" | {num / den:.2f} ({den}) |")
    print(f"\n{len(nested)} (early, late) pairs whose late unit lies inside the early unit's loops "
          "(half or more of its contacts inside the sequence interval of half or more of the early "
          "unit's contacts), so that a path on which a contact forms only once the chain between "
          "its residues is near native cannot form the early unit first:")
    for line in nested:
        print(f"- {line}")


if __name__ == "__main__":
    main()
