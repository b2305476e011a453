"""The pair term of the repulsive tier: S = Σ log(δ² − ρ²) over the chain's pairs, its forces,
and the overlap test: the plain triangle loop (serial, below 200 beads), or the row kernel in
fixed row blocks on one thread or over threads (bitwise the same as each other)."""

from __future__ import annotations

import math

import numba
import numpy as np

from ._jit import jit
from ._records import PAIRS_BLOCKED, PAIRS_SERIAL

N_BLOCKS = 32  # fixed, so the reduction order never depends on the thread count
PROD_LO, PROD_HI = 1e-200, 1e200  # the running product of excesses is logged before it leaves these


@jit
def pair_barrier(x, radii, min_sep, forces):
    """Repulsive tier: S = Σ log(δ² − ρ²) over pairs with j − m ≥ min_sep.

    Fills forces[m] = ∂S/∂x_m and returns (S, smallest δ² − ρ²). S is meaningful only when the
    smallest excess is > 0 (no overlap). O(p²); one pass serves the value, the gradient and the
    collision guard.
    """
    return _pair_block(x, radii, min_sep, 0, x.shape[0], forces)


@jit
def _pair_block(x, radii, min_sep, lo, hi, buf):
    """Pairs (m, j), lo ≤ m < hi, j ≥ m + min_sep, into one block's own force buffer."""
    p = x.shape[0]
    for m in range(p):
        buf[m, 0] = 0.0
        buf[m, 1] = 0.0
        buf[m, 2] = 0.0
    total = 0.0
    prod = 1.0  # Σ log e as log Π e: one log per many pairs (the log was most of the loop's time)
    least = np.inf
    for m in range(lo, hi):
        xm0 = x[m, 0]
        xm1 = x[m, 1]
        xm2 = x[m, 2]
        rm = radii[m]
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        for j in range(m + min_sep, p):
            d0 = xm0 - x[j, 0]
            d1 = xm1 - x[j, 1]
            d2 = xm2 - x[j, 2]
            r = rm + radii[j]
            e = d0 * d0 + d1 * d1 + d2 * d2 - r * r
            if e < least:
                least = e
            if e > 0.0:
                prod *= e
                if not PROD_LO < prod < PROD_HI:
                    total += math.log(prod)
                    prod = 1.0
                c = 2.0 / e
                f0 += c * d0
                f1 += c * d1
                f2 += c * d2
                buf[j, 0] -= c * d0
                buf[j, 1] -= c * d1
                buf[j, 2] -= c * d2
        buf[m, 0] += f0
        buf[m, 1] += f1
        buf[m, 2] += f2
    return total + math.log(prod), least


# the row kernels: reassociation lets LLVM turn each row's sums into SIMD lanes (the order of a
# row's sums is fixed by the compiled code and the row's length, never by the thread count);
# no nnan/ninf (NaN and the infinite start of a minimum keep their meaning) and no contract: e =
# δ² − ρ² is rounded as every other kernel rounds it (no fused multiply-add), so verdicts agree
ROW_MATH = {"reassoc", "nsz", "arcp"}
ROW_CHUNK = 32  # pairs whose excesses are multiplied before one log (≤ (4·10⁶ Å²)^32 < 10³⁰⁰)
row_jit = numba.njit(cache=True, nogil=True, fastmath=ROW_MATH, error_model="numpy")


@row_jit
def _row_below(xs, radii, m, hi):
    """Σ 2(x_m − x_j)/e over j < hi with e = δ² − ρ² > 0: the forces on m from beads before it."""
    X0, X1, X2 = xs[0], xs[1], xs[2]
    xm0 = X0[m]
    xm1 = X1[m]
    xm2 = X2[m]
    rm = radii[m]
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    for j in range(hi):
        d0 = xm0 - X0[j]
        d1 = xm1 - X1[j]
        d2 = xm2 - X2[j]
        r = rm + radii[j]
        e = d0 * d0 + d1 * d1 + d2 * d2 - r * r
        c = 2.0 / e if e > 0.0 else 0.0
        f0 += c * d0
        f1 += c * d1
        f2 += c * d2
    return f0, f1, f2


@row_jit
def _row_above(xs, radii, m, lo):
    """The forces on m from beads lo… and Σ log e over those pairs, in chunks of ROW_CHUNK whose
    excesses are multiplied before one log; a chunk whose product leaves (10⁻³⁰⁰, 10³⁰⁰), which
    an overlap (e ≤ 0 counts as 0) always does, is summed pair by pair and gives the least
    excess among its pairs. Returns (f0, f1, f2, Σ log e, least; +inf when no chunk fell back)."""
    X0, X1, X2 = xs[0], xs[1], xs[2]
    p = X0.shape[0]
    xm0 = X0[m]
    xm1 = X1[m]
    xm2 = X2[m]
    rm = radii[m]
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    total = 0.0
    least = np.inf
    for a in range(lo, p, ROW_CHUNK):
        b = min(a + ROW_CHUNK, p)
        q = 1.0
        for j in range(a, b):
            d0 = xm0 - X0[j]
            d1 = xm1 - X1[j]
            d2 = xm2 - X2[j]
            r = rm + radii[j]
            e = d0 * d0 + d1 * d1 + d2 * d2 - r * r
            pos = e > 0.0
            c = 2.0 / e if pos else 0.0
            q *= e if pos else 0.0
            f0 += c * d0
            f1 += c * d1
            f2 += c * d2
        if 1e-300 < q < 1e300:
            total += math.log(q)
        else:
            for j in range(a, b):
                d0 = xm0 - X0[j]
                d1 = xm1 - X1[j]
                d2 = xm2 - X2[j]
                r = rm + radii[j]
                e = d0 * d0 + d1 * d1 + d2 * d2 - r * r
                if e < least:
                    least = e
                if e > 0.0:
                    total += math.log(e)
    return f0, f1, f2, total, least


@jit
def _rows(x, radii, min_sep, forces, xs, lo, hi):
    """Rows lo ≤ m < hi of the full pair matrix: forces[m] from every bead |j − m| ≥ min_sep,
    Σ log e over the pairs (m, j > m). Returns (Σ log e, least excess as ``_row_above``)."""
    p = x.shape[0]
    total = 0.0
    least = np.inf
    for m in range(lo, hi):
        a0, a1, a2 = _row_below(xs, radii, m, max(m - min_sep + 1, 0))
        b0, b1, b2, t, lst = _row_above(xs, radii, m, min(m + min_sep, p))
        forces[m, 0] = a0 + b0
        forces[m, 1] = a1 + b1
        forces[m, 2] = a2 + b2
        total += t
        least = min(least, lst)
    return total, least


@jit
def _soa(x, xs):
    for i in range(x.shape[0]):
        xs[0, i] = x[i, 0]
        xs[1, i] = x[i, 1]
        xs[2, i] = x[i, 2]


@jit
def pair_barrier_rows(x, radii, min_sep, forces, bounds, xs, totals, leasts):
    """The pair term by rows of the full pair matrix (each pair's force computed from both
    ends, twice the arithmetic of the triangle, but no scattered writes, so every row runs in
    SIMD lanes), in the fixed row blocks of ``bounds``, one after another. Returns (S, least):
    S as :func:`pair_barrier` up to rounding; least ≤ 0 exactly when a pair overlaps (then the
    smallest excess), else a positive number (+inf, or the least excess of the chunks summed
    pair by pair), which is all the guard reads."""
    _soa(x, xs)
    for b in range(bounds.shape[0] - 1):
        totals[b], leasts[b] = _rows(x, radii, min_sep, forces, xs, bounds[b], bounds[b + 1])
    return _reduce(totals, leasts)


@numba.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def pair_barrier_rows_parallel(x, radii, min_sep, forces, bounds, xs, totals, leasts):
    """:func:`pair_barrier_rows` with the row blocks spread over threads: bitwise the same
    result for any thread count (each row and each block sums serially in its own fixed order,
    blocks are reduced in a fixed order)."""
    _soa(x, xs)
    for b in numba.prange(bounds.shape[0] - 1):
        totals[b], leasts[b] = _rows(x, radii, min_sep, forces, xs, bounds[b], bounds[b + 1])
    return _reduce(totals, leasts)


@jit
def _reduce(totals, leasts):
    total = 0.0
    least = np.inf
    for b in range(totals.shape[0]):
        total += totals[b]
        if leasts[b] < least:
            least = leasts[b]
    return total, least


_THREADS_UP = []


def start_threads():
    """Call the parallel row kernel once from Python (on 4 beads): that starts numba's threading
    layer, whose scheduler symbols a kernel loaded from the disk cache links against. Without it
    a cached driver that calls the parallel kernel dies with "Symbol not found: allocate_sched"."""
    if not _THREADS_UP:
        x = np.arange(12.0).reshape(4, 3) * 4.0
        pair_barrier_rows_parallel(x, np.ones(4), 2, np.zeros((4, 3)), row_bounds(4, 2),
                                   np.zeros((3, 4)), np.zeros(2), np.zeros(2))
        _THREADS_UP.append(True)


def row_bounds(p, n_blocks=N_BLOCKS):
    """Row boundaries (n_blocks + 1,) splitting the p rows of the full pair matrix evenly."""
    return np.linspace(0, p, n_blocks + 1).round().astype(np.int64)


@jit
def pair_term(mode, x, radii, min_sep, forces, bounds, xs, totals, leasts):
    """The pair term by ``mode`` (``_records``): PAIRS_SERIAL, the plain triangle loop;
    PAIRS_BLOCKED, the row kernel's fixed blocks on one thread; PAIRS_PARALLEL, the same blocks
    over threads (bitwise the same as PAIRS_BLOCKED). xs: (3, p) workspace."""
    if mode == PAIRS_SERIAL:
        return pair_barrier(x, radii, min_sep, forces)
    if mode == PAIRS_BLOCKED:
        return pair_barrier_rows(x, radii, min_sep, forces, bounds, xs, totals, leasts)
    return pair_barrier_rows_parallel(x, radii, min_sep, forces, bounds, xs, totals, leasts)


@jit
def near_pairs(x, radii, min_sep, reach, near):
    """Pairs (j − m ≥ min_sep) closer than ρ_m + ρ_j + 2·reach + 1e-6 Å into ``near`` (c, 2):
    the only pairs a move of at most ``reach`` per bead (after superposition, which keeps every
    distance) can bring into overlap. Returns their count, or −2 when ``near`` cannot hold them."""
    p = x.shape[0]
    n = 0
    for m in range(p):
        for j in range(m + min_sep, p):
            lim = radii[m] + radii[j] + 2.0 * reach + 1e-6
            d0 = x[m, 0] - x[j, 0]
            d1 = x[m, 1] - x[j, 1]
            d2 = x[m, 2] - x[j, 2]
            if d0 * d0 + d1 * d1 + d2 * d2 < lim * lim:
                if n >= near.shape[0]:
                    return -2
                near[n, 0] = m
                near[n, 1] = j
                n += 1
    return n


@jit
def near_sublist(x, radii, pairs, n_pairs, gap, out):
    """The rows of ``pairs[:n_pairs]`` closer than ρ_m + ρ_j + gap + 1e-6 Å at x, in their
    order, into ``out``; returns their count."""
    n = 0
    for c in range(n_pairs):
        m = pairs[c, 0]
        j = pairs[c, 1]
        lim = radii[m] + radii[j] + gap + 1e-6
        d0 = x[m, 0] - x[j, 0]
        d1 = x[m, 1] - x[j, 1]
        d2 = x[m, 2] - x[j, 2]
        if d0 * d0 + d1 * d1 + d2 * d2 < lim * lim:
            out[n, 0] = m
            out[n, 1] = j
            n += 1
    return n


@jit
def near_least(x, radii, near, n_near):
    """Smallest δ² − ρ² over the first ``n_near`` pairs of ``near``, computed as the pair term
    computes it: when it is ≤ 0 it is the pair term's least excess too."""
    least = np.inf
    for c in range(n_near):
        m = near[c, 0]
        j = near[c, 1]
        e = _pair_excess(x[m, 0], x[m, 1], x[m, 2], x[j, 0], x[j, 1], x[j, 2], radii[m] + radii[j])
        if e < least:
            least = e
    return least


@jit
def count_new_overlaps(x, radii, min_sep, over):
    """Pairs (j − m ≥ min_sep) that overlap now but did not at the previous call."""
    p = x.shape[0]
    new = 0
    for m in range(p):
        for j in range(m + min_sep, p):
            r = radii[m] + radii[j]
            now = _pair_excess(x[m, 0], x[m, 1], x[m, 2], x[j, 0], x[j, 1], x[j, 2], r) <= 0.0
            if now and not over[m, j]:
                new += 1
            over[m, j] = now
    return new


@jit
def _pair_excess(b0, b1, b2, c0, c1, c2, r):
    d0 = b0 - c0
    d1 = b1 - c1
    d2 = b2 - c2
    return d0 * d0 + d1 * d1 + d2 * d2 - r * r
