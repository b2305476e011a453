"""The two-segment model's folding order as a motion: an unfolding in stages, read backwards,
beside the default pathway and the cheap predictors: the first sketch of what the package's
``--route model-stages`` does (docs/notes/2026-12-24-model-stages.md), kept for its variants: the
last stage with γ alone and the default escapes, the bond angles unfolded with the dihedrals,
the tier bounded or harmonic.

The model (``foldpath.protein.segments``, MJ energies in RT) gives nested sets of native
residues S_1 ⊂ … ⊂ S_k: at n_j = j·N/(k + 1) native residues, those native with probability
≥ ½ there (and those of the sets before). From the native, stage j = k … 1 runs the default
flow (its step rule, bead cap and swept guard; no escapes, ``--stage-steps`` steps at most)
towards a goal native inside S_j and extended outside, while a contact tier (λ ``--scale``
deg²/Å², range ``--reach`` Å; 0: harmonic) holds every native contact between two residues of
S_j at its native distance, so that S_j's segments stay together while the chain between them
unfolds; a last stage unfolds everything to the extended start (the default escapes). Read
backwards, the stages are one continuous motion from (near) the extended start to the native in
which S_1's contacts form first: a contact's forward step is the path's length minus the last
step at which the unfolding had it formed.

    python benchmarks/study_unfold_stages.py [--stages 3] [--scale 10] [--reach 1]
"""

from __future__ import annotations

import argparse
import sys
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from foldpath.comparison import experiment_targets
from foldpath.core import geometry as G
from foldpath.core import run_chain
from foldpath.core.integrate import ContactTier, EscapePolicy
from foldpath.protein import extended_start, fold, load_chain, resolve
from foldpath.protein.energetics import contact_energies
from foldpath.protein.experiments import BASELINE_LABELS, agreement, read_experiments, unit_times
from foldpath.protein.fold import FoldParams, choose_radius
from foldpath.protein.segments import MAX_RESIDUES, nested_native_sets

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from study_stages import _goal, overall_row, score_beside  # noqa: E402


def model_sets(chain, contacts, k):
    """The nested native sets S_1 … S_k (bool (k, p)) of the two-segment model."""
    e = np.asarray(contact_energies(chain.residue_names, contacts), dtype=float)
    return nested_native_sets(chain.n_residues, contacts, e, k)


def staged_unfolding(chain, params, contacts, sets, radius, scale, reach, stage_steps):
    """The stages from the native (see the module's text): (torsion frames of the whole
    unfolding, one per step, the stages' runs)."""
    p = chain.n_residues
    radii = np.full(p, radius)
    w_ext = extended_start(chain, params.start_theta_deg, params.start_phi_deg)
    nd = np.linalg.norm(chain.coords[contacts[:, 0]] - chain.coords[contacts[:, 1]], axis=1)
    common = dict(contacts=contacts, cutoff=params.cutoff, beta_separation=params.beta_separation,
                  wrap_phi=params.wrap_phi)
    w = chain.torsions.copy()
    frames, runs = [w[None]], []
    for s in reversed(sets):
        held = s[contacts[:, 0]] & s[contacts[:, 1]]
        if not held.any():
            continue
        tier = ContactTier(contacts[held], nd[held], np.ones(int(held.sum())), scale, reach)
        r = run_chain(w, _goal(chain, w_ext, s), chain.lengths, radii, **common,
                      rule=replace(params.step_rule(), rmsd_tol=0.0, max_steps=stage_steps),
                      escape=EscapePolicy(strategy="none"), contact_tier=tier)
        frames.append(r.frames[1:])
        runs.append(r)
        w = r.final_w
    r = run_chain(w, w_ext, chain.lengths, radii, **common, rule=params.step_rule(),
                  escape=params.escape_policy())
    frames.append(r.frames[1:])
    runs.append(r)
    return np.concatenate(frames), runs


def forward_steps(chain, frames, contacts, cutoff):
    """Each contact's first-formation step on the unfolding read backwards: (frames − 1) minus
    the last frame at which it is within ``cutoff`` (−1: never formed)."""
    nt = chain.n_residues - 2
    last = np.full(len(contacts), -1)
    for f, w in enumerate(frames):
        x = G.local_coords(chain.lengths, w[:nt], w[nt:])
        d = np.linalg.norm(x[contacts[:, 0]] - x[contacts[:, 1]], axis=1)
        last[d < cutoff] = f
    return np.where(last >= 0, len(frames) - 1 - last, -1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--stages", type=int, default=3)
    ap.add_argument("--scale", type=float, default=10.0)
    ap.add_argument("--reach", type=float, default=1.0)
    ap.add_argument("--stage-steps", type=int, default=3000)
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    units = read_experiments(args.experiments)
    params = FoldParams()
    cols = ["unfolded in stages", "default"] + list(BASELINE_LABELS.values())
    scores = {c: {} for c in cols}
    print("| protein | sets | stages | " + " | ".join(cols) + " |")
    print("|---|---|---|" + "---|" * len(cols))
    for pdb, chain_id in experiment_targets(units):
        us = [u for u in units if u.pdb == pdb and (u.chain or None) == chain_id]
        ch = load_chain(resolve(pdb), chain=chain_id)
        if ch.n_residues > MAX_RESIDUES:
            continue
        base = fold(ch, params)
        c = base.contacts
        radius = choose_radius(ch, params.radius, params.beta_separation,
                               params.step_rule().barrier_margin)[0]
        sets = model_sets(ch, c, args.stages)
        frames, runs = staged_unfolding(ch, params, c, sets, radius, args.scale, args.reach,
                                        args.stage_steps)
        first = forward_steps(ch, frames, c, params.cutoff)
        t = unit_times(ch.residue_ids, c, first, us)
        scores[cols[0]][pdb] = agreement(us, t)
        cells = score_beside(scores, cols, pdb, ch, c, us, t, base)
        print(f"| {Path(str(pdb)).stem} | {' '.join(str(int(s.sum())) for s in sets)} of "
              f"{ch.n_residues} | {' '.join(f'{r.status} {r.steps}' for r in runs)} | "
              + " | ".join(cells) + " |", flush=True)
    print("| overall | | | " + " | ".join(overall_row(scores, cols)) + " |")


if __name__ == "__main__":
    main()
