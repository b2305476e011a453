"""Secondary-structure elements from the C-alpha trace alone, for files without HELIX/SHEET records.

Files written by simulation packages, models and many mmCIF exports carry no secondary-structure
records, and without elements the formation table (the tool's main output) is empty. The
C-alpha trace holds enough to find helices and strands: P-SEA's geometric criteria (Labesse et
al., CABIOS 13:291, 1997), read per residue i from the virtual bond angle r_i at bead i, the
virtual dihedral a_i of beads i−1…i+2 and the distances d_k from bead i to bead i+k:

* helix: r = 89 ± 12° and a = 50 ± 20°, or d3 = 5.3 ± 0.5 Å and d4 = 6.4 ± 0.6 Å;
* strand: r = 124 ± 14° and a in [145°, 180°] ∪ [−180°, −125°], or d2 = 6.7 ± 0.6 Å,
  d3 = 9.9 ± 0.9 Å and d4 = 12.4 ± 1.1 Å.

A helix is a run of at least ``HELIX_MIN_RUN`` helical residues and the two beads after it (the
last residue's virtual dihedral reaches bead i+2). A strand is a run of at least
``STRAND_MIN_RUN`` extended residues and the bead after it that pairs with another such run
(some C-alpha pair ≤ ``PAIR_DISTANCE`` Å apart, ≥ 3 apart in the chain): as for the records, a
strand of the formation table is a strand of a sheet. Agreement with deposited records and with
DSSP over every file we have: docs/method.md §4.
"""

from __future__ import annotations

import numpy as np

from ..core.geometry import torsions_from_coords

__all__ = ["assign_from_trace"]

# chosen by agreement with the 23 files with records and 50 DSSP assignments (method §4)
HELIX_MIN_RUN = 4  # helical residues in a row
HELIX_WIDEN = (0, 2)  # beads added before and after a helical run
STRAND_MIN_RUN = 2  # extended residues in a row
STRAND_WIDEN = (0, 1)
PAIR_DISTANCE = 5.5  # Å: C-alphas of two paired strands
_HELIX = dict(r=(77.0, 101.0), a=(30.0, 70.0), d3=(4.8, 5.8), d4=(5.8, 7.0))
_STRAND = dict(r=(110.0, 138.0), d2=(6.1, 7.3), d3=(9.0, 10.8), d4=(11.3, 13.5))


def _trace_measures(x: np.ndarray):
    """Per residue (NaN where undefined): virtual bond angle r_i (deg, beads i−1, i, i+1),
    virtual dihedral a_i (deg in (−180, 180], beads i−1 … i+2; IUPAC sign, so a right-handed
    α-helix has +50°), and distances d2, d3, d4 from bead i (Å). The angles are the chain's own
    θ and φ (eqs. 4.3–4.4, ``geometry.torsions_from_coords``), read per residue."""
    p = len(x)
    theta, phi = torsions_from_coords(x)
    r = np.full(p, np.nan)
    a = np.full(p, np.nan)
    r[1:-1] = np.degrees(theta)
    a[1:-2] = np.degrees(np.where(phi > np.pi, phi - 2.0 * np.pi, phi))
    d = {}
    for k in (2, 3, 4):
        dk = np.full(p, np.nan)
        dk[:-k] = np.linalg.norm(x[k:] - x[:-k], axis=1)
        d[k] = dk
    return r, a, d[2], d[3], d[4]


def _within(v, lo_hi):
    lo, hi = lo_hi
    with np.errstate(invalid="ignore"):
        return (v >= lo) & (v <= hi)


def _runs(flags: np.ndarray, min_run: int) -> list[tuple[int, int]]:
    """(start, end) inclusive of every run of True at least ``min_run`` long."""
    out, start = [], None
    for i, f in enumerate(list(flags) + [False]):
        if f and start is None:
            start = i
        elif not f and start is not None:
            if i - start >= min_run:
                out.append((start, i - 1))
            start = None
    return out


def _across_links(p: int, links) -> tuple:
    """Masks of the residues whose r, a, d2, d3, d4 span a virtual link (a bridged break or a
    chain join after bead i, for i in ``links``): those measures say nothing of the fold."""
    seg = np.zeros(p + 4, dtype=int)
    for i in links:
        seg[i + 1:] += 1
    i = np.arange(p)
    return (seg[np.maximum(i - 1, 0)] != seg[i + 1], seg[np.maximum(i - 1, 0)] != seg[i + 2],
            seg[i] != seg[i + 2], seg[i] != seg[i + 3], seg[i] != seg[i + 4])


def assign_from_trace(coords: np.ndarray, links=()) -> list[tuple]:
    """Helix and strand ranges of the C-alpha trace ``coords`` (p, 3), Å: ("a" or "b", start,
    end), 0-based inclusive bead indices, in sequence order within each kind, none overlapping
    another and none shorter than two beads (the elements as they are, nothing left to merge).
    ``links``: beads after which the next link is virtual (chain breaks, joins); no element is
    read across one."""
    x = np.asarray(coords, dtype=float)
    p = len(x)
    if p < 5:
        return []
    measures = list(_trace_measures(x))
    for m, across in zip(measures, _across_links(p, links)):
        m[across] = np.nan
    r, a, d2, d3, d4 = measures
    helical = ((_within(r, _HELIX["r"]) & _within(a, _HELIX["a"]))
               | (_within(d3, _HELIX["d3"]) & _within(d4, _HELIX["d4"])))
    with np.errstate(invalid="ignore"):
        a_ext = (a >= 145.0) | (a <= -125.0)
    extended = ((_within(r, _STRAND["r"]) & a_ext)
                | (_within(d2, _STRAND["d2"]) & _within(d3, _STRAND["d3"])
                   & _within(d4, _STRAND["d4"])))
    extended &= ~helical
    helices = _merged(_widened(_runs(helical, HELIX_MIN_RUN), HELIX_WIDEN, p, links), links)
    in_helix = np.zeros(p, dtype=bool)
    for s, e in helices:
        in_helix[s:e + 1] = True
    runs = []
    for s, e in _widened(_runs(extended & ~in_helix, STRAND_MIN_RUN), STRAND_WIDEN, p, links):
        while in_helix[e]:  # a strand's widening stops short of a helix
            e -= 1
        while in_helix[s]:
            s += 1
        runs.append((s, e))
    strands = [run for run in runs if _pairs_with_another(run, runs, x)]
    return [(kind, s, e) for kind, spans in (("a", helices), ("b", strands))
            for s, e in spans if e > s]


def _widened(runs, widen, p: int, links) -> list[tuple[int, int]]:
    """Each run widened by ``widen`` (before, after) beads, never across a virtual link (a link
    after bead b puts beads b and b + 1 on two sides)."""
    out = []
    for s, e in runs:
        lo, hi = max(0, s - widen[0]), min(p - 1, e + widen[1])
        for b in links:
            if e <= b < hi:
                hi = b
            if lo <= b < s:
                lo = b + 1
        out.append((lo, hi))
    return out


def _merged(spans, links) -> list[tuple[int, int]]:
    """Overlapping or touching spans joined, unless a virtual link lies where they touch."""
    out: list[list[int]] = []
    for s, e in sorted(spans):
        if out and s <= out[-1][1] + 1 and not (s == out[-1][1] + 1 and out[-1][1] in links):
            out[-1][1] = max(out[-1][1], e)
        else:
            out.append([s, e])
    return [(s, e) for s, e in out]


def _pairs_with_another(run, runs, x) -> bool:
    """Some C-alpha of ``run`` lies within PAIR_DISTANCE of one of another run, ≥ 3 apart."""
    s, e = run
    for s2, e2 in runs:
        if (s2, e2) == run:
            continue
        dist = np.linalg.norm(x[s:e + 1, None, :] - x[None, s2:e2 + 1, :], axis=2)
        far = np.abs(np.arange(s, e + 1)[:, None] - np.arange(s2, e2 + 1)[None, :]) >= 3
        if np.any((dist <= PAIR_DISTANCE) & far):
            return True
    return False
