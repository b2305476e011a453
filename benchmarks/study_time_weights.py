"""The model-stages route with per-angle weights in γ from the two-segment model's residue
times (``segments.residue_times``: the number of native residues at which a residue's
probability of being native reaches ½), so that the angles of the residues the model folds
late are pulled harder towards the start and unfold first, read backwards: form last.

``--where held``: the weights in the held stages' γ (each stage's kernel run);
``--where unfold``: in the free unfolding after them, in place of the reciprocal weights.
An angle's time is its bead's (θ) or the mean of its bond's two beads' (φ), as the burial
weights read them (``energetics.angle_weights``), the weights (t / mean t)^B scaled to mean 1.
The package has no option for this reading; the study sets the weights in its own process by
wrapping ``reverse.run_chain`` (``held``) or ``FoldParams.unfold_angle_weights`` (``unfold``).
Prints the route's score on an experiments file from the extended start, overall and per
protein beside the route's own and the two-segment model's. Asserts nothing.

    python benchmarks/study_time_weights.py [--where held|unfold] [--power B]
        [--experiments FILE]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import foldpath.protein as protein
from foldpath.comparison import compare_proteins, experiment_targets, overall_agreement
from foldpath.protein import params as params_module
from foldpath.protein import reverse
from foldpath.protein.energetics import model_energies
from foldpath.protein.experiments import read_experiments
from foldpath.protein.segments import MAX_RESIDUES, residue_times

ROOT = Path(__file__).resolve().parents[1]


def time_weights(ch, contacts, power):
    """Per-angle weights (2p − 5,) from the model's residue times, mean 1."""
    p = ch.n_residues
    c = np.sort(np.asarray(contacts), axis=1)
    t = residue_times(p, c, model_energies(ch.residue_names, c, ch.heavy_atom_counts(c)))
    a = np.concatenate([t[1:p - 1], 0.5 * (t[1:p - 2] + t[2:p - 1])]).astype(float)
    w = (a / a.mean()) ** power
    return w * (len(w) / w.sum())


def install(where, power):
    """Wrap the loader (to know each run's chain) and the weights' one place of use."""
    chains, cache = {}, {}
    load = protein.load_chain

    def loading(*a, **k):
        ch = load(*a, **k)
        chains[id(ch.lengths)] = chains[id(ch.coords)] = ch
        return ch

    def weights(ch, contacts):
        if id(ch) not in cache:
            cache[id(ch)] = time_weights(ch, contacts, power)
        return cache[id(ch)]

    protein.load_chain = loading
    if where == "held":
        run = reverse.run_chain

        def held_run(w, goal, lengths, radii, **kw):
            ch = chains.get(id(lengths))
            if kw.get("contact_tier") is not None and ch is not None and ch.n_residues <= MAX_RESIDUES:
                kw["angle_weights"] = weights(ch, kw["contacts"])
            return run(w, goal, lengths, radii, **kw)

        reverse.run_chain = held_run
    else:
        plain = params_module.FoldParams.unfold_angle_weights

        def unfold_weights(self, contacts, coords, residue_names=None):
            ch = chains.get(id(coords))
            if ch is None or ch.n_residues > MAX_RESIDUES:
                return plain(self, contacts, coords, residue_names)
            return weights(ch, contacts)

        params_module.FoldParams.unfold_angle_weights = unfold_weights


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--where", choices=("held", "unfold"), default="held")
    ap.add_argument("--power", type=float, default=1.0)
    args = ap.parse_args()
    units = read_experiments(args.experiments)
    params = params_module.FoldParams(route="model-stages", model_sets="residues", model_stages=3)
    targets = experiment_targets(units)
    plain = compare_proteins(targets, params, units=units, workers=1)
    install(args.where, args.power)
    weighted = compare_proteins(targets, params, units=units, workers=1)
    print(f"{'protein':12s} {'pairs':>5s} {'route':>6s} {'weighted':>8s} {'model':>6s}")
    for a, b in zip(plain, weighted):
        if a.exp_pairs:
            print(f"{a.pdb:12s} {a.exp_pairs:5d} {a.exp_score:6.2f} {b.exp_score:8.2f} "
                  f"{a.exp_segments:6.2f}")
    print(f"{'pooled':12s} {overall_agreement(plain)[1]:5d} {overall_agreement(plain)[0]:6.2f} "
          f"{overall_agreement(weighted)[0]:8.2f} "
          f"{overall_agreement(plain, 'exp_segments')[0]:6.2f}")


if __name__ == "__main__":
    main()
