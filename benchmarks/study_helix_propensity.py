"""The two-segment model with each helix residue's intrinsic helix propensity in its cost of
being native, against the unit order of an experiments file, beside the model without it.

The model (``foldpath.protein.segments``) charges every native residue the same q. Here each
residue inside a helix of the C-alpha trace (``sse.assign_from_trace``) is charged, beside q,
α · ΔΔG_i / RT, ΔΔG_i its helix propensity relative to alanine (Pace & Scholtz, Biophys. J. 75
(1998) 422, kcal/mol; ``energetics.HELIX_PROPENSITY``), RT = 0.593 kcal/mol, the costs then
shifted by one constant so that they sum to 0 over the chain (the folding midpoint stays where
it was). ``--center helices`` shifts them over the helix residues alone (their mean cost is
then q; only which helix residues are cheap changes). Contacts as `fold` reads them on a chain
without breaks (C-alpha within 7 Å, |i − j| ≥ 3). Prints per protein the agreement scores of
size-first and of the model at each α (α 0: the model as the package has it), and the scores
pooled over pairs. Asserts nothing.

    python benchmarks/study_helix_propensity.py [--experiments FILE] [--alpha 0.5 1 2]
        [--center chain|helices]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from foldpath.comparison import experiment_targets
from foldpath.protein import load_chain, native_contacts, resolve
from foldpath.protein.energetics import helix_costs, model_energies
from foldpath.protein.experiments import agreement, baseline_times, read_experiments, unit_contacts
from foldpath.protein.segments import MAX_RESIDUES, segment_unit_times

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--alpha", type=float, nargs="*", default=[0.5, 1.0, 2.0])
    ap.add_argument("--center", choices=("chain", "helices"), default="chain")
    args = ap.parse_args()
    units = read_experiments(args.experiments)
    alphas = [0.0] + list(args.alpha)
    tot = {a: [0.0, 0] for a in alphas}
    size_tot = [0.0, 0]
    print(f"{'protein':12s} {'pairs':>5s} {'size':>6s} " + " ".join(f"{'α ' + format(a, 'g'):>7s}" for a in alphas))
    for pdb, chain in experiment_targets(units):
        us = [u for u in units if u.pdb == pdb and (u.chain or None) == chain]
        ch = load_chain(resolve(pdb), chain=chain)
        n = ch.n_residues
        if n > MAX_RESIDUES:
            continue
        c = native_contacts(ch.coords, 7.0, 3)
        e = model_energies(ch.residue_names, c, ch.heavy_atom_counts(c))
        idx = [unit_contacts(ch.residue_ids, c, u) for u in us]
        row = []
        for a in alphas:
            costs = (helix_costs(ch.residue_names, ch.coords, [b.index for b in ch.breaks], alpha=a,
                                 center=args.center) if a else None)
            t = segment_unit_times(n, c, e, idx, costs=costs)
            times = {u.name: (v, len(i)) for u, v, i in zip(us, t, idx)}
            s, k = agreement(us, times)
            if k:
                tot[a][0] += s * k
                tot[a][1] += k
            row.append(s)
        size = baseline_times(ch.residue_ids, c, us, "size")
        s, k = agreement(us, size)
        size_tot[0] += s * k if k else 0
        size_tot[1] += k
        print(f"{pdb:12s} {k:5d} {s:6.2f} " + " ".join(f"{v:7.2f}" for v in row))
    print(f"{'pooled':12s} {size_tot[1]:5d} {size_tot[0] / size_tot[1]:6.2f} "
          + " ".join(f"{tot[a][0] / tot[a][1]:7.2f}" for a in alphas))


if __name__ == "__main__":
    main()
