"""The pair term of the repulsive tier: S = Σ log(δ² − ρ²) over the chain's pairs, its forces,
and the overlap count: serial (the plain loop), or in fixed blocks by a vectorised block kernel,
on one thread or over threads (those two bitwise the same; the same terms as the plain loop,
summed in another order)."""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.extending import intrinsic

from ._jit import inner, jit
from ._records import PAIRS_BLOCKED, PAIRS_SERIAL

N_BLOCKS = 32  # fixed, so the reduction order never depends on the thread count
PROD_LO, PROD_HI = 1e-200, 1e200  # the plain loop's running product is logged before it leaves these
# the fast row kernel takes a block unless some excess is below FAST_LO (an overlap, or a
# near-touching pair) or the chain is wider than √FAST_HI; such a block is summed by the plain loop
FAST_LO, FAST_HI = 1e-12, 1e12
CHUNK = 512  # pairs of a row per product of mantissas (each in [1, 2): the product stays < 2^512)
MANTISSA, ONE = np.int64(0x000FFFFFFFFFFFFF), np.int64(0x3FF0000000000000)
LN2 = math.log(2.0)
NO_BITS = np.int64(0x7FFFFFFFFFFFFFFF)  # no float's bits exceed it: the least of no excess
NEAR_BLOCK = 8  # beads per bounding sphere of near_pairs
MIN_BLOCK_PAIRS = 4096  # pairs per block of block_bounds at least (but one block, or N_BLOCKS)


@intrinsic
def _bits(typingctx, v):
    """The bits of a float64 as an int64 (for e > 0 their order is the floats' order; the
    exponent field is bits >> 52)."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return numba.types.int64(numba.types.float64), codegen


@intrinsic
def _float(typingctx, v):
    """The float64 of the bits of an int64 (the inverse of :func:`_bits`)."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return numba.types.float64(numba.types.int64), codegen


@jit
def pair_barrier(x, radii, min_sep, forces):
    """Repulsive tier: S = Σ log(δ² − ρ²) over pairs with j − m ≥ min_sep.

    Fills forces[m] = ∂S/∂x_m and returns (S, smallest δ² − ρ²). S is meaningful only when the
    smallest excess is > 0 (no overlap). O(p²); one pass serves the value, the gradient and the
    collision guard. The plain loop over every row at once (the thesis rule's chains, p <
    integrate.PARALLEL_FROM, run it: its sums are the golden outputs').
    """
    return _pair_block(x, radii, min_sep, np.int64(0), x.shape[0], forces)  # not a literal: one signature


def block_bounds(p, min_sep, n_blocks=N_BLOCKS):
    """Block boundaries (n_blocks + 1,) of the blocked kernels: runs of rows (block b holds the
    pairs (m, j), bounds[b] ≤ m < bounds[b + 1], j ≥ m + min_sep), splitting the pair triangle
    into near-equal pair counts, and into fewer non-empty blocks (the last ones empty) when there
    are fewer than MIN_BLOCK_PAIRS pairs a block: a block's fixed cost is O(p)."""
    m = np.arange(p)
    pairs = np.maximum(p - m - max(min_sep, 0), 0).astype(np.float64)
    cum = np.concatenate((np.zeros(1), np.cumsum(pairs)))
    used = int(min(n_blocks, max(1, math.ceil(cum[-1] / MIN_BLOCK_PAIRS))))
    b = np.full(n_blocks + 1, p, dtype=np.int64)
    b[: used + 1] = np.searchsorted(cum, np.linspace(0.0, cum[-1], used + 1))
    b[0] = 0
    b[used:] = p
    return np.maximum.accumulate(b)


@inner
def _pair_block(x, radii, min_sep, lo, hi, buf):
    """Pairs (m, j), lo ≤ m < hi, j ≥ m + min_sep, into one block's own force buffer.

    Row by row in two passes: the first computes each pair's excess e and its force 2 d / e
    (independent per pair, so LLVM vectorises it), the second runs the sums in the pair order
    (S as a running product logged before it leaves [PROD_LO, PROD_HI], the least excess, the
    row's force and the force on each j). Each number is the same IEEE operation on the same
    operands as in a single loop over the pairs, so the results are bitwise that loop's
    (the golden outputs); the split only lets the first pass run on vectors."""
    p = x.shape[0]
    xs = np.empty((4, p))
    for m in range(p):
        xs[0, m] = x[m, 0]
        xs[1, m] = x[m, 1]
        xs[2, m] = x[m, 2]
        xs[3, m] = radii[m]
        buf[m, 0] = 0.0
        buf[m, 1] = 0.0
        buf[m, 2] = 0.0
    ex = np.empty(p)  # the row's excesses
    g = np.empty((3, p))  # and its forces (2 / e) d, by j
    total = 0.0
    prod = 1.0  # Σ log e as log Π e: one log per many pairs (the log was most of the loop's time)
    least = np.inf
    top = numba.uint64(p)
    for m in range(lo, hi):
        xm0 = xs[0, m]
        xm1 = xs[1, m]
        xm2 = xs[2, m]
        rm = xs[3, m]
        # an unsigned index: numba then drops the negative-index wraparound of every access (a
        # negative start clamped first, as the fast kernel clamps it: every index stays in range)
        j0 = numba.uint64(max(m + min_sep, 0))
        for j in range(j0, top):
            d0 = xm0 - xs[0, j]
            d1 = xm1 - xs[1, j]
            d2 = xm2 - xs[2, j]
            r = rm + xs[3, j]
            e = d0 * d0 + d1 * d1 + d2 * d2 - r * r
            c = 2.0 / e
            ex[j] = e
            g[0, j] = c * d0
            g[1, j] = c * d1
            g[2, j] = c * d2
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        for j in range(j0, top):
            e = ex[j]
            if e < least:
                least = e
            if e > 0.0:
                prod *= e
                if not PROD_LO < prod < PROD_HI:
                    total += math.log(prod)
                    prod = 1.0
                g0 = g[0, j]
                g1 = g[1, j]
                g2 = g[2, j]
                f0 += g0
                f1 += g1
                f2 += g2
                buf[j, 0] -= g0
                buf[j, 1] -= g1
                buf[j, 2] -= g2
        buf[m, 0] += f0
        buf[m, 1] += f1
        buf[m, 2] += f2
    return total + math.log(prod), least


@inner
def _fast_setup(x, radii):
    """The fast row kernel's shared input: (x and radii as four contiguous rows (4, p), whether
    its bounds hold (every excess finite and below FAST_HI, since δ² − ρ² ≤ δ² ≤ the squared
    diagonal of the chain's bounding box; false for non-finite input), all radii equal)."""
    p = x.shape[0]
    xs = np.empty((4, p))
    if p == 0:
        return xs, True, True
    lo0 = hi0 = x[0, 0]
    lo1 = hi1 = x[0, 1]
    lo2 = hi2 = x[0, 2]
    uniform = True
    for j in range(p):
        xs[0, j] = x[j, 0]
        xs[1, j] = x[j, 1]
        xs[2, j] = x[j, 2]
        xs[3, j] = radii[j]
        lo0 = min(lo0, x[j, 0])
        hi0 = max(hi0, x[j, 0])
        lo1 = min(lo1, x[j, 1])
        hi1 = max(hi1, x[j, 1])
        lo2 = min(lo2, x[j, 2])
        hi2 = max(hi2, x[j, 2])
        if radii[j] != radii[0]:
            uniform = False
    w0 = hi0 - lo0
    w1 = hi1 - lo1
    w2 = hi2 - lo2
    return xs, (w0 * w0 + w1 * w1 + w2 * w2) * (1 + 1e-9) < FAST_HI, uniform


@inner
def _excess(d0, d1, d2, r2):
    """δ² − r2 as the plain loop computes it (compiled without fastmath, so the row kernel's
    reassociation never reaches it: every excess, and so the least, is the plain loop's)."""
    return d0 * d0 + d1 * d1 + d2 * d2 - r2


@inner
def _sum_radius(rm, rj):
    return (rm + rj) * (rm + rj)


# The row kernel alone may reassociate: its sums over a row's pairs (the forces on bead m, the
# exponents and the product of mantissas) are then vectorised by LLVM as reductions, in an order
# fixed by the compiled code (the vector width of the CPU) and by nothing else. No contraction,
# no approximate division, no assumption about NaN or infinity.
_reassoc = numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"reassoc"},
                      no_cpython_wrapper=True, no_cfunc_wrapper=True)


@_reassoc
def _row(xs, m, j0, rr, uniform, f):
    """The pairs (m, j), j0 ≤ j < p, of one row: adds each pair's force on j to f[:, j] and their
    sum on m to f[:, m]; returns (Σ log e, the least excess's bits). Σ log e is ln 2 times the sum
    of the excesses' binary exponents plus the log of the product of their mantissas (each in
    [1, 2), CHUNK at a time, renormalised by frexp between chunks): no log per pair and no
    product to overflow. Valid only when every excess is ≥ FAST_LO (the caller checks the bits)."""
    p = xs.shape[1]
    x0 = xs[0]
    x1 = xs[1]
    x2 = xs[2]
    rad = xs[3]
    f0 = f[0]
    f1 = f[1]
    f2 = f[2]
    y0 = x0[m]
    y1 = x1[m]
    y2 = x2[m]
    rm = rad[m]
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    low = NO_BITS
    expo = np.int64(0)
    mant = 1.0
    mexp = 0
    for c0 in range(j0, p, CHUNK):
        c1 = min(c0 + CHUNK, p)
        prod = 1.0
        for j in range(numba.uint64(c0), numba.uint64(c1)):
            d0 = y0 - x0[j]
            d1 = y1 - x1[j]
            d2 = y2 - x2[j]
            e = _excess(d0, d1, d2, rr if uniform else _sum_radius(rm, rad[j]))
            b = _bits(e)
            low = min(low, b)
            expo += b >> 52
            prod *= _float((b & MANTISSA) | ONE)
            c = 2.0 / e
            a0 += c * d0
            a1 += c * d1
            a2 += c * d2
            f0[j] -= c * d0
            f1[j] -= c * d1
            f2[j] -= c * d2
        fr, fe = math.frexp(prod)
        mant *= fr
        mexp += fe
        fr, fe = math.frexp(mant)
        mant = fr
        mexp += fe
    f0[m] += a0
    f1[m] += a1
    f2[m] += a2
    return (expo - 1023 * (p - j0) + mexp) * LN2 + math.log(mant), low


@inner
def _pair_block_fast(x, radii, min_sep, lo, hi, buf, xs, fast, uniform):
    """The pairs (m, j), lo ≤ m < hi, j ≥ m + min_sep (one block of :func:`block_bounds`), into
    ``buf``, row by row (:func:`_row`, whose sums LLVM vectorises). The excesses are the plain
    loop's (:func:`_pair_block`; with all radii equal, (ρ_m + ρ_j)² is one hoisted constant: the
    same number), so the least excess is bitwise the plain loop's; S and the forces are the same
    terms summed in another order. When ``fast`` is false or any excess is below FAST_LO (an
    overlap, or a near-touching pair, or a NaN) the block is summed by :func:`_pair_block`."""
    p = x.shape[0]
    if not fast:
        return _pair_block(x, radii, min_sep, lo, hi, buf)
    f = np.zeros((3, p))
    rr = _sum_radius(xs[3, 0], xs[3, 0]) if p > 0 else 0.0
    total = 0.0
    low = NO_BITS
    for m in range(lo, hi):
        if m + min_sep >= p:
            break
        s, b = _row(xs, m, max(m + min_sep, 0), rr, uniform, f)
        total += s
        low = min(low, b)
    least = _float(low) if low < NO_BITS else np.inf
    if not least >= FAST_LO:  # an excess the fast sums cannot take (or a negative one)
        return _pair_block(x, radii, min_sep, lo, hi, buf)
    for m in range(p):
        buf[m, 0] = f[0, m]
        buf[m, 1] = f[1, m]
        buf[m, 2] = f[2, m]
    return total, least


@inner
def _reduce_blocks(bufs, totals, leasts, forces):
    nb = bufs.shape[0]
    p = forces.shape[0]
    # forces[m] = ((0.0 + bufs[0, m]) + bufs[1, m]) + …, block after block: each sum in the same
    # order as a loop over the blocks per bead, in a loop LLVM vectorises over the beads
    for m in range(p):
        forces[m, 0] = 0.0
        forces[m, 1] = 0.0
        forces[m, 2] = 0.0
    for b in range(nb):
        for m in range(p):
            forces[m, 0] += bufs[b, m, 0]
            forces[m, 1] += bufs[b, m, 1]
            forces[m, 2] += bufs[b, m, 2]
    total = 0.0
    least = np.inf
    for b in range(nb):
        total += totals[b]
        if leasts[b] < least:
            least = leasts[b]
    return total, least


@inner
def pair_barrier_blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    """The sums of :func:`pair_barrier` in the fixed block order, one block after another, by the
    vectorised block kernel (:func:`_pair_block_fast`: the same terms, summed in another order, so
    S and the forces may differ from the serial loop's in their last bits)."""
    xs, fast, uniform = _fast_setup(x, radii)
    for b in range(bounds.shape[0] - 1):
        totals[b], leasts[b] = _pair_block_fast(x, radii, min_sep, bounds[b], bounds[b + 1], bufs[b],
                                                xs, fast, uniform)
    return _reduce_blocks(bufs, totals, leasts, forces)


@numba.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def pair_barrier_parallel(x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    """:func:`pair_barrier_blocked` with the blocks spread over threads: bitwise the same result
    for any thread count (each block sums serially, blocks are reduced in a fixed order)."""
    xs, fast, uniform = _fast_setup(x, radii)
    for b in numba.prange(bounds.shape[0] - 1):
        totals[b], leasts[b] = _pair_block_fast(x, radii, min_sep, bounds[b], bounds[b + 1], bufs[b],
                                                xs, fast, uniform)
    return _reduce_blocks(bufs, totals, leasts, forces)


@inner
def pair_term_serial(mode, x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    """:func:`pair_term` of a run whose mode is PAIRS_SERIAL, with the same arguments: the plain
    loop alone (the driver's runs under PARALLEL_FROM beads compile only this, ``_jit.keyed``)."""
    return pair_barrier(x, radii, min_sep, forces)


@inner
def pair_term(mode, x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    """The pair term by ``mode`` (``_records``): PAIRS_SERIAL, the plain loop; PAIRS_BLOCKED, the
    fixed blocks on one thread; PAIRS_PARALLEL, the blocks over threads (bitwise the same)."""
    if mode == PAIRS_SERIAL:
        return pair_barrier(x, radii, min_sep, forces)
    if mode == PAIRS_BLOCKED:
        return pair_barrier_blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts)
    return pair_barrier_parallel(x, radii, min_sep, forces, bounds, bufs, totals, leasts)


@jit
def near_pairs(x, radii, min_sep, reach, near):
    """Pairs (j − m ≥ min_sep) closer than ρ_m + ρ_j + 2·reach + 1e-6 Å into ``near`` (c, 2):
    the only pairs a move of at most ``reach`` per bead (after superposition, which keeps every
    distance) can bring into overlap. Returns their count, or −2 when ``near`` cannot hold them.

    The plain double loop's list, pair for pair and in its order (m ascending, then j), found
    faster: the beads are grouped in runs of NEAR_BLOCK, each with a bounding sphere (centre c,
    radius σ); a row m skips a run when |x_m − c| exceeds σ + ρ_m + max ρ_j + 2·reach + 1e-6 by
    a margin far above rounding, since then every pair of it is farther than its limit, and
    every other pair is tested as the plain loop tests it. Non-finite input (or a negative
    min_sep) takes the plain loop."""
    p = x.shape[0]
    nb = (p + NEAR_BLOCK - 1) // NEAR_BLOCK
    scale = 0.0
    tot = abs(reach)
    for j in range(p):
        a = abs(x[j, 0]) + abs(x[j, 1]) + abs(x[j, 2]) + abs(radii[j])
        tot += a  # NaN or inf if any input is (or if the sum overflows: then too the plain loop)
        if a > scale:
            scale = a
    if not tot < np.inf or min_sep < 0:
        return _near_pairs_plain(x, radii, min_sep, reach, near)
    slack = 1e-4 + 1e-9 * scale  # Å; rounding of the distances below is ~1e-15·scale
    c0 = np.empty(nb)
    c1 = np.empty(nb)
    c2 = np.empty(nb)
    far = np.empty(nb)  # σ + max ρ_j + 2·reach + 1e-6 + slack
    for b in range(nb):
        j0 = b * NEAR_BLOCK
        j1 = min(j0 + NEAR_BLOCK, p)
        lo0 = hi0 = x[j0, 0]
        lo1 = hi1 = x[j0, 1]
        lo2 = hi2 = x[j0, 2]
        rmax = radii[j0]
        for j in range(j0, j1):
            lo0 = min(lo0, x[j, 0])
            hi0 = max(hi0, x[j, 0])
            lo1 = min(lo1, x[j, 1])
            hi1 = max(hi1, x[j, 1])
            lo2 = min(lo2, x[j, 2])
            hi2 = max(hi2, x[j, 2])
            rmax = max(rmax, radii[j])
        c0[b] = 0.5 * (lo0 + hi0)
        c1[b] = 0.5 * (lo1 + hi1)
        c2[b] = 0.5 * (lo2 + hi2)
        sig = 0.0
        for j in range(j0, j1):
            d0 = x[j, 0] - c0[b]
            d1 = x[j, 1] - c1[b]
            d2 = x[j, 2] - c2[b]
            sig = max(sig, d0 * d0 + d1 * d1 + d2 * d2)
        far[b] = math.sqrt(sig) + rmax + 2.0 * reach + 1e-6 + slack
    close = np.empty(nb, dtype=np.bool_)
    n = 0
    for m in range(p):
        xm0 = x[m, 0]
        xm1 = x[m, 1]
        xm2 = x[m, 2]
        rm = radii[m]
        js = m + min_sep
        if js >= p:
            break
        b0 = js // NEAR_BLOCK
        for b in range(b0, nb):  # elementwise: vectorised
            d0 = xm0 - c0[b]
            d1 = xm1 - c1[b]
            d2 = xm2 - c2[b]
            t = far[b] + rm
            close[b] = d0 * d0 + d1 * d1 + d2 * d2 <= t * t
        for b in range(b0, nb):
            if not close[b]:
                continue
            for j in range(max(js, b * NEAR_BLOCK), min(p, (b + 1) * NEAR_BLOCK)):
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
def _near_pairs_plain(x, radii, min_sep, reach, near):
    """:func:`near_pairs` by the plain double loop (its definition)."""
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
