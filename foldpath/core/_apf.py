"""The attractive tier and the log-domain APF (eqs. 3.11-3.12, Appendix A): γ in deg², log φ̂,
φ̌, the adaptive k and the gradient of log φ̂."""

from __future__ import annotations

import math

from ._jit import jit

DEG = 180.0 / math.pi
K_MAX = 2.0**60  # ceiling of the adaptive exponent
LOG1000 = math.log(1000.0)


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
def weighted_gamma_deg2(diff, weight):
    """γ = Σ c_i (w − w_g)_i² in squared degrees, with per-angle weights c (empty: all 1)."""
    if weight.shape[0] == 0:
        return gamma_deg2(diff)
    g = 0.0
    for i in range(diff.shape[0]):
        g += weight[i] * diff[i] * diff[i]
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
def doubled_k(k, gamma, log_beta, log_scale):
    """The adaptive exponent (Appendix A): k doubled while log φ̂ = log_scale + k log γ − log β
    ≤ 0 (φ̂ ≤ 1), up to K_MAX, when γ > 1. For γ ≤ 1 doubling k lowers φ̂: it would never end.

    The one loop of every driver: the chain (``adapted_k``, log_scale = log 1000, eq. 3.12), each
    robot of a chain under partial information (``_partial``, the same) and each free robot
    (``_free``, log_scale = 0: its φ̂ has no factor 1000). γ in the unit its φ̂ takes (deg²;
    squared length for free robots)."""
    if gamma > 1.0:
        lg = math.log(gamma)
        while log_scale + k * lg - log_beta <= 0.0 and k < K_MAX:
            k *= 2.0
    return k


@jit
def adapted_k(gamma, k, log_beta, gamma_tol):
    """Appendix A as method §2 reads it: while φ̂ ≤ 1 and γ > 1 deg², double k."""
    if gamma > gamma_tol:
        k = doubled_k(k, gamma, log_beta, LOG1000)
    return k


@jit
def log_potential_gradient(diff, gamma, k, angle_grad_S, out):
    """∇ log φ̂ = k ∇γ/γ − ∇ log β (per radian), with ∇γ/γ = 2 Δ / Σ Δ² (unit free)."""
    ss = gamma / (DEG * DEG)
    for i in range(diff.shape[0]):
        out[i] = k * 2.0 * diff[i] / ss - angle_grad_S[i]


@jit
def contact_term(x, ci, cj, d0, eps, r, forces):
    """The contact tier G = Σ_c ε_c f_c(d_c) (Å²) over the listed bead pairs, each pulled
    towards its goal distance d⁰_c; fills forces[m] = ∂G/∂x_m.

    r ≤ 0 (no range): f_c = (d − d⁰)², the harmonic tier, whose pull grows with the distance
    still to close. r > 0 (Å): f_c = r² ln(1 + ((d − d⁰)/r)²), harmonic for |d − d⁰| ≪ r, with
    the force 2(d − d⁰)/(1 + ((d − d⁰)/r)²) bounded by r: a short-ranged contact, whose pull no
    longer grows with the distance."""
    forces[:] = 0.0
    g = 0.0
    ranged = r > 0.0
    for c in range(ci.shape[0]):
        a = ci[c]
        b = cj[c]
        r0 = x[a, 0] - x[b, 0]
        r1 = x[a, 1] - x[b, 1]
        r2 = x[a, 2] - x[b, 2]
        d = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        e = d - d0[c]
        q = 1.0  # f_c'(d) = 2 e / q
        if ranged:
            u = e / r
            g += eps[c] * (r * r) * math.log1p(u * u)
            q = 1.0 + u * u
        else:
            g += eps[c] * e * e
        if d > 0.0:
            f = 2.0 * eps[c] * e / (d * q)
            forces[a, 0] += f * r0
            forces[a, 1] += f * r1
            forces[a, 2] += f * r2
            forces[b, 0] -= f * r0
            forces[b, 1] -= f * r1
            forces[b, 2] -= f * r2
    return g


@jit
def blended_gradient(diff, weight, attraction, k, contact_grad, scale, angle_grad_S, out):
    """∇ log φ̂ with the attractive tier a = γ_c + scale·G (deg²; γ_c = Σ c_i Δ_i², c = ``weight``,
    empty: all 1; G in Å², scale in deg²/Å², 0: no contact tier): k ∇a / a − ∇ log β per radian,
    ∇γ_c = 2 c Δ · (180/π)², ∇G from ``contact_grad``."""
    d2 = DEG * DEG
    weighted = weight.shape[0] > 0
    for i in range(diff.shape[0]):
        g = 2.0 * diff[i] * d2
        if weighted:
            g *= weight[i]
        if scale > 0.0:
            g += scale * contact_grad[i]
        out[i] = k * g / attraction - angle_grad_S[i]
