"""Does `--route model-stages` carry the two-segment model's order? For each protein of an
experiments file (up to 250 residues), the route from the extended start at each ``--hold`` λ,
and the Spearman correlation between each native contact's stage (0 inside the model's S_1,
1 inside S_2 only, 2 inside S_3 only, 3 outside them: ``segments.nested_native_sets`` on
``energetics.model_energies``) and its first-formation step. A route that holds its stages gives
a positive correlation; the mean and the count above 0.3 are printed last. Asserts nothing.

    python benchmarks/study_stage_fidelity.py [--experiments FILE] [--hold 25 50 100]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy import stats

from foldpath.compare import experiment_targets
from foldpath.protein import FoldParams, fold, load_chain, resolve
from foldpath.protein.energetics import model_energies
from foldpath.protein.experiments import read_experiments
from foldpath.protein.segments import MAX_RESIDUES, nested_native_sets

ROOT = Path(__file__).resolve().parents[1]


def fidelity(ch, hold: float) -> tuple[float, int]:
    """(Spearman of stage against first-formation step, steps) of one route."""
    params = FoldParams(route="model-stages", model_hold=hold)
    res = fold(ch, params)
    c = res.contacts
    sets = nested_native_sets(ch.n_residues, c, model_energies(ch.residue_names, c,
                                                               ch.heavy_atom_counts(c)),
                              params.model_stages)
    stage = np.full(len(c), len(sets))
    for k in range(len(sets) - 1, -1, -1):
        stage[sets[k][c[:, 0]] & sets[k][c[:, 1]]] = k
    rho = stats.spearmanr(stage, res.run.first_step)[0] if len(set(stage)) > 1 else np.nan
    return float(rho), res.run.steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--hold", type=float, nargs="*", default=[25.0, 50.0, 100.0])
    args = ap.parse_args()
    units = read_experiments(args.experiments)
    found = {h: [] for h in args.hold}
    print("| protein | " + " | ".join(f"λ {h:g}: ρ (steps)" for h in args.hold) + " |")
    print("|---|" + "---|" * len(args.hold))
    for pdb, chain in experiment_targets(units):
        ch = load_chain(resolve(pdb), chain=chain)
        if ch.n_residues > MAX_RESIDUES:
            continue
        cells = []
        for h in args.hold:
            rho, steps = fidelity(ch, h)
            found[h].append(rho)
            cells.append(f"{rho:+.2f} ({steps})")
        print(f"| {Path(pdb).stem} | " + " | ".join(cells) + " |", flush=True)
    for h, v in found.items():
        a = np.array(v)
        print(f"λ {h:g}: mean ρ {np.nanmean(a):+.2f}; above 0.3 on {int((a > 0.3).sum())} of "
              f"{int(np.isfinite(a).sum())}")


if __name__ == "__main__":
    main()
