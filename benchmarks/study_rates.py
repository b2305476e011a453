"""An ensemble of APF paths with random angle rates, read as the energetically most probable order.

The default's paths from different starts give nearly the same order (docs/method.md §11), so
weighting them by any path functional changes little. Here the ensemble is made diverse: path s
folds the extended start under the default's angle weights times random factors exp(σ·z_i)
(z_i standard normal, seed s; the weights scaled to mean 1), so each path closes the angles at
its own rates and forms the units in its own order. Each converged path is then weighted by how
early it gains its native-contact energy,

    S_s = Σ_c ε_c (1 − f_c) / Σ_c ε_c,   f_c = the contact's first-formation step / the path's steps,

the time integral of the (first-formation) Gō energy −Σ ε_c [c formed] along the path with
ε_c the Miyazawa–Jernigan energy of the contact's residues ("mj") or 1 ("go"), a path-action
reading of the roadmap planners' most probable path. The order is the weighted mean unit time
(unit time: the mean f of its contacts) with w_s = exp((S_s − max S) / (τ · sd(S))): τ = ∞ the
plain consensus, τ → 0 the single best path. Prints a Markdown table (readings × proteins,
overall pooled over pairs) beside the native-only baselines on the same pairs. Asserts nothing.

    python benchmarks/study_rates.py --paths 30 --sigma 1
"""

from __future__ import annotations

import argparse
import math
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from foldpath.comparison import experiment_targets
from foldpath.protein import fold, load_chain, resolve
from foldpath.protein.energetics import contact_energies
from foldpath.protein.experiments import (BASELINES, agreement, baseline_times, read_experiments,
                                          same_pairs, unit_times)
from foldpath.protein.fold import FoldParams
from study_readings import consensus as weighted_consensus  # the weighted mean unit time

ROOT = Path(__file__).resolve().parents[1]
TAUS = (math.inf, 2.0, 1.0, 0.5, 0.0)


@dataclass(frozen=True)
class Rates(FoldParams):
    """The default's γ weights times exp(σ z), z drawn with ``rate_seed`` (none when σ = 0)."""

    sigma: float = 0.0
    rate_seed: int = 0

    def gamma_weights(self, contacts, coords, residue_names=None):
        c = super().gamma_weights(contacts, coords, residue_names)
        if self.sigma <= 0:
            return c
        c = np.ones(2 * len(coords) - 5) if c is None else c
        z = np.random.default_rng(self.rate_seed).standard_normal(len(c))
        c = c * np.exp(self.sigma * z)
        return c * (len(c) / c.sum())


def _paths(job):
    pdb, ch, units, n_paths, sigma = job
    warnings.simplefilter("ignore")
    chain = load_chain(resolve(pdb), chain=ch)
    keep = FoldParams().max_steps
    ref = fold(chain, FoldParams(frame_stride=keep))
    contacts = ref.contacts
    eps = {"go": np.ones(len(contacts)), "mj": contact_energies(chain.residue_names, contacts)}
    paths = []
    for s in range(n_paths):
        res = fold(chain, Rates(sigma=sigma, rate_seed=s, frame_stride=keep))
        if res.status != "converged" or res.run.steps == 0:
            continue
        f = np.where(res.run.first_step >= 0, res.run.first_step / res.run.steps, 1.0)
        times = unit_times(chain.residue_ids, contacts, f, units)
        action = {k: float(np.dot(e, 1 - f) / e.sum()) for k, e in eps.items()}
        paths.append((times, action, res.route["kind"]))
    ext = unit_times(chain.residue_ids, contacts, ref.run.first_step, units)
    base = {b: agreement(units, same_pairs(baseline_times(chain.residue_ids, contacts, units, b,
                                                          chain.residue_names), ext))[0]
            for b in BASELINES}
    return chain.pdb_id, units, ext, paths, base


def consensus(units, paths, key, tau):
    s = np.array([a[key] for _, a, _ in paths])
    if tau == math.inf or s.std() == 0:
        w = np.ones(len(s))
    elif tau == 0:
        w = (s == s.max()).astype(float)
    else:
        w = np.exp((s - s.max()) / (tau * s.std()))
    return weighted_consensus(units, [(ts, a) for ts, a, _ in paths], w)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--paths", type=int, default=30)
    ap.add_argument("--sigma", type=float, default=1.0)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    units_all = read_experiments(args.experiments)
    jobs = []
    for pdb, ch in experiment_targets(units_all):
        units = [u for u in units_all if u.pdb.upper() == pdb.upper() and u.chain in ("", ch or "")]
        jobs.append((pdb, ch, units, args.paths, args.sigma))
    with ProcessPoolExecutor(args.workers) as ex:
        results = list(ex.map(_paths, jobs))
    table: dict = {}
    for pid, units, ext, paths, base in results:
        score, n = agreement(units, ext)
        if not n:
            continue
        table.setdefault("default, extended start", {})[pid] = (score, n)
        if paths:
            per = [agreement(units, ts)[0] for ts, _, _ in paths]
            table.setdefault(f"random rates σ={args.sigma:g}, mean over paths", {})[pid] = (
                float(np.nanmean(per)), n)
            table.setdefault("consensus, uniform", {})[pid] = (
                consensus(units, paths, "go", math.inf), n)
            for key in ("go", "mj"):
                for tau in TAUS[1:]:
                    table.setdefault(f"consensus, {key} action, τ={tau:g}", {})[pid] = (
                        consensus(units, paths, key, tau), n)
            fwd = sum(k == "forward" for _, _, k in paths)
            print(f"{pid}: {len(paths)}/{args.paths} paths converged ({fwd} forward)", flush=True)
        for b, v in base.items():
            table.setdefault(f"*{b}-first*", {})[pid] = (v, n)
    proteins = list(table["default, extended start"])
    print("\n| reading | " + " | ".join(proteins) + " | overall |")
    print("|---|" + "---|" * (len(proteins) + 1))
    for name, row in table.items():
        cells = [f"{row[p][0]:.2f}" if p in row and math.isfinite(row[p][0]) else "" for p in proteins]
        ok = [p for p in row if math.isfinite(row[p][0])]
        tot = sum(row[p][1] for p in ok)
        overall = sum(row[p][0] * row[p][1] for p in ok) / tot if tot else math.nan
        print(f"| {name} | " + " | ".join(cells) + f" | {overall:.2f} |")


if __name__ == "__main__":
    main()
