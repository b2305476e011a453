"""The pair term of the repulsive tier: S = Σ log(δ² − ρ²) over the chain's pairs, its forces,
and the overlap count: serial (the plain loop), or in fixed blocks by a vectorised block kernel,
on one thread or over threads (those two bitwise the same; the same terms as the plain loop,
summed in another order)."""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import cgutils
from numba.extending import intrinsic

from ._jit import inner, jit
from ._records import PAIRS_BLOCKED, PAIRS_SERIAL

N_BLOCKS = 32  # fixed, so the reduction order never depends on the thread count
PROD_LO, PROD_HI = 1e-200, 1e200  # the running product of excesses is logged before it leaves these
# the blocked kernel's products (one per bead m, of its pairs (m, m + k)) take one factor per
# diagonal k and are checked every CHECK_ROWS diagonals: from [1e-200, 1e200] they stay normal
# while every factor lies in [FAST_LO, FAST_HI] (1e±(200 + 8·12) = 1e±296). A block with a
# smaller excess (an overlap, or a near-touching pair) or a chain too wide for FAST_HI is summed
# by the plain loop instead
CHECK_ROWS = 8
STRIP = 512  # beads per strip of the fast block kernel, so that a strip's arrays stay in L1
FAST_LO, FAST_HI = 1e-12, 1e12
NEAR_BLOCK = 8  # beads per bounding sphere of near_pairs
MIN_BAND_PAIRS = 4096  # pairs per band of block_bounds at least (but one band, or N_BLOCKS)


@intrinsic
def _least(typingctx, a, b):
    """min(a, b) of two floats as LLVM's ``minnum``: ``b if b < a else a`` wherever neither is
    NaN (a NaN operand gives the other one), bitwise, except that ±0 ties may give either zero.

    A diagonal kernel's ``low[m] = b if b < low[m] else low[m]`` stores only where b is smaller,
    which LLVM vectorises with masked stores (``vmaskmovpd``: on AMD Zen a dozen or more cycles
    each, most of the pair loop's time); the stored ``minnum`` is one plain vector store."""
    def codegen(context, builder, signature, args):
        f64 = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(f64, [f64, f64]),
                                            "llvm.minnum.f64")
        return builder.call(fn, args)

    return numba.types.float64(numba.types.float64, numba.types.float64), codegen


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
    """Block boundaries (n_blocks + 1,) of the blocked kernels: bands of diagonals k = j − m
    (block b holds the pairs (m, m + k), bounds[b] ≤ k < bounds[b + 1], every m), splitting the
    pair triangle into equal pair counts, and into fewer non-empty bands (the last ones empty)
    when there are fewer than MIN_BAND_PAIRS pairs a band: a band's fixed cost is O(p)."""
    k = np.arange(p)
    pairs = np.where(k >= min_sep, np.maximum(p - k, 0), 0).astype(np.float64)
    cum = np.concatenate((np.zeros(1), np.cumsum(pairs)))
    used = int(min(n_blocks, max(1, math.ceil(cum[-1] / MIN_BAND_PAIRS))))
    targets = np.linspace(0.0, cum[-1], used + 1)
    b = np.full(n_blocks + 1, p, dtype=np.int64)
    b[: used + 1] = np.searchsorted(cum, targets)
    b[0] = min(max(min_sep, 0), p)
    b[used:] = p
    return np.maximum(np.maximum.accumulate(b), b[0])


@inner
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
    top = numba.uint64(p)
    for m in range(lo, hi):
        xm0 = x[m, 0]
        xm1 = x[m, 1]
        xm2 = x[m, 2]
        rm = radii[m]
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        # an unsigned index: numba then drops the negative-index wraparound of every access
        # (13 % of the loop's time; the arithmetic, and so every result, is unchanged)
        for j in range(numba.uint64(m + min_sep), top):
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


@inner
def _fast_setup(x, radii):
    """The fast block kernel's shared input: (x and radii as four contiguous rows (4, p); its
    bounds hold, i.e. no excess above FAST_HI, since δ² − ρ² ≤ δ² ≤ the squared diagonal of
    the chain's bounding box; all radii equal)."""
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
def _band_plain(x, radii, k0, k1, buf):
    """The pairs (m, m + k), k0 ≤ k < k1, by the plain loop's arithmetic (a running product
    logged before it leaves [PROD_LO, PROD_HI]), into one block's force buffer: the fast band
    kernel's fallback."""
    p = x.shape[0]
    for m in range(p):
        buf[m, 0] = 0.0
        buf[m, 1] = 0.0
        buf[m, 2] = 0.0
    total = 0.0
    prod = 1.0
    least = np.inf
    for k in range(k0, k1):
        for m in range(numba.uint64(p - k)):
            j = m + numba.uint64(k)
            d0 = x[m, 0] - x[j, 0]
            d1 = x[m, 1] - x[j, 1]
            d2 = x[m, 2] - x[j, 2]
            r = radii[m] + radii[j]
            e = d0 * d0 + d1 * d1 + d2 * d2 - r * r
            if e < least:
                least = e
            if e > 0.0:
                prod *= e
                if not PROD_LO < prod < PROD_HI:
                    total += math.log(prod)
                    prod = 1.0
                c = 2.0 / e
                buf[m, 0] += c * d0
                buf[m, 1] += c * d1
                buf[m, 2] += c * d2
                buf[j, 0] -= c * d0
                buf[j, 1] -= c * d1
                buf[j, 2] -= c * d2
    return total + math.log(prod), least


@inner
def _pair_block_fast(x, radii, min_sep, k0, k1, buf, xs, fast, uniform):
    """The pairs (m, m + k), k0 ≤ k < k1 (one band of :func:`block_bounds`), into ``buf``, in
    loops LLVM vectorises without reassociating anything (numba runs no SLP vectoriser, and a
    plain FP sum or min is never vectorised without fastmath). Along a diagonal every update is
    elementwise: the pair (m, m + k) adds its force on m to fa[m] and on m + k to fb[m + k] (two
    arrays, so no iteration touches another's), its excess to the least excess of m, low[m], and
    to the product of m's excesses, prd[m]. The beads are taken in strips of STRIP, every
    diagonal of the band over each strip in turn. Products are logged when they leave [PROD_LO,
    PROD_HI], checked every CHECK_ROWS diagonals, and folded in bead order at the end. Every sum
    has a fixed order, so the result depends on the input and the band only.

    Excesses are as :func:`_pair_block` computes them (with all radii equal, (ρ_m + ρ_j)² is one
    hoisted constant: the same number), so the least excess is bitwise the plain loop's; S and
    the forces are the same terms summed in another order. When ``fast`` is false or any excess
    is below FAST_LO (an overlap, or a near-touching pair) the band is redone by
    :func:`_band_plain`, whose running product has no such bound."""
    p = x.shape[0]
    if k0 >= k1:  # an empty band
        for m in range(p):
            buf[m, 0] = 0.0
            buf[m, 1] = 0.0
            buf[m, 2] = 0.0
        return 0.0, np.inf
    if not fast:
        return _band_plain(x, radii, k0, k1, buf)
    x0 = xs[0]
    x1 = xs[1]
    x2 = xs[2]
    rad = xs[3]
    a = np.empty((8, p))
    fa0 = a[0]
    fa1 = a[1]
    fa2 = a[2]
    fb0 = a[3]
    fb1 = a[4]
    fb2 = a[5]
    low = a[6]
    prd = a[7]
    n = p - k0 if k0 < p else 0  # beads m with pairs in the band: 0 … n − 1
    for m in range(p):
        fa0[m] = 0.0
        fa1[m] = 0.0
        fa2[m] = 0.0
        fb0[m] = 0.0
        fb1[m] = 0.0
        fb2[m] = 0.0
    for m in range(n):
        low[m] = np.inf
        prd[m] = 1.0
    total = 0.0
    rr = (rad[0] + rad[0]) * (rad[0] + rad[0]) if p > 0 else 0.0
    beads = (x0, x1, x2)  # the diagonals' arrays by role (a tuple is passed as its members)
    fa = (fa0, fa1, fa2)
    fb = (fb0, fb1, fb2)
    lp = (low, prd)
    for s0 in range(0, n, STRIP):
        s1 = min(s0 + STRIP, n)
        for k in range(k0, k1):
            e1 = min(s1, p - k)
            if e1 <= s0:
                break
            if uniform:
                _diag_uniform(beads, fa, fb, lp, rr, k, s0, e1)
            else:
                _diag(beads, rad, fa, fb, lp, k, s0, e1)
            if (k - k0) % CHECK_ROWS == CHECK_ROWS - 1:
                inside = True  # an elementwise test (vectorised), then the rare scalar pass
                for m in range(s0, s1):
                    inside &= (prd[m] > PROD_LO) & (prd[m] < PROD_HI)
                if not inside:
                    for m in range(s0, s1):
                        if not PROD_LO < prd[m] < PROD_HI:
                            total += math.log(prd[m])
                            prd[m] = 1.0
        inside = True  # and after the strip's last diagonal
        for m in range(s0, s1):
            inside &= (prd[m] > PROD_LO) & (prd[m] < PROD_HI)
        if not inside:
            for m in range(s0, s1):
                if not PROD_LO < prd[m] < PROD_HI:
                    total += math.log(prd[m])
                    prd[m] = 1.0
    least = np.inf
    for m in range(n):
        if low[m] < least:
            least = low[m]
    if not least >= FAST_LO:  # an excess the products cannot take (or a NaN)
        return _band_plain(x, radii, k0, k1, buf)
    prod = 1.0
    for m in range(n):
        v = prd[m]  # in [PROD_LO, PROD_HI]; folded into prod only from within 1e±100
        if 1e-100 < v < 1e100:
            prod *= v
            if not PROD_LO < prod < PROD_HI:
                total += math.log(prod)
                prod = 1.0
        else:
            total += math.log(v)
    for m in range(p):
        buf[m, 0] = fa0[m] + fb0[m]
        buf[m, 1] = fa1[m] + fb1[m]
        buf[m, 2] = fa2[m] + fb2[m]
    return total + math.log(prod), least


@inner
def _diag_uniform(beads, fa, fb, lp, rr, k, m0, m1):
    """The pairs (m, m + k), m0 ≤ m < m1, all radii equal (see :func:`_pair_block_fast`):
    ``beads`` the coordinate columns (x, y, z), ``fa`` and ``fb`` the force columns of the pairs'
    first and second beads, ``lp`` the least excess and the running product of each first bead,
    ``rr`` (2ρ)²."""
    x0, x1, x2 = beads
    fa0, fa1, fa2 = fa
    fb0, fb1, fb2 = fb
    low, prd = lp
    uk = numba.uint64(k)
    for m in range(numba.uint64(m0), numba.uint64(m1)):
        j = m + uk
        d0 = x0[m] - x0[j]
        d1 = x1[m] - x1[j]
        d2 = x2[m] - x2[j]
        e = d0 * d0 + d1 * d1 + d2 * d2 - rr
        pos = e > 0.0
        # both stores unconditional (see _least): low[m] = e if e < low[m] else low[m] (e is
        # never −0.0, a difference of squares), and prd[m] times e if pos else 1.0 (max(0.0, e)
        # is e when pos, else 0.0, plus 1.0 when not pos: the same factor, bitwise)
        low[m] = _least(low[m], e)
        prd[m] = prd[m] * (max(0.0, e) + (1.0 - np.float64(pos)))
        c = 2.0 / e if pos else 0.0
        c0 = c * d0
        c1 = c * d1
        c2 = c * d2
        fa0[m] += c0
        fa1[m] += c1
        fa2[m] += c2
        fb0[j] -= c0
        fb1[j] -= c1
        fb2[j] -= c2


@inner
def _diag(beads, rad, fa, fb, lp, k, m0, m1):
    """The pairs (m, m + k), m0 ≤ m < m1, as :func:`_diag_uniform` with each bead's radius
    ``rad``."""
    x0, x1, x2 = beads
    fa0, fa1, fa2 = fa
    fb0, fb1, fb2 = fb
    low, prd = lp
    uk = numba.uint64(k)
    for m in range(numba.uint64(m0), numba.uint64(m1)):
        j = m + uk
        d0 = x0[m] - x0[j]
        d1 = x1[m] - x1[j]
        d2 = x2[m] - x2[j]
        r = rad[m] + rad[j]
        e = d0 * d0 + d1 * d1 + d2 * d2 - r * r
        pos = e > 0.0
        low[m] = _least(low[m], e)  # as in _diag_uniform
        prd[m] = prd[m] * (max(0.0, e) + (1.0 - np.float64(pos)))
        c = 2.0 / e if pos else 0.0
        c0 = c * d0
        c1 = c * d1
        c2 = c * d2
        fa0[m] += c0
        fa1[m] += c1
        fa2[m] += c2
        fb0[j] -= c0
        fb1[j] -= c1
        fb2[j] -= c2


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
