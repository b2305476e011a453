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
def adapted_k(gamma, k, log_beta, gamma_tol):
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
