"""Does `--route model-stages` carry the two-segment model's order? For each protein of an
experiments file (up to 250 residues), the route from the extended start at each ``--hold`` λ,
and the Spearman correlation between each native contact's stage (0 held in the first stage,
1 in the second only, 2 in the third only, 3 in none: ``segments.nested_contact_sets``, or with
``--sets residues`` the contacts inside ``nested_native_sets``, on
``energetics.model_energies``) and its first-formation step. A route that holds its stages gives
a positive correlation; the mean and the count above 0.3 are printed last. Asserts nothing.

    python benchmarks/study_stage_fidelity.py [--experiments FILE] [--hold 25 50 100]
        [--sets pairs|residues]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy import stats

from foldpath.comparison import experiment_targets
from foldpath.protein import FoldParams, fold, load_chain, resolve
from foldpath.protein.energetics import model_energies
from foldpath.protein.experiments import read_experiments
from foldpath.protein.segments import MAX_RESIDUES, nested_contact_sets, nested_native_sets

ROOT = Path(__file__).resolve().parents[1]


def fidelity(ch, hold: float, kind: str = "pairs") -> tuple[float, int]:
    """(Spearman of stage against first-formation step, steps) of one route."""
    params = FoldParams(route="model-stages", model_hold=hold, model_sets=kind)
    res = fold(ch, params)
    c = res.contacts
    e = model_energies(ch.residue_names, c, ch.heavy_atom_counts(c))
    if kind == "pairs":
        held = nested_contact_sets(ch.n_residues, c, e, params.model_stages)
    else:
        sets = nested_native_sets(ch.n_residues, c, e, params.model_stages)
        held = sets[:, c[:, 0]] & sets[:, c[:, 1]]
    stage = np.full(len(c), len(held))
    for k in range(len(held) - 1, -1, -1):
        stage[held[k]] = k
    rho = stats.spearmanr(stage, res.run.first_step)[0] if len(set(stage)) > 1 else np.nan
    return float(rho), res.run.steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--hold", type=float, nargs="*", default=[25.0, 50.0, 100.0])
    ap.add_argument("--sets", choices=["pairs", "residues"], default="pairs")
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
            rho, steps = fidelity(ch, h, args.sets)
            found[h].append(rho)
            cells.append(f"{rho:+.2f} ({steps})")
        print(f"| {Path(pdb).stem} | " + " | ".join(cells) + " |", flush=True)
    for h, v in found.items():
        a = np.array(v)
        print(f"λ {h:g}: mean ρ {np.nanmean(a):+.2f}; above 0.3 on {int((a > 0.3).sum())} of "
              f"{int(np.isfinite(a).sum())}")


if __name__ == "__main__":
    main()
