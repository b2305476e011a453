"""Order-constrained robot chains with partial information (thesis Ch. 3).

p spherical robots (default 15, radius ρ = 1) linked with a fixed link length λ (default 3ρ). The
intrinsic geometry (θ, φ) follows the torsion APF of ``foldpath.core`` — the very kernel that folds
proteins — with every robot's own potential over the robots whose order lies between the lowest
and highest it senses; the extrinsic pose (b_1, κ) follows eq. 3.13. Metrics: nal (3.14), nrc
(2.10) and tightness scaled by 0.1.

nal: the thesis's numerator integrates signed rates, which would just give the net change; foldpath
integrates |θ̇| and |φ̇| (the angle path length), so nal ≥ 1 and 1 means a straight path in
torsion space. φ differences in the denominator are plain differences of the stored values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core import geometry as G
from ..core.integrate import (PARALLEL_FROM, EscapePolicy, StepRule, compile_drivers, is_real,
                              run_chain)
from ..errors import ParameterError
from .independent import SweepSpec, nrc, run_sweep, summary_table, tightness

__all__ = [
    "ChainScenario", "random_conformation", "make_chain_scenarios", "run_robot_chain", "nal",
    "ChainExperimentSpec", "run_chain_experiment", "CHAIN_TIGHTNESS", "bench_one_chain",
]

CHAIN_TIGHTNESS = (7.964, 10.001, 12.592, 15.077)
CHAIN_NOISE = (0.001, 0.0025, 0.005, 0.01, 0.02)
CHAIN_RANGES = (7.5, 10, 12.5, 15, 20)
GOAL_POSE = np.array([10.0, 5.0, -3.0, 0.4, 0.3, -0.2])


def _feasible(x: np.ndarray, radius: float, margin: float = 0.2) -> bool:
    p = len(x)
    for s in range(2, p):
        if np.min(np.linalg.norm(x[s:] - x[:-s], axis=1)) <= 2 * radius + margin:
            return False
    return True


def random_conformation(p: int, link: float, radius: float, rng: np.random.Generator,
                        theta_deg=(60.0, 170.0), tries: int = 10000) -> np.ndarray:
    """Torsions (2p − 5,) of a random feasible chain: θ uniform in theta_deg, φ uniform."""
    lengths = np.full(p - 1, link)
    for _ in range(tries):
        th = np.radians(rng.uniform(*theta_deg, p - 2))
        ph = rng.uniform(0, 2 * math.pi, p - 3)
        if _feasible(G.local_coords(lengths, th, ph), radius):
            return np.concatenate([th, ph])
    raise ParameterError("no feasible random conformation found")


def chain_tightness(w: np.ndarray, p: int, link: float, radius: float) -> float:
    x = G.local_coords(np.full(p - 1, link), w[: p - 2], w[p - 2 :])
    return tightness(x, np.full(p, radius), scale=0.1)


@dataclass
class ChainScenario:
    levels: tuple
    goals: np.ndarray  # (L, 2p − 5)
    achieved: tuple
    starts: np.ndarray  # (n, 2p − 5)
    p: int
    link: float
    radius: float


# the θ range (degrees) of the random starts: the text says only "random initial configurations"
CHAIN_STARTS = {"random": (60.0, 170.0), "open": (120.0, 178.0), "compact": (40.0, 100.0)}


def make_chain_scenarios(p: int = 15, runs: int = 200, seed: int = 0, levels=CHAIN_TIGHTNESS,
                         link: float = 3.0, radius: float = 1.0, candidates: int = 4000,
                         starts: str = "random") -> ChainScenario:
    """Goal chains whose tightness (×0.1) lies nearest each level, from random feasible chains of
    varying compactness, and ``runs`` random feasible starts shared by every scenario, their θ
    uniform in ``CHAIN_STARTS[starts]`` and φ uniform."""
    if starts not in CHAIN_STARTS:
        raise ParameterError(f"chain starts must be one of {', '.join(CHAIN_STARTS)}")
    rng = np.random.default_rng(seed)
    pool, tight = [], []
    for c in range(candidates):
        lo = 40.0 + 120.0 * (c % 20) / 20  # from compact (small θ) to open chains
        try:
            w = random_conformation(p, link, radius, rng, (lo, min(lo + 40, 178.0)), tries=50)
        except ParameterError:
            continue
        if c % 3 == 0:  # straighter still: φ near 180°
            w[p - 2 :] = math.pi + rng.normal(scale=0.3, size=p - 3)
            if not _feasible(G.local_coords(np.full(p - 1, link), w[: p - 2], w[p - 2 :]), radius):
                continue
        pool.append(w)
        tight.append(chain_tightness(w, p, link, radius))
    tight = np.array(tight)
    goals, achieved = [], []
    for t in levels:
        k = int(np.argmin(np.abs(tight - t)))
        goals.append(pool[k])
        achieved.append(round(float(tight[k]), 3))
    starts = np.array([random_conformation(p, link, radius, rng, CHAIN_STARTS[starts])
                       for _ in range(runs)])
    return ChainScenario(tuple(levels), np.array(goals), tuple(achieved), starts, p, link, radius)


def nal(angle_path: np.ndarray, w0: np.ndarray, wf: np.ndarray) -> float:
    """eq. 3.14 with |θ̇|, |φ̇| (see module docstring)."""
    return float(np.sum(angle_path) / max(np.sum(np.abs(w0 - wf)), 1e-300))


def run_robot_chain(start, goal, p, link=3.0, radius=1.0, sensing=None, noise_variance=0.0, seed=0,
                    max_steps=5000, goal_pose=GOAL_POSE, frame_stride=None) -> tuple[dict, object]:
    """One chain run from torsions ``start`` to ``goal`` and pose 0 → ``goal_pose``."""
    if not (is_real(noise_variance) and noise_variance >= 0 and is_real(link) and link > 0
            and is_real(radius) and radius >= 0):
        raise ParameterError("noise_variance must be finite and ≥ 0, link finite and > 0, radius "
                             "finite and ≥ 0")
    lengths = np.full(p - 1, link)
    radii = np.full(p, radius)
    # with noisy readings γ cannot fall below the noise floor: converged within n·σ² (deg²)
    tol = max(1.0, len(start) * math.degrees(math.sqrt(noise_variance)) ** 2)
    try:
        run = run_chain(
            start, goal, lengths, radii, rule=StepRule(max_steps=max_steps, gamma_tol=tol),
            escape=EscapePolicy(strategy="none", stall_window=10**9), sensing=sensing,
            noise_std=math.sqrt(noise_variance), start_pose=np.zeros(6), goal_pose=goal_pose,
            frame_stride=frame_stride or max(max_steps, 1), contacts=None,
        )
    except (ValueError, TypeError) as e:  # the core's checks of its inputs, named for this call
        raise ParameterError(f"run_robot_chain: {e}") from e
    x0 = G.coords_from_torsions(lengths, start[: p - 2], start[p - 2 :], np.zeros(6))
    xg = G.coords_from_torsions(lengths, goal[: p - 2], goal[p - 2 :], goal_pose)
    nt = p - 2
    xf = G.coords_from_torsions(lengths, run.final_w[:nt], run.final_w[nt:], run.poses[-1])
    metrics = {
        "status": run.status, "steps": run.steps, "success": run.status == "converged",
        "nal": nal(run.angle_path, start, run.final_w), "nrc": nrc(run.collisions, x0, xg),
        "collisions": run.collisions,
        "final_gamma": run.final_gamma,
        "pose_error": float(np.abs(run.poses[-1] - goal_pose).max()),
        "position_error": float(np.linalg.norm(xf - xg, axis=1).max()),
    }
    return metrics, run


@dataclass(frozen=True)
class ChainExperimentSpec(SweepSpec):
    experiment: str = "tightness"
    runs: int = 200
    seed: int = 0
    p: int = 15
    base_tightness: float = 10.001
    max_steps: int = 5000
    values: tuple = field(default=())
    starts: str = "random"  # the θ range of the starts: CHAIN_STARTS

    def __post_init__(self):
        if self.experiment not in ("tightness", "noise", "range"):
            raise ParameterError(f"chain experiments: tightness, noise or range (not {self.experiment!r})")
        if self.starts not in CHAIN_STARTS:
            raise ParameterError(f"chain starts must be one of {', '.join(CHAIN_STARTS)}")
        self.check_common(least_p=5)  # a chain's torsions need five beads

    def figure(self) -> tuple:
        """(x label, metrics, x column) of this sweep's figure."""
        return (XLABEL[self.experiment], ("nal", "nrc") if self.experiment == "noise" else ("nal",),
                "tightness" if self.experiment == "tightness" else "value")

    KIND = "robots-chain"
    DEFAULTS = {"tightness": CHAIN_TIGHTNESS, "noise": CHAIN_NOISE, "range": CHAIN_RANGES}


COLUMNS = ["run", "value", "start", "seed", "status", "steps", "success", "nal", "nrc", "collisions",
           "final_gamma", "pose_error", "tightness"]


def _task(spec: ChainExperimentSpec, scen: ChainScenario, index: int) -> tuple[int, str]:
    level, start = divmod(index, spec.runs)
    value = spec.swept()[level]
    seed = int(np.random.SeedSequence(spec.seed, spawn_key=(index,)).generate_state(1)[0])
    if spec.experiment == "tightness":
        goal, t, kw = scen.goals[level], scen.achieved[level], {}
    else:
        goal, t = scen.goals[0], scen.achieved[0]
        kw = {"noise_variance": value} if spec.experiment == "noise" else {"sensing": value * scen.radius}
    m, _ = run_robot_chain(scen.starts[start], goal, scen.p, scen.link, scen.radius, seed=seed,
                           max_steps=spec.max_steps, **kw)
    cells = [index, value, start, seed, m["status"], m["steps"], int(m["success"]), f"{m['nal']:.6f}",
             f"{m['nrc']:.6f}", m["collisions"], f"{m['final_gamma']:.6g}", f"{m['pose_error']:.3g}", f"{t:.4f}"]
    return index, ",".join(str(c) for c in cells) + "\n"


def scenario_for(spec: ChainExperimentSpec) -> ChainScenario:
    levels = spec.swept() if spec.experiment == "tightness" else (spec.base_tightness,)
    return make_chain_scenarios(spec.p, spec.runs, spec.seed, levels, starts=spec.starts)


XLABEL = {"tightness": "tightness × 0.1 (eq. 2.7)", "noise": "noise variance (rad²)",
          "range": "sensing range n (μ = nρ)"}


def run_chain_experiment(spec: ChainExperimentSpec, out: str | Path, workers=None, client=None,
                         scheduler=None, progress=True, figures=None) -> Path:
    """Run (or resume) a chain experiment into ``out``: runs.csv, summary.csv (and, through
    ``figures``, <experiment>.png)."""
    return run_sweep(_task, spec, scenario_for(spec), out, COLUMNS, summarize, workers, client,
                     scheduler, progress, "chains", figures, warm=lambda: warm_chain_runs(spec.p))


def warm_chain_runs(p: int) -> None:
    """Compile (or load) every chain-driver specialization a chain sweep of ``p`` robots uses,
    before its workers start: the plain run (and the pair loop in blocks from PARALLEL_FROM
    robots on), partial sensing and noisy readings; not the contact tier or the free bodies."""
    compile_drivers(blocks=p >= PARALLEL_FROM, tier=False, free=False)


def summarize(out: Path, spec: ChainExperimentSpec):
    return summary_table(out, ("nal", "nrc"), first=("tightness",))


def bench_one_chain() -> None:
    import time

    scen = make_chain_scenarios(15, 5, seed=0, levels=(10.001,))
    run_robot_chain(scen.starts[0], scen.goals[0], 15)
    t0 = time.perf_counter()
    for k in range(5):
        run_robot_chain(scen.starts[k], scen.goals[0], 15)
    print(f"15-robot chain, complete information: {(time.perf_counter() - t0) / 5:.4f} s per run  target ≤ 0.2 s")
    t0 = time.perf_counter()
    for k in range(5):
        run_robot_chain(scen.starts[k], scen.goals[0], 15, sensing=10.0)
    print(f"15-robot chain, sensing 10ρ:          {(time.perf_counter() - t0) / 5:.4f} s per run")


def bench_chain_sweep() -> None:
    import tempfile
    import time

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_chain_experiment(ChainExperimentSpec(experiment="noise", runs=200, values=(0.01,)),
                             Path(tmp) / "c", progress=False)
        print(f"chain sweep point (200 runs, noise 0.01): {time.perf_counter() - t0:.1f} s  target ≤ 60 s")
