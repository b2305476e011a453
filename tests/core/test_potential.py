import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from conftest import ROOT

from foldpath.core import ChainPotential, adapt_k
from foldpath.core import _pairs as K
from foldpath.core import geometry as G
from foldpath.protein import load_chain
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


# property tests (hypothesis)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), k=st.sampled_from([1.0, 8.0, 512.0]))
def test_gradient_vs_finite_differences_at_random_states(seed, k):
    rng = np.random.default_rng(seed)
    p = 14
    lengths = np.full(p - 1, 3.8)
    goal = np.concatenate([rng.uniform(1.4, 2.2, p - 2), rng.uniform(0, 2 * math.pi, p - 3)])
    w = goal + rng.normal(scale=0.3, size=goal.shape)
    w[: p - 2] = np.clip(w[: p - 2], 0.5, 3.0)
    pot = ChainPotential(goal, lengths, np.full(p, 1.0))
    v = pot.evaluate(w, k)
    assume(v.min_excess > 0.5)  # overlapping: the potential is not defined there
    h = 1e-6
    fd = np.array([(pot.log_phi_hat(w + h * e, k) - pot.log_phi_hat(w - h * e, k)) / (2 * h) for e in np.eye(len(w))])
    assert np.abs(fd - v.gradient).max() <= 1e-5 * np.abs(fd).max()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_potential_invariant_under_rigid_motion(seed, ):
    rng = np.random.default_rng(seed)
    x = load_chain(ROOT / "data" / "1GB1.pdb").coords
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    y = x @ q.T + rng.normal(scale=50, size=3)
    radii = np.full(len(x), 1.5)
    f1, f2 = np.empty_like(x), np.empty_like(x)
    s1, _ = K.pair_barrier(np.ascontiguousarray(x), radii, 2, f1)
    s2, _ = K.pair_barrier(np.ascontiguousarray(y), radii, 2, f2)
    assert s1 == pytest.approx(s2, rel=1e-12)
    np.testing.assert_allclose(f1 @ q.T, f2, atol=1e-9)
    for a, b in zip(G.torsions_from_coords(x), G.torsions_from_coords(y)):
        d = np.abs(a - b)
        assert np.all(np.minimum(d, 2 * math.pi - d) < 1e-9)


@pytest.mark.parametrize("p, spread", [(40, 3.0), (600, 400.0)])
def test_pair_term_equals_a_plain_sum_of_logs(p, spread):
    """S is summed as the log of running products (logged before they leave 1e±200); against
    Σ log(δ² − ρ²) and its forces by plain numpy, for tight and for far-flung beads."""
    rng = np.random.default_rng(p)
    x = rng.uniform(-spread, spread, size=(p, 3))
    radii = np.full(p, 0.01)
    f = np.empty_like(x)
    s, least = K.pair_barrier(x, radii, 2, f)
    i, j = np.triu_indices(p, 2)
    d = x[i] - x[j]
    e = (d * d).sum(1) - 0.02 ** 2
    assert s == pytest.approx(np.log(e).sum(), rel=1e-12) and least == pytest.approx(e.min())
    ref = np.zeros_like(x)
    np.add.at(ref, i, 2 * d / e[:, None])
    np.add.at(ref, j, -2 * d / e[:, None])
    np.testing.assert_allclose(f, ref, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("scheme, reach", [("uniform", 0.0), ("burial", 0.0), ("loop", 0.0),
                                           ("uniform", 2.0), ("burial", 0.5)])
def test_contact_tier_gradient_matches_central_differences(chains, scheme, reach):
    """log φ̂ with the attraction γ + scale·Σ ε f(d) (f = (d − d⁰)², or r² ln(1 + ((d − d⁰)/r)²)
    with a range r): the analytic gradient (the driver's kernels) against central differences
    of the value."""
    from foldpath.core.integrate import ContactTier
    from foldpath.protein.contacts import native_contacts
    from foldpath.protein.energetics import contact_weights

    ch = chains("1BDD")
    c = native_contacts(ch.coords, 7.0, 3)
    d0 = np.linalg.norm(ch.coords[c[:, 0]] - ch.coords[c[:, 1]], axis=1)
    tier = ContactTier(c, d0, contact_weights(c, ch.n_residues, scheme), 0.7, reach)
    pot = ChainPotential(ch.torsions, ch.lengths, np.full(ch.n_residues, 1.5), contact_tier=tier)
    plain = ChainPotential(ch.torsions, ch.lengths, np.full(ch.n_residues, 1.5))
    rng = np.random.default_rng(5)
    tried = 0
    for _ in range(40):
        w = _random_state(ch, rng, 0.15)
        v = pot.evaluate(w, 4.0)
        if v.min_excess <= 1.0:
            continue
        tried += 1
        assert v.gamma > plain.evaluate(w, 4.0).gamma  # the tier adds a positive term away from the native
        h = 1e-6
        fd = np.array([(pot.log_phi_hat(w + h * e, 4.0) - pot.log_phi_hat(w - h * e, 4.0)) / (2 * h)
                       for e in np.eye(len(w))])
        assert np.abs(fd - v.gradient).max() / np.abs(fd).max() < 1e-5
        if tried == 2:
            break
    assert tried == 2
    assert pot.evaluate(ch.torsions, 4.0).gamma == pytest.approx(0.0, abs=1e-9)  # a = 0 at the native


def test_contact_weights_follow_their_definitions():
    from foldpath.protein.energetics import contact_weights

    c = np.array([[0, 3], [0, 9], [3, 9], [5, 8]])
    np.testing.assert_allclose(contact_weights(c, 10, "uniform"), np.ones(4))
    n = np.array([2, 0, 0, 2, 0, 1, 0, 0, 1, 2])  # each residue's contacts, counted by hand
    burial = np.array([n[0] + n[3], n[0] + n[9], n[3] + n[9], n[5] + n[8]], float)
    np.testing.assert_allclose(contact_weights(c, 10, "burial"), burial * 4 / burial.sum())
    loop = 1 / np.log([3.0, 9.0, 6.0, 3.0])
    np.testing.assert_allclose(contact_weights(c, 10, "loop"), loop * 4 / loop.sum())
    with pytest.raises(ValueError):
        contact_weights(c, 10, "other")


def test_mj_contact_weights_are_the_table_s_energies_at_mean_one():
    from foldpath.protein.energetics import contact_weights
    from foldpath.protein.shipped import data_dir

    rows = [ln.split(",") for ln in (data_dir() / "contact_energies_mj1996.csv").read_text()
            .splitlines() if ln.strip() and not ln.startswith("#")]
    col = {name: k for k, name in enumerate(rows[0][1:])}
    table = {r[0]: [float(v) for v in r[1:]] for r in rows[1:]}
    names = ["LEU", "LYS", "GLY", "ILE", "ASP", "PHE", "ALA", "TRP", "SER", "VAL"]
    c = np.array([[0, 3], [0, 9], [3, 9], [5, 8], [1, 4]])
    e = np.array([-table[names[i]][col[names[j]]] for i, j in c])  # read from the file by hand
    np.testing.assert_allclose(contact_weights(c, 10, "mj", names), e * 5 / e.sum())
    w = contact_weights(c, 10, "mj", names)
    assert w[0] > w[4]  # LEU-ILE (hydrophobic) pulled harder than LYS-ASP
    with pytest.raises(ValueError, match="residue names"):
        contact_weights(c, 10, "mj")


@pytest.mark.parametrize("exponents", [(1.5, 0.0), (0.0, 1.5), (1.0, 2.0)])
def test_angle_weighted_gamma_gradient_matches_central_differences(chains, exponents):
    from foldpath.core.integrate import ContactTier
    from foldpath.protein.contacts import native_contacts
    from foldpath.protein.energetics import angle_weights

    ch = chains("1GB1")
    c = native_contacts(ch.coords, 7.0, 3)
    cw = angle_weights(c, ch.n_residues, *exponents)
    assert cw.shape == (ch.n_dof,) and cw.mean() == pytest.approx(1.0) and cw.std() > 0.1
    d0 = np.linalg.norm(ch.coords[c[:, 0]] - ch.coords[c[:, 1]], axis=1)
    for tier in (None, ContactTier(c, d0, np.ones(len(c)), 0.3)):
        pot = ChainPotential(ch.torsions, ch.lengths, np.full(ch.n_residues, 1.5),
                             contact_tier=tier, angle_weights=cw)
        rng = np.random.default_rng(8)
        for _ in range(40):
            w = _random_state(ch, rng, 0.1)
            v = pot.evaluate(w, 8.0)
            if v.min_excess > 1.0:
                break
        d = np.degrees(w - ch.torsions)
        if tier is None:  # γ is the weighted sum, by hand
            assert v.gamma == pytest.approx(np.sum(cw * d * d))
        h = 1e-6
        fd = np.array([(pot.log_phi_hat(w + h * e, 8.0) - pot.log_phi_hat(w - h * e, 8.0)) / (2 * h)
                       for e in np.eye(len(w))])
        assert np.abs(fd - v.gradient).max() / np.abs(fd).max() < 1e-5


def test_angle_weights_by_hand():
    from foldpath.protein.energetics import angle_weights

    c = np.array([[0, 4], [1, 5]])  # p = 6: θ_0..θ_3 (beads 1-4), φ_0..φ_2 (bonds 1-2, 2-3, 3-4)
    n = np.array([1, 1, 0, 0, 1, 1], float)
    bur = 1 + np.array([n[1], n[2], n[3], n[4], (n[1] + n[2]) / 2, (n[2] + n[3]) / 2, (n[3] + n[4]) / 2])
    np.testing.assert_allclose(angle_weights(c, 6, burial=1.0), bur * 7 / bur.sum())
    # span: the contacts whose distance the angle changes, measured by turning it (a test of
    # the rule "θ_t splits beads ≤ t from ≥ t + 2; φ_t splits ≤ t from ≥ t + 3")
    from foldpath.core import geometry as G

    rng = np.random.default_rng(3)
    w = np.concatenate([rng.uniform(1.5, 2.5, 4), rng.uniform(0, 6, 3)])
    lengths = np.full(5, 3.8)
    x = G.local_coords(lengths, w[:4], w[4:])
    span = []
    for a in range(7):
        w2 = w.copy()
        w2[a] += 0.3
        y = G.local_coords(lengths, w2[:4], w2[4:])
        span.append(sum(abs(np.linalg.norm(x[i] - x[j]) - np.linalg.norm(y[i] - y[j])) > 1e-9 for i, j in c))
    span = 1 + np.array(span, float)
    assert span.tolist() == [2, 3, 3, 2, 2, 3, 2]
    np.testing.assert_allclose(angle_weights(c, 6, span=2.0), span**2 * 7 / (span**2).sum())
    both = bur**0.5 * span
    np.testing.assert_allclose(angle_weights(c, 6, 0.5, 1.0), both * 7 / both.sum())
    assert angle_weights(c, 6) is None


def test_native_stiffness_against_finite_differences_of_the_contact_distances(chains):
    from foldpath.core import geometry as G
    from foldpath.protein.contacts import native_contacts
    from foldpath.protein.energetics import angle_weights, native_stiffness

    ch = chains("1BDD")
    c = native_contacts(ch.coords, 7.0, 3)
    nt = ch.n_residues - 2

    def dist(w):
        x = G.local_coords(ch.lengths, w[:nt], w[nt:])
        return np.linalg.norm(x[c[:, 0]] - x[c[:, 1]], axis=1)

    w, h = ch.torsions, 1e-6
    fd = np.array([np.sum(((dist(w + h * e) - dist(w - h * e)) / (2 * h)) ** 2) for e in np.eye(len(w))])
    got = native_stiffness(ch.coords, c)
    assert np.abs(fd - got).max() < 1e-6 * fd.max()
    cw = angle_weights(c, ch.n_residues, stiffness=1.0, coords=ch.coords)
    want = 1 + got / got.mean()
    np.testing.assert_allclose(cw, want * len(want) / want.sum())
