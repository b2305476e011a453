"""Native contacts, their first formation along a path, and formation-order tables (method §4).

A native contact is a bead pair whose native C-alpha distance is below ``cutoff`` (7 Å) and
whose sequence separation is at least ``min_separation``. It forms at the first step its distance
is below the cutoff. The run kernel tracks contacts live; :class:`ContactTracker` replays a stored
trajectory the same way (prepare → per frame → conclude), which is how the two are checked
against each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .structure import SSE

__all__ = [
    "native_contacts",
    "ContactTracker",
    "element_of",
    "formation_table",
    "formation_sequence",
    "pretty",
    "pair_name",
    "formation_profile",
    "first_reach",
    "profile_at",
]


def native_contacts(coords: np.ndarray, cutoff: float = 7.0, min_separation: int = 3,
                    positions: np.ndarray | None = None) -> np.ndarray:
    """Pairs (i, j), i < j, at least min_separation apart in sequence, native distance < cutoff.

    Parameters
    ----------
    coords : ndarray, shape (p, 3), Å
    positions : ndarray (p,), int, optional
        Sequence positions (``Chain.positions``): across a bridged gap or a chain join, beads
        next to each other in the chain are far apart in sequence. Default: the bead indices.

    Returns
    -------
    ndarray, shape (c, 2), int64, sorted by (i, j)
    """
    x = np.asarray(coords, dtype=float)
    p = len(x)
    if positions is None:
        i, j = np.triu_indices(p, k=max(1, int(min_separation)))
    else:
        i, j = np.triu_indices(p, k=1)
        pos = np.asarray(positions)
        # beads next to each other are held by a fixed (virtual) link: never a contact
        far = (pos[j] - pos[i] >= max(1, int(min_separation))) & (j - i >= min(2, int(min_separation)))
        i, j = i[far], j[far]
    d = np.linalg.norm(x[i] - x[j], axis=1)
    keep = d < cutoff
    return np.stack([i[keep], j[keep]], axis=1).astype(np.int64)


@dataclass
class ContactResults:
    first_step: np.ndarray  # (c,), −1 if never formed
    q: np.ndarray  # (frames,), fraction formed at each frame


class ContactTracker:
    """Replay of contact formation over stored frames (the live tracker runs in the kernel).

    >>> t = ContactTracker(contacts, cutoff=7.0)
    >>> for step, x in zip(steps, frames): t.update(step, x)
    >>> res = t.conclude()
    """

    def __init__(self, contacts: np.ndarray, cutoff: float = 7.0):
        self.contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
        self.cutoff = float(cutoff)
        self.first = np.full(len(self.contacts), -1, dtype=np.int64)
        self.q: list[float] = []

    def update(self, step: int, coords: np.ndarray) -> None:
        x = np.asarray(coords, dtype=float)
        d = np.linalg.norm(x[self.contacts[:, 0]] - x[self.contacts[:, 1]], axis=1)
        formed = d < self.cutoff
        new = formed & (self.first < 0)
        self.first[new] = step
        self.q.append(float(formed.mean()) if len(formed) else 0.0)

    def conclude(self) -> ContactResults:
        return ContactResults(self.first.copy(), np.array(self.q))


def element_of(p: int, sses) -> np.ndarray:
    """Index of the SSE each bead belongs to (−1 outside every SSE), shape (p,)."""
    out = np.full(p, -1, dtype=np.int64)
    for e, s in enumerate(sses):
        out[s.start : s.end + 1] = e
    return out


def pair_name(a: str, b: str) -> str:
    return a if a == b else f"{a}-{b}"


def formation_table(contacts: np.ndarray, first_step: np.ndarray, sses, p: int):
    """Mean first-formation step of the native contacts between every pair of SSEs.

    Returns
    -------
    mean : ndarray (e, e), NaN where the pair has no native contact (N/A) or none formed
    count : ndarray (e, e), int, native contacts per pair
    formed : ndarray (e, e), int, of them formed
    """
    sses = list(sses)
    e = len(sses)
    mean = np.full((e, e), np.nan)
    count = np.zeros((e, e), dtype=np.int64)
    formed = np.zeros((e, e), dtype=np.int64)
    total = np.zeros((e, e))
    el = element_of(p, sses)
    for (i, j), f in zip(np.asarray(contacts).reshape(-1, 2), np.asarray(first_step)):
        a, b = el[i], el[j]
        if a < 0 or b < 0:
            continue
        a, b = min(a, b), max(a, b)
        count[a, b] += 1
        if f >= 0:
            formed[a, b] += 1
            total[a, b] += f
    with np.errstate(invalid="ignore", divide="ignore"):
        m = np.where(formed > 0, total / np.maximum(formed, 1), np.nan)
    for a in range(e):
        for b in range(a, e):
            mean[a, b] = mean[b, a] = m[a, b]
            count[b, a] = count[a, b]
            formed[b, a] = formed[a, b]
    return mean, count, formed


def formation_sequence(mean: np.ndarray, sses) -> list[str]:
    """SSEs sorted by their own mean time, then SSE pairs by theirs (method §4).

    Entries without a formed native contact are left out. Ties: by sequence position of the
    element (pairs: of the first, then the second element), so the order is deterministic.
    """
    names = [s.name for s in sses]
    e = len(names)
    singles = [(mean[a, a], a, a) for a in range(e) if math.isfinite(mean[a, a])]
    pairs = [
        (mean[a, b], a, b) for a in range(e) for b in range(a + 1, e) if math.isfinite(mean[a, b])
    ]
    singles.sort()
    pairs.sort()
    return [names[a] for _, a, _ in singles] + [pair_name(names[a], names[b]) for _, a, b in pairs]


_GREEK = {"a": "α", "b": "β"}


def pretty(name: str) -> str:
    """ASCII element name → thesis spelling: a1 → α1, b2-b3 → β2-β3, a → α."""
    parts = []
    for part in name.split("-"):
        if part[:1] in _GREEK and (len(part) == 1 or part[1:].isdigit()):
            part = _GREEK[part[0]] + part[1:]
        parts.append(part)
    return "-".join(parts)


def sse_label(s: SSE, residue_ids) -> str:
    return f"{pretty(s.name)} ({residue_ids[s.start]}-{residue_ids[s.end]})"


def formation_profile(p: int, contacts: np.ndarray, first_step: np.ndarray, q: np.ndarray,
                      level: float = 0.5) -> tuple[np.ndarray, np.ndarray, int]:
    """Per residue, the fraction of its native contacts formed when Q first reaches ``level``
    (a transition-state-like snapshot, the quantity structure-based models compare with
    Φ-values).

    Parameters
    ----------
    p : residues; contacts : (c, 2) bead indices; first_step : (c,), −1 if never formed;
    q : (steps + 1,) fraction of native contacts formed at each step.

    Returns
    -------
    fraction : (p,), NaN for a residue without native contacts; n : (p,) its native contacts;
    t_star : the step at which Q first reaches ``level`` (−1 if never: every fraction is then
    over the whole path).
    """
    t_star = first_reach(q, level)
    fraction, n = profile_at(p, contacts, first_step, t_star)
    return fraction, n, t_star


def first_reach(q: np.ndarray, level: float = 0.5) -> int:
    """The first step at which Q(t) reaches ``level``; −1 if it never does."""
    hit = np.flatnonzero(np.asarray(q) >= level)
    return int(hit[0]) if len(hit) else -1


def profile_at(p: int, contacts: np.ndarray, first_step: np.ndarray, t_star: int
               ) -> tuple[np.ndarray, np.ndarray]:
    """Per residue, the fraction of its native contacts first formed at or before step
    ``t_star`` (every formed contact when ``t_star`` is −1), and its number of native contacts."""
    first_step = np.asarray(first_step)
    limit = t_star if t_star >= 0 else np.iinfo(np.int64).max
    formed = (first_step >= 0) & (first_step <= limit)
    n = np.zeros(p, dtype=np.int64)
    k = np.zeros(p)
    for (i, j), f in zip(contacts, formed):
        n[i] += 1
        n[j] += 1
        k[i] += f
        k[j] += f
    with np.errstate(invalid="ignore", divide="ignore"):
        fraction = np.where(n > 0, k / np.maximum(n, 1), np.nan)
    return fraction, n
