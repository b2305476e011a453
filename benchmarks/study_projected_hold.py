"""Would a held stage keep its contacts if the hold were a constraint instead of a penalty? A
plain-numpy sketch, outside the package's kernel: no swept guard, no escapes. Asserts nothing.

    python benchmarks/study_projected_hold.py [ID ...]        # default: 2GB1 1GB1 1BDD 1UBQ
    python benchmarks/study_projected_hold.py --score data/experiments.csv [--part I --parts K]

For each chain, the model-stages route's held stages are rebuilt (``reverse.held_stages``, the
route's defaults). Each is run twice from where the last ended, for at most 3000 steps of at
most 0.5 Å per bead:

- **penalty**: the route's own stage, the package's kernel (``reverse._held_runs``);
- **projected**: gradient descent of γ (the squared distance of the dihedrals to the stage's
  goal) in the null space of the held contacts' distance Jacobian (by finite differences), each
  step followed by a Gauss–Newton correction of the held distances.

Printed per stage:
- the held contacts past 7 Å;
- the native contacts still formed;
- the share of γ removed;
- the closest approach of two beads at least two apart (the sketch's only guard: no step
  brings two such beads closer than 3.5 Å, checked at the step's end, not along it).

``--score FILE``: the whole route with projected stages (with ``--unit-stages``, the stages of
``benchmarks/study_element_stages.py``, read on the chain's own units). The sketch's stages run from the native,
then the package's free unfolding (``reverse.unfold`` without held stages) runs from where they
end. The path is read backwards: each native contact forms at the first frame with its C-alpha
distance under 7 Å. The script prints each protein's agreement with FILE's units, beside the
package's route, and the pooled scores.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from foldpath.core import geometry as G
from foldpath.protein import FoldParams, fold, load_chain, resolve
from foldpath.protein import reverse as R
from foldpath.protein.energetics import model_energies
from foldpath.protein.segments import nested_native_sets

STEP = 0.5  # Å per bead at most
MAX_STEPS = 3000


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _coords(ch, theta, phi):
    return G.local_coords(ch.lengths, theta, phi)


def _dist(x, pairs):
    return np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)


def _jacobian(ch, theta, phi, pairs, h=1e-6):
    base = _dist(_coords(ch, theta, phi), pairs)
    J = np.empty((len(pairs), len(phi)))
    for t in range(len(phi)):
        q = phi.copy()
        q[t] += h
        J[:, t] = (_dist(_coords(ch, theta, q), pairs) - base) / h
    return J


def projected_stage(ch, theta, phi, goal_phi, pairs, target, frames=None, clear=3.5):
    phi = phi.copy()
    g0 = float(np.sum(_wrap(phi - goal_phi) ** 2))
    x = _coords(ch, theta, phi)
    last, hist = g0, []
    for step in range(MAX_STEPS):
        d = -_wrap(phi - goal_phi)
        J = _jacobian(ch, theta, phi, pairs)
        U, sv, Vt = np.linalg.svd(J, full_matrices=False)
        k = int(np.sum(sv > 1e-6 * sv[0]))  # held contacts pin at most this many directions
        U, sv, Vt = U[:, :k], sv[:k], Vt[:k]
        d = d - Vt.T @ (Vt @ d)  # γ's descent, projected onto the null space of J
        if not np.any(np.abs(d) > 1e-12):
            break
        a = 0.2 / np.max(np.abs(d))
        while a > 1e-9:  # at most STEP Å per bead, and no two beads closer than CLEAR Å
            q = phi + a * d
            r = _dist(_coords(ch, theta, q), pairs) - target  # drift of the held distances
            q = q - Vt.T @ ((U.T @ r) / sv)  # the least-squares (pseudo-inverse) correction
            y = _coords(ch, theta, q)
            if np.max(np.linalg.norm(y - x, axis=1)) <= STEP and closest(y) >= clear:
                break
            a *= 0.5
        if a <= 1e-9:
            break
        phi = q
        x = _coords(ch, theta, phi)
        if frames is not None:
            frames.append(phi.copy())
        g = float(np.sum(_wrap(phi - goal_phi) ** 2))
        hist.append(g)
        if step >= 100 and hist[-1] > (1 - 1e-3) * hist[-101]:
            break
        last = g
    return phi, 1 - last / g0 if g0 else 0.0, step + 1


def closest(x):
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    iu = np.triu_indices(len(x), 2)
    return float(d[iu].min())


def main(ids):
    for pid in ids:
        ch = load_chain(resolve(pid))
        params = FoldParams(route="model-stages", model_sets="residues", model_stages=3)
        r = fold(ch, params)
        c = r.contacts
        e = model_energies(ch.residue_names, c, ch.heavy_atom_counts(c))
        held = R.held_stages(ch, c, r.start, nested_native_sets(ch.n_residues, c, e, 3),
                             params.model_hold)
        nt = ch.n_residues - 2
        runs, _ = R._held_runs(ch, params, r.radius, c, held, None)
        theta, phi = ch.torsions[:nt], ch.torsions[nt:].copy()
        for j, ((goal, tier), run) in enumerate(zip(held, runs)):
            xp = _coords(ch, run.final_w[:nt], run.final_w[nt:])
            phi, share, steps = projected_stage(ch, theta, phi, goal[nt:], tier.pairs,
                                                tier.distances)
            xq = _coords(ch, theta, phi)
            for name, x, n in (("penalty", xp, run.steps), ("projected", xq, steps)):
                print(f"{pid} stage {j + 1} {name:9s} steps {n:5d}  held past 7 Å "
                      f"{int((_dist(x, tier.pairs) >= 7).sum()):3d}/{len(tier.pairs):3d}  native "
                      f"contacts formed {int((_dist(x, c) < 7).sum()):3d}/{len(c)}"
                      + (f"  γ removed {share:.2f}" if name == "projected" else "")
                      + f"  closest {closest(x):.2f} Å", flush=True)


def projected_route_score(pdb, chain_id, units, units_sets=False):
    """The route with projected stages (this sketch), then the package's free unfolding, read
    backwards: (agreement with ``units``, pairs, the package's route's agreement); a reason
    instead when the route is not taken or the unfolding does not reach the start."""
    from foldpath.protein.experiments import agreement, unit_times

    ch = load_chain(resolve(pdb), chain=chain_id)
    params = FoldParams(route="model-stages", model_sets="residues", model_stages=3)
    ref = fold(ch, params)
    if ref.route["kind"] != "model-stages":
        return ("route not taken", 0, float("nan"))
    c = ref.contacts
    e = model_energies(ch.residue_names, c, ch.heavy_atom_counts(c))
    if units_sets:  # the stages of benchmarks/study_element_stages.py (the chain's own units)
        import study_element_stages as U
        from foldpath.protein.segments import contact_residues

        U.CURRENT.update(chain=ch, reading="half")
        masks = U.element_sets(ch.n_residues, c, e, 3)
        held = R.held_stages(ch, c, ref.start, contact_residues(ch.n_residues, c, masks),
                             params.model_hold, masks)
    else:
        held = R.held_stages(ch, c, ref.start, nested_native_sets(ch.n_residues, c, e, 3),
                             params.model_hold)
    nt = ch.n_residues - 2
    theta, phi = ch.torsions[:nt], ch.torsions[nt:].copy()
    frames = [phi.copy()]
    for goal, tier in held:
        phi = projected_stage(ch, theta, phi, goal[nt:], tier.pairs, tier.distances,
                              frames=frames)[0]
    keep = R._held_runs  # the free unfolding, from where the sketch's stages ended
    R._held_runs = lambda *a, **k: ([], np.concatenate([theta, phi]))
    try:
        un, _ = R.unfold(ch, params, ref.start, ref.radius, c)
    finally:
        R._held_runs = keep
    if un.status != "converged":
        return ("unfolding " + un.status, int(un.steps), float("nan"))
    path = [np.concatenate([theta, f]) for f in frames] + list(un.frames[1:])
    first = np.full(len(c), -1)
    for s, w in enumerate(path[::-1]):  # read backwards: from the start to the native
        new = (first < 0) & (_dist(_coords(ch, w[:nt], w[nt:]), c) < 7.0)
        first[new] = s
    mine = agreement(units, unit_times(ch.residue_ids, c, first, units))
    theirs = agreement(units, unit_times(ch.residue_ids, c, ref.run.first_step, units))
    return mine[0], mine[1], theirs[0]


def score(path, part=0, parts=1, units_sets=False):
    from foldpath.comparison import experiment_targets
    from foldpath.protein.experiments import read_experiments

    units = read_experiments(path)
    num = {"projected": 0.0, "penalty": 0.0}
    den = 0
    for pdb, chain_id in experiment_targets(units)[part::parts]:
        mine = [u for u in units if u.pdb == pdb and (u.chain or None) == chain_id]
        r = projected_route_score(pdb, chain_id, mine, units_sets)
        print(pdb, r, flush=True)
        if r is None or isinstance(r[0], str) or not r[1]:
            continue
        num["projected"] += r[0] * r[1]
        num["penalty"] += r[2] * r[1]
        den += r[1]
    if den:
        print(f"pooled over {den} pairs: projected {num['projected'] / den:.3f}, "
              f"the package's route {num['penalty'] / den:.3f}")


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("ids", nargs="*", default=["2GB1", "1GB1", "1BDD", "1UBQ"])
    ap.add_argument("--score", type=Path)
    ap.add_argument("--part", type=int, default=0)
    ap.add_argument("--parts", type=int, default=1)
    ap.add_argument("--unit-stages", action="store_true",
                    help="hold the stages of study_element_stages.py (the chain's own units)")
    args = ap.parse_args()
    if args.score:
        score(args.score, args.part, args.parts, args.unit_stages)
    else:
        main(args.ids)
