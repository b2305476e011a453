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
from ._kinematics import _cross, nerf
from ._records import (CONVERGED, ESCAPE_AUTO, ESCAPE_FLIP, ESCAPE_K,  # noqa: F401 (re-export)
                       ESCAPE_NONE, ESCAPE_RANDOM_WALK, K_RELAX_AFTER, MAX_STEPS, NUMERICAL,
                       STALLED, STUCK)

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
                      grad_S, cnt, C, Q, out):
    """Σ_i c_i ∇ log φ̂_i over every robot's own potential (eqs. 3.11-3.12, partial information).

    Robot i's potential covers the beads lo_i…hi_i: γ_i over the θ and φ among them (θ_t for
    lo_i ≤ t ≤ hi_i − 2, φ_t for lo_i ≤ t ≤ hi_i − 3) and β_i over their pairs; k_rob[i] adapts as
    Appendix A per robot. Each robot's gradient enters with the positive weight c_i = γ_i/(2 k_i)
    (its attraction becomes ∇γ_i/2; the thesis's weights (φ̌_i/k)(1 − σ_i) underflow), so with
    complete information the direction is the single chain's. The repulsive parts add up to one
    pair loop weighted by Σ c_i over the robots whose range holds the pair, and log β_i is a 2-D
    prefix sum: the whole step is O(p²). Returns (total γ in deg², log β over all pairs, max k_i).
    """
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


# --------------------------------------------------------------------------- free bodies (Ch. 2)


@jit
def _pair_excess(b0, b1, b2, c0, c1, c2, r):
    d0 = b0 - c0
    d1 = b1 - c1
    d2 = b2 - c2
    return d0 * d0 + d1 * d1 + d2 * d2 - r * r


@jit
def _free_overlaps(b, radii, rho0, min_gap):
    """Smallest pair excess δ² − ρ² and smallest boundary excess (ρ0 − ρ)² − |b|²."""
    p = b.shape[0]
    least = np.inf
    least0 = np.inf
    for m in range(p):
        e0 = (rho0 - radii[m]) ** 2 - (b[m, 0] ** 2 + b[m, 1] ** 2 + b[m, 2] ** 2)
        if e0 < least0:
            least0 = e0
        for j in range(m + 1, p):
            e = _pair_excess(b[m, 0], b[m, 1], b[m, 2], b[j, 0], b[j, 1], b[j, 2], radii[m] + radii[j])
            if e < least:
                least = e
    min_gap[0] = least
    min_gap[1] = least0
    return least > 0.0 and least0 > 0.0


@jit
def _gaps(b, radii, rho0):
    """Smallest surface gap δ − ρ_mj between robots and smallest gap to the boundary."""
    p = b.shape[0]
    g = np.inf
    g0 = np.inf
    for m in range(p):
        r0 = rho0 - radii[m] - math.sqrt(b[m, 0] ** 2 + b[m, 1] ** 2 + b[m, 2] ** 2)
        if r0 < g0:
            g0 = r0
        for j in range(m + 1, p):
            d = math.sqrt((b[m, 0] - b[j, 0]) ** 2 + (b[m, 1] - b[j, 1]) ** 2 + (b[m, 2] - b[j, 2]) ** 2)
            if d - radii[m] - radii[j] < g:
                g = d - radii[m] - radii[j]
    return g, g0


@jit
def free_directions(b, seen, goals, radii, rho0, mu, n_exp, tol2, adapt, out, gammas, exact,
                    own_gamma=False):
    """Each robot's descent direction −∇_{b_i} log φ̂_i (eqs. 2.5-2.6), semi-cooperative.

    b : true positions (p, 3); seen : positions as read (noisy, p × 3; own position exact);
    robot i senses j when |b_i − seen_j| < mu_i. γ_i sums |b − g|² over i and what it senses;
    β_i multiplies (δ² − ρ²) over the pairs among them and the boundary terms of each. n_exp (p,)
    is doubled while φ̂_i ≤ 1 and γ_i > tol2 when ``adapt``. With ``own_gamma`` γ_i is robot
    i's own |b_i − g_i|² only (not semi-cooperative). Returns the total γ.
    """
    p = b.shape[0]
    sense = np.zeros(p, dtype=np.bool_)
    shared = np.zeros(2)  # [known, log β] for robots that see everyone exactly
    total = 0.0
    for i in range(p):
        gi = (b[i, 0] - goals[i, 0]) ** 2 + (b[i, 1] - goals[i, 1]) ** 2 + (b[i, 2] - goals[i, 2]) ** 2
        total += gi
        gamma = gi
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        count = 0
        for j in range(p):
            sense[j] = False
            if j == i:
                continue
            d0 = b[i, 0] - seen[j, 0]
            d1 = b[i, 1] - seen[j, 1]
            d2 = b[i, 2] - seen[j, 2]
            dd = d0 * d0 + d1 * d1 + d2 * d2
            if dd < mu[i] * mu[i]:
                sense[j] = True
                count += 1
                if not own_gamma:
                    gamma += (seen[j, 0] - goals[j, 0]) ** 2 + (seen[j, 1] - goals[j, 1]) ** 2 + (seen[j, 2] - goals[j, 2]) ** 2
                r = radii[i] + radii[j]
                e = dd - r * r
                if e > 1e-12:
                    c = 2.0 / e
                    f0 += c * d0
                    f1 += c * d1
                    f2 += c * d2
        e0 = (rho0 - radii[i]) ** 2 - (b[i, 0] ** 2 + b[i, 1] ** 2 + b[i, 2] ** 2)
        if e0 > 1e-12:
            c0 = 2.0 / e0
            f0 -= c0 * b[i, 0]
            f1 -= c0 * b[i, 1]
            f2 -= c0 * b[i, 2]
        if adapt and gamma > tol2 and count == p - 1 and shared[0] == 1.0:
            lb = shared[1]  # complete, exact information: every robot's β is the same
            if gamma > 1.0:
                while n_exp[i] * math.log(gamma) - lb <= 0.0 and n_exp[i] < K_MAX:
                    n_exp[i] *= 2.0
        elif adapt and gamma > tol2:
            # log β_i over the robots i sees (and i), pairs among them and their boundary terms
            lb = 0.0
            if e0 > 1e-300:
                lb += math.log(e0)
            for m in range(p):
                if not sense[m]:
                    continue
                e_m = (rho0 - radii[m]) ** 2 - (seen[m, 0] ** 2 + seen[m, 1] ** 2 + seen[m, 2] ** 2)
                lb += math.log(max(e_m, 1e-300))
                e_im = _pair_excess(b[i, 0], b[i, 1], b[i, 2], seen[m, 0], seen[m, 1], seen[m, 2], radii[i] + radii[m])
                lb += math.log(max(e_im, 1e-300))
                for j in range(m + 1, p):
                    if sense[j]:
                        e = _pair_excess(seen[m, 0], seen[m, 1], seen[m, 2], seen[j, 0], seen[j, 1], seen[j, 2], radii[m] + radii[j])
                        lb += math.log(max(e, 1e-300))
            if count == p - 1 and exact:
                shared[0] = 1.0
                shared[1] = lb
            if gamma > 1.0:  # as for the chain: doubling only raises φ̂ while log γ > 0
                while n_exp[i] * math.log(gamma) - lb <= 0.0 and n_exp[i] < K_MAX:
                    n_exp[i] *= 2.0
        gammas[i] = gamma
        a = n_exp[i] * 2.0 / max(gamma, 1e-300)
        out[i, 0] = -(a * (b[i, 0] - goals[i, 0]) - f0)
        out[i, 1] = -(a * (b[i, 1] - goals[i, 1]) - f1)
        out[i, 2] = -(a * (b[i, 2] - goals[i, 2]) - f2)
    return total


@jit
def _fixed_step(direction, dt, cap, out):
    """out = dt · direction, scaled down so that no coordinate changes by more than cap."""
    big = 0.0
    for c in range(direction.shape[0]):
        out[c] = dt * direction[c]
        big = max(big, abs(out[c]))
    if not (big > 0.0) or not math.isfinite(big):
        for c in range(direction.shape[0]):
            out[c] = 0.0
        return False
    if big > cap:
        for c in range(direction.shape[0]):
            out[c] *= cap / big
    return True


# free-robot options, one float array (integrate.FreeRule builds it)
FREE_STEP_CAP, FREE_NEAR_GOAL, FREE_TOL, FREE_MAX_HALVINGS, FREE_ADAPT, FREE_NOISE_OWN, \
    FREE_OWN_GAMMA, FREE_FIXED_DT = range(8)
FREE_N_OPTS = 8


@jit
def run_free(b0, goals, radii, rho0, mu, noise_std, guard, n0, opts, max_steps, frame_stride,
             seed, series, frames, frame_steps, path_len):
    """Independent robots (Ch. 2): every robot moves by −∇ log φ̂_i, all at once.

    The step is the protein integrator's rule applied to each robot (scaled_step: its largest
    coordinate change = min(step_cap, near_goal·√γ_i)); with ``guard`` an overlapping step (pair or boundary) is halved
    until none overlaps. Readings of the others' positions carry Gaussian noise of std noise_std
    (eq. 2.9), drawn each step from the run's seed; with opts[FREE_NOISE_OWN] a robot's reading
    of its own position is noisy too (it acts on what it reads). opts[FREE_FIXED_DT] > 0: the
    step is dt·d (first-order dynamics with a fixed time step), its largest coordinate change
    still capped as above. series (max_steps+1, 6): γ, smallest pair gap,
    smallest boundary gap, largest distance to goal, collisions so far, mean n. A collision is a
    pair or robot-boundary overlap that starts at a step. Returns (status, steps, frames, collisions).
    """
    np.random.seed(seed)
    step_cap = opts[FREE_STEP_CAP]
    near_goal = opts[FREE_NEAR_GOAL]
    tol = opts[FREE_TOL]
    max_halvings = int(opts[FREE_MAX_HALVINGS])
    adapt = opts[FREE_ADAPT] != 0.0
    noise_own = opts[FREE_NOISE_OWN] != 0.0
    own_gamma = opts[FREE_OWN_GAMMA] != 0.0
    dt = opts[FREE_FIXED_DT]
    p = b0.shape[0]
    b = b0.copy()
    seen = b0.copy()
    trial = np.empty_like(b)
    d = np.empty_like(b)
    step = np.empty(3 * p)
    gap = np.empty(2)
    n_exp = n0.copy()
    gam_i = np.empty(p)
    tol2 = tol * tol
    over = np.zeros((p, p), dtype=np.bool_)
    over0 = np.zeros(p, dtype=np.bool_)
    collisions = 0
    n_frames = 0
    s = 0
    status = MAX_STEPS
    while True:
        g, g0 = _gaps(b, radii, rho0)
        far = 0.0
        for i in range(p):
            r = math.sqrt((b[i, 0] - goals[i, 0]) ** 2 + (b[i, 1] - goals[i, 1]) ** 2 + (b[i, 2] - goals[i, 2]) ** 2)
            if r > far:
                far = r
        for i in range(p):
            for c in range(3):
                seen[i, c] = b[i, c] + (noise_std * np.random.standard_normal() if noise_std > 0 else 0.0)
        # every robot reads the same positions when its own reading is noisy too, so with
        # complete information one β serves all (as without noise)
        gamma = free_directions(seen if noise_own else b, seen, goals, radii, rho0, mu, n_exp,
                                tol2, adapt, d, gam_i, noise_std == 0.0 or noise_own, own_gamma)
        series[s, 0] = gamma
        series[s, 1] = g
        series[s, 2] = g0
        series[s, 3] = far
        series[s, 4] = collisions
        series[s, 5] = np.mean(n_exp)
        if s % frame_stride == 0:
            frames[n_frames] = b
            frame_steps[n_frames] = s
            n_frames += 1
        if not math.isfinite(gamma):
            status = NUMERICAL
            break
        if far < tol:
            status = CONVERGED
            break
        if s >= max_steps:
            break
        # each robot is its own player with a bounded actuator: the protein step rule per robot,
        # its cap min(step_cap, near_goal·√γ_i) from the γ of what it senses
        moving = False
        for i in range(p):
            cap = min(step_cap, near_goal * math.sqrt(gam_i[i]))
            if dt > 0.0:
                moving = _fixed_step(d[i], dt, cap, step[3 * i : 3 * i + 3]) or moving
            elif scaled_step(d[i], cap, step[3 * i : 3 * i + 3]):
                moving = True
            else:
                step[3 * i] = 0.0
                step[3 * i + 1] = 0.0
                step[3 * i + 2] = 0.0
        if not moving:
            status = STUCK
            break
        ok = False
        for h in range(max_halvings + 1):
            for i in range(p):
                for c in range(3):
                    trial[i, c] = b[i, c] + step[3 * i + c]
            if not guard or _free_overlaps(trial, radii, rho0, gap):
                ok = True
                break
            for q in range(3 * p):
                step[q] *= 0.5
        if not ok:
            status = STUCK
            break
        for i in range(p):
            path_len[i] += math.sqrt(step[3 * i] ** 2 + step[3 * i + 1] ** 2 + step[3 * i + 2] ** 2)
        b[:, :] = trial
        # collisions that start at this step
        for m in range(p):
            e0 = (rho0 - radii[m]) ** 2 - (b[m, 0] ** 2 + b[m, 1] ** 2 + b[m, 2] ** 2)
            now = e0 <= 0.0
            if now and not over0[m]:
                collisions += 1
            over0[m] = now
            for j in range(m + 1, p):
                now = _pair_excess(b[m, 0], b[m, 1], b[m, 2], b[j, 0], b[j, 1], b[j, 2], radii[m] + radii[j]) <= 0.0
                if now and not over[m, j]:
                    collisions += 1
                over[m, j] = now
        s += 1
    if n_frames == 0 or frame_steps[n_frames - 1] != s:
        frames[n_frames] = b
        frame_steps[n_frames] = s
        n_frames += 1
    return status, s, n_frames, collisions
