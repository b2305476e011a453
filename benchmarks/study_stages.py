"""A two-stage pathway: the two-segment model's nucleus first, then the rest (a reading outside
the package), from the extended start, beside the default and the cheap predictors.

The nucleus is the stretch from the first to the last residue that the two-segment model
(``foldpath.protein.segments``, MJ energies in RT) has native with probability ≥ ``--level`` at
its transition state (``--level 0``: the stretch of its heaviest state there), its two segments
and the loop between them. With ``--loop ccd`` that loop is not made native but closed by cyclic
coordinate descent from the start's angles, so the two segments meet in their native pose across
a loop that is not native (``closed_loop``); with ``--loop free`` the loop's angles are left
nearly free while the bounded contact tier pulls the two segments' contacts together
(``free_loop_stage``). Stage 1 is the default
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
from dataclasses import replace
from pathlib import Path

import numpy as np

from foldpath.comparison import experiment_targets
from foldpath.core import geometry as G
from foldpath.core import run_chain
from foldpath.core.integrate import ContactTier
from foldpath.protein import extended_start, fold, load_chain, resolve
from foldpath.protein.energetics import contact_energies
from foldpath.protein.experiments import (BASELINE_LABELS, agreement, baseline_times,
                                          read_experiments, same_pairs, unit_times)
from foldpath.protein.fold import FoldParams, choose_radius
from foldpath.protein.segments import native_probabilities, segment_model

ROOT = Path(__file__).resolve().parents[1]


def nucleus(chain, contacts, level):
    """(first, last) residue index of the transition state's nucleus: the stretch of the
    residues native with probability ≥ ``level`` there, or with ``level`` 0 the stretch of
    its heaviest state (its one segment, or its two and the loop between)."""
    e = np.asarray(contact_energies(chain.residue_names, contacts), dtype=float)
    m = segment_model(chain.n_residues, contacts, e, at_top=True)
    if level == 0:
        a1, b1, a2, b2 = m.top_state
        return a1, (b2 if a2 >= 0 else b1)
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


def free_loop_stage(chain, params, contacts, segs, radius, scale=10.0, reach=1.0, loose=1e-3):
    """Stage 1 of ``--loop free``: the forward flow towards the two segments native and the
    start's angles elsewhere, the loop's angles weighted ``loose`` in γ (nearly free) and the
    contacts between the segments pulled to their native distances by the bounded contact tier
    (λ ``scale`` deg²/Å², range ``reach`` Å), so the loop takes whatever shape closes them; the
    run converges when that attraction is below 1 deg² (no RMSD test: the goal's loop is not
    the one taken)."""
    (a1, b1), (a2, b2) = segs
    p = chain.n_residues
    nt = p - 2
    native = np.zeros(p, dtype=bool)
    native[a1:b1 + 1] = True
    native[a2:b2 + 1] = True
    w0 = extended_start(chain, params.start_theta_deg, params.start_phi_deg)
    goal = _goal(chain, w0, native)
    c = params.gamma_weights(contacts, chain.coords, chain.residue_names)
    c = np.ones(2 * p - 5) if c is None else c.copy()
    for t in range(nt):  # θ_t at bead t + 1
        if b1 < t + 1 < a2:
            c[t] *= loose
    for t in range(p - 3):  # φ_t on the bond t + 1 → t + 2
        if b1 <= t + 1 and t + 2 <= a2:
            c[nt + t] *= loose
    c *= len(c) / c.sum()
    i, j = contacts[:, 0], contacts[:, 1]
    across = ((a1 <= i) & (i <= b1) & (a2 <= j) & (j <= b2))
    nd = np.linalg.norm(chain.coords[i] - chain.coords[j], axis=1)
    tier = ContactTier(contacts[across], nd[across], np.ones(int(across.sum())), scale, reach)
    return run_chain(w0, goal, chain.lengths, np.full(p, radius), contacts=contacts,
                     cutoff=params.cutoff, beta_separation=params.beta_separation,
                     wrap_phi=params.wrap_phi, rule=replace(params.step_rule(), rmsd_tol=0.0),
                     escape=params.escape_policy(), contact_tier=tier, angle_weights=c)


def staged(chain, params, goals, first_run=None):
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
    if first_run is not None:  # a stage run already made (``--loop free``)
        first[first_run.first_step >= 0] = first_run.first_step[first_run.first_step >= 0]
        done, w = first_run.steps, first_run.final_w
        runs.append(first_run)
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


def nucleus_goals(chain, contacts, level, loop="native", radius=1.5):
    """One stage: the nucleus (see the module's text) native, the start elsewhere; with ``loop``
    "ccd" the loop between the nucleus's two segments is not made native but closed by cyclic
    coordinate descent from the start's angles (:func:`closed_loop`)."""
    a, b = nucleus(chain, contacts, level)
    native = np.zeros(chain.n_residues, dtype=bool)
    native[a:b + 1] = True
    w0 = extended_start(chain)
    label = f"{chain.residue_ids[a]}–{chain.residue_ids[b]}"
    if loop == "ccd":
        segs = two_segments(chain, contacts, level)
        if segs is not None:
            goal = closed_loop(chain, w0, segs, radius)
            if goal is not None:
                (a1, b1), (a2, b2) = segs
                ids = chain.residue_ids
                return [goal], f"{ids[a1]}–{ids[b1]} + {ids[a2]}–{ids[b2]} (loop closed)"
            label += " (no closure)"
    return [_goal(chain, w0, native)], label


def two_segments(chain, contacts, level):
    """The two runs of residues native with probability ≥ ``level`` at the model's top that hold
    the most probability (with ``level`` 0: the heaviest state's two segments), each of ≥ 3
    residues, in chain order; None when there are fewer."""
    e = np.asarray(contact_energies(chain.residue_names, contacts), dtype=float)
    m = segment_model(chain.n_residues, contacts, e, at_top=True)
    if level == 0:
        a1, b1, a2, b2 = m.top_state
        ok = a2 >= 0 and b1 - a1 >= 2 and b2 - a2 >= 2
        return ((a1, b1), (a2, b2)) if ok else None
    pr = m.residues
    on = np.concatenate([[False], pr >= level, [False]])
    edges = np.flatnonzero(np.diff(on.astype(int)))
    runs = [(int(s), int(t) - 1) for s, t in zip(edges[::2], edges[1::2]) if t - s >= 3]
    if len(runs) < 2:
        return None
    runs = sorted(sorted(runs, key=lambda r: -pr[r[0]:r[1] + 1].sum())[:2])
    return runs[0], runs[1]


def _rotate(x, start, origin, axis, angle):
    """Rotate beads start … end of x (in place) by ``angle`` about ``axis`` through ``origin``."""
    c, s = math.cos(angle), math.sin(angle)
    r = x[start:] - origin
    cross = np.cross(axis, r)
    x[start:] = origin + r * c + cross * s + np.outer(r @ axis, axis) * (1 - c)


def _allowed(x, j, start, kind, lo, hi, contact):
    """A CCD turn keeps the bond angle at bead j in [lo, hi] (a θ turn) and brings no moved bead
    within ``contact`` of a fixed one (|i − j| ≥ 2; distances inside either part are kept)."""
    if kind == "theta":
        u, v = x[j - 1] - x[j], x[j + 1] - x[j]
        th = math.pi - math.acos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1.0, 1.0))
        if not lo <= th <= hi:
            return False
    fixed, moved = x[:start], x[start:]
    d = np.linalg.norm(fixed[:, None] - moved[None], axis=-1)
    i = np.arange(start)[:, None]
    k = np.arange(start, len(x))[None]
    return bool(np.all((d >= contact) | (k - i < 2)))


def closed_loop(chain, w0, segs, radius, sweeps=400, tol=0.3, theta_range=(80.0, 150.0)):
    """Torsions whose two segments are native, each in its native pose relative to the other,
    joined by a loop that is not native: the start's angles (w0) outside the segments, the
    loop's dihedrals and bond angles turned by cyclic coordinate descent (the inverse
    kinematics of robot arms: each joint in turn rotated to bring the second segment's first
    three beads onto their native places, by the whole turn or the half or quarter of it that
    brings no two beads (|i − j| ≥ 2) closer than 2·``radius`` + 0.5 Å) until those beads lie within
    ``tol`` Å (RMSD). None when it does not close, or when the closed goal still holds such a
    pair (the start's own)."""
    (a1, b1), (a2, b2) = segs
    native = np.zeros(chain.n_residues, dtype=bool)
    native[a1:b1 + 1] = True
    native[a2:b2 + 1] = True
    w = _goal(chain, w0, native)
    p = chain.n_residues
    nt = p - 2
    x = G.local_coords(chain.lengths, w[:nt], w[nt:])
    rot, t = G._kabsch(chain.coords[a1:b1 + 1], x[a1:b1 + 1])  # native seg 1 onto the built one
    target = chain.coords[a2:a2 + 3] @ rot.T + t
    lo, hi = np.radians(theta_range)
    for _ in range(sweeps):
        for j in range(b1, a2):  # the joints between the segments, bonds j → j + 1 and beads j
            for kind in ("phi", "theta"):
                if kind == "phi":
                    origin = x[j]
                    axis = x[j + 1] - x[j]
                    start = j + 2
                else:
                    if j == b1:
                        continue
                    origin = x[j]
                    axis = np.cross(x[j - 1] - x[j], x[j + 1] - x[j])
                    start = j + 1
                n = np.linalg.norm(axis)
                if n < 1e-9:
                    continue
                axis = axis / n
                r = x[a2:a2 + 3] - origin
                sv = target - origin
                rp = r - np.outer(r @ axis, axis)
                A = float(np.sum(sv * rp))
                B = float(np.sum(sv * np.cross(axis, rp)))
                angle = math.atan2(B, A)
                keep = x.copy()
                for part in (1.0, 0.5, 0.25):  # the turn, or a part of it that clashes nowhere
                    _rotate(x, start, origin, axis, part * angle)
                    if _allowed(x, j, start, kind, lo, hi, 2.0 * radius + 0.5):
                        break
                    x[:] = keep
        if np.sqrt(np.mean(np.sum((x[a2:a2 + 3] - target) ** 2, axis=1))) < tol:
            break
    else:
        return None
    d = np.linalg.norm(x[:, None] - x[None], axis=-1)
    i, j = np.triu_indices(p, 2)
    if np.min(d[i, j]) < 2.0 * radius + 0.5:
        return None
    theta, phi = G.torsions_from_coords(x)
    return np.concatenate([theta, phi])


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
    ap.add_argument("--loop", choices=("native", "ccd", "free"), default="native",
                    help="the nucleus's loop: native, closed by cyclic coordinate descent, or "
                         "left free while the contact tier pulls the segments together")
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
        radius = choose_radius(ch, params.radius, params.beta_separation,
                               params.step_rule().barrier_margin)[0]
        segs = two_segments(ch, c0, args.level) if args.loop == "free" else None
        if segs is not None:
            (a1, b1), (a2, b2) = segs
            ids = ch.residue_ids
            first, c, runs, last = staged(ch, params, [], free_loop_stage(ch, params, c0, segs,
                                                                           radius))
            what = f"{ids[a1]}–{ids[b1]} + {ids[a2]}–{ids[b2]} (free loop)"
        else:
            goals, what = (waypoint_goals(ch, c0, args.waypoints) if args.waypoints
                           else nucleus_goals(ch, c0, args.level,
                                              "native" if args.loop == "free" else args.loop,
                                              radius))
            first, c, runs, last = staged(ch, params, goals)
        t = unit_times(ch.residue_ids, c, first, us)
        scores["staged"][pdb] = agreement(us, t)
        cells = score_beside(scores, cols, pdb, ch, c, us, t, fold(ch, params))
        name = Path(str(pdb)).stem
        print(f"| {name} | {what} of {ch.n_residues} | "
              f"{' '.join(f'{r.status} {r.steps}' for r in runs)} | {last.run.status} "
              f"{last.route['kind']} | "
              + " | ".join(cells) + " |", flush=True)
    print("| overall | | | | " + " | ".join(overall_row(scores, cols)) + " |")


def score_beside(scores, cols, pdb, ch, c, us, t, base):
    """Score the reading's unit times ``t`` (into scores[cols[0]]), the default fold ``base``'s
    and the native-only baselines' on the same pairs, for protein ``pdb``; its table cells."""
    scores["default"][pdb] = agreement(us, unit_times(ch.residue_ids, c, base.run.first_step, us))
    for kind, label in BASELINE_LABELS.items():
        scores[label][pdb] = agreement(us, same_pairs(
            baseline_times(ch.residue_ids, c, us, kind, ch.residue_names), t))
    return [f"{scores[k][pdb][0]:.2f}" if math.isfinite(scores[k][pdb][0]) else "" for k in cols]


def overall_row(scores, cols):
    """Each column's score over all proteins (pairs weighted), with its pair count."""
    row = []
    for k in cols:
        num = sum(s * n for s, n in scores[k].values() if n and math.isfinite(s))
        den = sum(n for s, n in scores[k].values() if n and math.isfinite(s))
        row.append(f"{num / den:.2f} ({den})" if den else "")
    return row


if __name__ == "__main__":
    main()
