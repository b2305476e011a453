"""Perturbed starts (method §5, thesis Ch. 4.4.4).

Pool: the conformations of the first 40 % of the extended → native run. A start: draw a pool
member; draw N_P uniformly in [1, 2p − 5]; pick N_P distinct angles; give each a random weight;
add ± M · weight / Σ weights (random sign) to each; wrap φ into [0, 2π); reject (and draw again)
if any θ leaves (0, π] or any bead pair clashes. Start ``i`` of a batch with seed ``S`` draws from
``numpy.random.SeedSequence(S, spawn_key=(i,))`` — the i-th child of ``SeedSequence(S).spawn`` — so
it never depends on worker count, order or batch size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core import geometry as G
from ..errors import ParameterError

__all__ = ["PerturbedStart", "start_pool", "perturbed_start", "start_rng", "MAX_TRIES"]

MAX_TRIES = 10000


@dataclass(frozen=True)
class PerturbedStart:
    index: int
    seed: int  # 32-bit seed derived from the start's SeedSequence (also seeds its escapes)
    pool_index: int
    n_perturbed: int
    magnitude: float  # radians, total over the perturbed angles
    w: np.ndarray  # radians, (2p − 5,)
    delta: np.ndarray  # the perturbation added to the pool member, before φ is wrapped
    gamma: float  # deg², against the native
    tries: int


def start_pool(frames: np.ndarray, frame_steps: np.ndarray, steps: int, fraction: float = 0.4) -> np.ndarray:
    """Frames of the first ``fraction`` of a run (by step), shape (m, n)."""
    keep = frame_steps <= math.floor(fraction * steps)
    return np.ascontiguousarray(frames[keep])


def start_rng(seed: int, index: int) -> tuple[np.random.Generator, int]:
    ss = np.random.SeedSequence(int(seed), spawn_key=(int(index),))
    return np.random.Generator(np.random.PCG64(ss)), int(ss.generate_state(1)[0])


def _clashes(x: np.ndarray, radius: float, min_sep: int) -> bool:
    p = len(x)
    lim = (2 * radius) ** 2
    for s in range(min_sep, p):
        d = x[s:] - x[:-s]
        if np.min(np.einsum("ij,ij->i", d, d)) <= lim:
            return True
    return False


def perturbed_start(
    pool: np.ndarray,
    goal: np.ndarray,
    lengths: np.ndarray,
    radius: float,
    magnitude: float,
    seed: int,
    index: int,
    min_sep: int = 2,
) -> PerturbedStart:
    """Start ``index`` of a batch (radians in, radians out; γ in deg²)."""
    if magnitude < 0 or not math.isfinite(magnitude):
        raise ParameterError("the perturbation magnitude must be a finite number ≥ 0")
    rng, seed32 = start_rng(seed, index)
    n = pool.shape[1]
    nt = len(lengths) - 1
    for tries in range(1, MAX_TRIES + 1):
        m = int(rng.integers(len(pool)))
        n_p = int(rng.integers(1, n + 1))
        idx = rng.choice(n, size=n_p, replace=False)
        weights = rng.random(n_p)
        signs = rng.choice([-1.0, 1.0], size=n_p)
        delta = np.zeros(n)
        delta[idx] = signs * magnitude * weights / weights.sum()
        w = pool[m] + delta
        w[nt:] = np.mod(w[nt:], 2 * math.pi)
        if np.any(w[:nt] <= 0) or np.any(w[:nt] > math.pi):
            continue
        x = G.local_coords(lengths, w[:nt], w[nt:])
        if _clashes(x, radius, min_sep):
            continue
        gamma = float(np.sum(np.degrees(w - goal) ** 2))
        return PerturbedStart(index, seed32, m, n_p, magnitude, w, delta, gamma, tries)
    raise ParameterError(f"no feasible perturbed start in {MAX_TRIES} draws (magnitude too large?)")
