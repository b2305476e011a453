import os
import subprocess
import sys

import numba
import numpy as np
import pytest

from foldpath.core import EscapePolicy, StepRule, run_chain
from foldpath.protein import extended_start
from foldpath.protein.synthetic import helix_bundle


@pytest.fixture(scope="module")
def big():
    return helix_bundle(200, seed=3)


def test_synthetic_bundle_is_a_valid_native(big):
    from foldpath.core import geometry as G
    from foldpath.protein.structure import closest_nonbonded

    assert big.n_residues == 200 and len(big.sses) >= 8
    assert closest_nonbonded(big.coords) >= 4.0
    assert G.rmsd(G.local_coords(big.lengths, big.theta, big.phi), big.coords) < 1e-6


def test_parallel_and_serial_kernels_give_identical_paths(big):
    args = (extended_start(big), big.torsions, big.lengths, np.full(200, 1.5))
    kw = dict(rule=StepRule(max_steps=300), escape=EscapePolicy(strategy="none"))
    serial = run_chain(*args, parallel=False, **kw)
    threads = numba.get_num_threads()
    try:
        runs = []
        for t in sorted({1, threads}):
            numba.set_num_threads(t)
            runs.append(run_chain(*args, parallel=True, **kw))
    finally:
        numba.set_num_threads(threads)
    for par in runs:
        assert par.steps == serial.steps
        np.testing.assert_array_equal(par.frames, serial.frames)
        np.testing.assert_array_equal(par.series["gamma"], serial.series["gamma"])
    # and the plain loop (another summation order) follows the same path to rounding
    plain = run_chain(*args, parallel=None, rule=StepRule(max_steps=50), escape=kw["escape"])
    np.testing.assert_allclose(plain.series["gamma"], serial.series["gamma"][:51], rtol=1e-8)


def test_core_import_pulls_no_heavy_dependency():
    code = ("import sys, foldpath.core, foldpath.cli; "
            "bad = [m for m in ('Bio', 'pandas', 'matplotlib', 'dask') if m in sys.modules]; "
            "print(','.join(bad))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == ""


def test_clipped_rule_folds_a_250_bead_bundle():
    from foldpath.protein import FoldParams, fold

    ch = helix_bundle(250)
    res = fold(ch, FoldParams(rule="clipped", frame_stride=50))
    assert res.status == "converged" and res.final_rmsd < 1.0


def test_lever_caps_bound_every_swing():
    from foldpath.core import _steps as K

    ch = helix_bundle(120, seed=1)
    x = np.ascontiguousarray(ch.coords)
    nt = ch.n_residues - 2
    caps = np.empty(ch.n_dof)
    K.lever_caps(x, nt, 0.01, 30.0, caps)
    for t in range(nt):  # θ_t swings beads t+2… about bead t+1
        lever = np.linalg.norm(x[t + 2 :] - x[t + 1], axis=1).max()
        assert caps[t] <= 0.01 + 1e-15 and caps[t] * lever <= 0.01 * 30.0 + 1e-12
    for t in range(ch.n_residues - 3):  # φ_t swings beads t+3… about the bond t+1 → t+2
        lever = np.linalg.norm(x[t + 3 :] - x[t + 2], axis=1).max()
        assert caps[nt + t] * lever <= 0.01 * 30.0 * 1.0001 + 1e-12
    assert caps[0] < 0.01 * 0.5  # the first angles swing the whole chain: tightly capped


def test_k_escape_folds_a_bundle_that_stalls():
    """300 beads from the extended start: the repulsion of all pairs balances the attraction
    long before the goal (stalled with escapes off); doubling k at the stall folds it."""
    from foldpath.core import geometry as G

    ch = helix_bundle(300)
    args = (extended_start(ch), ch.torsions, ch.lengths, np.full(300, 1.5))
    rule = StepRule(max_steps=3000)
    r = run_chain(*args, rule=rule, escape=EscapePolicy(strategy="none", stall_window=20))
    assert r.status == "stalled" and r.final_gamma > 1e6
    r = run_chain(*args, rule=rule, escape=EscapePolicy(strategy="k", stall_window=20), frame_stride=10)
    assert r.status == "converged" and r.escapes and all(e["strategy"] == "k" for e in r.escapes)
    k = r.series["k"]
    for e in r.escapes:  # the stall's row holds the doubled k the next step is taken with
        assert k[e["step"]] >= 2 * k[e["step"] - 1]
    nt = 298
    x = G.local_coords(ch.lengths, r.final_w[:nt], r.final_w[nt:])
    assert G.rmsd(x, ch.coords) < 1.0
    i, j = np.triu_indices(300, 2)
    for w in r.frames:
        y = G.local_coords(ch.lengths, w[:nt], w[nt:])
        assert (np.linalg.norm(y[i] - y[j], axis=1) > 3.0).all()


@pytest.mark.integration
def test_synthetic_native_written_as_pdb_loads_back(tmp_path):
    from foldpath.protein import load_chain
    from foldpath.protein.synthetic import main

    out = tmp_path / "syn.pdb"
    old = os.umask(0o022)
    try:
        assert main(["150", "--seed", "2", "--out", str(out)]) == 0
    finally:
        os.umask(old)
    assert out.stat().st_mode & 0o777 == 0o644  # the user's usual permissions, not 0600
    assert [f.name for f in tmp_path.iterdir()] == ["syn.pdb"]
    back, ch = load_chain(out), helix_bundle(150, seed=2)
    assert back.n_residues == 150 and back.sses == ch.sses
    assert np.abs(back.coords - ch.coords).max() < 1e-3  # %8.3f
    assert main(["5", "--out", str(tmp_path / "bad.pdb")]) == 2 and not (tmp_path / "bad.pdb").exists()
