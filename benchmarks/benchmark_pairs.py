"""Per-call cost of the pair term at long chains: the blocked kernel (PAIRS_BLOCKED, one thread)
and its parallel form (PAIRS_PARALLEL), old (the same blocks of rows, each by the plain loop,
``_pair_block``, which is still the serial path's kernel, and the old block reduction) against new
(the same rows by ``_pair_block_fast``, whose row sums LLVM vectorises), plus the near-list
rebuild (``near_pairs``) against the plain double loop (``_near_pairs_plain``) at the driver's
reach (half its skin, ≥ 4 Å). CPU
time (time.process_time, all threads), best of N rounds; prints a table and checks that old and
new agree to rounding, blocked == parallel bitwise and the near lists are the same. Asserts
nothing.

    python benchmarks/benchmark_pairs.py [--sizes 1000 1181] [--rounds 7] [--calls 10]

Coordinates: a self-avoiding random coil with 3.8 Å bonds (seed 0), the synthetic helix-bundle
native (compact) and its extended start, all radii 1.5 Å, min_sep 2.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from foldpath.core import _pairs as P
from foldpath.protein.synthetic import helix_bundle, random_coil


@numba.njit(cache=True, nogil=True, error_model="numpy")
def old_reduce(bufs, totals, leasts, forces):
    """_reduce_blocks as it was (a loop over the blocks per bead)."""
    nb = bufs.shape[0]
    p = forces.shape[0]
    for m in range(p):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for b in range(nb):
            a0 += bufs[b, m, 0]
            a1 += bufs[b, m, 1]
            a2 += bufs[b, m, 2]
        forces[m, 0] = a0
        forces[m, 1] = a1
        forces[m, 2] = a2
    total = 0.0
    least = np.inf
    for b in range(nb):
        total += totals[b]
        if leasts[b] < least:
            least = leasts[b]
    return total, least


@numba.njit(cache=True, nogil=True, error_model="numpy")
def old_blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    for b in range(bounds.shape[0] - 1):
        totals[b], leasts[b] = P._pair_block(x, radii, min_sep, bounds[b], bounds[b + 1], bufs[b])
    return old_reduce(bufs, totals, leasts, forces)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def new_blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    return P.pair_barrier_blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts)


@numba.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def old_parallel(x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    for b in numba.prange(bounds.shape[0] - 1):
        totals[b], leasts[b] = P._pair_block(x, radii, min_sep, bounds[b], bounds[b + 1], bufs[b])
    return old_reduce(bufs, totals, leasts, forces)


old_near_pairs = P._near_pairs_plain  # the old near_pairs, kept as its definition


def extended(p):
    """The bundle's extended start (the fold's first state)."""
    from foldpath.core import geometry as G
    from foldpath.protein import extended_start

    ch = helix_bundle(p)
    w = extended_start(ch)
    nt = p - 2
    return np.ascontiguousarray(G.local_coords(ch.lengths, w[:nt], w[nt:]))


def best_of(f, rounds, calls):
    f()
    best = np.inf
    for _ in range(rounds):
        t0 = time.process_time()
        for _ in range(calls):
            f()
        best = min(best, (time.process_time() - t0) / calls)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[1000, 1181])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--calls", type=int, default=10)
    args = ap.parse_args()
    print(f"threads: {numba.get_num_threads()}; CPU µs per call, best of {args.rounds} × {args.calls}")
    print(f"{'p':>5s} {'coords':>7s} {'kernel':>9s} {'old µs':>9s} {'new µs':>9s} {'speed-up':>8s}  check")
    for p in args.sizes:
        for name, x in (("coil", random_coil(p)), ("bundle", np.ascontiguousarray(helix_bundle(p).coords)),
                        ("extended", extended(p))):
            radii = np.full(p, 1.5)
            bounds = P.block_bounds(p, 2)  # the blocks of rows, for old and new alike
            nb = bounds.shape[0] - 1

            def ws():
                return np.empty((p, 3)), np.empty((nb, p, 3)), np.empty(nb), np.empty(nb)

            out = {}
            for kname, old, new in (("blocked", old_blocked, new_blocked),
                                    ("parallel", old_parallel, P.pair_barrier_parallel)):
                wo, wn = ws(), ws()
                to = best_of(lambda: old(x, radii, 2, wo[0], bounds, *wo[1:]), args.rounds, args.calls)
                tn = best_of(lambda: new(x, radii, 2, wn[0], bounds, *wn[1:]), args.rounds, args.calls)
                so, lo_ = old(x, radii, 2, wo[0], bounds, *wo[1:])
                sn, ln = new(x, radii, 2, wn[0], bounds, *wn[1:])
                out[kname] = (sn, ln, wn[0].copy())
                ferr = np.abs(wn[0] - wo[0]).max() / np.abs(wo[0]).max()
                check = f"S rel {abs(sn - so) / abs(so):.1e}, F rel {ferr:.1e}, least {'==' if ln == lo_ else '!='}"
                print(f"{p:5d} {name:>7s} {kname:>9s} {to * 1e6:9.0f} {tn * 1e6:9.0f} {to / tn:7.2f}x  {check}")
            (sb, lb, fb), (sp, lp, fp) = out["blocked"], out["parallel"]
            same = sb == sp and lb == lp and np.array_equal(fb, fp)
            print(f"{'':5s} {'':7s} {'':9s} blocked == parallel bitwise: {same}")
            for reach in (4.0, 6.0):  # the driver's: half its skin, ≥ NEAR_SKIN = 8 Å
                near_o = np.empty((48 * p, 2), dtype=np.int64)
                near_n = np.empty((48 * p, 2), dtype=np.int64)
                to = best_of(lambda: old_near_pairs(x, radii, 2, reach, near_o), args.rounds, args.calls)
                tn = best_of(lambda: P.near_pairs(x, radii, 2, reach, near_n), args.rounds, args.calls)
                no = old_near_pairs(x, radii, 2, reach, near_o)
                nn = P.near_pairs(x, radii, 2, reach, near_n)
                same = no == nn and np.array_equal(near_o[:no], near_n[:nn])
                print(f"{p:5d} {name:>7s} {'near ' + str(reach):>9s} {to * 1e6:9.0f} {tn * 1e6:9.0f}"
                      f" {to / tn:7.2f}x  {no} pairs, same list: {same}")


if __name__ == "__main__":
    main()
