import math

import numpy as np
import pytest

from foldpath.core import ChainPotential, adapt_k
from foldpath.core import geometry as G
from foldpath.core.potential import sharpen, sigma


def _random_state(ch, rng, spread):
    w = ch.torsions + rng.normal(scale=spread, size=ch.n_dof)
    w[: ch.n_residues - 2] = np.clip(w[: ch.n_residues - 2], 0.3, math.pi - 0.05)
    return w


@pytest.mark.parametrize("pid", ["1BDD", "1GB1"])
@pytest.mark.parametrize("k", [1.0, 64.0])
def test_gradient_matches_central_differences(chains, pid, k):
    ch = chains(pid)
    pot = ChainPotential(ch.torsions, ch.lengths, np.full(ch.n_residues, 1.5))
    rng = np.random.default_rng(11)
    tried = 0
    for _ in range(40):
        w = _random_state(ch, rng, 0.15)
        v = pot.evaluate(w, k)
        if v.min_excess <= 1.0:
            continue  # an overlapping random state: the potential is not defined there
        tried += 1
        h = 1e-6
        fd = np.empty_like(w)
        for i in range(len(w)):
            e = np.zeros_like(w)
            e[i] = h
            fd[i] = (pot.log_phi_hat(w + e, k) - pot.log_phi_hat(w - e, k)) / (2 * h)
        rel = np.abs(fd - v.gradient).max() / np.abs(fd).max()
        assert rel < 1e-5
        if tried == 3:
            break
    assert tried == 3


def test_phi_check_gradient_matches_central_differences():
    # φ̌ itself is saturated (0 or 1 to machine precision) on a protein; a short chain keeps it
    # in the range where its gradient can be checked.
    p = 8
    lengths = np.full(p - 1, 3.8)
    goal = np.array([math.radians(100)] * (p - 2) + [1.0] * (p - 3))
    pot = ChainPotential(goal, lengths, np.full(p, 0.5))
    rng = np.random.default_rng(5)
    w = goal + rng.normal(scale=0.3, size=goal.shape)
    for k in (9.0, 10.0, 11.0):  # log φ̂ ≈ 0 here
        g = pot.phi_check_gradient(w, k)
        h = 1e-6
        fd = np.array([(pot.phi_check(w + h * e, k) - pot.phi_check(w - h * e, k)) / (2 * h)
                       for e in np.eye(len(w))])
        assert np.abs(fd).max() > 1e-4
        assert np.abs(fd - g).max() / np.abs(fd).max() < 1e-5


def test_log_domain_equals_direct_formula_on_a_small_chain():
    rng = np.random.default_rng(2)
    p = 6
    x = np.cumsum(rng.normal(size=(p, 3)) * 2.0 + [3.0, 0, 0], axis=0)
    theta, phi = G.torsions_from_coords(x)
    lengths = G.bond_lengths(x)
    radii = np.full(p, 0.5)
    goal = np.concatenate([theta, phi]) + 0.1
    pot = ChainPotential(goal, lengths, radii)
    k = 2.0
    v = pot.evaluate(np.concatenate([theta, phi]), k)
    gamma = np.sum(np.degrees(np.concatenate([theta, phi]) - goal) ** 2)
    beta = 1.0
    for m in range(p):
        for j in range(m + 2, p):
            beta *= np.sum((x[m] - x[j]) ** 2) - 1.0
    phat = 1000 * gamma**k / beta
    assert v.gamma == pytest.approx(gamma)
    assert v.log_phi_hat == pytest.approx(math.log(phat))
    assert v.phi_check == pytest.approx(sharpen(sigma(phat), k))


def test_adapt_k_doubles_until_phi_hat_exceeds_one():
    # log φ̂ = log 1000 + k log γ − log β; γ = 100 deg², log β = 50 → k log 100 > 50 − 6.9
    k = adapt_k(100.0, 1.0, 50.0)
    assert k == 16.0
    assert math.log(1000) + k * math.log(100) - 50 > 0
    assert math.log(1000) + (k / 2) * math.log(100) - 50 <= 0
    assert adapt_k(0.5, 4.0, 1e4) == 4.0  # γ ≤ 1 deg²: k is left alone
