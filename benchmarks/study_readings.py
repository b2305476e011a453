"""Readings of the attraction outside the package, measured against experiment.

docs/method.md §11 lists what the package's candidates (FoldParams fields) reach
(benchmarks/study_attraction.py). This script measures readings that are not package options,
each on every protein of an experiments file from the extended start and from N perturbed starts
(the batch's draw: seed 0, magnitude 4π, pool of the first 40 % of the extended run):

span            the default (c_i = 1 + the native contacts the angle spans), for reference
mj-span         the span count weighted by each contact's sequence-specific energy −e_ij of
                Miyazawa & Jernigan (J. Mol. Biol. 256 (1996) 623, Table III;
                energetics.contact_energies), mean 1
burial          c_i = 1 + the burial count (the native contacts of the angle's beads)
mj-burial       the burial count weighted the same way
A*B^e           a product of readings (each scaled to mean 1), e.g. mj-burial*span^0.5
coreA-span      the span count with each contact counted by κ^A, κ = (n_a + n_b) / 2 its
                residues' native contacts scaled to mean 1 (core-span: A = 1): the angles that
                the most buried contacts need pulled hardest (burial-first as a weighting)
max-burial      c_i = 1 + max over the contacts the angle spans of n_a + n_b (its residues'
                native contacts): an angle as strong as the most buried contact needing it
max-density     the same with the contact's neighbourhood in the contact map (contacts within
                two residues at both ends) instead of n_a + n_b
ensemble-*      the default's paths over the starts, each weighted by the largest rise of a
                Gō energy along it (12-10 native-contact potential, ε = 1): the order read as the
                weighted mean unit time; minimax keeps the path of the lowest barrier,
                boltzmann-T weights exp(−barrier / T)

Prints one line per protein and reading, then a Markdown table (readings × proteins, overall
pooled over pairs beside the native-only baselines on the same pairs). Asserts nothing.

    python benchmarks/study_readings.py --starts 30
"""

from __future__ import annotations

import argparse
import math
import re
import time
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from foldpath.comparison import experiment_targets
from foldpath.protein import fold, load_chain, resolve
from foldpath.protein.batch import DEFAULT_MAGNITUDE
from foldpath.protein.energetics import contact_energies
from foldpath.protein.experiments import (BASELINES, agreement, baseline_times, pooled_interval,
                                          read_experiments, same_pairs, unit_contacts)
from foldpath.protein.fold import FoldParams
from foldpath.protein.starts import perturbed_start, start_pool

ROOT = Path(__file__).resolve().parents[1]
def weighted_interval_counts(first, last, w, n) -> np.ndarray:
    """For t = 0 … n − 1, the sum of w_c over the intervals [first_c, last_c] holding t."""
    keep = first <= last
    d = np.zeros(n + 1)
    np.add.at(d, np.clip(first[keep], 0, n), w[keep])
    np.add.at(d, np.clip(last[keep] + 1, 0, n), -w[keep])
    return np.cumsum(d[:n])


def spanning_max(lo, hi, rho, p) -> np.ndarray:
    """1 + max of rho over the contacts each angle spans (θ_t: lo ≤ t, hi ≥ t + 2; φ_t: t + 3)."""
    c = np.ones(2 * p - 5)
    for t in range(p - 2):
        m = (lo <= t) & (hi >= t + 2)
        c[t] = 1 + rho[m].max() if m.any() else 1
    for t in range(p - 3):
        m = (lo <= t) & (hi >= t + 3)
        c[p - 2 + t] = 1 + rho[m].max() if m.any() else 1
    return c


@dataclass(frozen=True)
class Reading(FoldParams):
    """FoldParams whose γ weights follow ``reading`` (the residue ``names`` for the MJ ones)."""

    reading: str = "span"
    names: tuple = ()

    def gamma_weights(self, contacts, coords, residue_names=None):
        if "*" in self.reading:  # a product of readings, each "name" or "name^exponent"
            c = np.ones(2 * len(coords) - 5)
            for part in self.reading.split("*"):
                name, _, e = part.partition("^")
                c = c * replace(self, reading=name).gamma_weights(contacts, coords) ** float(e or 1)
            return c * (len(c) / c.sum())
        contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
        p = len(coords)
        if self.reading == "span" or not len(contacts):
            return super().gamma_weights(contacts, coords)
        lo, hi = contacts.min(axis=1), contacts.max(axis=1)
        eps = contact_energies(self.names, contacts) if self.reading.startswith("mj") else np.ones(len(lo))
        eps = eps / eps.mean()
        n = np.bincount(contacts.ravel(), weights=np.repeat(eps, 2), minlength=p)
        core = re.fullmatch(r"core(\d*)-span", self.reading)
        if core:  # each spanning contact counted by its residues' burial κ = (n_a + n_b) / 2
            kappa = 0.5 * (n[lo] + n[hi])
            eps = (kappa / kappa.mean()) ** float(core.group(1) or 1)
        if self.reading == "mj-span" or core:
            c = 1 + np.concatenate([weighted_interval_counts(lo, hi - 2, eps, p - 2),
                                    weighted_interval_counts(lo, hi - 3, eps, p - 3)])
        elif self.reading in ("mj-burial", "burial"):
            c = 1 + np.concatenate([n[1:p - 1], 0.5 * (n[1:p - 2] + n[2:p - 1])])
        elif self.reading == "max-burial":
            c = spanning_max(lo, hi, n[lo] + n[hi], p)
        elif self.reading == "max-density":
            near = (np.abs(lo[:, None] - lo[None, :]) <= 2) & (np.abs(hi[:, None] - hi[None, :]) <= 2)
            c = spanning_max(lo, hi, near.sum(axis=1).astype(float), p)
        else:
            raise ValueError(self.reading)
        return c * (len(c) / c.sum())


WEIGHTINGS = ("span", "mj-span", "mj-burial", "max-burial", "max-density")


def go_barrier(traj: np.ndarray, contacts: np.ndarray, d0: np.ndarray) -> float:
    """Largest rise of the native-contact 12-10 energy along a trajectory (F, p, 3)."""
    d = np.linalg.norm(traj[:, contacts[:, 0]] - traj[:, contacts[:, 1]], axis=2)
    r = d0[None, :] / d
    e = np.sum(5 * r ** 12 - 6 * r ** 10, axis=1)
    return float(np.max(e - np.minimum.accumulate(e)))


def unit_time_table(idx: dict, first: np.ndarray) -> dict:
    out = {}
    for name, i in idx.items():
        f = first[i][first[i] >= 0]
        out[name] = (float(f.mean()) if len(i) and len(f) else math.nan, len(i))
    return out


def protein_paths(chain, params, units, starts: int, barriers: bool):
    """(extended unit times, [(unit times, barrier) per converged start], contacts)."""
    ref = fold(chain, replace(params, frame_stride=1))
    idx = {u.name: unit_contacts(chain.residue_ids, ref.contacts, u) for u in units}
    d0 = np.linalg.norm(chain.coords[ref.contacts[:, 0]] - chain.coords[ref.contacts[:, 1]], axis=1)
    pool = start_pool(ref.run.frames, ref.run.frame_steps, ref.run.steps, 0.4)
    out = []
    for i in range(starts):
        st = perturbed_start(pool, chain.torsions, chain.lengths, params.radius, DEFAULT_MAGNITUDE,
                             0, i, params.beta_separation)
        keep = {} if barriers else {"frame_stride": max(params.max_steps, 1)}
        res = fold(chain, replace(params, seed=st.seed, **keep), start=st.w)
        if res.status == "converged":
            b = go_barrier(res.trajectory(), ref.contacts, d0) if barriers else math.nan
            out.append((unit_time_table(idx, res.run.first_step), b))
    return unit_time_table(idx, ref.run.first_step), out, ref.contacts


def consensus(units, per_start, weights) -> float:
    t = {}
    for u in units:
        v = np.array([ts[u.name][0] for ts, _ in per_start])
        ok = np.isfinite(v)
        t[u.name] = (float(np.dot(weights[ok], v[ok]) / weights[ok].sum()) if ok.any() else math.nan, 0)
    return agreement(units, t)[0]


def ensemble_scores(units, per_start) -> dict:
    b = np.array([x for _, x in per_start])
    out = {"ensemble, uniform consensus": consensus(units, per_start, np.ones(len(b))),
           "ensemble, minimax barrier": agreement(units, per_start[int(np.argmin(b))][0])[0]}
    for temp in (1.0, 10.0):
        out[f"ensemble, boltzmann T={temp:g}"] = consensus(units, per_start, np.exp(-(b - b.min()) / temp))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--starts", type=int, default=10)
    ap.add_argument("--readings", default=",".join(WEIGHTINGS))
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    units_all = read_experiments(args.experiments)
    table: dict = {}
    for pdb, ch in experiment_targets(units_all):
        chain = load_chain(resolve(pdb), chain=ch)
        units = [u for u in units_all if u.pdb.upper() == chain.pdb_id.upper()
                 and u.chain in ("", chain.chain_id)]
        for reading in args.readings.split(","):
            t0 = time.process_time()
            params = Reading(reading=reading, names=tuple(chain.residue_names))
            ext, per_start, contacts = protein_paths(chain, params, units, args.starts,
                                                     barriers=reading == "span")
            score, n = agreement(units, ext)
            if not n:
                break
            over = [agreement(units, ts)[0] for ts, _ in per_start]
            table.setdefault(reading, {})[chain.pdb_id] = (score, float(np.nanmean(over)), n, over)
            if reading == "span" and per_start:
                for name, v in ensemble_scores(units, per_start).items():
                    table.setdefault(name, {})[chain.pdb_id] = (v, v, n)
            if reading == "span":
                for base in BASELINES:
                    b = agreement(units, same_pairs(baseline_times(
                        chain.residue_ids, contacts, units, base, chain.residue_names), ext))[0]
                    table.setdefault(f"*{base}-first*", {})[chain.pdb_id] = (b, b, n)
            print(f"{chain.pdb_id} {reading}: extended {score:.2f}, over {len(per_start)} starts "
                  f"{np.nanmean(over):.2f} ({time.process_time() - t0:.0f} s CPU)", flush=True)
    print_table(table, args.starts > 0)


def _pooled(row: dict, k: int) -> float:
    """Pair-weighted mean of column k (0: extended start, 1: mean over starts), NaN if none."""
    ok = [p for p in row if math.isfinite(row[p][k])]
    n = sum(row[p][2] for p in ok)
    return sum(row[p][k] * row[p][2] for p in ok) / n if n else math.nan


def print_table(table: dict, over: bool) -> None:
    proteins = list(next(iter(table.values())))
    k = 1 if over else 0  # protein cells: over starts when there are starts, else the extended
    print("\n| reading | " + " | ".join(proteins) + " | overall, extended | overall, over starts [95 % CI] |")
    print("|---|" + "---|" * (len(proteins) + 2))
    for name, row in table.items():
        cells = [f"{row[p][k]:.2f}" if p in row and math.isfinite(row[p][k]) else "" for p in proteins]
        ci = ""
        if over and all(len(row[p]) > 3 for p in row):  # a reading's own paths: the pooled interval
            _, lo, hi = pooled_interval([(row[p][3], row[p][2]) for p in row])
            ci = f" [{lo:.2f}, {hi:.2f}]"
        print(f"| {name} | " + " | ".join(cells) + f" | {_pooled(row, 0):.2f} | {_pooled(row, 1):.2f}{ci} |")
    print("\nProtein cells: the mean over starts (the ensemble rows: one consensus order); "
          "the extended start's scores when run with --starts 0.")

if __name__ == "__main__":
    main()
