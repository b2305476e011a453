"""A native-only folding model of native segments: which units form first when a contact may
form before the chain between its residues is native.

Each residue is native or not; a state holds at most two native segments [a1, b1] and
[a2, b2] (a2 ≥ b1 + 2), the chain between them disordered (the double-sequence approximation of
Ising-like models of the Wako–Saitô–Muñoz–Eaton kind). A native contact (i, j) is formed when both
residues are native and lie in one segment, or one in each (the loop between the segments then
closes). In units of kT, a state's free energy is

    G = q · (native residues) + Σ r_i (native residues) − Σ ε_c (formed contacts)
        + (3/2) ln(loop length)  [two segments in contact]

with ε_c the contact's energy (``compare``'s two-segment baseline and the model-stages route read
it as :func:`.energetics.model_energies`: the energy −e_ij of Miyazawa & Jernigan, in RT as their
Table III gives it, times the pair's native heavy-atom contacts, scaled to the −e_ij total; the Φ
reading of a pathway's files, which hold no side chains, as −e_ij alone), q = Σ ε_c / N so that the native state and the
unfolded one have the same G (the folding midpoint), (3/2) ln l the closure entropy of a Gaussian loop
of l residues, and r_i a residue's own cost of being native (``costs``; 0 unless given, e.g.
:func:`.energetics.helix_costs`). Along n, the number of native residues, the states are weighed by exp(−G); a
contact's probability of being formed at n is its weighted share of the states with n native
residues. A unit (:mod:`.experiments`) forms at the smallest n at which the mean probability of
its native contacts reaches ½.

The enumeration visits every state once: O(N⁴ / 24) states, each in O(1) by 2-D prefix sums of
the contact energies (about 3 s at 153 residues). What is read at a few numbers k of native
residues (the route's nested sets, the transition state's residues) visits only the states of
those k, O(N³) each (0.1 s for three k at 153). Each contact's time (the smallest k at which
it is formed with probability ≥ ½) takes two passes over every state. ``MAX_RESIDUES``
bounds the chains it is run on.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numba
import numpy as np

__all__ = ["LOOP_CLOSURE", "MAX_RESIDUES", "SegmentModel", "contact_residues", "contact_times",
           "native_probabilities", "nested_contact_sets", "nested_contact_times",
           "nested_native_sets", "residue_times", "segment_model", "segment_unit_times"]

LOOP_CLOSURE = 1.5  # kT per ln(loop length): a Gaussian chain's closure entropy
MAX_RESIDUES = 250  # longer chains: no model (O(N⁴) states; about 10 s at 250)
# a state weighing less than e^NEGLIGIBLE times the heaviest one seen of its n is left out of the
# sums (each changes them by less than 1e-26 of that state's weight)
NEGLIGIBLE = -60.0

# what a state's free energy is read from (the kernels' one argument for it, unpacked before their
# loops): P, C, the 2-D
# prefix sums of the contacts' energies and of their count (the count's exact in floating
# point); q, the cost of a native residue; R, the prefix sums of the residues' own costs beside q
# (zeros: none); closure, the closure cost of a loop of l residues at [l]
Energies = namedtuple("Energies", "P C q R closure")
# the sums of one pass over the states, per number k of native residues, relative to the
# heaviest state seen of k (top[k], its −G): Z[k] and share[u, k], unit u's formed share
# weighted alike; PU[u], unit u's prefix sums (1 / its contact count per contact)
Sums = namedtuple("Sums", "PU top Z share")


def _prefix(n: int, contacts: np.ndarray, w: np.ndarray) -> np.ndarray:
    """P[i, j] = Σ w over contacts (a, b), a < i, b < j: a 2-D prefix sum, (n + 1, n + 1)."""
    m = np.zeros((n + 1, n + 1))
    np.add.at(m, (contacts[:, 0] + 1, contacts[:, 1] + 1), w)
    return m.cumsum(0).cumsum(1)


@numba.njit(cache=True, nogil=True)
def _rect(P, a0, a1, b0, b1):
    """Σ w over contacts (a, b) with a0 ≤ a ≤ a1, b0 ≤ b ≤ b1 (an empty range: 0)."""
    if a1 < a0 or b1 < b0:
        return 0.0
    return P[a1 + 1, b1 + 1] - P[a0, b1 + 1] - P[a1 + 1, b0] + P[a0, b0]


@numba.njit(cache=True, nogil=True)
def _free_energy(P, C, q, R, closure, a1, b1, a2, b2):
    """G of the state with segments [a1, b1] and, when a2 ≥ 0, [a2, b2] (the fields of
    :data:`Energies`, unpacked by the kernels that call it: passed apart, the inner loops run
    about 10 % faster than on the tuple)."""
    if a2 < 0:
        return q * (b1 - a1 + 1) + (R[b1 + 1] - R[a1]) - _rect(P, a1, b1, a1, b1)
    g = (q * (b1 - a1 + b2 - a2 + 2) + (R[b1 + 1] - R[a1]) + (R[b2 + 1] - R[a2])
         - _rect(P, a1, b1, a1, b1) - _rect(P, a2, b2, a2, b2) - _rect(P, a1, b1, a2, b2))
    if _rect(C, a1, b1, a2, b2) > 0.5:  # a contact between the segments closes the loop
        g += closure[a2 - b1 - 1]
    return g


@numba.njit(cache=True, nogil=True)
def _formed(PU, u, a1, b1, a2, b2):
    """Unit u's formed share (its prefix sums PU[u] hold 1 / its contact count per contact)."""
    f = _rect(PU[u], a1, b1, a1, b1)
    if a2 >= 0:
        f += _rect(PU[u], a2, b2, a2, b2) + _rect(PU[u], a1, b1, a2, b2)
    return f


@numba.njit(cache=True, nogil=True)
def _state(n_native, g, PU, top, Z, share, a1, b1, a2, b2):
    """Add one state to the sums (the fields of :data:`Sums`) of its number of native residues,
    which are held relative to the heaviest state seen so far (top[k], its −G): a heavier one
    rescales them."""
    lw = -g - top[n_native]
    if lw > 0.0:
        f = math.exp(-lw)
        Z[n_native] *= f
        for u in range(PU.shape[0]):
            share[u, n_native] *= f
        top[n_native] = -g
        lw = 0.0
    if lw < NEGLIGIBLE:
        return
    wt = math.exp(lw)
    Z[n_native] += wt
    for u in range(PU.shape[0]):
        share[u, n_native] += wt * _formed(PU, u, a1, b1, a2, b2)


@numba.njit(cache=True, nogil=True)
def _visit(n, E, S):
    """Every state once: S.Z[k] = Σ exp(−G − top[k]) over the states of k native residues and
    S.share[u, k] the same sum weighted by unit u's formed share."""
    P, C, q, R, closure = E
    PU, top, Z, share = S
    for a1 in range(n):
        for b1 in range(a1, n):
            _state(b1 - a1 + 1, _free_energy(P, C, q, R, closure, a1, b1, -1, -1), PU, top, Z,
                   share, a1, b1, -1, -1)
            for a2 in range(b1 + 2, n):
                for b2 in range(a2, n):
                    _state(b1 - a1 + b2 - a2 + 2, _free_energy(P, C, q, R, closure, a1, b1, a2, b2),
                           PU, top, Z, share, a1, b1, a2, b2)


@numba.njit(cache=True, nogil=True)
def _top_of(n, E, k):
    """The largest −G among the states of k native residues (O(n³) states: the second segment's
    end is fixed by k)."""
    P, C, q, R, closure = E
    top = -np.inf
    for a1 in range(n):
        for b1 in range(a1, n):
            m = b1 - a1 + 1
            if m == k:
                top = max(top, -_free_energy(P, C, q, R, closure, a1, b1, -1, -1))
            if m >= k:
                continue
            for a2 in range(b1 + 2, n):
                b2 = a2 + k - m - 1
                if b2 >= n:
                    break
                top = max(top, -_free_energy(P, C, q, R, closure, a1, b1, a2, b2))
    return top


@numba.njit(cache=True, nogil=True)
def _at(n, E, k, top, residues, D, best):
    """The states of k native residues: each residue's weight of being native into
    ``residues``, each residue pair's weight of being native together into the 2-D difference
    array ``D`` (relative to top, the heaviest state's −G), and the heaviest state's segments
    into ``best`` (a1, b1, a2, b2; a2 = b2 = −1 for one segment). Returns the states' total
    weight, relative to top."""
    P, C, q, R, closure = E
    heaviest = -1.0
    total = 0.0
    for a1 in range(n):
        for b1 in range(a1, n):
            m = b1 - a1 + 1
            if m == k:
                wt = math.exp(-_free_energy(P, C, q, R, closure, a1, b1, -1, -1) - top)
                total += wt
                _add_segment(residues, D, a1, b1, wt)
                if wt > heaviest:
                    heaviest = wt
                    best[0], best[1], best[2], best[3] = a1, b1, -1, -1
            if m >= k:  # no room left for a second segment
                continue
            for a2 in range(b1 + 2, n):
                b2 = a2 + k - m - 1  # the one second segment that makes k residues
                if b2 >= n:
                    break
                wt = math.exp(-_free_energy(P, C, q, R, closure, a1, b1, a2, b2) - top)
                total += wt
                _add_segment(residues, D, a1, b1, wt)
                _add_segment(residues, D, a2, b2, wt)
                _add_block(D, a1, b1, a2, b2, wt)
                if wt > heaviest:
                    heaviest = wt
                    best[0], best[1], best[2], best[3] = a1, b1, a2, b2
    return total


@numba.njit(cache=True, nogil=True)
def _residues_all(n, E, top, D):
    """Every state once more, for each number m of native residues: each residue's weight of
    being native into row m of the difference array ``D`` (n + 1, n + 1), relative to top[m]."""
    P, C, q, R, closure = E
    for a1 in range(n):
        for b1 in range(a1, n):
            m = b1 - a1 + 1
            lw = -_free_energy(P, C, q, R, closure, a1, b1, -1, -1) - top[m]
            if lw >= NEGLIGIBLE:
                wt = math.exp(lw)
                D[m, a1] += wt
                D[m, b1 + 1] -= wt
            for a2 in range(b1 + 2, n):
                for b2 in range(a2, n):
                    k = m + b2 - a2 + 1
                    lw = -_free_energy(P, C, q, R, closure, a1, b1, a2, b2) - top[k]
                    if lw < NEGLIGIBLE:
                        continue
                    wt = math.exp(lw)
                    D[k, a1] += wt
                    D[k, b1 + 1] -= wt
                    D[k, a2] += wt
                    D[k, b2 + 1] -= wt


@numba.njit(cache=True, nogil=True)
def _pairs_all(n, E, top, D):
    """Every state once more, for each number m of native residues: each residue pair's weight
    of being native together into the 2-D difference array ``D[m]`` (D: (n + 1)³), relative to
    top[m]. The loop of :func:`_residues_all`, written again: one loop taking what it adds as a
    function argument is compiled anew in every process (numba's cache does not keep it), about
    3 s before each worker's first model."""
    P, C, q, R, closure = E
    for a1 in range(n):
        for b1 in range(a1, n):
            m = b1 - a1 + 1
            lw = -_free_energy(P, C, q, R, closure, a1, b1, -1, -1) - top[m]
            if lw >= NEGLIGIBLE:
                _add_block(D[m], a1, b1, a1, b1, math.exp(lw))
            for a2 in range(b1 + 2, n):
                for b2 in range(a2, n):
                    k = m + b2 - a2 + 1
                    lw = -_free_energy(P, C, q, R, closure, a1, b1, a2, b2) - top[k]
                    if lw < NEGLIGIBLE:
                        continue
                    wt = math.exp(lw)
                    Dk = D[k]
                    _add_block(Dk, a1, b1, a1, b1, wt)
                    _add_block(Dk, a2, b2, a2, b2, wt)
                    _add_block(Dk, a1, b1, a2, b2, wt)


@numba.njit(cache=True, nogil=True)
def _add_block(D, r0, r1, c0, c1, wt):
    D[r0, c0] += wt
    D[r0, c1 + 1] -= wt
    D[r1 + 1, c0] -= wt
    D[r1 + 1, c1 + 1] += wt


@numba.njit(cache=True, nogil=True)
def _add_segment(residues, D, a, b, wt):
    for i in range(a, b + 1):
        residues[i] += wt
    _add_block(D, a, b, a, b, wt)


@dataclass(frozen=True)
class SegmentModel:
    """What :func:`segment_model` found: ``G`` (n + 1,), the free energy of k = 0 … n native
    residues in kT relative to the unfolded state; ``units`` (units, n + 1), each unit's mean
    formed probability against k; ``top``, the k of the highest G between the unfolded and the
    native state (the transition state); with ``at_top``, ``residues`` (n,), each residue's
    probability of being native there (the model's Φ), and ``pairs`` (n, n), each residue pair's
    probability of being native together there (a contact (i, j), i < j, at [i, j]), and
    ``top_state``, the segments (a1, b1, a2, b2) of the heaviest state there (a2 = b2 = −1: one
    segment)."""
    G: np.ndarray
    units: np.ndarray
    top: int
    residues: np.ndarray | None = None
    pairs: np.ndarray | None = None
    top_state: tuple | None = None


def _setup(n, contacts, energies, closure, costs=None):
    """(contacts as (c, 2) int64, :data:`Energies`) of the model's input."""
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    w = np.asarray(energies, dtype=float)
    if contacts.shape[0] != w.shape[0] or (len(w) and np.any(contacts[:, 0] >= contacts[:, 1])):
        raise ValueError("contacts (i < j) and energies must match")
    R = np.zeros(n + 1)
    if costs is not None:
        costs = np.asarray(costs, dtype=float)
        if costs.shape != (n,) or not np.all(np.isfinite(costs)):
            raise ValueError(f"costs must be {n} finite numbers, one per residue")
        R[1:] = np.cumsum(costs)
    loop = np.zeros(n + 1)
    loop[1:] = closure * np.log(np.arange(1, n + 1))
    return contacts, Energies(_prefix(n, contacts, w), _prefix(n, contacts, np.ones(len(w))),
                              float(w.sum()) / n if n else 0.0, R, loop)


def _sums(n, contacts, E, unit_contacts):
    """(top (n + 1,), Z (n + 1,), shares (units, n + 1)) of one pass over every state."""
    PU = np.zeros((len(unit_contacts), n + 1, n + 1))
    for u, idx in enumerate(unit_contacts):
        idx = np.asarray(idx, dtype=np.int64)
        if len(idx):
            PU[u] = _prefix(n, contacts[idx], np.full(len(idx), 1.0 / len(idx)))
    top = np.full(n + 1, -np.inf)
    top[0] = 0.0
    Z = np.zeros(n + 1)
    share = np.zeros((len(unit_contacts), n + 1))
    _visit(n, E, Sums(PU, top, Z, share))
    Z[0] = 1.0  # the unfolded state, G = 0 (no native residue)
    return top, Z, share


def _native_at(n, E, k):
    """(each residue's probability of being native, each residue pair's of being native
    together, the heaviest state's segments) among the states of k native residues: two passes
    over those states alone, O(n³), not over all of them."""
    residues, D, best = np.zeros(n), np.zeros((n + 1, n + 1)), np.full(4, -1, dtype=np.int64)
    Z_k = _at(n, E, k, _top_of(n, E, k), residues, D, best)
    pairs = np.clip(D.cumsum(0).cumsum(1)[:n, :n] / Z_k, 0.0, 1.0)  # rounding of the sums
    return residues / Z_k, pairs, tuple(int(v) for v in best)


def segment_model(n: int, contacts: np.ndarray, energies: np.ndarray, unit_contacts=(),
                  closure: float = LOOP_CLOSURE, at_top: bool = False,
                  costs=None) -> SegmentModel:
    """The model on a chain of ``n`` residues with native ``contacts`` (c, 2), i < j, their
    energies ε_c (c,) in kT and ``unit_contacts`` a sequence of index arrays into ``contacts``,
    one per unit (:class:`SegmentModel`; ``at_top`` also visits the transition state's states
    again for its residue and pair probabilities). ``costs`` (n,): each residue's own cost r_i
    in kT, added to G while it is native (None: none); the same in the functions below."""
    contacts, E = _setup(n, contacts, energies, closure, costs)
    top, Z, share = _sums(n, contacts, E, unit_contacts)
    G = -(np.log(Z) + top)
    k = int(np.argmax(G[1:n])) + 1 if n > 1 else n
    if not at_top:
        return SegmentModel(G, share / Z, k)
    residues, pairs, best = _native_at(n, E, k)
    return SegmentModel(G, share / Z, k, residues, pairs, best)


def native_probabilities(n: int, contacts: np.ndarray, energies: np.ndarray, ks,
                         closure: float = LOOP_CLOSURE, costs=None) -> np.ndarray:
    """Each residue's probability of being native among the model's states of k native
    residues, for each k of ``ks`` (1 ≤ k ≤ n): (len(ks), n)."""
    contacts, E = _setup(n, contacts, energies, closure, costs)
    out = np.zeros((len(ks), n))
    for r, k in enumerate(ks):
        if not 1 <= k <= n:
            raise ValueError(f"k must lie in 1 … {n}")
        out[r] = _native_at(n, E, int(k))[0]
    return out


def residue_times(n: int, contacts: np.ndarray, energies: np.ndarray,
                  closure: float = LOOP_CLOSURE, costs=None) -> np.ndarray:
    """Each residue's time in the model (n,): the smallest number of native residues at which
    its probability of being native reaches ½, read as :func:`segment_unit_times` reads a unit's
    (a residue that never reaches it before the native state: n)."""
    if n < 1:
        raise ValueError("the model needs a chain of at least one residue")
    contacts, E = _setup(n, contacts, energies, closure, costs)
    top, Z, _ = _sums(n, contacts, E, ())
    D = np.zeros((n + 1, n + 1))
    _residues_all(n, E, top, D)
    prob = D.cumsum(1)[:, :n] / Z[:, None]
    reached = prob[1:] >= 0.5
    return np.argmax(reached, axis=0) + 1


def segment_unit_times(n: int, contacts: np.ndarray, energies: np.ndarray,
                       unit_contacts, closure: float = LOOP_CLOSURE, costs=None) -> list[float]:
    """Each unit's time under :func:`segment_model`: the smallest number of native residues at
    which its contacts' mean formed probability reaches ½ (NaN for a unit without contacts)."""
    out = []
    model = segment_model(n, contacts, energies, unit_contacts, closure, costs=costs)
    for idx, row in zip(unit_contacts, model.units):
        hit = np.flatnonzero(row >= 0.5)
        out.append(float(hit[0]) if len(idx) and len(hit) else math.nan)
    return out


def _stage_ks(n: int, k: int) -> list[int]:
    """The numbers of native residues round(j·n/(k + 1)), j = 1 … k, at which the nested sets
    are read."""
    if k < 1:
        raise ValueError("k must be ≥ 1")
    return [min(n, max(1, round(j * n / (k + 1)))) for j in range(1, k + 1)]


def nested_native_sets(n: int, contacts: np.ndarray, energies: np.ndarray, k: int,
                       closure: float = LOOP_CLOSURE, costs=None,
                       reached: bool = False) -> np.ndarray:
    """The model's folding order as k nested sets of residues S_1 ⊆ … ⊆ S_k (bool (k, n)): S_j
    holds the residues native with probability ≥ ½ among the states of round(j·n/(k + 1))
    native residues, and those of S_1 … S_{j−1}. ``reached``: S_j holds the residues whose
    probability has reached ½ at any number of native residues up to round(j·n/(k + 1))
    (:func:`residue_times`), the reading of a unit's time in :func:`segment_unit_times`."""
    if reached:
        ks = _stage_ks(n, k)
        t = residue_times(n, contacts, energies, closure, costs)
        return np.array([t <= kk for kk in ks]).reshape(-1, n)
    prob = native_probabilities(n, contacts, energies, _stage_ks(n, k), closure, costs)
    return np.logical_or.accumulate(prob >= 0.5, axis=0)


def nested_contact_sets(n: int, contacts: np.ndarray, energies: np.ndarray, k: int,
                        closure: float = LOOP_CLOSURE) -> np.ndarray:
    """The model's folding order as k nested sets of native contacts H_1 ⊆ … ⊆ H_k (bool (k, c)):
    H_j holds the contacts whose two residues are native together with probability ≥ ½ among
    the states of round(j·n/(k + 1)) native residues, and those of H_1 … H_{j−1}.

    Read on pairs, not on single residues: two residues each native in half of the states are
    native together in anything from none to half of them, so the contacts between the residues
    of :func:`nested_native_sets` can include pairs the model rarely forms."""
    ks = _stage_ks(n, k)
    c, E = _setup(n, contacts, energies, closure)
    held = np.zeros((len(ks), len(c)), dtype=bool)
    for r, kk in enumerate(ks):
        pairs = _native_at(n, E, kk)[1]
        held[r] = pairs[c[:, 0], c[:, 1]] >= 0.5
    return np.logical_or.accumulate(held, axis=0)


def contact_times(n: int, contacts: np.ndarray, energies: np.ndarray,
                  closure: float = LOOP_CLOSURE, costs=None) -> np.ndarray:
    """Each contact's time in the model (c,): the smallest number of native residues at which
    it is formed (its two residues native together) with probability ≥ ½, read as
    :func:`segment_unit_times` reads a unit's mean (a contact that never reaches it before the
    native state: n). Two passes over every state (the sums of :func:`segment_model`, then
    the pair weights), O(n⁴ / 24) each, and (n + 1)³ numbers of memory;
    the last few answers are kept, since every perturbed start of a batch asks the same."""
    if n < 1:
        raise ValueError("the model needs a chain of at least one residue")
    c, E = _setup(n, contacts, energies, closure, costs)
    key = (n, c.tobytes(), np.asarray(energies, dtype=float).tobytes(), float(closure),
           None if costs is None else np.asarray(costs, dtype=float).tobytes())
    if key not in _TIMES:
        top, Z, _ = _sums(n, c, E, ())
        D = np.zeros((n + 1, n + 1, n + 1))
        _pairs_all(n, E, top, D)
        np.cumsum(D, axis=1, out=D)  # in place: at 250 residues D alone is 126 MB
        np.cumsum(D, axis=2, out=D)
        formed = D[1:, c[:, 0], c[:, 1]] / Z[1:, None]  # (n, c): k = 1 … n
        reached = formed >= 0.5  # at k = n only the native state: every contact, exactly 1
        while len(_TIMES) >= 8:
            _TIMES.pop(next(iter(_TIMES)))
        _TIMES[key] = np.argmax(reached, axis=0) + 1
    return _TIMES[key].copy()


_TIMES: dict = {}  # contact_times' last answers, by their input


def nested_contact_times(n: int, contacts: np.ndarray, energies: np.ndarray, k: int,
                         closure: float = LOOP_CLOSURE, costs=None) -> np.ndarray:
    """The model's folding order as k nested sets of native contacts (bool (k, c)): set j holds
    the contacts whose time (:func:`contact_times`) is at most round(j·n/(k + 1)) native
    residues, the reading of a unit's time in :func:`segment_unit_times` applied to each
    contact."""
    t = contact_times(n, contacts, energies, closure, costs)
    ks = _stage_ks(n, k)
    return np.array([t <= kk for kk in ks], dtype=bool).reshape(len(ks), len(t))


def contact_residues(n: int, contacts: np.ndarray, held: np.ndarray) -> np.ndarray:
    """The residues of each set of held contacts (bool (k, n) from ``held`` (k, c))."""
    c = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    out = np.zeros((held.shape[0], n), dtype=bool)
    for r, m in enumerate(held):
        out[r, c[m, 0]] = True
        out[r, c[m, 1]] = True
    return out
