"""Every numba kernel of the core (private).

Kernels take arrays and scalars only; the public wrappers in ``geometry``, ``potential`` and
``integrate`` validate their input. All lengths are Å, all angles radians, except γ, which the
thesis (docs/method.md §2) measures in squared degrees.

Nothing here is compiled at import time: ``numba.njit`` compiles lazily on first call and caches
the machine code on disk (``cache=True``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._jit import jit
from ._kinematics import _cross, nerf  # noqa: F401 (nerf: used by the tests through K)

DEG = 180.0 / math.pi
K_MAX = 2.0**60  # ceiling of the adaptive exponent
LOG1000 = math.log(1000.0)



# --------------------------------------------------------------------------- geometry


# --------------------------------------------------------------------------- pair term


@jit
def pair_barrier(x, radii, min_sep, forces):
    """Repulsive tier: S = Σ log(δ² − ρ²) over pairs with j − m ≥ min_sep.

    Fills forces[m] = ∂S/∂x_m and returns (S, smallest δ² − ρ²). S is meaningful only when the
    smallest excess is > 0 (no overlap). O(p²); one pass serves the value, the gradient and the
    collision guard. It is the block loop of the parallel kernel run over every row at once.
    """
    return _pair_block(x, radii, min_sep, 0, x.shape[0], forces)


@jit
def angle_gradient(x, forces, n_theta, out):
    """Map Cartesian gradients to torsion-angle gradients in O(p).

    ∂/∂α = â · Σ_{moved beads b} (b − c) × F_b, with axis â through pivot c, using suffix sums
    of F and b × F along the chain. θ_t (bead t+1) moves beads t+2…; φ_t (bond t+1 → t+2) moves
    beads t+3….
    """
    p = x.shape[0]
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    h0 = 0.0
    h1 = 0.0
    h2 = 0.0
    for s in range(p - 1, 1, -1):
        f0 = forces[s, 0]
        f1 = forces[s, 1]
        f2 = forces[s, 2]
        g0 += f0
        g1 += f1
        g2 += f2
        c0, c1, c2 = _cross(x[s, 0], x[s, 1], x[s, 2], f0, f1, f2)
        h0 += c0
        h1 += c1
        h2 += c2
        # θ_t, t = s − 2, pivot bead t+1, axis ⟂ plane (t, t+1, t+2)
        t = s - 2
        px = x[t + 1, 0]
        py = x[t + 1, 1]
        pz = x[t + 1, 2]
        ux = x[t, 0] - px
        uy = x[t, 1] - py
        uz = x[t, 2] - pz
        vx = x[t + 2, 0] - px
        vy = x[t + 2, 1] - py
        vz = x[t + 2, 2] - pz
        ax, ay, az = _cross(ux, uy, uz, vx, vy, vz)
        na = math.sqrt(ax * ax + ay * ay + az * az)
        k0, k1, k2 = _cross(px, py, pz, g0, g1, g2)
        if na > 1e-300:
            out[t] = (ax * (h0 - k0) + ay * (h1 - k1) + az * (h2 - k2)) / na
        else:
            out[t] = 0.0
        if s >= 3:
            t = s - 3
            px = x[t + 1, 0]
            py = x[t + 1, 1]
            pz = x[t + 1, 2]
            ax = x[t + 2, 0] - px
            ay = x[t + 2, 1] - py
            az = x[t + 2, 2] - pz
            na = math.sqrt(ax * ax + ay * ay + az * az)
            k0, k1, k2 = _cross(px, py, pz, g0, g1, g2)
            out[n_theta + t] = (ax * (h0 - k0) + ay * (h1 - k1) + az * (h2 - k2)) / na


N_BLOCKS = 32  # fixed, so the reduction order never depends on the thread count


def block_bounds(p, min_sep, n_blocks=N_BLOCKS):
    """Row boundaries (n_blocks + 1,) splitting the pair triangle into equal pair counts."""
    rows = np.maximum(p - np.arange(p) - min_sep, 0).astype(np.float64)
    cum = np.concatenate((np.zeros(1), np.cumsum(rows)))
    targets = np.linspace(0.0, cum[-1], n_blocks + 1)
    b = np.searchsorted(cum, targets).astype(np.int64)
    b[0] = 0
    b[-1] = p
    return np.maximum.accumulate(b)


@jit
def _pair_block(x, radii, min_sep, lo, hi, buf):
    """Pairs (m, j), lo ≤ m < hi, j ≥ m + min_sep, into one block's own force buffer."""
    p = x.shape[0]
    for m in range(p):
        buf[m, 0] = 0.0
        buf[m, 1] = 0.0
        buf[m, 2] = 0.0
    total = 0.0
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
                total += math.log(e)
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
    return total, least


@jit
def _reduce_blocks(bufs, totals, leasts, forces):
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


@jit
def pair_barrier_blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    """Same sums as :func:`pair_barrier` in the fixed block order, one block after another."""
    for b in range(bounds.shape[0] - 1):
        totals[b], leasts[b] = _pair_block(x, radii, min_sep, bounds[b], bounds[b + 1], bufs[b])
    return _reduce_blocks(bufs, totals, leasts, forces)


@numba.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def pair_barrier_parallel(x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    """:func:`pair_barrier_blocked` with the blocks spread over threads: bitwise the same result
    for any thread count (each block sums serially, blocks are reduced in a fixed order)."""
    for b in numba.prange(bounds.shape[0] - 1):
        totals[b], leasts[b] = _pair_block(x, radii, min_sep, bounds[b], bounds[b + 1], bufs[b])
    return _reduce_blocks(bufs, totals, leasts, forces)


@jit
def pair_term(mode, x, radii, min_sep, forces, bounds, bufs, totals, leasts):
    """mode 0: plain serial loop; 1: blocked serial; 2: blocked parallel."""
    if mode == 0:
        return pair_barrier(x, radii, min_sep, forces)
    if mode == 1:
        return pair_barrier_blocked(x, radii, min_sep, forces, bounds, bufs, totals, leasts)
    return pair_barrier_parallel(x, radii, min_sep, forces, bounds, bufs, totals, leasts)


# --------------------------------------------------------------------------- attractive tier


@jit
def goal_offsets(w, w_goal, n_theta, wrap_phi, out):
    """w − w_goal in radians; φ differences optionally taken on the shortest arc."""
    n = w.shape[0]
    for i in range(n):
        d = w[i] - w_goal[i]
        if wrap_phi and i >= n_theta:
            d = (d + math.pi) % (2.0 * math.pi) - math.pi
        out[i] = d


@jit
def gamma_deg2(diff):
    """γ = Σ (w − w_g)² in squared degrees (method §2)."""
    g = 0.0
    for i in range(diff.shape[0]):
        g += diff[i] * diff[i]
    return g * DEG * DEG


@jit
def log_phi_hat(gamma, k, log_beta):
    """log φ̂ = log 1000 + k log γ − log β (eq. 3.12 in log domain)."""
    return LOG1000 + k * math.log(gamma) - log_beta


@jit
def phi_check(log_phat, k):
    """φ̌ = σ_d(σ(φ̂)) = σ^(1/k), computed from log φ̂ without forming φ̂."""
    if log_phat > 0:
        log_sigma = -math.log1p(math.exp(-log_phat))
    else:
        log_sigma = log_phat - math.log1p(math.exp(log_phat))
    return math.exp(log_sigma / k), math.exp(log_sigma)


@jit
def adapt_k(gamma, k, log_beta, gamma_tol):
    """Appendix A as method §2 reads it: while φ̂ ≤ 1 and γ > 1 deg², double k."""
    if gamma > gamma_tol and gamma > 1.0:  # for γ ≤ 1 doubling k lowers φ̂: it would never end
        while log_phi_hat(gamma, k, log_beta) <= 0.0 and k < K_MAX:
            k *= 2.0
    return k


@jit
def log_potential_gradient(diff, gamma, k, angle_grad_S, out):
    """∇ log φ̂ = k ∇γ/γ − ∇ log β (per radian), with ∇γ/γ = 2 Δ / Σ Δ² (unit free)."""
    ss = gamma / (DEG * DEG)
    for i in range(diff.shape[0]):
        out[i] = k * 2.0 * diff[i] / ss - angle_grad_S[i]


# --------------------------------------------------------------------------- step rule


@jit
def _max_abs(a, factor):
    big = 0.0
    for i in range(a.shape[0]):
        v = abs(factor * a[i])
        if v > big:
            big = v
    return big


@jit
def scaled_step(direction, cap, out):
    """Scale direction so that max |out_i| = cap (method §3 default rule). Returns False if zero."""
    big = _max_abs(direction, 1.0)
    if not (big > 0.0) or not math.isfinite(big):
        return False
    s = cap / big
    for i in range(direction.shape[0]):
        out[i] = direction[i] * s
    return True


@jit
def clipped_step(direction, diff, gamma, k, cap, out):
    """Scale ``direction`` by cap / max |attractive part|, then clip each entry to ±cap."""
    big = _max_abs(diff, k * 2.0 / (gamma / (DEG * DEG)))  # the attractive part k ∇γ/γ
    if not (big > 0.0) or not math.isfinite(big):
        return False
    s = cap / big
    for i in range(direction.shape[0]):
        v = direction[i] * s
        if v > cap:
            v = cap
        elif v < -cap:
            v = -cap
        out[i] = v
    return True


@jit
def lever_caps(x, n_theta, cap, reach, out):
    """Per-angle caps cap · min(1, reach / lever): lever = distance from the angle's pivot to the
    farthest corner of the bounding box of the beads it moves (an O(p) upper bound)."""
    p = x.shape[0]
    lo0 = np.inf
    lo1 = np.inf
    lo2 = np.inf
    hi0 = -np.inf
    hi1 = -np.inf
    hi2 = -np.inf
    for s in range(p - 1, 1, -1):
        lo0 = min(lo0, x[s, 0])
        lo1 = min(lo1, x[s, 1])
        lo2 = min(lo2, x[s, 2])
        hi0 = max(hi0, x[s, 0])
        hi1 = max(hi1, x[s, 1])
        hi2 = max(hi2, x[s, 2])
        # pivot bead s−1 for θ_{s−2} and φ_{s−3}
        c0 = x[s - 1, 0]
        c1 = x[s - 1, 1]
        c2 = x[s - 1, 2]
        r = math.sqrt(max(abs(lo0 - c0), abs(hi0 - c0)) ** 2 + max(abs(lo1 - c1), abs(hi1 - c1)) ** 2
                      + max(abs(lo2 - c2), abs(hi2 - c2)) ** 2)
        f = cap * min(1.0, reach / max(r, 1e-12))
        out[s - 2] = f
        if s >= 3:
            out[n_theta + s - 3] = f


@jit
def clamp_theta(w, n_theta, lo, hi):
    for i in range(n_theta):
        if w[i] < lo:
            w[i] = lo
        elif w[i] > hi:
            w[i] = hi


# --------------------------------------------------------------------------- partial information


@jit
def sensed_ranges(x, mu, lo, hi):
    """Robot i senses the robots within mu_i; K_i is every robot whose order lies between the
    lowest and highest it senses (eq. 3.1), returned as [lo_i, hi_i] (0-based, inclusive)."""
    p = x.shape[0]
    for i in range(p):
        a = i
        b = i
        m2 = mu[i] * mu[i]
        for j in range(p):
            d = (x[i, 0] - x[j, 0]) ** 2 + (x[i, 1] - x[j, 1]) ** 2 + (x[i, 2] - x[j, 2]) ** 2
            if d < m2:
                if j < a:
                    a = j
                if j > b:
                    b = j
        lo[i] = a
        hi[i] = b


@jit
def partial_direction(x, diff, n_theta, radii, min_sep, lo, hi, k_rob, gamma_tol, adapt, forces,
                      grad_S, scratch, out):
    """Σ_i c_i ∇ log φ̂_i over every robot's own potential (eqs. 3.11-3.12, partial information).

    Robot i's potential covers the beads lo_i…hi_i: γ_i over the θ and φ among them (θ_t for
    lo_i ≤ t ≤ hi_i − 2, φ_t for lo_i ≤ t ≤ hi_i − 3) and β_i over their pairs; k_rob[i] adapts as
    Appendix A per robot. Each robot's gradient enters with the positive weight c_i = γ_i/(2 k_i)
    (its attraction becomes ∇γ_i/2; the thesis's weights (φ̌_i/k)(1 − σ_i) underflow), so with
    complete information the direction is the single chain's. The repulsive parts add up to one
    pair loop weighted by Σ c_i over the robots whose range holds the pair, and log β_i is a 2-D
    prefix sum: the whole step is O(p²). scratch: three (p, p) arrays (the robots' weights, their
    range sums, the log-excess prefix sums). Returns (total γ in deg², log β over all pairs,
    max k_i).
    """
    cnt, C, Q = scratch
    p = x.shape[0]
    n = diff.shape[0]
    for a in range(p):
        for b in range(p):
            cnt[a, b] = 0.0
            Q[a, b] = 0.0
    total_lb = 0.0
    for m in range(p):
        for j in range(m + min_sep, p):
            r = radii[m] + radii[j]
            e = _pair_excess(x[m, 0], x[m, 1], x[m, 2], x[j, 0], x[j, 1], x[j, 2], r)
            if e > 0.0:
                le = math.log(e)
                Q[m, j] = le
                total_lb += le
    # Q[m, j] = Σ_{m' ≥ m, j' ≤ j} log e_{m'j'}: row prefix, then column suffix
    for m in range(p):
        acc = 0.0
        for j in range(p):
            acc += Q[m, j]
            Q[m, j] = acc
    for j in range(p):
        acc = 0.0
        for m in range(p - 1, -1, -1):
            acc += Q[m, j]
            Q[m, j] = acc
    for t in range(n):
        out[t] = 0.0
    kmax = 0.0
    for i in range(p):
        a = lo[i]
        b = hi[i]
        ss = 0.0
        for t in range(a, b - 1):  # θ_t, t ≤ b − 2
            ss += diff[t] * diff[t]
        for t in range(a, b - 2):  # φ_t, t ≤ b − 3
            ss += diff[n_theta + t] * diff[n_theta + t]
        if ss > 0.0:
            gamma_i = ss * DEG * DEG
            if adapt and gamma_i > gamma_tol and gamma_i > 1.0:
                lb = Q[a, b]
                while LOG1000 + k_rob[i] * math.log(gamma_i) - lb <= 0.0 and k_rob[i] < K_MAX:
                    k_rob[i] *= 2.0
            c_i = ss / (2.0 * k_rob[i])
            cnt[a, b] += c_i
            for t in range(a, b - 1):  # c_i · k_i 2 Δ / ss = Δ
                out[t] += diff[t]
            for t in range(a, b - 2):
                out[n_theta + t] += diff[n_theta + t]
        if k_rob[i] > kmax:
            kmax = k_rob[i]
    # C[m, j] = Σ c_i over robots with lo_i ≤ m and hi_i ≥ j: suffix over hi, prefix over lo
    for l in range(p):
        acc = 0.0
        for j in range(p - 1, -1, -1):
            acc += cnt[l, j]
            cnt[l, j] = acc
    for j in range(p):
        acc = 0.0
        for m in range(p):
            acc += cnt[m, j]
            C[m, j] = acc
    for m in range(p):
        forces[m, 0] = 0.0
        forces[m, 1] = 0.0
        forces[m, 2] = 0.0
    for m in range(p):
        for j in range(m + min_sep, p):
            w = C[m, j]
            if w <= 0.0:
                continue
            d0 = x[m, 0] - x[j, 0]
            d1 = x[m, 1] - x[j, 1]
            d2 = x[m, 2] - x[j, 2]
            r = radii[m] + radii[j]
            e = d0 * d0 + d1 * d1 + d2 * d2 - r * r
            if e > 0.0:
                c = w * 2.0 / e
                forces[m, 0] += c * d0
                forces[m, 1] += c * d1
                forces[m, 2] += c * d2
                forces[j, 0] -= c * d0
                forces[j, 1] -= c * d1
                forces[j, 2] -= c * d2
    angle_gradient(x, forces, n_theta, grad_S)
    for t in range(n):
        out[t] -= grad_S[t]
    return gamma_deg2(diff), total_lb, kmax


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
