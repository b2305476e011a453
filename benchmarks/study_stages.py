"""A two-stage pathway: the two-segment model's nucleus first, then the rest (a reading outside
the package), from the extended start, beside the default and the cheap predictors.

The nucleus is the stretch from the first to the last residue that the two-segment model
(``foldpath.protein.segments``, MJ energies in RT) has native with probability ≥ ``--level`` at
its transition state: its two segments and the loop between them. Stage 1 is the default
forward flow (its step rule, bead cap, swept guard, escapes and angle weights) towards a goal
whose angles are native inside the nucleus and the start's outside; stage 2 is the default fold
(with its fallback) from where stage 1 ended to the native. A contact's time is its
first-formation step on stage 1, or stage 1's steps plus its step on stage 2. Both stages are
continuous motions, so the whole path is one.

With ``--waypoints k`` the stages follow the model instead: k stages, the j-th towards a goal
whose angles are native among the residues the model has native with probability ≥ ½ at
j·N/(k + 1) native residues (and those of the stages before).

    python benchmarks/study_stages.py [--level 0.5 | --waypoints 3] [--experiments FILE]
"""

from __future__ import annotations

import argparse
import math
import warnings
from pathlib import Path

import numpy as np

from foldpath.compare import experiment_targets
from foldpath.core import run_chain
from foldpath.protein import extended_start, fold, load_chain, resolve
from foldpath.protein.energetics import contact_energies
from foldpath.protein.experiments import (BASELINE_LABELS, agreement, baseline_times,
                                          read_experiments, same_pairs, unit_times)
from foldpath.protein.fold import FoldParams, choose_radius
from foldpath.protein.segments import native_probabilities, segment_model

ROOT = Path(__file__).resolve().parents[1]


def nucleus(chain, contacts, level):
    """(first, last) residue index of the transition state's nucleus."""
    e = np.asarray(contact_energies(chain.residue_names, contacts), dtype=float)
    m = segment_model(chain.n_residues, contacts, e, at_top=True)
    on = np.flatnonzero(m.residues >= level)
    if not len(on):
        on = np.array([int(np.argmax(m.residues))])
    return int(on[0]), int(on[-1])


def _goal(chain, w, native):
    """``w`` with the angles among ``native`` residues (bool, p) set to the native's: θ_t sits at
    bead t + 1, φ_t on the bond t + 1 → t + 2."""
    p = chain.n_residues
    nt = p - 2
    goal = w.copy()
    for t in range(nt):
        if native[t + 1]:
            goal[t] = chain.torsions[t]
    for t in range(p - 3):
        if native[t + 1] and native[t + 2]:
            goal[nt + t] = chain.torsions[nt + t]
    return goal


def staged(chain, params, goals):
    """The stages towards ``goals`` in turn (the default forward flow), then the default fold to
    the native: (first-formation steps over all stages, the contacts, the stages' runs, the last
    fold)."""
    contacts = fold(chain, params).contacts  # the default pathway's native contacts
    p = chain.n_residues
    radius, _ = choose_radius(chain, params.radius, params.beta_separation,
                              params.step_rule().barrier_margin)
    w = extended_start(chain, params.start_theta_deg, params.start_phi_deg)
    first = np.full(len(contacts), -1)
    done, runs = 0, []
    for goal in goals:
        r = run_chain(w, goal, chain.lengths, np.full(p, radius), contacts=contacts,
                      cutoff=params.cutoff, beta_separation=params.beta_separation,
                      wrap_phi=params.wrap_phi, rule=params.step_rule(),
                      escape=params.escape_policy(),
                      angle_weights=params.gamma_weights(contacts, chain.coords,
                                                         chain.residue_names))
        new = (first < 0) & (r.first_step >= 0)
        first[new] = done + r.first_step[new]
        done += r.steps
        w = r.final_w
        runs.append(r)
    last = fold(chain, params, start=w)
    new = (first < 0) & (last.run.first_step >= 0)
    first[new] = done + last.run.first_step[new]
    return first, contacts, runs, last


def nucleus_goals(chain, contacts, level):
    """One stage: the nucleus (see the module's text) native, the start elsewhere."""
    a, b = nucleus(chain, contacts, level)
    native = np.zeros(chain.n_residues, dtype=bool)
    native[a:b + 1] = True
    w0 = extended_start(chain)
    return [_goal(chain, w0, native)], f"{chain.residue_ids[a]}–{chain.residue_ids[b]}"


def waypoint_goals(chain, contacts, k):
    """k stages: at n_j = j·N/(k + 1) native residues (j = 1 … k), the residues the model has
    native with probability ≥ ½ there join those already native."""
    n = chain.n_residues
    e = np.asarray(contact_energies(chain.residue_names, contacts), dtype=float)
    ks = [max(1, round(j * n / (k + 1))) for j in range(1, k + 1)]
    prob = native_probabilities(n, contacts, e, ks)
    native = np.zeros(n, dtype=bool)
    goals, w = [], extended_start(chain)
    for row in prob:
        native |= row >= 0.5
        w = _goal(chain, w, native)
        goals.append(w)
    return goals, " ".join(str(int(native.sum())) for native in (prob >= 0.5))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--level", type=float, default=0.5)
    ap.add_argument("--waypoints", type=int, default=0,
                    help="k stages along the model's native residues instead of the nucleus")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    units = read_experiments(args.experiments)
    params = FoldParams()
    cols = ["staged", "default"] + list(BASELINE_LABELS.values())
    scores = {c: {} for c in cols}
    print("| protein | nucleus | stage 1 | stage 2 | " + " | ".join(cols) + " |")
    print("|---|---|---|---|" + "---|" * len(cols))
    for pdb, chain_id in experiment_targets(units):
        us = [u for u in units if u.pdb == pdb and (u.chain or None) == chain_id]
        ch = load_chain(resolve(pdb), chain=chain_id)
        c0 = fold(ch, params).contacts
        goals, what = (waypoint_goals(ch, c0, args.waypoints) if args.waypoints
                       else nucleus_goals(ch, c0, args.level))
        first, c, runs, last = staged(ch, params, goals)
        t = unit_times(ch.residue_ids, c, first, us)
        scores["staged"][pdb] = agreement(us, t)
        base = fold(ch, params)
        t0 = unit_times(ch.residue_ids, c, base.run.first_step, us)
        scores["default"][pdb] = agreement(us, t0)
        for kind, label in BASELINE_LABELS.items():
            scores[label][pdb] = agreement(us, same_pairs(
                baseline_times(ch.residue_ids, c, us, kind, ch.residue_names), t))
        cells = [f"{scores[k][pdb][0]:.2f}" if math.isfinite(scores[k][pdb][0]) else ""
                 for k in cols]
        name = Path(str(pdb)).stem
        print(f"| {name} | {what} of {ch.n_residues} | "
              f"{' '.join(f'{r.status} {r.steps}' for r in runs)} | {last.run.status} "
              f"{last.route['kind']} | "
              + " | ".join(cells) + " |", flush=True)
    row = []
    for k in cols:
        num = sum(s * n for s, n in scores[k].values() if n and math.isfinite(s))
        den = sum(n for s, n in scores[k].values() if n and math.isfinite(s))
        row.append(f"{num / den:.2f} ({den})" if den else "")
    print("| overall | | | | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
