"""The attractive tier and the log-domain APF (foldpath/core/_apf.py), piece by piece: each
kernel against numpy written from the formula, and every gradient against central differences."""

import math

import numpy as np
import pytest

from foldpath.core import _apf as A

DEG = 180.0 / math.pi


def _state(rng, nt=9, nphi=8):
    w = np.concatenate([rng.uniform(0.2, 3.0, nt), rng.uniform(-7.0, 7.0, nphi)])
    goal = np.concatenate([rng.uniform(0.2, 3.0, nt), rng.uniform(-3.0, 3.0, nphi)])
    return w, goal, nt


@pytest.mark.parametrize("wrap", [False, True])
def test_goal_offsets_are_the_difference_and_wrap_only_the_phis(wrap):
    rng = np.random.default_rng(3)
    w, goal, nt = _state(rng)
    out = np.empty_like(w)
    A.goal_offsets(w, goal, nt, wrap, out)
    d = w - goal
    np.testing.assert_array_equal(out[:nt], d[:nt])
    if not wrap:
        np.testing.assert_array_equal(out, d)
        return
    assert np.all(np.abs(out[nt:]) <= math.pi + 1e-12)  # the shortest arc
    turns = (d[nt:] - out[nt:]) / (2 * math.pi)  # the same angle on the circle
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    assert np.any(np.abs(d[nt:]) > math.pi)  # the case the wrap is for did occur


def test_gamma_in_squared_degrees_plain_and_weighted():
    rng = np.random.default_rng(4)
    diff = rng.normal(size=17)
    c = rng.uniform(0.1, 3.0, 17)
    assert A.gamma_deg2(diff) == pytest.approx(np.sum(np.degrees(diff) ** 2), rel=1e-13)
    assert A.weighted_gamma_deg2(diff, c) == pytest.approx(np.sum(c * np.degrees(diff) ** 2), rel=1e-13)
    assert A.weighted_gamma_deg2(diff, np.empty(0)) == A.gamma_deg2(diff)  # empty: every weight 1


def test_log_phi_hat_and_phi_check_against_the_direct_formulas():
    for gamma, k, log_beta in [(250.0, 1.0, 3.0), (40.0, 4.0, 30.0), (2.0, 8.0, -5.0), (9.0, 1.0, 12.0)]:
        phat = 1000.0 * gamma**k / math.exp(log_beta)  # eq. 3.12 without logs (moderate values)
        lp = A.log_phi_hat(gamma, k, log_beta)
        assert lp == pytest.approx(math.log(phat), rel=1e-12, abs=1e-12)
        check, sigma = A.phi_check(lp, k)
        assert sigma == pytest.approx(phat / (1.0 + phat), rel=1e-12)  # σ(x) = x / (1 + x)
        assert check == pytest.approx((phat / (1.0 + phat)) ** (1.0 / k), rel=1e-12)
    # far out in either direction the log form neither overflows nor loses the value
    lo, s_lo = A.phi_check(-800.0, 2.0)
    hi, s_hi = A.phi_check(800.0, 2.0)
    assert s_lo == 0.0 and lo == pytest.approx(math.exp(-400.0), rel=1e-12)
    assert s_hi == 1.0 and hi == 1.0


def _k_by_doubling_count(gamma, k, log_beta, tol):
    """The smallest k·2^m (m ≥ 0) with log 1000 + k·2^m·log γ > log β, counted upwards."""
    if not (gamma > tol and gamma > 1.0):
        return k
    m = 0
    while math.log(1000.0) + k * 2.0**m * math.log(gamma) <= log_beta and k * 2.0**m < A.K_MAX:
        m += 1
    return k * 2.0**m


def test_adapted_k_is_the_first_doubling_that_lifts_phi_hat_above_one():
    rng = np.random.default_rng(5)
    for _ in range(200):
        gamma = float(np.exp(rng.uniform(-1.0, 9.0)))
        k = float(2.0 ** rng.integers(0, 6))
        log_beta = float(rng.uniform(-20.0, 400.0))
        got = A.adapted_k(gamma, k, log_beta, 1.0)
        assert got == _k_by_doubling_count(gamma, k, log_beta, 1.0)
        if gamma > 1.0:
            assert A.log_phi_hat(gamma, got, log_beta) > 0.0
            if got > k:  # one doubling fewer was not enough
                assert A.log_phi_hat(gamma, got / 2, log_beta) <= 0.0
    # at the boundary: φ̂ = 1 exactly, and just below it, is doubled; just above it is not
    g = math.exp(2.0)
    at_one = math.log(1000.0) + math.log(g)
    assert A.log_phi_hat(g, 1.0, at_one) == 0.0
    assert A.adapted_k(g, 1.0, at_one, 1.0) == 2.0
    assert A.adapted_k(g, 1.0, at_one + 0.25, 1.0) == 2.0
    assert A.adapted_k(g, 1.0, at_one - 0.25, 1.0) == 1.0
    assert A.adapted_k(0.5, 1.0, 500.0, 0.1) == 1.0  # γ ≤ 1: doubling would lower φ̂
    assert A.adapted_k(50.0, 1.0, 500.0, 60.0) == 1.0  # converged: left alone
    assert A.adapted_k(1.0 + 1e-12, 1.0, 1e9, 0.0) == A.K_MAX  # the ceiling ends the loop


def _central(f, w, h=1e-6):
    g = np.empty_like(w)
    for i in range(len(w)):
        a, b = w.copy(), w.copy()
        a[i] += h
        b[i] -= h
        g[i] = (f(a) - f(b)) / (2 * h)
    return g


def test_log_potential_gradient_matches_central_differences():
    rng = np.random.default_rng(6)
    w, goal, nt = _state(rng)
    k = 3.0
    grad_S = rng.normal(size=w.shape)  # ∇ log β, given
    out = np.empty_like(w)
    diff = w - goal
    A.log_potential_gradient(diff, A.gamma_deg2(diff), k, grad_S, out)
    fd = _central(lambda v: k * math.log(np.sum(np.degrees(v - goal) ** 2)), w)
    np.testing.assert_allclose(out, fd - grad_S, rtol=1e-6, atol=1e-8)


def test_contact_term_value_and_forces():
    rng = np.random.default_rng(7)
    x = rng.normal(scale=5.0, size=(12, 3))
    ci = np.array([0, 2, 3, 5, 0, 7], dtype=np.int64)
    cj = np.array([4, 9, 11, 8, 10, 11], dtype=np.int64)
    d0 = rng.uniform(4.0, 8.0, 6)
    eps = rng.uniform(0.5, 2.0, 6)
    G = lambda y: float(np.sum(eps * (np.linalg.norm(y[ci] - y[cj], axis=1) - d0) ** 2))  # noqa: E731
    forces = np.full_like(x, np.nan)
    assert A.contact_term(x, ci, cj, d0, eps, 0.0, forces) == pytest.approx(G(x), rel=1e-12)
    fd = _central(lambda v: G(v.reshape(x.shape)), x.ravel()).reshape(x.shape)
    np.testing.assert_allclose(forces, fd, rtol=1e-6, atol=1e-7)
    assert np.all(forces[[1, 6]] == 0.0)  # beads in no contact feel nothing


def _contacts(rng, p=12):
    x = rng.normal(scale=5.0, size=(p, 3))
    ci = np.array([0, 2, 3, 5, 0, 7], dtype=np.int64)
    cj = np.array([4, 9, 11, 8, 10, 11], dtype=np.int64)
    return x, ci, cj, rng.uniform(4.0, 8.0, 6), rng.uniform(0.5, 2.0, 6)


@pytest.mark.parametrize("r", [0.5, 2.0, 8.0])
def test_ranged_contact_term_value_forces_and_bound(r):
    """G = Σ ε r² ln(1 + ((d − d⁰)/r)²): the value against numpy, the bead forces against
    central differences, and each contact's force along its pair at most ε·r."""
    rng = np.random.default_rng(11)
    x, ci, cj, d0, eps = _contacts(rng)

    def G(y):
        e = np.linalg.norm(y[ci] - y[cj], axis=1) - d0
        return float(np.sum(eps * r * r * np.log1p((e / r) ** 2)))

    forces = np.full_like(x, np.nan)
    assert A.contact_term(x, ci, cj, d0, eps, r, forces) == pytest.approx(G(x), rel=1e-12)
    fd = _central(lambda v: G(v.reshape(x.shape)), x.ravel()).reshape(x.shape)
    np.testing.assert_allclose(forces, fd, rtol=1e-6, atol=1e-7)
    assert np.all(forces[[1, 6]] == 0.0)
    # one contact at a time, stretched far beyond its range: its force is bounded by ε r
    one = np.zeros_like(x)
    for c in range(len(ci)):
        far = x.copy()
        far[cj[c]] = far[ci[c]] + (d0[c] + 50.0 * r) * np.array([1.0, 0.0, 0.0])
        A.contact_term(far, ci[c:c + 1], cj[c:c + 1], d0[c:c + 1], eps[c:c + 1], r, one)
        assert np.linalg.norm(one[ci[c]]) <= eps[c] * r * (1 + 1e-12)
        assert np.linalg.norm(one[ci[c]]) > 0.0


def _harmonic_reference(x, ci, cj, d0, eps, forces):
    """The harmonic contact_term before it had a range, line for line in Python floats."""
    forces[:] = 0.0
    g = 0.0
    for c in range(ci.shape[0]):
        a, b = ci[c], cj[c]
        r0, r1, r2 = (float(x[a, k] - x[b, k]) for k in range(3))
        d = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        e = d - d0[c]
        g += eps[c] * e * e
        if d > 0.0:
            f = 2.0 * eps[c] * e / d
            for k, rk in enumerate((r0, r1, r2)):
                forces[a, k] += f * rk
                forces[b, k] -= f * rk
    return g


def test_contact_term_without_range_is_the_harmonic_one_bit_for_bit():
    """range 0 is the harmonic tier exactly (same value and forces to the last bit); a range far
    beyond every offset approaches it."""
    rng = np.random.default_rng(12)
    x, ci, cj, d0, eps = _contacts(rng)
    x[3] = x[11]  # a pair at distance 0 takes the d > 0 guard
    got, want = np.empty_like(x), np.empty_like(x)
    g = A.contact_term(x, ci, cj, d0, eps, 0.0, got)
    assert g == _harmonic_reference(x, ci, cj, d0, eps, want)
    np.testing.assert_array_equal(got, want)
    far = np.empty_like(x)
    assert A.contact_term(x, ci, cj, d0, eps, 1e6, far) == pytest.approx(g, rel=1e-9)
    np.testing.assert_allclose(far, got, rtol=1e-9, atol=1e-12)
    near = np.empty_like(x)
    assert A.contact_term(x, ci, cj, d0, eps, 1.0, near) < g  # a range lowers every offset's cost


@pytest.mark.parametrize("weighted, scale", [(False, 0.0), (True, 0.0), (True, 25.0), (False, 3.0)])
def test_blended_gradient_matches_central_differences(weighted, scale):
    """a = γ_c + scale·G with G(w) = Σ q_i w_i² standing in for the contact tier, whose
    gradient 2 q w the kernel is handed: the kernel's k ∇a / a − ∇ log β against differences."""
    rng = np.random.default_rng(8)
    w, goal, nt = _state(rng)
    c = rng.uniform(0.2, 2.0, len(w)) if weighted else np.empty(0)
    q = rng.uniform(0.1, 1.0, len(w))
    k = 2.0
    grad_S = rng.normal(size=w.shape)

    def attraction(v):
        d = np.degrees(v - goal) ** 2
        return float(np.sum(c * d if weighted else d) + scale * np.sum(q * v * v))

    diff = w - goal
    out = np.empty_like(w)
    A.blended_gradient(diff, c, attraction(w), k, 2 * q * w, scale, grad_S, out)
    fd = _central(lambda v: k * math.log(attraction(v)), w)
    np.testing.assert_allclose(out, fd - grad_S, rtol=1e-6, atol=1e-8)
    if not weighted and scale == 0.0:  # the plain tier: the same as log_potential_gradient
        plain = np.empty_like(w)
        A.log_potential_gradient(diff, A.gamma_deg2(diff), k, grad_S, plain)
        np.testing.assert_allclose(out, plain, rtol=1e-13)
