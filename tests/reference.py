"""Slow, plain-numpy reference of the method §2-3 algorithm: independent of the numba kernels.

Forward kinematics by explicit rotation matrices, the pair term by a vectorised distance matrix,
angle gradients by rotating the downstream part about each axis (no suffix sums), and the same
step rule and collision guard. Used by the tests (paths must agree) and by the benchmark (the
"plain numpy version of the same algorithm").
"""

from __future__ import annotations

import math

import numpy as np


def kinematics(lengths, theta, phi):
    p = len(lengths) + 1
    x = np.zeros((p, 3))
    x[1] = [lengths[0], 0, 0]
    x[2] = x[1] + lengths[1] * np.array([-math.cos(theta[0]), math.sin(theta[0]), 0.0])
    for i in range(3, p):
        a, b, c = x[i - 3], x[i - 2], x[i - 1]
        bc = (c - b) / np.linalg.norm(c - b)
        n = np.cross(b - a, bc)
        n /= np.linalg.norm(n)
        m = np.cross(n, bc)
        frame = np.stack([bc, m, n], axis=1)
        th, ph, length = theta[i - 2], phi[i - 3], lengths[i - 1]
        d = length * np.array([-math.cos(th), math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph)])
        x[i] = c + frame @ d
    return x


def log_beta(x, radii, min_sep=2):
    p = len(x)
    i, j = np.triu_indices(p, k=min_sep)
    e = np.sum((x[i] - x[j]) ** 2, axis=1) - (radii[i] + radii[j]) ** 2
    return float(np.sum(np.log(e))) if np.all(e > 0) else -np.inf, float(e.min())


def cartesian_gradient(x, radii, min_sep=2):
    p = len(x)
    i, j = np.triu_indices(p, k=min_sep)
    d = x[i] - x[j]
    e = np.sum(d**2, axis=1) - (radii[i] + radii[j]) ** 2
    f = (2.0 / e)[:, None] * d
    g = np.zeros_like(x)
    np.add.at(g, i, f)
    np.add.at(g, j, -f)
    return g


def angle_gradient(x, g, n_theta):
    """∂S/∂w by summing (b − c) × F over the moved beads for every angle separately: O(p²)."""
    p = len(x)
    out = np.zeros(2 * p - 5)
    for t in range(p - 2):
        c = x[t + 1]
        axis = np.cross(x[t] - c, x[t + 2] - c)
        axis /= np.linalg.norm(axis)
        out[t] = axis @ np.sum(np.cross(x[t + 2 :] - c, g[t + 2 :]), axis=0)
    for t in range(p - 3):
        c = x[t + 1]
        axis = (x[t + 2] - c) / np.linalg.norm(x[t + 2] - c)
        out[n_theta + t] = axis @ np.sum(np.cross(x[t + 3 :] - c, g[t + 3 :]), axis=0)
    return out


def guarded_step(w, step, lengths, radii, max_halvings, min_sep):
    """The collision guard: halve the step until its end state has no overlap; returns (w, x,
    log β) of that state, or None when max_halvings halvings were not enough."""
    nt = len(lengths) - 1
    for _ in range(max_halvings + 1):
        trial = w + step
        trial[:nt] = np.clip(trial[:nt], 1e-4, math.pi - 1e-4)
        xt = kinematics(lengths, trial[:nt], trial[nt:])
        St, least = log_beta(xt, radii, min_sep)
        if least > 0:
            return trial, xt, St
        step = step * 0.5
    return None


def run(start, goal, lengths, radii, max_steps=5000, gamma_tol=1.0, step_deg=1.0, near=0.2,
        max_halvings=30, min_sep=2):
    """The default run: returns (status, steps, gammas, ks, final w)."""
    deg = 180 / math.pi
    p = len(lengths) + 1
    nt = p - 2
    w = np.array(start, float)
    k = 1.0
    gammas, ks = [], []
    x = kinematics(lengths, w[:nt], w[nt:])
    S, least = log_beta(x, radii, min_sep)
    s = 0
    while True:
        diff = w - goal
        gamma = float(np.sum(diff**2)) * deg * deg
        if gamma > gamma_tol:
            while math.log(1000) + k * math.log(gamma) - S <= 0:
                k *= 2
        gammas.append(gamma)
        ks.append(k)
        if gamma < gamma_tol:
            return "converged", s, np.array(gammas), np.array(ks), w
        if s >= max_steps:
            return "max_steps", s, np.array(gammas), np.array(ks), w
        gs = angle_gradient(x, cartesian_gradient(x, radii, min_sep), nt)
        grad = k * 2 * diff / np.sum(diff**2) - gs
        cap = min(math.radians(step_deg), near * math.sqrt(gamma) / deg)
        step = -grad * cap / np.abs(grad).max()
        taken = guarded_step(w, step, lengths, radii, max_halvings, min_sep)
        if taken is None:
            return "stuck", s, np.array(gammas), np.array(ks), w
        w, x, S = taken
        s += 1


def free_robots_reference(start, goals, radii, rho0, steps, step=0.25, near_goal=0.2,
                          own_gamma=False, n0=1.0, tol=None, max_halvings=30):
    """Independent robots (Ch. 2) by the formulas, complete exact information, plain numpy:
    each robot's −∇_{b_i} log φ̂_i with log φ̂_i = n_i log γ_i − log β_i (eq. 2.6), n_i doubled
    while φ̂_i ≤ 1 (Appendix A), a step whose largest coordinate change is
    min(step, near_goal·√γ_i), halved while any pair or boundary overlaps. Returns the positions
    after every step (steps + 1, p, 3)."""
    b = np.array(start, float)
    goals = np.asarray(goals, float)
    p = len(b)
    n = np.full(p, float(n0))
    tol = 0.01 * rho0 if tol is None else tol
    out = [b.copy()]
    iu = np.triu_indices(p, 1)
    for _ in range(steps):
        e0 = (rho0 - radii) ** 2 - np.sum(b * b, axis=1)
        diff = b[:, None] - b[None]
        e = np.sum(diff ** 2, axis=2) - (radii[:, None] + radii[None]) ** 2
        log_beta = np.sum(np.log(e0)) + np.sum(np.log(e[iu]))
        own = np.sum((b - goals) ** 2, axis=1)
        d = np.empty_like(b)
        gam = np.empty(p)
        for i in range(p):
            g = own[i] if own_gamma else own.sum()
            if g > tol * tol and g > 1.0:
                while n[i] * math.log(g) - log_beta <= 0 and n[i] < 2.0 ** 60:
                    n[i] *= 2.0
            rep = -2.0 * b[i] / e0[i] + sum(2.0 * diff[i, j] / e[i, j] for j in range(p) if j != i)
            d[i] = -(n[i] * 2.0 * (b[i] - goals[i]) / g - rep)
            gam[i] = g
        cap = np.minimum(step, near_goal * np.sqrt(gam))
        dx = d * (cap / np.abs(d).max(axis=1))[:, None]
        for _ in range(max_halvings + 1):
            t = b + dx
            te = np.sum((t[:, None] - t[None]) ** 2, axis=2) - (radii[:, None] + radii[None]) ** 2
            if (te[iu] > 0).all() and ((rho0 - radii) ** 2 - np.sum(t * t, axis=1) > 0).all():
                break
            dx *= 0.5
        b = b + dx
        out.append(b.copy())
    return np.array(out)


def run_with_escapes(start, goal, lengths, radii, *, max_steps, window, fraction, max_escapes,
                     walk_steps, walk_deg, n_flip, seed, auto_order=("flip", "random-walk"),
                     gamma_tol=1.0, step_deg=1.0, near=0.2, max_halvings=30, min_sep=2):
    """The thesis's rule with the stall test and the auto escapes (flip, random walk), written
    plainly from method §9 for the kernel's escape bookkeeping: a window of γ falling by less than
    ``fraction`` is a stall (no crawl allowance); at a stall the pending escape is kept if γ lies
    below the stall it left, else rolled back, and the plain descent goes on a window; escapes
    are begun from what auto_order says at this stall. Random draws in the kernel's order from
    one Mersenne twister seeded with ``seed``. Returns (status, steps, work, escapes as tuples
    (step, strategy, γ before, γ after, accepted, work), γ per step, final w)."""
    deg = 180 / math.pi
    p = len(lengths) + 1
    nt = p - 2
    rng = np.random.RandomState(seed)
    w, goal = np.array(start, float), np.array(goal, float)
    x = kinematics(lengths, w[:nt], w[nt:])
    S, _ = log_beta(x, radii, min_sep)
    k, s, work, window_start, walk_left, blocked = 1.0, 0, 0, 0, 0, False
    gammas = np.full(max_steps + 1, np.nan)
    escapes, pending, tries, snap, walk_dir = [], None, 0, None, None
    status = None
    while True:
        diff = w - goal
        gamma = float(np.sum(diff**2)) * deg * deg
        if walk_left == 0 and gamma > gamma_tol and gamma > 1.0:
            while math.log(1000) + k * math.log(gamma) - S <= 0:
                k *= 2
        gammas[s] = gamma
        if gamma < gamma_tol:
            status = "converged"
            break
        if s >= max_steps:
            status = "max_steps"
            break
        if walk_left == 0 and (blocked or s - window_start >= window):
            progress = not blocked and gamma <= (1 - fraction) * gammas[max(s - window, 0)]
            blocked = False
            if not progress:
                if pending is not None:  # judge the attempt at its next stall
                    e = escapes[pending]
                    e[3], e[5] = gamma, work - e[5]
                    pending = None
                    if gamma < snap["gamma"]:
                        e[4], tries = True, 0
                    else:  # roll back to the stall; descend a window before the next attempt
                        w, goal, k, s = snap["w"].copy(), snap["goal"].copy(), snap["k"], snap["s"]
                        x = kinematics(lengths, w[:nt], w[nt:])
                        S, _ = log_beta(x, radii, min_sep)
                        if len(escapes) < max_escapes:
                            window_start = s
                            continue
                if len(escapes) >= max_escapes:
                    status = "stalled"
                    break
                snap = dict(w=w.copy(), goal=goal.copy(), k=k, s=s, gamma=gamma)
                strategy = auto_order[tries % len(auto_order)]
                tries += 1
                escapes.append([s, strategy, gamma, np.nan, False, work])
                pending = len(escapes) - 1
                if strategy == "random-walk":
                    walk_dir = rng.standard_normal(len(w))
                    walk_left = walk_steps
                else:  # flip the φ where attraction and repulsion are most opposed
                    gs = angle_gradient(x, cartesian_gradient(x, radii, min_sep), nt)
                    a, r = -diff[nt:], gs[nt:]
                    score = np.where(a * r < 0, a * r / (np.abs(a) + 1e-12), np.inf)
                    order = [nt + i for i in np.argsort(score) if np.isfinite(score[i])][:n_flip]
                    for q, i in enumerate(order):
                        if rng.random_sample() < 0.5 or q == 0:
                            goal[i] += 2 * math.pi if diff[i] > 0 else -2 * math.pi
                window_start = s
                continue
        if walk_left > 0:
            grad, cap = -walk_dir, math.radians(walk_deg)
        else:
            gs = angle_gradient(x, cartesian_gradient(x, radii, min_sep), nt)
            grad = k * 2 * diff / np.sum(diff**2) - gs
            cap = min(math.radians(step_deg), near * math.sqrt(gamma) / deg, np.abs(diff).max())
        step = -grad * cap / np.abs(grad).max()
        taken = guarded_step(w, step, lengths, radii, max_halvings, min_sep)
        if taken is None:
            if walk_left > 0:  # a blocked walk turns to a new random direction
                walk_dir = rng.standard_normal(len(w))
                walk_left -= 1
                work += 1
                if walk_left == 0:
                    window_start = s
                continue
            if len(escapes) < max_escapes or pending is not None:
                blocked = True
                continue
            status = "stuck"
            break
        w, x, S = taken
        s += 1
        work += 1
        if walk_left > 0:
            walk_left -= 1
            if walk_left == 0:
                window_start = s
    if pending is not None:  # the budget ran out inside an attempt
        e = escapes[pending]
        e[3], e[5] = gamma, work - e[5]
        e[4] = status == "converged" or gamma < snap["gamma"]
        if not e[4]:
            w, s = snap["w"], snap["s"]
    return status, s, work, [tuple(e) for e in escapes], gammas[: s + 1], w
