"""The order-constrained torsion APF (eqs. 3.11-3.12) in log domain, with its analytic gradient.

φ̌ = σ_d(σ(φ̂)), σ(x) = x/(1+x), σ_d(x) = x^(1/k), φ̂ = 1000 γ^k / β, with γ = Σ (w − w_g)² in
squared degrees and β = Π (δ² − ρ²) over all bead pairs two or more apart along the chain (the
bonded pairs have a fixed distance, so their factor is a constant and is left out). β itself is
never formed: ``log φ̂ = log 1000 + k log γ − Σ log(δ² − ρ²)`` (method §2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _apf, _kinematics, _pairs

__all__ = ["sigma", "sharpen", "ChainPotential", "adapt_k", "PotentialValue"]


def sigma(x: np.ndarray | float) -> np.ndarray | float:
    """Squashing function σ(x) = x / (1 + x), [0, ∞) → [0, 1)."""
    return x / (1.0 + x)


def sharpen(x: np.ndarray | float, k: float) -> np.ndarray | float:
    """Sharpening function σ_d(x) = x^(1/k)."""
    return x ** (1.0 / k)


@dataclass(frozen=True)
class PotentialValue:
    """The APF and its parts at one state.

    gamma : deg²; log_beta : Σ log(δ² − ρ²) (Å² inside the logs); log_phi_hat; phi_check (φ̌);
    gradient : ∂ log φ̂ / ∂w per radian, shape (n,); min_excess : smallest δ² − ρ² (Å², > 0 when
    no pair overlaps).
    """

    gamma: float
    log_beta: float
    log_phi_hat: float
    phi_check: float
    gradient: np.ndarray
    min_excess: float


class ChainPotential:
    """The torsion APF of one chain with complete information.

    Parameters
    ----------
    goal : ndarray, shape (2p − 5,), radians
        Goal torsions w_g = [θ_g…, φ_g…].
    lengths : ndarray, shape (p − 1,), Å
    radii : ndarray, shape (p,), Å
    beta_separation : int
        Pairs m < j enter β when j − m ≥ this (2: every pair whose distance can change).
    wrap_phi : bool
        Take φ differences on the shortest arc instead of plainly (method §2 option).
    contact_tier : ``integrate.ContactTier``, optional
        The attraction is then a = γ + scale · Σ ε_c (d_c − d⁰_c)² (deg²) in place of γ, and
        ``PotentialValue.gamma`` is a.
    angle_weights : ndarray (2p − 5,), optional
        Per-angle weights c in γ = Σ c_i (w − w_g)_i².
    """

    def __init__(self, goal, lengths, radii, beta_separation: int = 2, wrap_phi: bool = False,
                 contact_tier=None, angle_weights=None):
        self.goal = np.ascontiguousarray(goal, dtype=float)
        self.lengths = np.require(lengths, dtype=float, requirements=("C", "W"))  # one nerf
        self.radii = np.ascontiguousarray(radii, dtype=float)
        self.p = self.lengths.shape[0] + 1
        self.n_theta = self.p - 2
        if self.goal.shape != (2 * self.p - 5,):
            raise ValueError(f"goal must have 2p−5 = {2 * self.p - 5} angles")
        if self.radii.shape != (self.p,):
            raise ValueError(f"radii must have p = {self.p} entries")
        self.beta_separation = int(beta_separation)
        if self.beta_separation < 1:
            raise ValueError(f"beta_separation must be ≥ 1, not {beta_separation!r}")
        self.wrap_phi = bool(wrap_phi)
        self.contact_tier = contact_tier
        self.angle_weights = (np.zeros(0) if angle_weights is None
                              else np.ascontiguousarray(angle_weights, dtype=float))

    def coords(self, w: np.ndarray) -> np.ndarray:
        """Local-frame coordinates (p, 3), Å, of torsion state w."""
        out = np.empty((self.p, 3))
        w = np.require(w, dtype=float, requirements=("C", "W"))
        _kinematics.nerf(self.lengths, w[: self.n_theta], w[self.n_theta :], out)
        return out

    def evaluate(self, w: np.ndarray, k: float) -> PotentialValue:
        """Value and gradient of log φ̂ at w for exponent k."""
        w = np.ascontiguousarray(w, dtype=float)
        x = self.coords(w)
        forces = np.empty_like(x)
        log_beta, least = _pairs.pair_barrier(x, self.radii, self.beta_separation, forces)
        diff = np.empty_like(w)
        _apf.goal_offsets(w, self.goal, self.n_theta, self.wrap_phi, diff)
        gamma = _apf.weighted_gamma_deg2(diff, self.angle_weights)  # γ itself when unweighted
        grad_s = np.empty_like(w)
        _kinematics.angle_gradient(x, forces, self.n_theta, grad_s)
        grad = np.empty_like(w)
        tier, weight = self.contact_tier, self.angle_weights
        if tier is None and weight.shape[0] == 0:
            _apf.log_potential_gradient(diff, gamma, float(k), grad_s, grad)
        else:
            go_grad = np.zeros_like(w)
            scale = 0.0
            if tier is not None:
                pairs = np.ascontiguousarray(tier.pairs, dtype=np.int64).reshape(-1, 2)
                go_forces = np.empty_like(x)
                scale = float(tier.scale)
                gamma += scale * _apf.contact_term(
                    x, pairs[:, 0].copy(), pairs[:, 1].copy(), np.asarray(tier.distances, float),
                    np.asarray(tier.weights, float), float(tier.range), go_forces)
                _kinematics.angle_gradient(x, go_forces, self.n_theta, go_grad)
            _apf.blended_gradient(diff, weight, gamma, float(k), go_grad, scale, grad_s, grad)
        lph = _apf.log_phi_hat(gamma, float(k), log_beta)
        pc, _ = _apf.phi_check(lph, float(k))
        return PotentialValue(gamma, log_beta, lph, pc, grad, least)

    def log_phi_hat(self, w: np.ndarray, k: float) -> float:
        """log φ̂ at w (the quantity whose gradient gives the descent direction)."""
        return self.evaluate(w, k).log_phi_hat

    def phi_check(self, w: np.ndarray, k: float) -> float:
        """φ̌ at w, in [0, 1)."""
        return self.evaluate(w, k).phi_check

    def phi_check_gradient(self, w: np.ndarray, k: float) -> np.ndarray:
        """∇φ̌ = (φ̌/k)(1 − σ) ∇ log φ̂, per radian."""
        v = self.evaluate(w, k)
        _, sig = _apf.phi_check(v.log_phi_hat, float(k))
        return (v.phi_check / k) * (1.0 - sig) * v.gradient


def adapt_k(gamma: float, k: float, log_beta: float, gamma_tol: float = 1.0) -> float:
    """Appendix A as method §2 reads it: while φ̂ ≤ 1 and γ > gamma_tol (deg²), double k."""
    return _apf.adapted_k(float(gamma), float(k), float(log_beta), float(gamma_tol))
