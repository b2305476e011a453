"""Continuous-motion kernels (private): the bead-move cap, the swept collision guard, levers.

A step takes the chain along the straight torsion-space segment w → w + Δw. These kernels

* measure the largest bead move of a step after least-squares superposition (Kabsch), and shrink
  the step until it is at most the cap (``cap_bead_move``);
* certify that no pair comes closer than ρ_m + ρ_j anywhere along the segment, not only at its
  end (``swept_clearance``): the segment is taken whole, or, when that does not certify it,
  cut into sub-steps on which no bead moves more than ``sub_len`` (superposed), and for a pair whose distances at two consecutive sub-points are
  δ_a, δ_b while no bead moves more than ε between them, the distance in between is at least
  (δ_a + δ_b)/2 − ε (each bead's path from either end is at most ε long: add the two triangle
  inequalities). Pairs far enough apart at the start that even 2·(largest move) + ε cannot close
  their gap are certified without sub-steps, so only a short list of near pairs is walked;
* weigh each angle by the lever it swings (``lever_norms``), for a direction whose bead moves
  are even along the chain.

Lengths Å, angles radians.
"""

import math
from collections import namedtuple

import numpy as np

from ._jit import copy2, inner, jit
from ._kinematics import _cross, nerf
from ._records import THETA_MARGIN

# the chain a swept certificate moves: bond lengths (p − 1,), the number of θ in w, the beads'
# radii (p,), the smallest sequence separation j − m of a pair it checks
Sweep = namedtuple("Sweep", "lengths n_theta radii min_sep")

MAX_SUBSTEPS = 64
# a step certified whole takes each bead's path as at most (1 + WHOLE_ARC) × its superposed chord:
# an arc of a rotation by α is (α/2)/sin(α/2) times its chord, 1.02 at α = 0.69 rad, so the
# allowance covers any bead turned less than that within one step (a 1 Å move at 1.45 Å from its
# axis); a sub-step's chord is taken as its path
WHOLE_ARC = 0.02


@inner
def _superposition(a, b):
    """The least-squares superposition of a on b: (rotation R row by row as 9 numbers, a's
    centroid, b's centroid), so that R (a_i − ca) + cb ≈ b_i.

    The rotation is Horn's: the top eigenvector of his symmetric 4×4 quaternion matrix, found
    by cyclic Jacobi rotations (``_top_eigenvector4``; LAPACK's eigh cost ~3 µs a call here, and
    a step makes five or more of them).
    """
    p = a.shape[0]
    ca0 = ca1 = ca2 = cb0 = cb1 = cb2 = 0.0
    for i in range(p):
        ca0 += a[i, 0]
        ca1 += a[i, 1]
        ca2 += a[i, 2]
        cb0 += b[i, 0]
        cb1 += b[i, 1]
        cb2 += b[i, 2]
    ca0 /= p
    ca1 /= p
    ca2 /= p
    cb0 /= p
    cb1 /= p
    cb2 /= p
    sxx = sxy = sxz = syx = syy = syz = szx = szy = szz = 0.0
    for i in range(p):
        x = a[i, 0] - ca0
        y = a[i, 1] - ca1
        z = a[i, 2] - ca2
        u = b[i, 0] - cb0
        v = b[i, 1] - cb1
        w = b[i, 2] - cb2
        sxx += x * u
        sxy += x * v
        sxz += x * w
        syx += y * u
        syy += y * v
        syz += y * w
        szx += z * u
        szy += z * v
        szz += z * w
    n = np.empty((4, 4))
    n[0, 0] = sxx + syy + szz
    n[0, 1] = n[1, 0] = syz - szy
    n[0, 2] = n[2, 0] = szx - sxz
    n[0, 3] = n[3, 0] = sxy - syx
    n[1, 1] = sxx - syy - szz
    n[1, 2] = n[2, 1] = sxy + syx
    n[1, 3] = n[3, 1] = szx + sxz
    n[2, 2] = -sxx + syy - szz
    n[2, 3] = n[3, 2] = syz + szy
    n[3, 3] = -sxx - syy + szz
    q0, q1, q2, q3 = _top_eigenvector4(n)
    rot = (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2.0 * (q1 * q2 - q0 * q3),
           2.0 * (q1 * q3 + q0 * q2), 2.0 * (q1 * q2 + q0 * q3),
           q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2.0 * (q2 * q3 - q0 * q1),
           2.0 * (q1 * q3 - q0 * q2), 2.0 * (q2 * q3 + q0 * q1),
           q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)
    return rot, (ca0, ca1, ca2), (cb0, cb1, cb2)


@inner
def _superposed_sq(a, b, i, rot, ca, cb):
    """|R (a_i − ca) + cb − b_i|²."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    x = a[i, 0] - ca[0]
    y = a[i, 1] - ca[1]
    z = a[i, 2] - ca[2]
    d0 = r00 * x + r01 * y + r02 * z + cb[0] - b[i, 0]
    d1 = r10 * x + r11 * y + r12 * z + cb[1] - b[i, 1]
    d2 = r20 * x + r21 * y + r22 * z + cb[2] - b[i, 2]
    return d0 * d0 + d1 * d1 + d2 * d2


@jit
def superposed_max_move(a, b):
    """Largest |R a_i + t − b_i| (Å) after superposing a on b by least squares."""
    rot, ca, cb = _superposition(a, b)
    big = 0.0
    for i in range(a.shape[0]):
        s = _superposed_sq(a, b, i, rot, ca, cb)
        if s > big:
            big = s
    return math.sqrt(big)


@jit
def superposed_rmsd(a, b):
    """C-alpha RMSD (Å) of a and b after superposing a on b by least squares."""
    rot, ca, cb = _superposition(a, b)
    total = 0.0
    for i in range(a.shape[0]):
        total += _superposed_sq(a, b, i, rot, ca, cb)
    return math.sqrt(total / a.shape[0])


@jit
def _top_eigenvector4(a):
    """Unit eigenvector of the largest eigenvalue of the symmetric 4×4 ``a`` (overwritten).

    Cyclic Jacobi: each rotation zeroes one off-diagonal entry; the off-diagonal mass falls
    quadratically, so a handful of sweeps reach rounding level. Robust when eigenvalues are
    (nearly) equal, e.g. for collinear beads, where any vector of the top eigenspace is an
    equally good superposition.
    """
    v = np.zeros((4, 4))
    for i in range(4):
        v[i, i] = 1.0
    for _ in range(50):
        off = 0.0
        diag = 0.0
        for i in range(4):
            diag += a[i, i] * a[i, i]
            for j in range(i + 1, 4):
                off += a[i, j] * a[i, j]
        if off <= 1e-32 * diag or off == 0.0:
            break
        for i in range(3):
            for j in range(i + 1, 4):
                aij = a[i, j]
                if aij == 0.0:
                    continue
                theta = (a[j, j] - a[i, i]) / (2.0 * aij)
                t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(4):  # columns i, j of a·G
                    aki = a[k, i]
                    akj = a[k, j]
                    a[k, i] = c * aki - s * akj
                    a[k, j] = s * aki + c * akj
                for k in range(4):  # rows i, j of Gᵀ·(a·G)
                    aik = a[i, k]
                    ajk = a[j, k]
                    a[i, k] = c * aik - s * ajk
                    a[j, k] = s * aik + c * ajk
                a[i, j] = 0.0
                a[j, i] = 0.0
                for k in range(4):
                    vki = v[k, i]
                    vkj = v[k, j]
                    v[k, i] = c * vki - s * vkj
                    v[k, j] = s * vki + c * vkj
    top = 0
    for i in range(1, 4):
        if a[i, i] > a[top, top]:
            top = i
    return v[0, top], v[1, top], v[2, top], v[3, top]


@inner
def _configuration(w, dw, t, lengths, n_theta, wt, out):
    """Beads (p, 3) at w + t·Δw, in the chain's own frame."""
    for i in range(w.shape[0]):
        wt[i] = w[i] + t * dw[i]
    nerf(lengths, wt[:n_theta], wt[n_theta:], out)


@inner
def cap_bead_move(w, step, lengths, n_theta, x0, cap, wt, xt):
    """Shrink ``step`` in place until the largest superposed bead move is ≤ cap; returns it.

    θ is clamped to (0, π) as the driver clamps it, so the move measured is the one taken.
    """
    m = 0.0
    for _ in range(12):
        for i in range(w.shape[0]):
            wt[i] = w[i] + step[i]
        for i in range(n_theta):
            wt[i] = min(max(wt[i], THETA_MARGIN), math.pi - THETA_MARGIN)
        nerf(lengths, wt[:n_theta], wt[n_theta:], xt)
        m = superposed_max_move(xt, x0)
        if m <= cap:
            return m
        f = 0.97 * cap / m
        for i in range(step.shape[0]):
            step[i] *= f
    return m


@jit
def swept_clearance(w, dw, chain, x0, x1, sub_len, shrink, total, work):
    """Certified lower bound (Å) of min over the segment w → w + Δw of δ_mj − (ρ_m + ρ_j), over
    every pair with j − m ≥ min_sep (``chain``, a :data:`Sweep`); > 0 means the whole motion is
    free of overlap. ``shrink`` (Å) is taken off every ρ_m + ρ_j first: the barrier's radii may
    carry a margin the guarantee does not need. ``total``: the step's largest superposed bead move (``superposed_max_move``).

    The step is first taken as one sub-step (ε = (1 + WHOLE_ARC)·total, no beads built in
    between), which certifies it unless some pair comes within about 2·total of contact; only
    then is it cut into sub-steps of at most ``sub_len``. Either bound is valid; the first positive one is
    returned.

    x0, x1 : beads at the two ends. work : (wt (n,), subs (MAX_SUBSTEPS + 1, p, 3), eps
    (MAX_SUBSTEPS,), close (cap, 2) int, dprev (cap,)). Returns (clearance, sub-steps, largest
    sub-step move).
    """
    none = np.empty((0, 2), dtype=np.int64)
    return swept_clearance_listed(w, dw, chain, x0, x1, sub_len, shrink, total, work,
                                  ((none, np.int64(-1), 0.0),))


@jit
def swept_clearance_listed(w, dw, chain, x0, x1, sub_len, shrink, total, work, lists):
    """:func:`swept_clearance` from lists of the pairs that can matter: the same number wherever
    it lies below the lists' reach, a certified lower bound of it beyond.

    ``lists``: ((pairs, n_pairs, skin), …), shortest first: every pair (j − m ≥ min_sep) off the
    first ``n_pairs`` rows of ``pairs`` is known to lie at least ρ_m + ρ_j + ``skin`` apart at x0
    (n_pairs < 0: no list). Pairs that far are certified without sub-steps when skin exceeds the
    certificate's margin, with a bound of at least skin − margin + shrink; so a list's minimum is
    the exact one when it lies below that, and a list that does not settle it hands over to the
    next. The last usable list returns min(its minimum, skin − margin + shrink): a valid
    certificate (≤ the exact one, > 0 whenever the exact one is). With no usable list every pair
    is read, as swept_clearance reads them. Returns (clearance, sub-steps, largest sub-step
    move)."""
    lengths, n_theta = chain.lengths, chain.n_theta
    if total > sub_len:  # the whole step as one sub-step first
        _, subs, eps, _, _ = work
        copy2(subs[0], x0)
        copy2(subs[1], x1)
        eps[0] = whole = total * (1.0 + WHOLE_ARC)
        coarse = _certify(x0, chain, shrink, 2.0 * total + whole, 1, work, lists)
        if coarse > 0.0:
            return coarse, 1, whole
    n_sub, reach, eps_max = _sweep_points(w, dw, lengths, n_theta, x0, x1, sub_len, total, work)
    return _certify(x0, chain, shrink, 2.0 * reach + eps_max, n_sub, work, lists), n_sub, eps_max


@inner
def _certify(x0, chain, shrink, margin, n_sub, work, lists):
    """Passes 2 and 3 (the sub-points in work) from the first list of ``lists`` that settles the
    certificate, else min(the last usable one's minimum, its bound beyond its reach), else
    over every pair."""
    radii, min_sep = chain.radii, chain.min_sep
    capped = np.nan
    for pairs, n_pairs, skin in lists:
        if n_pairs >= 0 and skin > margin - shrink:
            worst = _sweep_pairs(x0, radii, min_sep, shrink, margin, n_sub, work, pairs, n_pairs)
            if worst <= skin - margin + shrink:
                return worst
            capped = min(worst, skin - margin + shrink)
    if not math.isnan(capped):
        return capped
    every = np.empty((0, 2), dtype=np.int64)
    return _sweep_pairs(x0, radii, min_sep, shrink, margin, n_sub, work, every, np.int64(-1))


@inner
def _sweep_points(w, dw, lengths, n_theta, x0, x1, sub_len, total, work):
    """Pass 1 of the swept guard: the sub-points of the segment into work's ``subs``, how far a
    bead moves within each sub-step (``eps``) and, chaining the sub-steps' superpositions (a
    rigid alignment, if not the best one), how far from x0 (reach). Returns (sub-steps, reach,
    largest sub-step move)."""
    wt, subs, eps, _, _ = work
    n_sub = int(math.ceil(total / sub_len)) if total > sub_len else 1
    if n_sub > MAX_SUBSTEPS:
        n_sub = MAX_SUBSTEPS
    reach = 0.0
    eps_max = 0.0
    copy2(subs[0], x0)
    for k in range(1, n_sub + 1):
        if k == n_sub:
            copy2(subs[k], x1)
        else:
            _configuration(w, dw, k / n_sub, lengths, n_theta, wt, subs[k])
        e = superposed_max_move(subs[k], subs[k - 1]) if n_sub > 1 else total
        eps[k - 1] = e
        eps_max = max(eps_max, e)
        reach += e
    return n_sub, reach, eps_max


@inner
def _sweep_pairs(x0, radii, min_sep, shrink, margin, n_sub, work, pairs, n_pairs):
    """Passes 2 and 3 of the swept guard over every pair (n_pairs < 0) or the first n_pairs
    rows of ``pairs``: pairs that 2·reach + eps (``margin``) cannot bring into contact are
    certified at once, the near ones walked through the sub-points. −1 when the near pairs
    overflow work's list (no certificate: the guard halves)."""
    _, subs, eps, close, dprev = work
    p = x0.shape[0]
    certified = np.inf
    # typed, not literal, starts: a literal 0 or False makes numba compile _sort_pair twice
    n_close = np.int64(0)
    overflow = np.bool_(False)
    if n_pairs < 0:
        for m in range(p):
            for j in range(m + min_sep, p):
                certified, n_close, overflow = _sort_pair(x0, radii, m, j, margin, shrink,
                                                          certified, close, dprev, n_close,
                                                          overflow)
    else:
        for c in range(n_pairs):
            certified, n_close, overflow = _sort_pair(x0, radii, pairs[c, 0], pairs[c, 1], margin,
                                                      shrink, certified, close, dprev, n_close,
                                                      overflow)
    if overflow:  # more near pairs than the list holds: no certificate, let the guard halve
        return -1.0
    # pass 3: walk the near pairs through the sub-points
    worst = certified
    for k in range(1, n_sub + 1):
        xb = subs[k]
        for c in range(n_close):
            m = close[c, 0]
            j = close[c, 1]
            d0 = xb[m, 0] - xb[j, 0]
            d1 = xb[m, 1] - xb[j, 1]
            d2 = xb[m, 2] - xb[j, 2]
            d = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            bound = 0.5 * (dprev[c] + d) - eps[k - 1] - radii[m] - radii[j] + shrink
            if bound < worst:
                worst = bound
            dprev[c] = d
    return worst


@inner
def _sort_pair(x0, radii, m, j, margin, shrink, certified, close, dprev, n_close, overflow):
    """One pair of pass 2: certified at once (the bound lowers ``certified``) or put on the list
    of near pairs. Returns (certified, n_close, overflow)."""
    d0 = x0[m, 0] - x0[j, 0]
    d1 = x0[m, 1] - x0[j, 1]
    d2 = x0[m, 2] - x0[j, 2]
    dd = d0 * d0 + d1 * d1 + d2 * d2
    far = margin + radii[m] + radii[j] - shrink  # certified when δ > far
    if far < 0.0 or dd > far * far:
        # √ only where it can lower the certificate: δ − far < certified
        lim = certified + far
        if lim > 0.0 and dd < lim * lim:
            certified = min(certified, math.sqrt(dd) - far)
    elif n_close < close.shape[0]:
        close[n_close, 0] = m
        close[n_close, 1] = j
        dprev[n_close] = math.sqrt(dd)
        n_close += 1
    else:
        overflow = True
    return certified, n_close, overflow


@inner
def _in_contact(x, radii, m, j, gap):
    d0 = x[m, 0] - x[j, 0]
    d1 = x[m, 1] - x[j, 1]
    d2 = x[m, 2] - x[j, 2]
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - radii[m] - radii[j] < gap


@inner
def _push_pair(active, n_act, m, j):
    if n_act == active.shape[0]:
        active = np.concatenate((active, np.empty_like(active)))
    active[n_act, 0] = m
    active[n_act, 1] = j
    return active, n_act + 1


@inner
def _joint_axes(x, n_theta):
    """Every angle's axis (unnormalised) and its norm, as ``angle_gradient`` computes them: θ_t
    ⟂ plane (t, t+1, t+2), φ_t along bond t+1 → t+2. Returns (θ axes, θ norms, φ axes, φ norms)."""
    p = x.shape[0]
    th_a = np.empty((n_theta, 3))
    th_n = np.empty(n_theta)
    ph_a = np.empty((max(p - 3, 0), 3))
    ph_n = np.empty(max(p - 3, 0))
    for t in range(n_theta):
        px = x[t + 1, 0]
        py = x[t + 1, 1]
        pz = x[t + 1, 2]
        ax, ay, az = _cross(x[t, 0] - px, x[t, 1] - py, x[t, 2] - pz,
                            x[t + 2, 0] - px, x[t + 2, 1] - py, x[t + 2, 2] - pz)
        th_a[t, 0] = ax
        th_a[t, 1] = ay
        th_a[t, 2] = az
        th_n[t] = math.sqrt(ax * ax + ay * ay + az * az)
    for t in range(p - 3):
        ax = x[t + 2, 0] - x[t + 1, 0]
        ay = x[t + 2, 1] - x[t + 1, 1]
        az = x[t + 2, 2] - x[t + 1, 2]
        ph_a[t, 0] = ax
        ph_a[t, 1] = ay
        ph_a[t, 2] = az
        ph_n[t] = math.sqrt(ax * ax + ay * ay + az * az)
    return th_a, th_n, ph_a, ph_n


@inner
def _pair_gradient(x, m, j, u0, u1, u2, n_theta, axes, out):
    """``angle_gradient`` of the unit forces +u on bead m and −u on bead j (m < j), in the same
    floating-point operations, for the angles it can make nonzero: θ_t for t ≤ j − 2 and φ_t for
    t ≤ j − 3 (an angle that moves neither bead gets an exact zero there). Returns how many θ
    and φ it wrote (out[:hi_t], out[n_theta : n_theta + hi_p])."""
    th_a, th_n, ph_a, ph_n = axes
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    h0 = 0.0
    h1 = 0.0
    h2 = 0.0
    top = min(j, x.shape[0] - 1)
    for s in range(top, 1, -1):
        if s == j or s == m:
            f0 = -u0 if s == j else u0
            f1 = -u1 if s == j else u1
            f2 = -u2 if s == j else u2
            g0 += f0
            g1 += f1
            g2 += f2
            c0, c1, c2 = _cross(x[s, 0], x[s, 1], x[s, 2], f0, f1, f2)
            h0 += c0
            h1 += c1
            h2 += c2
        t = s - 2
        na = th_n[t]
        k0, k1, k2 = _cross(x[t + 1, 0], x[t + 1, 1], x[t + 1, 2], g0, g1, g2)
        if na > 1e-300:
            out[t] = (th_a[t, 0] * (h0 - k0) + th_a[t, 1] * (h1 - k1) + th_a[t, 2] * (h2 - k2)) / na
        else:
            out[t] = 0.0
        if s >= 3:
            t = s - 3
            k0, k1, k2 = _cross(x[t + 1, 0], x[t + 1, 1], x[t + 1, 2], g0, g1, g2)
            out[n_theta + t] = (ph_a[t, 0] * (h0 - k0) + ph_a[t, 1] * (h1 - k1)
                                + ph_a[t, 2] * (h2 - k2)) / ph_n[t]
    return max(top - 1, 0), max(top - 2, 0)


@inner
def lever_norms(x, n_theta, out):
    """√(Σ dist(b, axis)²) over the beads each angle swings, on the lighter side of its joint.

    θ_t turns about the normal of beads t, t+1, t+2 through bead t+1; φ_t about the bond
    t+1 → t+2. Turning either side gives the same shape, so the lighter side is the motion's
    scale. Prefix and suffix sums of 1, b and b bᵀ make it O(p).
    """
    p = x.shape[0]
    pre = np.zeros((p + 1, 10))  # beads 0 … i−1
    suf = np.zeros((p + 1, 10))  # beads i … p−1
    for i in range(p):
        _moments_add(pre[i], x[i], pre[i + 1])
    for i in range(p - 1, -1, -1):
        _moments_add(suf[i + 1], x[i], suf[i])
    a = np.empty(3)  # the axis, filled in place (no array allocated per angle)
    for t in range(n_theta):  # pivot t+1, moves t+2… or …t
        c = x[t + 1]
        a[0], a[1], a[2] = _cross(x[t, 0] - c[0], x[t, 1] - c[1], x[t, 2] - c[2],
                                  x[t + 2, 0] - c[0], x[t + 2, 1] - c[1], x[t + 2, 2] - c[2])
        na = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
        if na > 1e-12:
            a /= na
        else:
            a[:] = 0.0
        out[t] = math.sqrt(max(0.0, min(_axis_moment(suf[t + 2], c, a), _axis_moment(pre[t + 1], c, a))))
    for t in range(out.shape[0] - n_theta):  # axis bond t+1 → t+2, moves t+3… or …t
        c = x[t + 1]
        for r in range(3):
            a[r] = x[t + 2, r] - c[r]
        a /= math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
        out[n_theta + t] = math.sqrt(max(0.0, min(_axis_moment(suf[t + 3], c, a),
                                                  _axis_moment(pre[t + 1], c, a))))


@inner
def _moments_add(src, b, dst):
    dst[0] = src[0] + 1.0
    for r in range(3):
        dst[1 + r] = src[1 + r] + b[r]
    dst[4] = src[4] + b[0] * b[0]
    dst[5] = src[5] + b[1] * b[1]
    dst[6] = src[6] + b[2] * b[2]
    dst[7] = src[7] + b[0] * b[1]
    dst[8] = src[8] + b[0] * b[2]
    dst[9] = src[9] + b[1] * b[2]


@inner
def _axis_moment(mo, c, a):
    """Σ dist(b, axis)² over a set summarised by its moments; axis through c along unit a."""
    n = mo[0]
    s1 = mo[1:4]
    tr = mo[4] + mo[5] + mo[6]
    cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
    cs = c[0] * s1[0] + c[1] * s1[1] + c[2] * s1[2]
    radial = tr - 2.0 * cs + n * cc
    asa = (a[0] * a[0] * mo[4] + a[1] * a[1] * mo[5] + a[2] * a[2] * mo[6]
           + 2.0 * (a[0] * a[1] * mo[7] + a[0] * a[2] * mo[8] + a[1] * a[2] * mo[9]))
    ac = a[0] * c[0] + a[1] * c[1] + a[2] * c[2]
    as1 = a[0] * s1[0] + a[1] * s1[1] + a[2] * s1[2]
    along = asa - 2.0 * ac * as1 + n * ac * ac
    return radial - along


@jit
def slide_step(x, step, radii, min_sep, n_theta, active_gap, push, grad):
    """Turn ``step`` (in place) into one that slides along the pairs it presses on.

    A chain pressed against the barrier crawls: the descent points through the obstacle and the
    guard halves it ten times and more (0.001 Å a step on 3ENL). Every pair whose surface gap is
    below ``active_gap`` (Å) and that the step closes to first order (∂δ/∂w · Δw < 0, the
    distance gradient from ``angle_gradient`` of unit forces ±(x_m − x_j)/δ) has that closing
    component removed, two sweeps over those pairs in turn (the tangent step of a contact); the
    result is scaled back to the step's largest angle. Returns the number of pairs it slid along
    (0: the step is unchanged).
    """
    return slide_step_listed(x, step, radii, min_sep, n_theta, active_gap, push, grad,
                             np.empty((0, 2), dtype=np.int64), np.int64(-1))


@jit
def slide_step_listed(x, step, radii, min_sep, n_theta, active_gap, push, grad, pairs, n_pairs):
    """:func:`slide_step`, the contacts read from the first ``n_pairs`` rows of ``pairs`` (in
    pair order; every pair off them lies more than ``active_gap`` beyond contact), or from every
    pair when n_pairs < 0: the same contacts in the same order, so the same step."""
    p = x.shape[0]
    n = step.shape[0]
    big = 0.0
    for i in range(n):
        big = max(big, abs(step[i]))
    active = np.empty((8 * p, 2), dtype=np.int64)  # the contacts, in pair order (grown if full)
    n_act = np.int64(0)  # not a literal 0: _push_pair would compile twice
    if n_pairs < 0:
        for m in range(p):
            for j in range(m + min_sep, p):
                if _in_contact(x, radii, m, j, active_gap):
                    active, n_act = _push_pair(active, n_act, m, j)
    else:
        for c in range(n_pairs):
            if _in_contact(x, radii, pairs[c, 0], pairs[c, 1], active_gap):
                active, n_act = _push_pair(active, n_act, pairs[c, 0], pairs[c, 1])
    axes = _joint_axes(x, n_theta)
    slid = 0
    for _ in range(2):
        for a in range(n_act):
            m = active[a, 0]
            j = active[a, 1]
            d0 = x[m, 0] - x[j, 0]
            d1 = x[m, 1] - x[j, 1]
            d2 = x[m, 2] - x[j, 2]
            d = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            hi_t, hi_p = _pair_gradient(x, m, j, d0 / d, d1 / d, d2 / d, n_theta, axes, grad)
            c = 0.0
            nn = 0.0
            for i in range(hi_t):
                c += grad[i] * step[i]
                nn += grad[i] * grad[i]
            for i in range(n_theta, n_theta + hi_p):
                c += grad[i] * step[i]
                nn += grad[i] * grad[i]
            if c < 0.0 and nn > 0.0:
                f = c / nn
                for i in range(hi_t):
                    step[i] -= f * grad[i]
                for i in range(n_theta, n_theta + hi_p):
                    step[i] -= f * grad[i]
                slid += 1
    now = 0.0
    for i in range(n):
        now = max(now, abs(step[i]))
    if now > 0.0:
        for i in range(n):
            step[i] *= big / now
    return slid
