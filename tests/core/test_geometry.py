import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from conftest import SHIPPED

from foldpath.core import geometry as G


@pytest.mark.parametrize("pid", SHIPPED)
def test_round_trip_every_shipped_structure(chains, pid):
    ch = chains(pid)
    x = G.local_coords(ch.lengths, ch.theta, ch.phi)
    assert G.rmsd(x, ch.coords) < 1e-6
    # and with the extrinsic pose the coordinates come back in place, no superposition
    pose = G.pose_from_coords(ch.coords)
    back = G.coords_from_torsions(ch.lengths, ch.theta, ch.phi, pose)
    assert np.abs(back - ch.coords).max() < 1e-6


@pytest.mark.parametrize("pid", ["1BDD", "1GB1", "1TEN"])
def test_angles_match_biopython(chains, pid):
    from Bio.PDB.vectors import Vector, calc_angle, calc_dihedral

    ch = chains(pid)
    v = [Vector(*c) for c in ch.coords]
    theta = [calc_angle(v[i - 1], v[i], v[i + 1]) for i in range(1, len(v) - 1)]
    phi = [calc_dihedral(v[i - 1], v[i], v[i + 1], v[i + 2]) % (2 * math.pi) for i in range(1, len(v) - 2)]
    np.testing.assert_allclose(ch.theta, theta, atol=1e-9)
    d = np.abs(np.asarray(phi) - ch.phi)
    assert np.all(np.minimum(d, 2 * math.pi - d) < 1e-9)
    assert np.all((ch.phi >= 0) & (ch.phi < 2 * math.pi))
    assert np.all((ch.theta > 0) & (ch.theta <= math.pi))


def test_helix_and_strand_angles_as_spec(chains):
    ch = chains("1BDD")
    helix = slice(25, 35)  # inside α2
    assert 80 < np.degrees(ch.theta[helix]).mean() < 100
    assert 30 < np.degrees(ch.phi[helix]).mean() < 70
    # C-alpha pseudo-angles of a β-strand: θ ≈ 120-135°, φ ≈ 195-210° (extended, slightly twisted)
    g = chains("1GB1")
    for s in [s for s in g.sses if s.name.startswith("b")][:2]:  # β1, β2: the interior angles
        inner = slice(s.start + 1, s.end - 2)
        assert 110 < np.degrees(g.theta[inner]).mean() < 140, s.name
        assert 180 < np.degrees(g.phi[inner]).mean() < 230, s.name


def test_pose_rotation_is_a_rotation_and_inverts():
    rng = np.random.default_rng(3)
    for _ in range(20):
        kappa = rng.uniform([-1.5, -3, -3], [1.5, 3, 3])
        r = G.pose_rotation(kappa)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
        np.testing.assert_allclose(G.pose_angles(r), kappa, atol=1e-10)


def test_superpose_recovers_rigid_motion():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(20, 3)) * 5
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    y = x @ q.T + [1.0, -2.0, 3.0]
    assert G.rmsd(y, x) < 1e-10
    assert G.rmsd(y, x, align=False) > 1.0


def test_superposer_is_superpose_onto_one_target_number_for_number():
    """The trajectory's frames are superposed with the target centred once: the same numbers as
    superpose() frame by frame, and Biopython's superposition to rounding."""
    from Bio.SVDSuperimposer import SVDSuperimposer

    rng = np.random.default_rng(2)
    target = rng.normal(size=(50, 3)) * 10 + 30.0
    onto = G.superposer(target)
    sup = SVDSuperimposer()
    for _ in range(20):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        x = target @ q.T + rng.normal(size=3) * 40 + rng.normal(size=(50, 3)) * rng.uniform(0.1, 5)
        got = onto(x)
        assert np.array_equal(got, G.superpose(x, target))
        sup.set(target, x)
        sup.run()
        assert np.allclose(got, sup.get_transformed(), atol=1e-9)


# property tests (hypothesis)


@settings(max_examples=40, deadline=None)
@given(p=st.integers(5, 40), seed=st.integers(0, 2**31 - 1))
def test_random_chain_coords_angles_coords(p, seed):
    rng = np.random.default_rng(seed)
    lengths = rng.uniform(2.8, 4.0, p - 1)
    theta = rng.uniform(0.3, math.pi - 0.05, p - 2)
    phi = rng.uniform(0, 2 * math.pi, p - 3)
    x = G.coords_from_torsions(lengths, theta, phi, pose=rng.normal(size=6))
    t2, f2 = G.torsions_from_coords(x)
    np.testing.assert_allclose(t2, theta, atol=1e-9)
    d = np.abs(f2 - phi)
    assert np.all(np.minimum(d, 2 * math.pi - d) < 1e-9)
    np.testing.assert_allclose(G.bond_lengths(x), lengths, atol=1e-9)
