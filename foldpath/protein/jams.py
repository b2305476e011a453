"""Why a fold stopped short of its native: the pair that a direct motion would pass through.

A continuous run can end jammed with every angle within a fraction of a degree of the native and
still several Å of RMSD away: on a long chain small angle errors add up along the lever arms, and
two segments can end up on the wrong side of each other. ``threading`` tells this case apart from
a plain minimum: it walks the straight torsion-space segment from the final state to the native
and reports the pair of C-alphas that comes closest on the way. If that pair comes closer than
2ρ, the direct motion would pass the two segments through each other (method §9): no descent step
can finish the fold; one of the segments has to go round the other, which for two stretches of a
chain means moving a chain end.

This is a diagnosis on ``n_sub + 1`` points of the segment, not a certificate: a crossing between
two points can be missed, and a run that stopped elsewhere can still carry one.
"""

from __future__ import annotations

import numpy as np

from ..core import geometry as G
from .structure import Chain

__all__ = ["threading", "describe"]


def threading(chain: Chain, w: np.ndarray, radius: float, n_sub: int = 40,
              beta_separation: int = 2, goal: np.ndarray | None = None) -> dict | None:
    """The closest approach of two C-alphas (at least ``beta_separation`` apart in the chain)
    along the straight torsion-space segment from ``w`` (radians, [θ…, φ…]) to the native (or
    to ``goal``), when it comes closer than 2·``radius`` (Å); else None.

    Returns a dict: ``residues`` (the two residue IDs), ``index`` (bead indices), ``closest``
    (Å, on the segment), ``at`` (its fraction of the way, 0 = ``w``), ``now`` and ``native`` (the
    pair's distance at ``w`` and in the native, Å).
    """
    p = chain.n_residues
    nt = p - 2
    w = np.asarray(w, dtype=float)
    goal = chain.torsions if goal is None else np.asarray(goal, dtype=float)
    if w.shape != goal.shape:
        raise ValueError(f"w must have 2p−5 = {goal.shape[0]} angles")
    from scipy.spatial.distance import pdist  # here: scipy.spatial takes 0.2 s to import

    i, j = np.triu_indices(p, 1)  # pdist's condensed order
    mask = j - i >= beta_separation
    i, j = i[mask], j[mask]
    if not len(i):  # no pair that far apart along the chain
        return None
    best, best_t, best_k = np.inf, 0.0, -1
    for t in np.linspace(0.0, 1.0, n_sub + 1):
        v = w + t * (goal - w)
        d = pdist(G.local_coords(chain.lengths, v[:nt], v[nt:]))[mask]
        k = int(np.argmin(d))
        if d[k] < best:
            best, best_t, best_k = float(d[k]), float(t), k
    if not best < 2.0 * radius:
        return None
    a, b = int(i[best_k]), int(j[best_k])
    x = G.local_coords(chain.lengths, w[:nt], w[nt:])
    return dict(residues=[chain.residue_ids[a], chain.residue_ids[b]], index=[a, b],
                closest=round(best, 3), at=round(best_t, 3),
                now=round(float(np.linalg.norm(x[a] - x[b])), 3),
                native=round(float(np.linalg.norm(chain.coords[a] - chain.coords[b])), 3))


def describe(jam: dict, chain_id: str) -> str:
    """One line for the notes."""
    a, b = (r if ":" in r else f"{chain_id}:{r}" for r in jam["residues"])
    return (f"jammed: the straight torsion path from the final state to the native passes "
            f"{a} and {b} within {jam['closest']:.2f} Å ({jam['now']:.1f} Å "
            f"apart now, {jam['native']:.1f} Å in the native): the two segments would have to pass "
            f"through each other, so one must go round the other")
