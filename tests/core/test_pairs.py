"""The blocked pair kernel (PAIRS_BLOCKED / PAIRS_PARALLEL, _pairs._pair_block_fast: rows whose
sums LLVM vectorises) against an independent plain loop, finite differences of S, and blocked ==
parallel bitwise."""

import math

import numba
import numpy as np
import pytest

from foldpath.core import _pairs as P
from foldpath.protein.synthetic import random_coil


@numba.njit(cache=True)
def _blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    return P.pair_barrier_blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts)


def _run(kernel, x, radii, min_sep=2, n_blocks=P.N_BLOCKS):
    p = len(x)
    bounds = P.block_bounds(p, min_sep, n_blocks)
    nb = len(bounds) - 1
    f = np.full((p, 3), np.nan)
    s, least = kernel(np.ascontiguousarray(x), radii, min_sep, f, bounds, np.full((nb, p, 3), np.nan),
                      np.empty(nb), np.empty(nb))
    return s, least, f


def blocked(x, radii, min_sep=2, n_blocks=P.N_BLOCKS):
    return _run(_blocked, x, radii, min_sep, n_blocks)


def parallel(x, radii, min_sep=2, n_blocks=P.N_BLOCKS):
    return _run(P.pair_barrier_parallel, x, radii, min_sep, n_blocks)


def reference(x, radii, min_sep=2):
    """Plain Python over the pairs (math.fsum for S), overlapping pairs left out of S and F."""
    p = len(x)
    logs, least = [], math.inf
    f = np.zeros((p, 3))
    for m in range(p):
        for j in range(m + min_sep, p):
            d = [x[m, k] - x[j, k] for k in range(3)]
            r = radii[m] + radii[j]
            e = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - r * r
            least = min(least, e)
            if e > 0:
                logs.append(math.log(e))
                for k in range(3):
                    f[m, k] += 2 * d[k] / e
                    f[j, k] -= 2 * d[k] / e
    return math.fsum(logs), least, f


def _agree(got, ref):
    s, least, f = got
    rs, rl, rf = ref
    assert s == pytest.approx(rs, rel=1e-12, abs=1e-9)
    assert least == pytest.approx(rl, rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(f, rf, rtol=1e-10, atol=1e-12 * np.abs(rf).max())


@pytest.mark.parametrize("p, seed, uniform", [(230, 0, True), (230, 1, False), (61, 2, True),
                                              (5, 3, True), (2, 4, True)])
def test_blocked_kernel_equals_a_plain_loop(p, seed, uniform):
    x = random_coil(p, seed)
    radii = np.full(p, 1.5) if uniform else np.random.default_rng(seed).uniform(1.0, 1.9, p)
    ref = reference(x, radii)
    for n_blocks in (P.N_BLOCKS, 1, 7):
        _agree(blocked(x, radii, n_blocks=n_blocks), ref)
        _agree(parallel(x, radii, n_blocks=n_blocks), ref)


@pytest.mark.parametrize("min_sep", [1, 3])
def test_blocked_kernel_other_separations(min_sep):
    x = random_coil(150, 5)
    radii = np.full(150, 1.2)
    _agree(blocked(x, radii, min_sep), reference(x, radii, min_sep))


def test_long_products_are_renormalised():
    """Far-flung beads (excesses up to ~1e6) and tight ones (~1e-4): the column products leave
    1e±200 within a few rows; against Σ log e."""
    rng = np.random.default_rng(7)
    for spread, r in ((400.0, 0.01), (0.3, 0.001)):
        x = rng.uniform(-spread, spread, size=(400, 3))
        radii = np.full(400, r)
        _agree(blocked(x, radii), reference(x, radii))


@pytest.mark.parametrize("case", ["overlap", "touching", "wide"])
def test_blocks_outside_the_fast_bounds_fall_back_to_the_plain_loop(case):
    """An overlap (e ≤ 0: least ≤ 0, the pair left out of S and F), a near-touching pair (0 < e
    < FAST_LO) and a chain wider than √FAST_HI: the same sums as the plain loop."""
    x = random_coil(240, 8)
    radii = np.full(240, 1.5)
    if case == "overlap":
        x[150] = x[20] + [0.5, 1.0, 0.0]
    elif case == "touching":
        x[150] = x[20] + [3.0 + 1e-14, 0.0, 0.0]
    else:
        x[200:] += [2e6, 0.0, 0.0]
    ref = reference(x, radii)
    got = blocked(x, radii)
    _agree(got, ref)
    if case == "overlap":
        assert got[1] <= 0.0 and got[1] == pytest.approx(0.25 + 1.0 - 9.0)
    if case == "touching":
        assert 0.0 < got[1] < P.FAST_LO
    s_ser, l_ser = P.pair_barrier(np.ascontiguousarray(x), radii, 2, np.empty((240, 3)))
    assert l_ser == got[1]


def test_forces_are_the_gradient_of_S():
    x = random_coil(220, 9)
    radii = np.full(220, 1.5)
    _, _, f = blocked(x, radii)
    rng = np.random.default_rng(9)
    h = 1e-4  # S is ~1e5: its rounding (~1e-11) over 2h stays below 1e-6
    for m in rng.choice(220, 12, replace=False):
        for k in range(3):
            xp, xm = x.copy(), x.copy()
            xp[m, k] += h
            xm[m, k] -= h
            fd = (blocked(xp, radii)[0] - blocked(xm, radii)[0]) / (2 * h)
            assert fd == pytest.approx(f[m, k], rel=1e-6, abs=1e-5)


@pytest.mark.parametrize("uniform", [True, False])
def test_blocked_and_parallel_are_bitwise_the_same_for_any_thread_count(uniform):
    x = random_coil(400, 10)
    radii = np.full(400, 1.5) if uniform else np.random.default_rng(10).uniform(1.0, 1.9, 400)
    s, least, f = blocked(x, radii)
    threads = numba.get_num_threads()
    try:
        for t in sorted({1, 2, threads} & set(range(1, numba.config.NUMBA_NUM_THREADS + 1))):
            numba.set_num_threads(t)
            sp, lp, fp = parallel(x, radii)
            assert sp == s and lp == least
            assert np.array_equal(fp, f) and np.array_equal(np.signbit(fp), np.signbit(f))
    finally:
        numba.set_num_threads(threads)
    s2, l2, f2 = blocked(x, radii)
    assert s2 == s and l2 == least and np.array_equal(f2, f)


@pytest.mark.parametrize("uniform", [True, False])
def test_rows_longer_than_a_chunk_equal_the_plain_loop(uniform):
    """Rows of more than CHUNK pairs (the product of mantissas renormalised between chunks),
    against the serial plain loop (the running product of excesses, logged as it leaves 1e±200)."""
    p = 2 * P.CHUNK + 150
    x = np.ascontiguousarray(random_coil(p, 17))
    radii = np.full(p, 1.5) if uniform else np.random.default_rng(17).uniform(1.0, 1.9, p)
    f_ser = np.empty((p, 3))
    s_ser, l_ser = P.pair_barrier(x, radii, 2, f_ser)
    s, least, f = blocked(x, radii)
    assert least == l_ser
    assert s == pytest.approx(s_ser, rel=1e-13)
    np.testing.assert_allclose(f, f_ser, rtol=1e-10, atol=1e-12 * np.abs(f_ser).max())


def test_least_excess_is_bitwise_the_serial_loops():
    x = random_coil(300, 11)
    radii = np.full(300, 1.5)
    _, least = P.pair_barrier(x, radii, 2, np.empty((300, 3)))
    assert blocked(x, radii)[1] == least


def _one_pass(x, radii, min_sep, lo=0, hi=None):
    """The serial pair loop written as one pass over the pairs (m, j), lo ≤ m < hi, in Python
    floats: the running product of the excesses, logged before it leaves [PROD_LO, PROD_HI], and
    each force summed in pair order. The serial kernel computes every number by the same IEEE
    operations."""
    p = len(x)
    hi = p if hi is None else hi
    buf = np.zeros((p, 3))
    total, prod, least = 0.0, 1.0, math.inf
    for m in range(lo, hi):
        f = [0.0, 0.0, 0.0]
        for j in range(max(m + min_sep, 0), p):
            d = [float(x[m, k]) - float(x[j, k]) for k in range(3)]
            r = float(radii[m]) + float(radii[j])
            e = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - r * r
            if e < least:
                least = e
            if e > 0.0:
                prod *= e
                if not P.PROD_LO < prod < P.PROD_HI:
                    total += math.log(prod)
                    prod = 1.0
                c = 2.0 / e
                for k in range(3):
                    f[k] += c * d[k]
                    buf[j, k] -= c * d[k]
        for k in range(3):
            buf[m, k] += f[k]
    return total + math.log(prod), least, buf


@numba.njit(cache=True)
def _block(x, radii, min_sep, lo, hi, buf):
    return P._pair_block(x, radii, min_sep, lo, hi, buf)


def _same(a, b):
    """Bitwise the same float (NaN: any NaN)."""
    return (math.isnan(a) and math.isnan(b)) or a == b


@pytest.mark.parametrize("case", ["coil", "overlaps", "touching", "nan", "mixed radii", "wide",
                                  "rows", "min_sep 0", "min_sep beyond"])
def test_serial_kernel_is_bitwise_a_one_pass_loop(case):
    """The serial kernel's two passes per row (excesses and forces first, then the sums) give
    the one-pass loop's S, least excess and forces bit for bit: overlapping and exactly
    touching pairs, a NaN bead, a block of rows (the blocked kernel's fallback), any min_sep."""
    rng = np.random.default_rng(7)
    x = random_coil(73, 5)
    radii = np.full(73, 1.5)
    min_sep, lo, hi = 2, 0, 73
    if case == "overlaps":
        x[40] = x[20] + 0.3
        x[41] = x[60]
    elif case == "touching":  # e exactly 0: on the barrier, left out of S and F
        x[50] = x[10] + np.array([3.0, 0.0, 0.0])
    elif case == "nan":
        x[33, 1] = np.nan
    elif case == "mixed radii":
        radii = rng.uniform(0.5, 2.5, 73)
    elif case == "wide":
        x = x * 1e3  # long products: renormalised many times
    elif case == "rows":
        lo, hi = 17, 45
    elif case == "min_sep 0":
        min_sep = 0  # each bead with itself too: an overlap, in the least excess only
    elif case == "min_sep beyond":
        min_sep = 80
    got_f = np.full((73, 3), np.nan)
    s, least = _block(np.ascontiguousarray(x), radii, min_sep, lo, hi, got_f)
    rs, rl, rf = _one_pass(x, radii, min_sep, lo, hi)
    assert _same(s, rs) and _same(least, rl)
    assert np.array_equal(got_f.view(np.int64), rf.view(np.int64)) or (
        case == "nan" and np.array_equal(np.isnan(got_f), np.isnan(rf))
        and np.array_equal(got_f[~np.isnan(rf)].view(np.int64), rf[~np.isnan(rf)].view(np.int64)))
    if case in ("coil", "overlaps", "wide"):  # the serial path's entry point is the same kernel
        f2 = np.full((73, 3), np.nan)
        assert (s, least) == P.pair_barrier(np.ascontiguousarray(x), radii, min_sep, f2)
        assert np.array_equal(f2.view(np.int64), got_f.view(np.int64))


def _near_both(x, radii, min_sep, reach, cap):
    a = np.full((cap, 2), -1, dtype=np.int64)
    b = np.full((cap, 2), -1, dtype=np.int64)
    na = P.near_pairs(np.ascontiguousarray(x), radii, min_sep, reach, a)
    nb = P._near_pairs_plain(np.ascontiguousarray(x), radii, min_sep, reach, b)
    return na, nb, a, b


def _plain_python_near(x, radii, min_sep, reach):
    out = []
    for m in range(len(x)):
        for j in range(m + min_sep, len(x)):
            lim = radii[m] + radii[j] + 2.0 * reach + 1e-6
            d = x[m] - x[j]
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < lim * lim:
                out.append((m, j))
    return out


@pytest.mark.parametrize("kind", ["coil", "random", "bundle", "line", "mixed radii"])
@pytest.mark.parametrize("min_sep", [2, 3, 0])
def test_near_pairs_is_the_plain_loops_list(kind, min_sep):
    rng = np.random.default_rng(len(kind) + min_sep)
    p = 203
    radii = np.full(p, 1.5)
    if kind == "coil":
        x = random_coil(p, 12)
    elif kind == "random":
        x = rng.uniform(-15, 15, size=(p, 3))
    elif kind == "bundle":
        from foldpath.protein.synthetic import helix_bundle

        x = helix_bundle(p).coords
    elif kind == "line":
        x = np.outer(np.arange(p) * 3.8, [1.0, 0.0, 0.0]) + 1e3
    else:
        x = random_coil(p, 13)
        radii = rng.uniform(0.5, 3.0, p)
    for reach in (0.0, 0.5, 4.0, 10.0):
        na, nb, a, b = _near_both(x, radii, min_sep, reach, p * p)
        assert na == nb and np.array_equal(a, b)
        assert [tuple(r) for r in a[:na]] == _plain_python_near(x, radii, min_sep, reach)


def test_near_pairs_on_pairs_at_the_limit_and_a_full_list():
    """Pairs placed at their limit up to rounding, and a list too short: −2, with the same rows
    written as the plain loop writes."""
    x = random_coil(150, 14)
    radii = np.full(150, 1.5)
    reach = 4.0
    lim = 3.0 + 2 * reach + 1e-6
    for j, eps in ((60, 0.0), (90, 1e-12), (120, -1e-12)):
        v = x[j] - x[10]
        x[j] = x[10] + v / np.linalg.norm(v) * (lim + eps)
    na, nb, a, b = _near_both(x, radii, 2, reach, 30 * 150)
    assert na == nb and np.array_equal(a, b)
    for cap in (0, 1, 7, na - 1):
        na, nb, a, b = _near_both(x, radii, 2, reach, cap)
        assert na == nb == -2 and np.array_equal(a, b)


def test_near_pairs_with_a_nan_bead_is_the_plain_loops_list():
    x = random_coil(100, 15)
    x[37, 1] = np.nan
    na, nb, a, b = _near_both(x, np.full(100, 1.5), 2, 4.0, 3000)
    assert na == nb and np.array_equal(a, b)


@pytest.mark.parametrize("where", [(0, 0), (37, 1), (99, 2), "radius", "inf"])
def test_near_pairs_with_non_finite_input_is_the_plain_loops_list(where):
    x = random_coil(100, 16)
    radii = np.full(100, 1.5)
    if where == "radius":
        radii[40] = np.nan
    elif where == "inf":
        x[50, 0] = np.inf
    else:
        x[where] = np.nan
    na, nb, a, b = _near_both(x, radii, 2, 4.0, 3000)
    assert na == nb and np.array_equal(a, b)


@pytest.mark.parametrize("p", [0, 1, 2, 3, 10, 200, 250, 1000, 1181])
@pytest.mark.parametrize("min_sep", [2, 3])
def test_block_bounds_split_the_rows_once(p, min_sep):
    b = P.block_bounds(p, min_sep)
    assert len(b) == P.N_BLOCKS + 1 and np.all(np.diff(b) >= 0)
    assert b[0] == 0 and b[-1] == p
    pairs = [sum(max(p - m - min_sep, 0) for m in range(lo, hi)) for lo, hi in zip(b[:-1], b[1:])]
    assert sum(pairs) == max(p - min_sep, 0) * max(p - min_sep + 1, 0) // 2
    used = [n for n in pairs if n]
    if len(used) > 1:  # equal shares up to one row
        assert max(used) - min(used) <= 2 * p
