import numpy as np
import pytest

from foldpath.core import geometry as G
from foldpath.protein import FoldParams, fold

HARD = ["1TEN", "2PTL", "1A2P", "1BF4"]


@pytest.mark.parametrize("pid", HARD)
def test_stalls_without_escape(chains, pid):
    res = fold(chains(pid), FoldParams(escape="none"))
    assert res.status == "stalled" and res.final_rmsd > 1.0


@pytest.mark.parametrize("pid", HARD)
def test_default_escape_converges_without_overlap(chains, pid):
    ch = chains(pid)
    res = fold(ch, FoldParams(frame_stride=1))
    assert res.status == "converged" and res.final_rmsd < 0.5
    assert any(e["accepted"] for e in res.run.escapes)
    nt = ch.n_residues - 2
    i, j = np.triu_indices(ch.n_residues, 2)
    for w in res.run.frames[::5]:
        x = G.local_coords(ch.lengths, w[:nt], w[nt:])
        assert (np.linalg.norm(x[i] - x[j], axis=1) > 2 * res.radius).all()


def test_escapes_are_reproducible_and_recorded(chains):
    a = fold(chains("1BF4"))
    b = fold(chains("1BF4"))
    assert a.run.escapes == b.run.escapes
    np.testing.assert_array_equal(a.run.first_step, b.run.first_step)
    e = a.run.escapes[0]
    assert set(e) == {"step", "strategy", "gamma_before", "gamma_after", "accepted", "work_steps"}


@pytest.mark.parametrize("pid", ["1BDD", "1GB1", "1SRL", "1SHG", "1UBQ"])
def test_escape_on_and_off_identical_for_thesis_proteins(chains, pid):
    on, off = fold(chains(pid)), fold(chains(pid), FoldParams(escape="none"))
    assert on.sequence == off.sequence and on.steps == off.steps
    np.testing.assert_array_equal(on.run.first_step, off.run.first_step)
