import math
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from foldpath.errors import ParameterError
from foldpath.protein import FoldParams, apply_regions, fold
from foldpath.protein.batch import BatchSpec, run_batch
from foldpath.protein.starts import perturbed_start, start_pool

from conftest import COMPILE_LISTENER, DATA


@pytest.fixture(scope="module")
def bdd(chains):
    ch = apply_regions(chains("1BDD"), preset="thesis")
    ref = fold(ch, FoldParams(min_separation=2))
    pool = start_pool(ref.run.frames, ref.run.frame_steps, ref.run.steps)
    return ch, ref, pool


def test_pool_is_first_40_percent(bdd):
    ch, ref, pool = bdd
    assert len(pool) == math.floor(0.4 * ref.steps) + 1
    np.testing.assert_array_equal(pool[0], ref.run.frames[0])


def test_start_generator_bookkeeping_and_determinism(bdd):
    ch, ref, pool = bdd
    n = ch.n_dof
    nt = ch.n_residues - 2
    M = 4 * math.pi
    seen = []
    for i in range(40):
        st = perturbed_start(pool, ch.torsions, ch.lengths, 1.5, M, seed=7, index=i)
        assert 1 <= st.n_perturbed <= n
        base = pool[st.pool_index]
        assert (np.abs(st.delta) > 0).sum() == st.n_perturbed
        assert np.abs(st.delta).sum() == pytest.approx(M)  # the total magnitude is M
        expect = base + st.delta
        expect[nt:] = np.mod(expect[nt:], 2 * math.pi)
        np.testing.assert_allclose(st.w, expect, atol=1e-12)
        assert np.all((st.w[:nt] > 0) & (st.w[:nt] <= math.pi))
        assert np.all((st.w[nt:] >= 0) & (st.w[nt:] < 2 * math.pi))
        again = perturbed_start(pool, ch.torsions, ch.lengths, 1.5, M, seed=7, index=i)
        np.testing.assert_array_equal(st.w, again.w)
        seen.append(st.n_perturbed)
    assert len(set(seen)) > 10  # N_P really varies over [1, 2p−5]
    other = perturbed_start(pool, ch.torsions, ch.lengths, 1.5, M, seed=8, index=0)
    assert not np.array_equal(other.w, perturbed_start(pool, ch.torsions, ch.lengths, 1.5, M, 7, 0).w)


def test_start_generator_rejects_clashes_and_bad_theta(bdd):
    from foldpath.core import geometry as G

    ch, ref, pool = bdd
    nt = ch.n_residues - 2
    i, j = np.triu_indices(ch.n_residues, 2)
    for idx in range(30):
        st = perturbed_start(pool, ch.torsions, ch.lengths, 1.5, 20 * math.pi, seed=3, index=idx)
        x = G.local_coords(ch.lengths, st.w[:nt], st.w[nt:])
        assert (np.linalg.norm(x[i] - x[j], axis=1) > 3.0).all()
        assert np.all((st.w[:nt] > 0) & (st.w[:nt] <= math.pi))
    assert max(perturbed_start(pool, ch.torsions, ch.lengths, 1.5, 20 * math.pi, 3, k).tries
               for k in range(30)) > 1  # some draws were rejected and redrawn
    with pytest.raises(ParameterError):
        perturbed_start(pool, ch.torsions, ch.lengths, 1.5, -1.0, 3, 0)


@pytest.mark.integration
def test_workers_do_not_change_results(bdd, tmp_path):
    ch = bdd[0]
    spec = BatchSpec(starts=12, seed=1, params=FoldParams(min_separation=2))
    from foldpath.plot import write_batch_figures

    a = run_batch(ch, spec, tmp_path / "w1", workers=1, progress=False, figures=write_batch_figures)
    b = run_batch(ch, spec, tmp_path / "w2", workers=2, progress=False)
    assert (a / "starts.csv").read_bytes() == (b / "starts.csv").read_bytes()
    for f in ("sequences.csv", "formation_table.csv", "gamma_hist.png", "summary.json"):
        assert (a / f).exists()
    # the statistics are the plain ones of starts.csv's converged rows, recomputed here
    import csv
    import statistics

    with open(a / "starts.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] == "converged"]
    with open(a / "formation_table.csv") as fh:
        table = {r["element"]: r for r in csv.DictReader(fh)}
    for key, r in table.items():
        v = [float(x[f"t_{key}"]) for x in rows if x[f"t_{key}"]]
        assert int(r["n_starts"]) == len(v)
        if v:
            assert float(r["mean"]) == pytest.approx(statistics.mean(v), abs=1e-3)
        if len(v) > 1:
            assert float(r["std"]) == pytest.approx(statistics.stdev(v), abs=1e-3)
    seqs = {}
    for x in rows:
        seqs[x["sequence"]] = seqs.get(x["sequence"], 0) + 1
    with open(a / "sequences.csv") as fh:
        got = {r["sequence"]: int(r["count"]) for r in csv.DictReader(fh)}
    assert got == seqs
    from foldpath.protein.stats import load_stats

    frame, summary = load_stats(a)  # the library's view: a DataFrame, not printed text
    assert dict(zip(frame["sequence"], frame["count"])) == seqs
    assert frame["percentage"].sum() == pytest.approx(100.0) and summary["n_starts"] == 12


def test_other_parameters_refused(bdd, tmp_path):
    ch = bdd[0]
    run_batch(ch, BatchSpec(starts=3, seed=1), tmp_path / "b", workers=1, progress=False)
    with pytest.raises(ParameterError, match="other parameters"):
        run_batch(ch, BatchSpec(starts=3, seed=2), tmp_path / "b", workers=1, progress=False)


def test_torn_last_line_is_dropped_on_resume(bdd, tmp_path):
    ch = bdd[0]
    spec = BatchSpec(starts=6, seed=4)
    full = run_batch(ch, spec, tmp_path / "full", workers=1, progress=False)
    part = tmp_path / "part"
    run_batch(ch, BatchSpec(starts=3, seed=4), part, workers=1, progress=False)
    with open(part / "starts.csv", "a") as fh:
        fh.write("3,12345,9,1")  # killed mid-row
    run_batch(ch, spec, part, workers=1, progress=False)
    assert (part / "starts.csv").read_bytes() == (full / "starts.csv").read_bytes()


@pytest.mark.integration
@pytest.mark.slow
def test_sigkill_halfway_then_resume_equals_uninterrupted(tmp_path, data_dir):
    args = [sys.executable, "-m", "foldpath.cli", "batch", str(data_dir / "1BDD.pdb"), "--preset",
            "thesis", "--starts", "60", "--seed", "1", "--workers", "1", "--quiet"]
    subprocess.run(args + ["--out", str(tmp_path / "ref")], check=True)
    out = tmp_path / "killed"
    proc = subprocess.Popen(args + ["--out", str(out)])
    starts = out / "starts.csv"
    deadline = time.time() + 120
    while time.time() < deadline:
        if starts.exists() and starts.read_text().count("\n") > 20:
            break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = starts.read_text().count("\n") - 1
    assert 0 < done < 60, done
    subprocess.run(args + ["--out", str(out)], check=True)
    assert starts.read_bytes() == (tmp_path / "ref" / "starts.csv").read_bytes()


@pytest.mark.integration
@pytest.mark.slow
def test_dask_local_cluster_matches_local_pool(bdd, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    ch = bdd[0]
    spec = BatchSpec(starts=8, seed=5)
    local = run_batch(ch, spec, tmp_path / "local", workers=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = run_batch(ch, spec, tmp_path / "dask", client=client, progress=False)
    assert (local / "starts.csv").read_bytes() == (remote / "starts.csv").read_bytes()


@pytest.mark.integration
def test_stats_reprints_without_recomputing(bdd, tmp_path, capsys):
    from foldpath.cli import main

    ch = bdd[0]
    out = run_batch(ch, BatchSpec(starts=5, seed=1), tmp_path / "s", workers=1, progress=False)
    (out / "batch.json").rename(out / "batch.json.bak")  # stats must not need to refold
    assert main(["stats", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Percentage" in text and "converged starts" in text


_WORKER_COMPILES = """
import sys
from dataclasses import replace
import numba.core.event as ev
from foldpath.api import load
from foldpath.protein.batch import warm_workers
from foldpath.protein.fold import FoldParams, extended_start, fold
chain, params = load(sys.argv[1]), FoldParams()
fold(chain, params)  # the batch's reference fold
""" + COMPILE_LISTENER + """if sys.argv[2] == "warm":
    warm_workers(chain, params)
else:
    fold(chain, replace(params, seed=3), start=extended_start(chain, 160.0, 170.0))
    fold(chain, replace(params, max_steps=1, unfold_work=3000))  # a start the fallback unfolds
print(" ".join(seen) or "-")
"""


@pytest.mark.integration
def test_the_workers_warm_up_leaves_nothing_for_a_start_to_compile(copy_install_cache):
    """A batch's workers compile nothing once the reference fold and ``warm_workers`` ran (in the
    numba cache a fresh install leaves, which holds what a reference fold of protein A compiles:
    test_build_backend): neither a start's forward flow nor the fallback's unfolding. The warm-up
    itself must compile something the reference fold did not (the unfolding's kernels), or the
    listener could not tell a compile from a load and the check could not fail."""
    import os

    pdb = str(DATA / "1BDD.pdb")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(copy_install_cache()))

    def run(how):
        return subprocess.run([sys.executable, "-c", _WORKER_COMPILES, pdb, how], env=env,
                              capture_output=True, text=True, check=True).stdout.split()

    assert run("warm") != ["-"]  # the parent: the reference fold, then the workers' warm-up
    assert run("starts") == ["-"]  # a worker, in the cache the parent left


def test_a_batch_warms_its_workers_with_warm_workers(bdd, tmp_path, monkeypatch):
    """run_batch hands the executor its own warm-up (warm_workers on its chain and parameters),
    not the executor's default of every specialization."""
    from foldpath.protein import batch as batch_mod

    seen = {}

    class Stop(Exception):
        pass

    def capture(*args, **kw):
        seen["warm"] = kw.get("warm")
        raise Stop

    monkeypatch.setattr(batch_mod, "run_indexed", capture)
    spec = BatchSpec(starts=2, params=FoldParams())
    chain = bdd[0]
    with pytest.raises(Stop):
        run_batch(chain, spec, tmp_path / "b", progress=False)
    called = []
    monkeypatch.setattr(batch_mod, "warm_workers", lambda chain, params: called.append(
        (chain, params)))
    seen["warm"]()
    assert called == [(chain, spec.params)]
