import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import COMPILE_LISTENER

from foldpath.core import _free as F
from foldpath.core.integrate import run_free_bodies
from foldpath.robotics.independent import (
    ExperimentSpec, make_scenarios, nrc, nrl, run_experiment, tightness,
)


def log_phi_hat_i(i, b, goals, radii, rho0, mu, n):
    """eq. 2.6 in logs, written out from the formula: robot i's sensed set, γ_i, β_i."""
    p = len(b)
    S = [j for j in range(p) if j == i or np.linalg.norm(b[i] - b[j]) < mu]
    gamma = sum(np.sum((b[j] - goals[j]) ** 2) for j in S)
    lb = sum(math.log((rho0 - radii[j]) ** 2 - b[j] @ b[j]) for j in S)
    lb += sum(math.log(np.sum((b[m] - b[j]) ** 2) - (radii[m] + radii[j]) ** 2) for m in S for j in S if m < j)
    return n * math.log(gamma) - lb


def _random_state(p, rng, spread=6.0):
    while True:
        b = rng.uniform(-spread, spread, (p, 3))
        d = np.linalg.norm(b[:, None] - b[None], axis=2) + np.eye(p) * 99
        if d.min() > 2.5 and np.linalg.norm(b, axis=1).max() < 9:
            return b


@pytest.mark.parametrize("mu", [np.inf, 7.0])
def test_directions_match_finite_differences(mu):
    rng = np.random.default_rng(1)
    p = 6
    radii = np.ones(p)
    for trial in range(4):
        b = _random_state(p, rng)
        goals = _random_state(p, rng)
        n = np.full(p, 3.0)
        d = np.empty((p, 3))
        gam = np.empty(p)
        F.free_directions(b, b.copy(), goals, F.FreeWorld(radii, 12.0, np.full(p, mu)), n.copy(),
                          F.FreeReading(0.0, False, True, False), d, gam)
        h = 1e-6
        for i in range(p):
            fd = np.empty(3)
            for c in range(3):
                bp, bm = b.copy(), b.copy()
                bp[i, c] += h
                bm[i, c] -= h
                # the sensed set must not change inside the difference
                fd[c] = (log_phi_hat_i(i, bp, goals, radii, 12.0, mu, 3.0) - log_phi_hat_i(i, bm, goals, radii, 12.0, mu, 3.0)) / (2 * h)
            np.testing.assert_allclose(d[i], -fd, rtol=1e-5, atol=1e-8)


def test_complete_information_cost_by_hand_for_two_robots():
    # two robots, radius 1, workspace 10: γ = |b1−g1|² + |b2−g2|², β = (δ² − 4)((9² − |b1|²)(9² − |b2|²))
    b = np.array([[0.0, 0, 0], [3.0, 0, 0]])
    g = np.array([[1.0, 0, 0], [3.0, 2, 0]])
    gamma = 1 + 4
    beta = (9 - 4) * (81 - 0) * (81 - 9)
    for i in range(2):
        assert log_phi_hat_i(i, b, g, np.ones(2), 10.0, np.inf, 2.0) == pytest.approx(2 * math.log(gamma) - math.log(beta))
    # and the kernel's adaptive n makes φ̂ > 1 exactly as eq. 2.6 says
    n = np.ones(2)
    d, gam = np.empty((2, 3)), np.empty(2)
    F.free_directions(b, b.copy(), g, F.FreeWorld(np.ones(2), 10.0, np.full(2, np.inf)), n,
                      F.FreeReading(0.0, True, True, False), d, gam)
    assert np.all(n * math.log(gamma) - math.log(beta) > 0) and np.all(gam == gamma)
    assert np.all((n / 2) * math.log(gamma) - math.log(beta) <= 0)


def test_metrics_by_hand():
    g = np.array([[0.0, 0, 0], [4, 0, 0], [0, 5, 0]])
    r = np.ones(3)
    expect = 20000 / (math.log10(16 - 4) + math.log10(25 - 4) + math.log10(41 - 4))
    assert tightness(g, r) == pytest.approx(expect)
    start = g + [[3, 0, 0], [0, 4, 0], [0, 0, 5]]
    assert nrl(np.array([3.0, 4.0, 5.0]), start, g) == pytest.approx(1.0)
    assert nrc(2, start, g) == pytest.approx(1000 * 2 / 12)


@pytest.fixture(scope="module")
def scen():
    return make_scenarios(50, 2, seed=0)


def test_scenarios_hit_the_thesis_tightness_levels(scen):
    for g, target, got in zip(scen.goals, scen.levels, scen.achieved):
        assert tightness(g, scen.radii) == pytest.approx(target, abs=1e-3)
        assert got == pytest.approx(target, abs=1e-3)
    d = np.linalg.norm(scen.starts[0], axis=1)
    assert np.allclose(d, d[0]) and d[0] < scen.workspace_radius  # starts on a sphere


@pytest.mark.parametrize("level", range(5))
def test_noise_free_runs_never_collide_and_reach_the_goals(scen, level):
    for k in range(2):
        run = run_free_bodies(scen.starts[k], scen.goals[level], scen.radii, scen.workspace_radius)
        assert run.status == "converged" and run.collisions == 0
        assert np.min(run.series["min_gap"]) > 0 and np.min(run.series["min_boundary_gap"]) > 0
        assert np.linalg.norm(run.final - scen.goals[level], axis=1).max() < 0.01 * scen.workspace_radius


def test_noise_is_seeded_and_collisions_are_counted():
    p = 8
    goals = np.array([[2.1 * i, 0, 0] for i in range(p)], float) - [7, 0, 0]
    start = goals[::-1] + [0, 0.3, 0]
    a = run_free_bodies(start, goals, np.ones(p), 30.0, noise_std=1.0, seed=5, max_steps=800)
    b = run_free_bodies(start, goals, np.ones(p), 30.0, noise_std=1.0, seed=5, max_steps=800)
    assert a.collisions == b.collisions and np.array_equal(a.frames, b.frames)
    assert a.collisions > 0  # strong noise and no guard: robots do collide, and it is counted
    assert a.series["collisions"][-1] == a.collisions


@pytest.mark.integration
def test_experiment_resumable_and_worker_independent(tmp_path):
    spec = ExperimentSpec(experiment="noise", runs=2, p=8, values=(0.0, 0.2), max_steps=2000,
                          base_tightness=300.0)  # 28 pairs: tightness scales with the pair count
    from foldpath.plot import write_sweep_figure

    a = run_experiment(spec, tmp_path / "a", workers=1, progress=False, figures=write_sweep_figure)
    b = run_experiment(spec, tmp_path / "b", workers=2, progress=False)
    assert (a / "runs.csv").read_bytes() == (b / "runs.csv").read_bytes()
    assert (a / "summary.csv").exists() and (a / "noise.png").exists()


def test_robotics_never_imports_protein():
    code = "import sys, foldpath.robotics.independent; print('foldpath.protein' in sys.modules, 'Bio' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split() == ["False", "False"]


@pytest.mark.integration
def test_robots_cli(tmp_path, capsys):
    """`foldpath robots independent`: every robot reaches its goal without a collision, the
    summary is the runs' aggregate, and range.png is the sweep figure of that summary."""
    import matplotlib.image as mpimg
    import pandas as pd

    from foldpath.cli import main
    from foldpath.plot import sweep_figure
    from foldpath.robotics.independent import XLABEL

    out = tmp_path / "r"
    assert main(["robots", "independent", "--experiment", "range", "--runs", "2", "--robots", "6",
                 "--values", "5,50", "--tightness", "600", "--out", str(out), "--workers", "1", "--quiet"]) == 0
    runs = pd.read_csv(out / "runs.csv")
    assert sorted(zip(runs["value"], runs["start"])) == [(5.0, 0), (5.0, 1), (50.0, 0), (50.0, 1)]
    assert (runs["status"] == "converged").all() and (runs["success"] == 1).all()  # at the goals
    assert (runs["collisions"] == 0).all() and (runs["min_gap"] > 0).all() and (runs["min_boundary_gap"] > 0).all()
    # Σ path lengths over Σ straight distances: no shorter than straight (less the goal tolerance)
    assert ((runs["nrl"] > 0.99) & (runs["nrl"] < 1.5)).all()
    summ = pd.read_csv(out / "summary.csv")
    for v, g in runs.groupby("value"):
        row = summ[summ["value"] == v].iloc[0]
        assert row["runs"] == len(g) and row["success_rate"] == g["success"].mean()
        assert row["nrl_mean"] == pytest.approx(g["nrl"].mean(), rel=1e-5)
        assert row["nrl_std"] == pytest.approx(g["nrl"].std(ddof=1), rel=1e-4, abs=1e-9)
        assert row["steps_mean"] == pytest.approx(g["steps"].mean()) and row["min_gap"] == pytest.approx(g["min_gap"].min(), rel=1e-5)
    # the figure: NRL mean ± std against the swept value, drawn from that summary
    fig = sweep_figure(summ, XLABEL["range"], ("nrl",))
    (ax,) = fig.axes
    x, y = (np.asarray(v, dtype=float) for v in ax.lines[0].get_data())
    np.testing.assert_allclose(x, summ["value"])
    np.testing.assert_allclose(y, summ["nrl_mean"])
    fig.savefig(tmp_path / "again.png")
    png, again = mpimg.imread(out / "range.png"), mpimg.imread(tmp_path / "again.png")
    assert png.shape == again.shape and png.shape[0] > 100 and len(np.unique(png.reshape(-1, png.shape[2]), axis=0)) > 20
    assert np.abs(png - again).mean() < 1e-3  # the same picture (sub-pixel rounding of the CSV aside)


@pytest.mark.integration
def test_experiment_results_in_memory(tmp_path):
    """foldpath.robotics.experiment returns DataFrames, equal to the folder it can resume into."""
    import pandas as pd

    from foldpath.robotics import ChainExperimentSpec, chain_experiment, experiment, read_experiment

    spec = ExperimentSpec(experiment="noise", runs=2, p=8, values=(0.0, 0.2), max_steps=2000,
                          base_tightness=300.0)
    mem = experiment(spec, workers=1)
    disk = experiment(spec, out=tmp_path / "e", workers=1)
    assert mem.folder is None and len(mem.runs) == 4
    pd.testing.assert_frame_equal(mem.runs, disk.runs)
    pd.testing.assert_frame_equal(read_experiment(tmp_path / "e").summary, disk.summary)
    c = chain_experiment(ChainExperimentSpec(experiment="range", runs=1, values=(7.5,), max_steps=2000),
                         workers=1)
    assert len(c.runs) == 1 and "nal" in c.runs.columns


@pytest.mark.parametrize("gamma", ["semi-cooperative", "own"])
def test_free_robots_follow_the_plain_numpy_reference(gamma):
    from reference import free_robots_reference

    from foldpath.robotics.independent import packed_configuration, sphere_starts

    p = 8
    goals = packed_configuration(p, 1.0, seed=2, fraction=0.08)
    r = float(np.max(np.linalg.norm(goals, axis=1))) + 3
    start = sphere_starts(p, r, np.ones(p), 1, 5)[0]
    run = run_free_bodies(start, goals, np.ones(p), r + 4, max_steps=40, gamma=gamma)
    want = free_robots_reference(start, goals, np.ones(p), r + 4, len(run.frames) - 1,
                                 own_gamma=gamma == "own")
    assert len(run.frames) > 20
    np.testing.assert_allclose(run.frames, want, atol=1e-9)


_SWEEP_COMPILES = """
import sys
import numba.core.event as ev
from foldpath import robot_figures as F
from foldpath.core.integrate import compile_free_bodies
from foldpath.robotics import independent as M
""" + COMPILE_LISTENER + """compile_free_bodies()
print(" ".join(seen) or "-")
seen.clear()
for e in ("tightness", "noise", "range", "range-noise"):
    spec = M.ExperimentSpec(experiment=e, runs=1)
    scen = M.scenario_for(spec)
    for i in range(min(2, len(spec.swept()))):
        M._task(spec, scen, i)
spec = F.ScalingSpec(runs=1)
F._scaling_task(spec, F._scaling_scenarios(spec), 0)
print(" ".join(seen) or "-")
"""


@pytest.mark.integration
def test_the_independent_sweeps_warm_up_leaves_nothing_for_a_run_to_compile(tmp_path):
    """After compile_free_bodies (the independent and scaling sweeps' warm-up before their
    workers start), none of their runs compiles anything, in an empty numba cache. The warm-up
    itself compiles (the listener sees compiles, so the check can fail)."""
    import os

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    warm, runs = subprocess.run([sys.executable, "-c", _SWEEP_COMPILES], env=env,
                                capture_output=True, text=True, check=True).stdout.splitlines()
    assert warm != "-" and runs == "-", (warm, runs)
