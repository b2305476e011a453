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
from ._motion import (MAX_SUBSTEPS, cap_bead_move, lever_norms, superposed_max_move,
                      swept_clearance)

DEG = 180.0 / math.pi
K_MAX = 2.0**60  # ceiling of the adaptive exponent
LOG1000 = math.log(1000.0)

# status codes shared by the drivers (mirrored in integrate.STATUS)
CONVERGED = 0
MAX_STEPS = 1
STUCK = 2
STALLED = 3
NUMERICAL = 4

# escape strategies
ESCAPE_NONE = 0
ESCAPE_RANDOM_WALK = 1
ESCAPE_FLIP = 2
ESCAPE_AUTO = 3  # flip first; after rolled-back attempts, a random walk, then k
ESCAPE_K = 4  # double k at a stall: attraction must outweigh the repulsive terms (Appendix A)
K_RELAX_AFTER = 2  # under ESCAPE_K, a step that needed more halvings than this halves k


# --------------------------------------------------------------------------- geometry


@jit
def place(local, rot, origin, out):
    """World coordinates out = local @ rot.T + origin (eq. 3.7)."""
    p = local.shape[0]
    for i in range(p):
        for r in range(3):
            out[i, r] = (
                rot[r, 0] * local[i, 0] + rot[r, 1] * local[i, 1] + rot[r, 2] * local[i, 2]
            ) + origin[r]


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


# --------------------------------------------------------------------------- chain driver


@jit
def _chain_state(w, lengths, radii, min_sep, n_theta, local, forces, pw):
    n_phi = w.shape[0] - n_theta
    nerf(lengths, w[:n_theta], w[n_theta : n_theta + n_phi], local)
    mode, bounds, bufs, totals, leasts = pw
    return pair_term(mode, local, radii, min_sep, forces, bounds, bufs, totals, leasts)


@jit
def _track_contacts(x, ci, cj, cutoff2, step, first_step):
    formed = 0
    for c in range(ci.shape[0]):
        a = ci[c]
        b = cj[c]
        d0 = x[a, 0] - x[b, 0]
        d1 = x[a, 1] - x[b, 1]
        d2 = x[a, 2] - x[b, 2]
        if d0 * d0 + d1 * d1 + d2 * d2 < cutoff2:
            formed += 1
            if first_step[c] < 0:
                first_step[c] = step
    if ci.shape[0] == 0:
        return 0.0
    return formed / ci.shape[0]


@jit
def _pick_flips(diff, grad_S, n_theta, n_flip, out_idx):
    """Choose the φ most blocked by the repulsive tier: attraction and repulsion opposed."""
    n = diff.shape[0]
    score = np.full(n, np.inf)
    for i in range(n_theta, n):
        # attraction wants −diff; the repulsive tier pushes along +grad_S
        a = -diff[i]
        r = grad_S[i]
        if a * r < 0.0:
            score[i] = a * r / (abs(a) + 1e-12)
    order = np.argsort(score)
    m = 0
    for q in range(n):
        i = order[q]
        if m >= n_flip or not math.isfinite(score[i]):
            break
        out_idx[m] = i
        m += 1
    return m


PROGRESS = 0
CRAWL = 1
STALL = 2


@jit
def _restore(w, goal, first_step, pose, s_w, s_goal, s_first, s_pose, n_theta, wrap_phi, diff):
    """Roll the state back to the snapshot taken at a stall; returns γ there (deg²)."""
    w[:] = s_w
    goal[:] = s_goal
    first_step[:] = s_first
    pose[:] = s_pose
    goal_offsets(w, goal, n_theta, wrap_phi, diff)
    return gamma_deg2(diff)


@jit
def _stall_verdict(series, best_g, s, window, fraction, bead_cap):
    """Why γ did or did not fall over the last ``window`` steps (series rows s − window … s).

    PROGRESS: γ fell by at least ``fraction``. CRAWL: it did not, but most of those steps were
    limited (the collision guard halved them, or they moved a bead by the full bead cap) and the
    lowest γ so far still crept down (by ≥ fraction/20): the chain is being steered past an
    obstacle, or travels as fast as the cap allows. STALL: γ flat with free steps (a minimum or a
    cycle).
    """
    then = max(s - window, 0)
    if series[s, 0] <= (1.0 - fraction) * series[then, 0]:
        return PROGRESS
    if best_g[s] < (1.0 - 0.05 * fraction) * best_g[then] and \
            _limited_share(series, s, window, bead_cap) > 0.5:
        return CRAWL
    return STALL


@jit
def _limited_share(series, s, window, bead_cap):
    """Share of the last ``window`` steps that the guard halved or the bead cap held back."""
    n = 0
    for q in range(max(s - window + 1, 1), s + 1):
        if series[q, 6] > 0.0 or (bead_cap > 0.0 and series[q, 7] >= 0.9 * bead_cap):
            n += 1
    return n / window


@jit
def run_chain(
    w0, w_goal, lengths, radii, n_theta, min_sep, wrap_phi,
    rule, step_cap, near_goal, dt, gamma_tol, max_steps, max_halvings, reach,
    contact_i, contact_j, cutoff,
    pose0, pose_goal, pose_rate,
    frame_stride,
    stall_window, stall_fraction, escape, max_escapes, walk_steps, walk_sigma, n_flip, seed,
    series, frames, frame_steps, frame_pose, first_step, esc_rec,
    pair_mode, bounds, partial, mu, noise_std, k_rob, angle_path, counts, motion,
):
    """The whole run of a chain on the torsion APF (eqs. 3.11-3.13), all steps in one call.

    rule 0: method §3 normalised step, max |Δw_i| = min(step_cap, near_goal·√γ °);
    rule 1: literal first order, Δw = −dt ∇φ̌ (radians).
    Every accepted step keeps all pairs with j − m ≥ min_sep apart (δ > ρ_m + ρ_j): a trial step
    that overlaps is halved, at most max_halvings times, then the run stops as STUCK.

    series (max_steps+1, 7): γ [deg²], log β, log φ̂, φ̌, k, Q, halvings — row s is the state after
    s accepted steps. frames (F, n) angles every frame_stride steps and at the end.
    esc_rec (max_escapes, 6): stall step, strategy, γ at stall, γ at next stall/end, accepted,
    steps spent.
    motion (5 + a,): bead cap (Å; ≤ 0: off), sub-step length (Å), lever power, the margin (Å) the
    caller added to every radius for the barrier (the swept guarantee is for radii − margin), and
    crawl windows: a window in which γ fell too little but the guard halved most steps while the
    lowest γ still crept down is a collision-limited crawl, not a stall, this many times in a row
    before it counts; then auto's strategies, in the order tried at one stall.
    After an escape is rolled back the plain descent goes on for a window before the next one. With a bead cap every
    step (descent, walk) is shrunk until no bead moves more than the cap after superposition and
    is accepted only if the whole straight torsion-space motion is certified free of overlap
    (``_motion.swept_clearance``); the descent direction's angle i is divided by its lever norm
    to the given power. series columns 7, 8: the step's largest bead move (Å) and its certified
    swept clearance (Å, NaN without a bead cap), in the row of the state the step reached.
    Returns (status, steps, n_frames, n_escapes, work_steps, final γ).
    """
    np.random.seed(seed)
    n = w0.shape[0]
    p = lengths.shape[0] + 1
    nb = bounds.shape[0] - 1
    pw = (pair_mode, bounds, np.zeros((nb if pair_mode > 0 else 0, p, 3)), np.zeros(nb), np.zeros(nb))
    # partial information and noisy readings (robot chains, Ch. 3)
    q = p if (partial or noise_std > 0.0) else 0
    lo = np.empty(p, dtype=np.int64)
    hi = np.empty(p, dtype=np.int64)
    cnt = np.zeros((q, q))
    Cw = np.zeros((q, q))
    Qs = np.zeros((q, q))
    read_w = np.empty(n)
    read_x = np.empty((p, 3))
    read_f = np.empty((p, 3))
    read_d = np.empty(n)
    over = np.zeros((q, q), dtype=np.bool_)
    guard = noise_std == 0.0  # noisy robots act on their readings and may collide (counted)
    deg = math.pi / 180.0
    cutoff2 = cutoff * cutoff
    w = w0.copy()
    goal = w_goal.copy()
    trial = np.empty(n)
    diff = np.empty(n)
    grad_S = np.empty(n)
    grad = np.empty(n)
    step = np.empty(n)
    local = np.empty((p, 3))
    forces = np.empty((p, 3))
    t_local = np.empty((p, 3))
    t_forces = np.empty((p, 3))
    pose = pose0.copy()
    flips = np.empty(max(n_flip, 1), dtype=np.int64)
    walk_dir = np.zeros(n)
    caps = np.empty(n)
    # continuous motion: bead cap, swept guard, lever-weighted direction
    bead_cap = motion[0]
    cont = bead_cap > 0.0 and guard
    sub_len = motion[1]
    lever_power = motion[2]
    margin = motion[3]  # Å added to every radius by the caller, kept out of the guarantee
    levers = np.empty(n)
    dwt = np.empty(n)
    n_close = min(p * (p - 1) // 2, 48 * p) if cont else 1
    n_sub_max = MAX_SUBSTEPS + 1 if cont else 1
    mwork = (np.empty(n), np.empty((n_sub_max, p, 3)), np.empty(MAX_SUBSTEPS),
             np.empty((n_close, 2), dtype=np.int64), np.empty(n_close))
    move = 0.0
    clearance = np.nan
    crawl_windows = int(motion[4])
    n_auto = motion.shape[0] - 5  # auto's strategies, in the order tried at one stall
    crawl_left = crawl_windows
    best_g = np.empty(series.shape[0])  # lowest γ on the path up to each step
    blocked = False  # the guard found no step: handled as a stall

    # snapshot for escapes that are rolled back
    s_w = w.copy()
    s_goal = goal.copy()
    s_first = first_step.copy()
    s_pose = pose.copy()
    s_k = 1.0
    s_step = 0
    s_frames = 0
    s_gamma = np.inf

    S, least = _chain_state(w, lengths, radii, min_sep, n_theta, local, forces, pw)
    if not least > 0.0:  # the start itself overlaps: record it and stop
        goal_offsets(w, goal, n_theta, wrap_phi, diff)
        series[0, 0] = gamma_deg2(diff)
        series[0, 5] = _track_contacts(local, contact_i, contact_j, cutoff2, 0, first_step)
        series[0, 4] = 1.0
        series[0, 6] = 0.0
        frames[0, :] = w
        frame_steps[0] = 0
        frame_pose[0, :] = pose
        return STUCK, 0, 1, 0, 0, series[0, 0]
    k = 1.0
    s = 0
    n_frames = 0
    n_esc = 0
    work = 0
    window_start = 0
    walk_left = 0
    pending = -1  # index of the escape awaiting its verdict
    tries_here = 0  # attempts made from the current stall
    status = MAX_STEPS
    halvings = 0
    while True:
        goal_offsets(w, goal, n_theta, wrap_phi, diff)
        gamma = gamma_deg2(diff)
        if not (math.isfinite(gamma) and math.isfinite(S)):
            status = NUMERICAL
            break
        if walk_left == 0 and not (partial or noise_std > 0.0):
            k = adapt_k(gamma, k, S, gamma_tol)
        lph = log_phi_hat(gamma, k, S)
        pc, sig = phi_check(lph, k)
        q = _track_contacts(local, contact_i, contact_j, cutoff2, s, first_step)
        series[s, 0] = gamma
        series[s, 1] = S
        series[s, 2] = lph
        series[s, 3] = pc
        series[s, 4] = k
        series[s, 5] = q
        series[s, 6] = halvings
        best_g[s] = gamma if s == 0 else min(gamma, best_g[s - 1])
        if s % frame_stride == 0 and (n_frames == 0 or frame_steps[n_frames - 1] != s):
            frames[n_frames, :] = w
            frame_steps[n_frames] = s
            frame_pose[n_frames, :] = pose
            n_frames += 1
        if gamma < gamma_tol:
            status = CONVERGED
            break
        if s >= max_steps:
            status = MAX_STEPS
            break
        # ---- stall detection and escapes
        if walk_left == 0 and (blocked or s - window_start >= stall_window):
            verdict = STALL if blocked else _stall_verdict(series, best_g, s, stall_window,
                                                                stall_fraction, bead_cap if cont else 0.0)
            crawling = verdict == CRAWL and crawl_left > 0
            if crawling:
                # collision-limited crawl, not a minimum: the guard is steering the chain past
                # an obstacle; give the plain descent more windows before calling it a stall
                crawl_left -= 1
                window_start = s
            elif verdict == PROGRESS:
                crawl_left = crawl_windows
            flat = verdict != PROGRESS and not crawling
            blocked = False
            if flat:
                if pending >= 0:
                    esc_rec[pending, 3] = gamma
                    esc_rec[pending, 5] = work - esc_rec[pending, 5]
                    if gamma < s_gamma:
                        esc_rec[pending, 4] = 1.0
                        tries_here = 0
                    else:  # roll back to the stall this escape started from
                        esc_rec[pending, 4] = 0.0
                        gamma = _restore(w, goal, first_step, pose, s_w, s_goal, s_first, s_pose,
                                         n_theta, wrap_phi, diff)
                        k = s_k
                        s = s_step
                        n_frames = s_frames
                        S, least = _chain_state(w, lengths, radii, min_sep, n_theta, local, forces, pw)
                        pending = -1
                        if n_esc < max_escapes:
                            # let the plain descent go on from the stall for a window first
                            window_start = s
                            crawl_left = crawl_windows
                            continue
                    pending = -1
                if escape == ESCAPE_NONE or n_esc >= max_escapes:
                    status = STALLED
                    break
                # take a snapshot at this stall, then start the escape
                s_w[:] = w
                s_goal[:] = goal
                s_first[:] = first_step
                s_pose[:] = pose
                s_k = k
                s_step = s
                s_frames = n_frames
                s_gamma = gamma
                strategy = escape
                if escape == ESCAPE_AUTO:  # what has not yet failed at this stall
                    strategy = int(motion[5 + tries_here % n_auto])
                tries_here += 1
                esc_rec[n_esc, 0] = s
                esc_rec[n_esc, 1] = strategy
                esc_rec[n_esc, 2] = gamma
                esc_rec[n_esc, 3] = np.nan
                esc_rec[n_esc, 4] = 0.0
                esc_rec[n_esc, 5] = work
                pending = n_esc
                n_esc += 1
                if strategy == ESCAPE_K:
                    k = min(k * 2.0 ** tries_here, K_MAX)  # a retry from the same stall doubles once more
                elif strategy == ESCAPE_RANDOM_WALK:
                    # one random direction, walked in guarded steps of at most walk_sigma
                    for i in range(n):
                        walk_dir[i] = np.random.standard_normal()
                    walk_left = walk_steps
                else:
                    # turn the most blocked φ the other way round the circle (goal ± 2π)
                    angle_gradient(local, forces, n_theta, grad_S)
                    m = _pick_flips(diff, grad_S, n_theta, n_flip, flips)
                    for q2 in range(m):
                        i = flips[q2]
                        if np.random.random() < 0.5 or q2 == 0:
                            if diff[i] > 0:
                                goal[i] += 2.0 * math.pi
                            else:
                                goal[i] -= 2.0 * math.pi
                window_start = s
                continue
        # ---- direction
        if walk_left > 0:
            for i in range(n):
                grad[i] = -walk_dir[i]
            cap = walk_sigma
        elif partial or noise_std > 0.0:
            # the robots read the angles (eq. 3.15: with Gaussian noise) and act on the reading
            for i in range(n):
                read_w[i] = w[i] + (noise_std * np.random.standard_normal() if noise_std > 0.0 else 0.0)
            clamp_theta(read_w, n_theta, 1e-4, math.pi - 1e-4)
            nerf(lengths, read_w[:n_theta], read_w[n_theta:], read_x)
            goal_offsets(read_w, goal, n_theta, wrap_phi, read_d)
            if partial:
                sensed_ranges(read_x, mu, lo, hi)
            else:
                for i in range(p):
                    lo[i] = 0
                    hi[i] = p - 1
            _, _, k = partial_direction(read_x, read_d, n_theta, radii, min_sep, lo, hi, k_rob,
                                        gamma_tol, True, read_f, grad_S, cnt, Cw, Qs, grad)
            cap = min(step_cap, near_goal * math.sqrt(gamma) * deg)
        else:
            angle_gradient(local, forces, n_theta, grad_S)
            log_potential_gradient(diff, gamma, k, grad_S, grad)
            if lever_power > 0.0:
                lever_norms(local, n_theta, levers)
                for i in range(n):
                    grad[i] /= max(levers[i], 1.0) ** lever_power
            # never further than the largest remaining difference: on long chains √γ is spread
            # over thousands of angles, and a 0.2·√γ° step would overshoot every one of them
            cap = min(step_cap, near_goal * math.sqrt(gamma) * deg, _max_abs(diff, 1.0))
        if rule == 3 and walk_left == 0:
            # lever: as clipped, but every angle's cap shrinks with the lever arm it swings
            ok = clipped_step(grad, diff, gamma, k, cap, step)
            if not ok:
                status = STUCK
                break
            lever_caps(local, n_theta, cap, reach, caps)
            for i in range(n):
                v = step[i]
                if v > caps[i]:
                    v = caps[i]
                elif v < -caps[i]:
                    v = -caps[i]
                step[i] = -v
        elif rule == 2 and walk_left == 0:
            # clipped: scale so the attractive part moves its largest angle by cap, then clip
            # every angle to ±cap; each component keeps its sign, so it is a descent direction
            ok = clipped_step(grad, diff, gamma, k, cap, step)
            if not ok:
                status = STUCK
                break
            for i in range(n):
                step[i] = -step[i]
        elif rule == 0 or walk_left > 0:
            ok = scaled_step(grad, cap, step)
            if not ok:
                status = STUCK
                break
            for i in range(n):
                step[i] = -step[i]
        else:
            factor = dt * (pc / k) * (1.0 - sig)
            for i in range(n):
                step[i] = -factor * grad[i]
        # ---- bead cap: no bead moves more than bead_cap (superposed)
        if cont:
            move = cap_bead_move(w, step, lengths, n_theta, local, bead_cap, dwt, t_local)
        # ---- collision guard: halve until no pair overlaps (along the whole motion if cont)
        accepted = False
        halvings = 0
        for h in range(max_halvings + 1):
            for i in range(n):
                trial[i] = w[i] + step[i]
            clamp_theta(trial, n_theta, 1e-4, math.pi - 1e-4)
            S_t, least = _chain_state(trial, lengths, radii, min_sep, n_theta, t_local, t_forces, pw)
            if cont and least > 0.0:
                for i in range(n):
                    dwt[i] = trial[i] - w[i]
                if h > 0:  # halved: the move shrank (the cap's measure holds for h = 0)
                    move = superposed_max_move(t_local, local)
                clearance, _, _ = swept_clearance(w, dwt, lengths, n_theta, local, t_local, radii,
                                                  min_sep, sub_len, 2.0 * margin, move, mwork)
                if not clearance > 0.0:
                    least = -1.0
            if least > 0.0 or not guard:
                accepted = True
                break
            halvings += 1
            for i in range(n):
                step[i] *= 0.5
        if not accepted:
            if walk_left > 0:  # blocked: turn to a new random direction
                for i in range(n):
                    walk_dir[i] = np.random.standard_normal()
                walk_left -= 1
                work += 1
                if walk_left == 0:
                    window_start = s
                continue
            if escape != ESCAPE_NONE and (n_esc < max_escapes or pending >= 0):
                blocked = True  # no step can be taken: a stall like any other (escape or roll back)
                continue
            status = STUCK
            break
        if escape == ESCAPE_K and halvings > K_RELAX_AFTER:
            k *= 0.5  # collision-limited: let the repulsive tier steer again (adapt_k keeps φ̂ > 1)
        for i in range(n):
            angle_path[i] += abs(trial[i] - w[i])
        if not cont:
            move = superposed_max_move(t_local, local)
        w[:] = trial
        local[:, :] = t_local
        if not guard:
            counts[0] += count_new_overlaps(local, radii, min_sep, over)
        forces[:, :] = t_forces
        S = S_t
        for r in range(6):
            pose[r] -= pose_rate * 2.0 * (pose[r] - pose_goal[r])  # eq. 3.13, plain descent
        s += 1
        work += 1
        series[s, 7] = move
        series[s, 8] = clearance if cont else np.nan
        if walk_left > 0:
            walk_left -= 1
            if walk_left == 0:
                window_start = s
    if pending >= 0:
        esc_rec[pending, 3] = gamma
        esc_rec[pending, 5] = work - esc_rec[pending, 5]
        esc_rec[pending, 4] = 1.0 if (status == CONVERGED or gamma < s_gamma) else 0.0
        if esc_rec[pending, 4] == 0.0:
            # the budget ran out inside an attempt that had not beaten its stall: the path ends at
            # the stall (the best state it knows), not half-way through the attempt
            gamma = _restore(w, goal, first_step, pose, s_w, s_goal, s_first, s_pose,
                             n_theta, wrap_phi, diff)
            s = s_step
            n_frames = s_frames
    if n_frames == 0 or frame_steps[n_frames - 1] != s:
        frames[n_frames, :] = w
        frame_steps[n_frames] = s
        frame_pose[n_frames, :] = pose
        n_frames += 1
    # rows past s belong to rolled-back attempts: they are not part of the path
    return status, s, n_frames, n_esc, work, gamma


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
