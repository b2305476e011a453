"""Pathways are motions: the bead-move cap and the swept guard, checked independently.

The checker (tests/pathcheck.py) shares no code with the kernels: it reads the written
trajectory.pdb, superposes consecutive frames with its own Kabsch, and walks every step's straight
torsion-space segment in 10 sub-steps rebuilt by its own numpy NeRF.
"""

import json

import numpy as np
import pytest
from pathcheck import check_path, kabsch_max_move, read_models

from foldpath.cli import main
from foldpath.core._motion import Sweep, superposed_max_move, swept_clearance
from foldpath.core._kinematics import nerf
from foldpath.protein import FoldParams, fold
from foldpath.protein.energetics import THESIS

TWO_RHO = 3.0


def _fold_cli(path, out, *extra):
    code = main(["fold", str(path), "--out", str(out), "--quiet", *map(str, extra)])
    assert code == 0
    return json.loads((out / "summary.json").read_text()), read_models(out / "trajectory.pdb")


@pytest.fixture(scope="module")
def checked(data_dir, tmp_path_factory):
    """(summary, models, checker's verdict) of a default fold through the CLI, once per protein."""
    cache = {}

    def get(pid):
        if pid not in cache:
            s, models = _fold_cli(data_dir / f"{pid}.pdb", tmp_path_factory.mktemp(pid) / "o")
            cache[pid] = s, models, check_path(models)
        return cache[pid]

    return get


@pytest.mark.integration
@pytest.mark.parametrize("pid", ["1BDD", "2PTL", "1BF4"])
def test_default_path_is_a_motion(pid, checked):
    s, models, c = checked(pid)
    assert s["status"] == "converged" and len(models) == s["steps"] + 1
    # 1.0 Å cap; the written coordinates carry 0.0005 Å of rounding per atom
    assert c["max_move"].max() <= 1.0 + 2e-3
    assert c["closest"].min() > TWO_RHO - 2e-3
    assert s["motion"]["rule"] == "continuous" and s["motion"]["max_bead_move"] <= 1.0
    assert s["motion"]["min_swept_clearance"] > 0


# default paths with escapes; which of them roll an attempt back depends on the machine's floating
# point (2PTL's did on one machine, on another its two flips were kept and 2CI2's and barnase's
# were rolled back)
ROLLBACK_CANDIDATES = ("2PTL", "2CI2", "1A2P", "1TEN")


@pytest.mark.integration
def test_escapes_and_rollbacks_keep_the_guarantee(checked):
    """A path with escapes (flip, walk) and rolled-back attempts stays a motion, because a
    rolled-back attempt is cut out and the path resumes at its stall, a state already on the
    path: checked on the first of ROLLBACK_CANDIDATES whose default path rolls one back."""
    for pid in ROLLBACK_CANDIDATES:
        s, models, c = checked(pid)
        esc = s["escapes"]
        if any(not e["accepted"] for e in esc):
            break
    else:
        pytest.fail(f"no default path of {ROLLBACK_CANDIDATES} rolled an escape attempt back")
    assert {"flip", "random-walk"} & {e["strategy"] for e in esc}
    assert c["max_move"].max() <= 1.0 + 2e-3 and c["closest"].min() > TWO_RHO - 2e-3
    for e in esc:  # each escape starts from a state on the recorded path
        assert e["step"] <= s["steps"]


@pytest.mark.integration
def test_thesis_rule_jumps_and_the_checker_sees_it(data_dir, tmp_path):
    """The checker can fail: the thesis's rule moves protein A's beads by up to 3.3 Å a step."""
    s, models = _fold_cli(data_dir / "1BDD.pdb", tmp_path / "o", "--motion", "thesis",
                         *[f"--{k.replace('_', '-')}={v}" for k, v in THESIS.items()])
    c = check_path(models)
    assert s["motion"]["rule"] == "thesis" and s["steps"] == 193
    assert c["max_move"].max() > 2.0


def test_bead_cap_is_configurable_and_recorded(chains):
    res = fold(chains("1BDD"), FoldParams(bead_cap=0.5))
    moves = res.run.series["max_move"][1:]
    assert res.status == "converged" and moves.max() <= 0.5 + 1e-9
    assert res.params.as_dict()["bead_cap"] == 0.5
    ref = [kabsch_max_move(a, b) for a, b in zip(res.trajectory()[1:], res.trajectory()[:-1])]
    np.testing.assert_allclose(moves, ref, atol=1e-6)


def test_superposed_move_matches_svd_kabsch():
    rng = np.random.default_rng(0)
    for _ in range(50):
        a = rng.normal(size=(30, 3)) * 8
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        q *= np.sign(np.linalg.det(q))
        b = a @ q.T + rng.normal(size=3) + rng.normal(size=(30, 3)) * rng.uniform(0.01, 2)
        assert abs(superposed_max_move(a, b) - kabsch_max_move(a, b)) < 1e-9


def test_superposed_rmsd_matches_biopython():
    from Bio.SVDSuperimposer import SVDSuperimposer

    from foldpath.core._motion import superposed_rmsd

    rng = np.random.default_rng(1)
    sup = SVDSuperimposer()
    for _ in range(50):
        a = rng.normal(size=(40, 3)) * 10
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        b = a @ q.T + rng.normal(size=3) * 20 + rng.normal(size=(40, 3)) * rng.uniform(0.01, 3)
        sup.set(b, a)  # reference, mobile
        sup.run()
        assert abs(superposed_rmsd(a, b) - sup.get_rms()) < 1e-9


def _chain(p, rng):
    lengths = np.full(p - 1, 3.8)
    theta = rng.uniform(1.4, 2.2, p - 2)
    phi = rng.uniform(0, 2 * np.pi, p - 3)
    return lengths, np.concatenate([theta, phi])


def _work(p, n):
    from foldpath.core._motion import MAX_SUBSTEPS

    return (np.empty(n), np.empty((MAX_SUBSTEPS + 1, p, 3)), np.empty(MAX_SUBSTEPS),
            np.empty((p * p, 2), dtype=np.int64), np.empty(p * p))


def test_swept_clearance_is_a_lower_bound_of_the_sampled_motion():
    """Against a dense walk of the segment (200 sub-steps): the certificate never exceeds the
    true closest approach, and is close to it for small steps."""
    rng = np.random.default_rng(3)
    p, nt = 25, 23
    radii = np.full(p, 1.5)
    checked = whole = cut = 0
    for case in range(90):
        lengths, w = _chain(p, rng)
        # the last 30: steps of 0.3-1 Å on chains opened up, so that many are certified whole
        if case >= 60:
            w[:nt] = rng.uniform(2.4, 2.8, nt)
        dw = rng.normal(size=w.size) * rng.uniform(0.001, 0.012)
        x0, x1 = np.empty((p, 3)), np.empty((p, 3))
        nerf(lengths, w[:nt], w[nt:], x0)
        nerf(lengths, (w + dw)[:nt], (w + dw)[nt:], x1)
        total = superposed_max_move(x1, x0)
        clr, n_sub, _ = swept_clearance(w, dw, Sweep(lengths, nt, radii, 2), x0, x1, 0.25, 0.0,
                                        total, _work(p, w.size))
        dense = np.inf
        for t in np.linspace(0, 1, 201):
            x = np.empty((p, 3))
            wt = w + t * dw
            nerf(lengths, wt[:nt], wt[nt:], x)
            i, j = np.triu_indices(p, 2)
            dense = min(dense, (np.linalg.norm(x[i] - x[j], axis=1) - 3.0).min())
        assert clr <= dense + 1e-9
        whole += n_sub == 1 and total > 0.25
        cut += n_sub > 1
        if np.isfinite(clr) and dense < 3:
            # a pair far enough apart is certified with the margin 2·(largest move) + sub-step;
            # a step certified whole (one sub-step, ε = 1.02·total) with the margin 3.02·total
            slack = 3.02 * total if n_sub == 1 else 2 * total + 0.25
            assert dense - clr <= slack + 1e-6
            checked += 1
    assert checked > 10 and whole > 3 and cut > 3


def test_top_eigenvector_by_jacobi_matches_lapack_also_when_degenerate():
    from foldpath.core._motion import _top_eigenvector4

    rng = np.random.default_rng(5)
    for case in range(300):
        q, _ = np.linalg.qr(rng.normal(size=(4, 4)))
        top = 5.0 + (1e-10 * rng.random() if case % 2 else 0.0)  # (nearly) double top eigenvalue
        d = np.array([-3.0, 1.0, 5.0, top]) if case % 3 else rng.normal(size=4) * 4
        m = q @ np.diag(d) @ q.T
        v = np.array(_top_eigenvector4(m.copy()))
        assert abs(np.linalg.norm(v) - 1) < 1e-12
        assert v @ m @ v == pytest.approx(np.linalg.eigvalsh(m)[-1], abs=1e-12)


def test_collinear_beads_superpose_exactly():
    """A straight chain leaves its rotation about its own axis undetermined; any choice moves no
    bead, so the move of a rigidly moved copy is 0 and a shifted bead shows its own shift."""
    a = np.zeros((20, 3))
    a[:, 0] = 3.8 * np.arange(20)
    q, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    b = a @ q.T + [1.0, -2.0, 0.5]
    assert superposed_max_move(a, b) < 1e-9
    c = a.copy()
    c[:, 1] += np.linspace(0, 0.3, 20)
    assert superposed_max_move(c, a) == pytest.approx(kabsch_max_move(c, a), abs=1e-9)


def test_slide_step_stops_closing_the_contact_it_presses_on():
    """The closest pair taken as the one contact: after slide_step the step no longer closes it
    to first order (finite differences of its distance on chains rebuilt by the reference NeRF),
    the step keeps its largest angle; a step that opens it, or no pair near contact, is left
    alone."""
    from reference import kinematics

    from foldpath.core._motion import slide_step

    rng = np.random.default_rng(11)
    p, nt = 20, 18
    lengths = np.full(p - 1, 3.8)
    radii = np.full(p, 1.5)
    i, j = np.triu_indices(p, 2)
    slid_cases = 0
    for _ in range(40):
        w = np.concatenate([rng.uniform(1.2, 2.0, nt), rng.uniform(0, 2 * np.pi, p - 3)])
        x = kinematics(lengths, w[:nt], w[nt:])
        gaps = np.linalg.norm(x[i] - x[j], axis=1) - 3.0
        order = np.argsort(gaps)
        m, k = i[order[0]], j[order[0]]
        one = 0.5 * (gaps[order[0]] + gaps[order[1]])  # only the closest pair is a contact
        step = rng.normal(size=w.size) * 1e-2

        def closing(s):
            h = 1e-6
            a = kinematics(lengths, (w + h * s)[:nt], (w + h * s)[nt:])
            return (np.linalg.norm(a[m] - a[k]) - np.linalg.norm(x[m] - x[k])) / h

        out = step.copy()
        n = slide_step(np.ascontiguousarray(x), out, radii, 2, nt, one, np.zeros((p, 3)), np.empty(w.size))
        if closing(step) < 0:
            assert n >= 1 and abs(closing(out)) < 1e-5 * np.abs(out).max() / 1e-2
            assert np.abs(out).max() == pytest.approx(np.abs(step).max())
            slid_cases += 1
        else:
            assert n == 0 and np.array_equal(out, step)
        out = step.copy()
        assert slide_step(np.ascontiguousarray(x), out, radii, 2, nt, gaps[order[0]] - 1e-3,
                          np.zeros((p, 3)), np.empty(w.size)) == 0
        assert np.array_equal(out, step)
    assert slid_cases >= 10


def test_near_list_gives_the_pair_terms_verdict_on_every_capped_trial(chains):
    """A halved trial is judged on the current state's near pairs only (driver _near_verdict):
    for moves within the bead cap (checked with the checker's own Kabsch) its verdict and least
    excess equal the full pair loop's, here a plain numpy sum over every pair."""
    from foldpath.core._pairs import near_least, near_pairs

    ch = chains("1BDD")
    p, nt = ch.n_residues, ch.n_residues - 2
    radii = np.full(p, 2.1)  # pairs of 4.2 Å: protein A's closest is 4.27, so trials overlap or not
    x0 = np.empty((p, 3))
    nerf(ch.lengths, ch.theta, ch.phi, x0)
    near = np.empty((48 * p, 2), dtype=np.int64)
    n_near = near_pairs(x0, radii, 2, 1.0, near)
    assert 0 < n_near < p * (p - 1) // 2
    i, j = np.triu_indices(p, 2)
    rng = np.random.default_rng(3)
    seen = {True: 0, False: 0}
    for _ in range(300):
        step = rng.normal(0.0, 1.0, ch.torsions.shape[0]) * rng.uniform(0.001, 0.012)
        w = ch.torsions + step
        x1 = np.empty((p, 3))
        nerf(ch.lengths, w[:nt], w[nt:], x1)
        if kabsch_max_move(x1, x0) > 1.0:
            continue
        full = (((x1[i] - x1[j]) ** 2).sum(1) - (radii[i] + radii[j]) ** 2).min()
        least = near_least(x1, radii, near, n_near)
        assert (least <= 0.0) == (full <= 0.0)
        if full <= 0.0:
            assert least == full
        seen[bool(full <= 0.0)] += 1
    assert seen[True] > 10 and seen[False] > 10  # both verdicts exercised


def test_listed_sweep_and_slide_equal_the_full_pair_loops():
    """The driver reads the swept certificate and the sliding contacts from a near list built at
    an earlier state (pairs within ρ_m + ρ_j + skin there). Moved on since by D (superposed), the
    list is good for skin − 2D; given that, the sliding step is exactly the every-pair one, and
    the certificate is the every-pair one wherever it lies below the list's reach, else a
    positive lower bound of it near that reach (also when the skin is too thin to use: then
    every pair is read)."""
    from foldpath.core._motion import slide_step, slide_step_listed, swept_clearance_listed
    from foldpath.core._pairs import near_pairs, near_sublist

    rng = np.random.default_rng(21)
    p, nt = 40, 38
    radii = np.full(p, 1.75)
    listed_used = slid = capped = 0
    for case in range(80):
        lengths, w = _chain(p, rng)
        chain3 = Sweep(lengths, nt, radii, 3)
        xb = np.empty((p, 3))
        nerf(lengths, w[:nt], w[nt:], xb)
        skin = rng.choice([2.0, 4.0, 8.0])
        pairs = np.empty((p * p, 2), dtype=np.int64)
        n_pairs = near_pairs(xb, radii, 3, 0.5 * skin, pairs)
        w = w + rng.normal(size=w.size) * 0.01  # the state the list is now used at
        x0, x1 = np.empty((p, 3)), np.empty((p, 3))
        nerf(lengths, w[:nt], w[nt:], x0)
        eff = skin - 2 * kabsch_max_move(x0, xb) - 1e-6
        dw = rng.normal(size=w.size) * rng.uniform(0.001, 0.01)
        nerf(lengths, (w + dw)[:nt], (w + dw)[nt:], x1)
        total = superposed_max_move(x1, x0)
        full = swept_clearance(w, dw, chain3, x0, x1, 0.25, 0.5, total,
                               _work(p, w.size))
        listed = swept_clearance_listed(w, dw, chain3, x0, x1, 0.25, 0.5, total,
                                        _work(p, w.size), ((pairs, n_pairs, eff),))
        assert listed[1:] == full[1:]
        assert listed[0] == full[0] or 0 < listed[0] < full[0]
        if listed[0] != full[0]:  # capped at the list's reach: skin − margin + shrink
            assert listed[0] >= eff - 3 * total - 0.25 + 0.5
        # an empty list that claims only what holds (every pair lies ≥ gap beyond contact)
        i, j = np.triu_indices(p, 3)
        gap = (np.linalg.norm(x0[i] - x0[j], axis=1) - 3.5).min() - 1e-9
        empty = swept_clearance_listed(w, dw, chain3, x0, x1, 0.25, 0.5, total,
                                       _work(p, w.size), ((pairs[:0], 0, gap),))
        assert empty[0] <= full[0] and (empty[0] > 0) == (full[0] > 0)
        capped += empty[0] < full[0]
        # a tight list of this state's pairs within 3.25 Å, then the near list: the same again
        tight = np.empty_like(pairs)
        n_tight = near_sublist(x0, radii, pairs, n_pairs, 3.25, tight) if eff >= 3.25 else -1
        two = swept_clearance_listed(w, dw, chain3, x0, x1, 0.25, 0.5, total,
                                     _work(p, w.size), ((tight, n_tight, 3.25), (pairs, n_pairs, eff)))
        assert two == listed
        listed_used += full[0] <= eff - (2 * total + 0.25) + 0.5
        if eff > 1.0:
            step = rng.normal(size=w.size) * 1e-2
            a, b = step.copy(), step.copy()
            na = slide_step(x0, a, radii, 3, nt, 1.0, np.zeros((p, 3)), np.empty(w.size))
            nb = slide_step_listed(x0, b, radii, 3, nt, 1.0, np.zeros((p, 3)), np.empty(w.size),
                                   pairs, n_pairs)
            assert na == nb and np.array_equal(a, b)
            slid += na > 0
    # an extended chain, every pair far beyond contact: the empty list's bound is the answer
    lengths = np.full(p - 1, 3.8)
    w = np.concatenate([np.full(nt, np.radians(170.0)), np.full(p - 3, np.pi)])
    dw = rng.normal(size=w.size) * 1e-3
    x0, x1 = np.empty((p, 3)), np.empty((p, 3))
    nerf(lengths, w[:nt], w[nt:], x0)
    nerf(lengths, (w + dw)[:nt], (w + dw)[nt:], x1)
    total = superposed_max_move(x1, x0)
    chain3 = Sweep(lengths, nt, radii, 3)
    full = swept_clearance(w, dw, chain3, x0, x1, 0.25, 0.5, total, _work(p, w.size))
    empty = swept_clearance_listed(w, dw, chain3, x0, x1, 0.25, 0.5, total,
                                   _work(p, w.size), ((np.empty((0, 2), dtype=np.int64), 0, 4.0),))
    assert 4.0 - 3 * total - 0.25 + 0.5 <= empty[0] < full[0]  # skin − margin + shrink
    assert listed_used > 10 and slid > 5 and capped >= 1


def test_summed_step_moves_bound_every_distance_change_since_the_near_list():
    """The driver keeps its near list while the steps' superposed largest moves since the list's
    state add up to less than (skin − need)/2 (``_driver._near_list``): chaining the steps'
    superpositions is one rigid alignment, so no pair distance has changed by more than twice
    that sum. Checked on random walks of a chain against every pair's distance change (numpy)."""
    rng = np.random.default_rng(8)
    p, nt = 30, 28
    for _ in range(20):
        lengths, w = _chain(p, rng)
        x_then = np.empty((p, 3))
        nerf(lengths, w[:nt], w[nt:], x_then)
        i, j = np.triu_indices(p, 2)
        d_then = np.linalg.norm(x_then[i] - x_then[j], axis=1)
        x_prev, drift = x_then.copy(), 0.0
        for _ in range(8):
            w = w + rng.normal(size=w.size) * 0.01
            x = np.empty((p, 3))
            nerf(lengths, w[:nt], w[nt:], x)
            drift += superposed_max_move(x, x_prev)
            change = np.abs(np.linalg.norm(x[i] - x[j], axis=1) - d_then).max()
            assert change <= 2 * drift + 1e-9
            x_prev = x
