"""Independent spherical robots in a spherical workspace (thesis Ch. 2).

Scenario: p robots of radius ρ (default 50 robots, ρ = 1), goal configurations at chosen
tightness (eq. 2.7) made by scaling one random packed configuration, and random starts on a
sphere enclosing every goal set, reused across scenarios as the thesis does. Metrics: tightness
(2.7), nrl (2.8), nrc (2.10). Experiments sweep tightness, noise variance or sensing range and
write one CSV row per run through the shared resumable executor.

Units: lengths in robot radii (ρ = 1 unless given), noise as a variance in those units².
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..core.integrate import REAL_TYPES, compile_free_bodies, is_real, is_whole, run_free_bodies
from ..errors import ParameterError

__all__ = [
    "tightness", "nrl", "nrc", "packed_configuration", "goals_at_tightness", "sphere_starts",
    "Scenario", "make_scenarios", "run_one", "ExperimentSpec", "run_experiment", "EXPERIMENTS",
    "TIGHTNESS_LEVELS",
]

TIGHTNESS_LEVELS = (4.284, 4.546, 4.999, 5.485, 6.028)
NOISE_LEVELS = (0.01, 0.05, 0.10, 0.15, 0.20)
RANGE_FACTORS = (15, 45, 75, 105, 150, 450)
EXPERIMENTS = ("tightness", "noise", "range", "range-noise")


def tightness(goals: np.ndarray, radii: np.ndarray, scale: float = 1.0) -> float:
    """eq. 2.7: 20000 / log10 Π (|g_i − g_j|² − ρ_ij²); ``scale`` multiplies the result (the
    thesis uses 0.1 for chains)."""
    g = np.asarray(goals, float)
    i, j = np.triu_indices(len(g), 1)
    e = np.sum((g[i] - g[j]) ** 2, axis=1) - (radii[i] + radii[j]) ** 2
    if np.any(e <= 0):
        raise ParameterError("goals overlap: tightness undefined")
    return scale * 20000.0 / float(np.sum(np.log10(e)))


def nrl(path_length: np.ndarray, start: np.ndarray, goals: np.ndarray) -> float:
    """eq. 2.8: Σ path lengths / Σ |b_i(0) − g_i|."""
    return float(np.sum(path_length) / np.sum(np.linalg.norm(start - goals, axis=1)))


def nrc(collisions: int, start: np.ndarray, goals: np.ndarray) -> float:
    """eq. 2.10: 1000 N_C / Σ |b_i(0) − g_i|."""
    return float(1000.0 * collisions / np.sum(np.linalg.norm(start - goals, axis=1)))


def packed_configuration(p: int, radius: float = 1.0, seed: int = 0, fraction: float = 0.25) -> np.ndarray:
    """p non-overlapping centres packed at about ``fraction`` volume fraction in a ball (the ball
    grows by 10 % whenever random sequential placement gets stuck)."""
    rng = np.random.default_rng(seed)
    ball = radius * (p / fraction) ** (1 / 3)
    while True:
        pts: list[np.ndarray] = []
        tries = 0
        while len(pts) < p and tries < 20000:
            tries += 1
            c = rng.uniform(-ball, ball, 3)
            if np.linalg.norm(c) > ball - radius:
                continue
            if pts and np.min(np.linalg.norm(np.array(pts) - c, axis=1)) < 2.2 * radius:
                continue
            pts.append(c)
        if len(pts) == p:
            x = np.array(pts)
            return x - x.mean(axis=0)
        ball *= 1.1


def goals_at_tightness(base: np.ndarray, radii: np.ndarray, target: float) -> tuple[np.ndarray, float]:
    """Scale ``base`` so its tightness is ``target`` (bisection); returns (goals, achieved)."""
    i, j = np.triu_indices(len(base), 1)
    d2 = np.sum((base[i] - base[j]) ** 2, axis=1)
    r2 = (radii[i] + radii[j]) ** 2
    lo = math.sqrt(np.max(r2 / d2)) * (1 + 1e-9)

    def t(s):
        e = s * s * d2 - r2
        return 20000.0 / np.sum(np.log10(e)) if np.all(e > 0) else np.inf

    hi = lo * 2
    while not (0 < t(hi) < target) and hi < 1e6:
        hi *= 2
    a = lo * (1 + 1e-6)
    while not (t(a) > target or t(a) < 0) and a < hi:  # the tight end must lie above target
        a = a * 1.0001 + 1e-9
    if t(hi) > target:
        raise ParameterError(f"tightness {target} is out of reach for {len(base)} robots "
                             "(it grows with the number of pairs; the thesis's levels are for 50)")
    for _ in range(200):
        mid = 0.5 * (a + hi)
        v = t(mid)
        if v > target or v < 0:
            a = mid
        else:
            hi = mid
    g = base * hi
    return g, tightness(g, radii)


def sphere_starts(p: int, sphere_radius: float, radii: np.ndarray, n: int, seed: int) -> np.ndarray:
    """n start configurations, p robots each placed at random on a sphere, none overlapping."""
    rng = np.random.default_rng(seed)
    out = np.empty((n, p, 3))
    for k in range(n):
        pts: list[np.ndarray] = []
        while len(pts) < p:
            v = rng.normal(size=3)
            v = sphere_radius * v / np.linalg.norm(v)
            m = len(pts)
            if m and np.min(np.linalg.norm(np.array(pts) - v, axis=1) - radii[:m] - radii[m]) < 0.2:
                continue
            pts.append(v)
        out[k] = pts
    return out


@dataclass
class Scenario:
    """Goal sets (one per tightness level), starts, radii and the workspace radius.

    ``starts`` is (n, p, 3), shared by every level, or (L, n, p, 3), one set per level."""

    levels: tuple
    goals: np.ndarray  # (L, p, 3)
    achieved: tuple
    starts: np.ndarray
    radii: np.ndarray
    workspace_radius: float

    def start(self, level: int, k: int) -> np.ndarray:
        return self.starts[k] if self.starts.ndim == 3 else self.starts[level, k]


START_READINGS = ("shared", "per-level")


def make_scenarios(p: int = 50, runs: int = 100, seed: int = 0, levels=TIGHTNESS_LEVELS,
                   radius: float = 1.0, starts: str = "shared") -> Scenario:
    """Goals at each tightness level (one packed configuration, scaled) and random starts on a
    sphere: ``shared`` — one sphere enclosing every level's goals (3ρ beyond the farthest),
    the same starts for every level, as the thesis says; ``per-level`` — a sphere 3ρ beyond
    each level's own goals (the same random directions, so tighter goals start closer)."""
    if starts not in START_READINGS:
        raise ParameterError(f"starts must be one of {', '.join(START_READINGS)}")
    radii = np.full(p, float(radius))
    base = packed_configuration(p, radius, seed)
    goals, achieved = zip(*(goals_at_tightness(base, radii, t) for t in levels))
    goals = np.array(goals)
    enclose = float(np.max(np.linalg.norm(goals, axis=2))) + 3 * radius
    shared = sphere_starts(p, enclose, radii, runs, seed + 1)
    if starts == "per-level":
        own = [float(np.max(np.linalg.norm(g, axis=1))) + 3 * radius for g in goals]
        # scaled copies of the shared starts; scaling down keeps them apart only while the
        # sphere holds them at ≥ 2ρ + 0.2, so redraw a level whose copy would overlap
        sets = []
        for level, r in enumerate(own):
            s = shared * (r / enclose)
            if _min_pair_gap(s, 2 * radius) <= 0.2:
                s = sphere_starts(p, r, radii, runs, seed + 1 + 1000 * (level + 1))
            sets.append(s)
        shared = np.array(sets)
    return Scenario(tuple(levels), goals, tuple(round(a, 4) for a in achieved), shared, radii,
                    workspace_radius=enclose + 4 * radius)


def _min_pair_gap(starts: np.ndarray, contact: float) -> float:
    i, j = np.triu_indices(starts.shape[1], 1)
    return float(np.min(np.linalg.norm(starts[:, i] - starts[:, j], axis=2)) - contact)


def run_one(goals, start, radii, workspace_radius, sensing=np.inf, noise_variance=0.0, seed=0,
            max_steps=5000, step=0.25, **readings) -> dict:
    """One run: metrics of eqs. 2.7, 2.8, 2.10, success and the smallest gaps along the path.
    ``readings``: gamma, noise_on, dt of :func:`foldpath.core.integrate.run_free_bodies`."""
    if not (is_real(noise_variance) and noise_variance >= 0):
        raise ParameterError(f"noise_variance must be finite and ≥ 0, not {noise_variance!r}")
    try:
        run = run_free_bodies(start, goals, radii, workspace_radius, sensing=sensing,
                              noise_std=math.sqrt(noise_variance), seed=seed, max_steps=max_steps,
                              step=step, frame_stride=max(int(max_steps), 1), **readings)
    except (ValueError, TypeError) as e:  # the core's checks of its inputs, named for this call
        raise ParameterError(f"run_one: {e}") from e
    return {
        "status": run.status,
        "steps": run.steps,
        "success": run.status == "converged",
        "nrl": nrl(run.path_length, start, goals),
        "nrc": nrc(run.collisions, start, goals),
        "collisions": run.collisions,
        "min_gap": float(np.min(run.series["min_gap"])),
        "min_boundary_gap": float(np.min(run.series["min_boundary_gap"])),
        "final_max_goal_distance": float(run.series["max_goal_distance"][-1]),
    }


class SweepSpec:
    """What every experiment spec shares: the swept values (the thesis's unless ``values`` is
    given) and the identity that fixes its results (stored beside runs.csv)."""

    KIND = ""
    DEFAULTS: dict = {}

    def swept(self) -> tuple:
        return tuple(self.values) if self.values else self.DEFAULTS[self.experiment]

    def check_common(self, least_p: int) -> None:
        """The bounds every sweep shares (the command line states them alike): whole numbers
        where counts are meant, a chain or swarm size any experiment could place, and swept
        values that are numbers (an unlimited sensing range: inf)."""
        checks = [
            (is_whole(self.runs) and 1 <= self.runs <= 10**6, "runs must be a whole number in 1…1 000 000"),
            (is_whole(self.seed) and self.seed >= 0, "seed must be a whole number ≥ 0"),
            (is_whole(self.p) and least_p <= self.p <= 10**4,
             f"p must be a whole number in {least_p}…10 000"),
            (is_whole(self.max_steps) and 1 <= self.max_steps <= 10**8,
             "max_steps must be a whole number in 1…100 000 000"),
            (is_real(self.base_tightness) and self.base_tightness > 0,
             "base_tightness must be finite and > 0"),
            (isinstance(self.values, (tuple, list)) and all(
                isinstance(v, REAL_TYPES) and not isinstance(v, bool)
                and (0 <= v <= 1e6 or v == math.inf) for v in self.values),
             "values must be a tuple of numbers in 0…1e6, or inf (an unlimited range)"),
        ]
        for ok, message in checks:
            if not ok:
                raise ParameterError(message)

    def identity(self) -> dict:
        d = asdict(self)
        d["values"] = list(self.swept())
        d["kind"] = self.KIND
        return d


@dataclass(frozen=True)
class ExperimentSpec(SweepSpec):
    """One of the thesis's sweeps. ``runs`` random starts per swept value (shared).

    The readings of the text that it leaves open (docs/method.md §6): ``gamma`` semi-cooperative
    or own; ``noise_on`` others (a robot reads its own position exactly) or all; ``dt`` 0 for the
    normalized step or a fixed time step; ``starts`` shared or per-level (see make_scenarios)."""

    experiment: str = "tightness"
    runs: int = 100
    seed: int = 0
    p: int = 50
    base_tightness: float = 5.485
    medium_noise: float = 0.10
    max_steps: int = 5000
    step: float = 0.25
    values: tuple = field(default=())
    gamma: str = "own"  # chosen by the reading study (docs/method.md §6.1, docs/validation.md)
    noise_on: str = "all"
    dt: float = 0.0
    starts: str = "shared"

    def __post_init__(self):
        if self.experiment not in EXPERIMENTS:
            raise ParameterError(f"unknown experiment {self.experiment!r} ({', '.join(EXPERIMENTS)})")
        self.check_common(least_p=2)
        if not (is_real(self.step) and self.step > 0
                and is_real(self.medium_noise) and self.medium_noise >= 0):
            raise ParameterError("step must be finite and > 0, medium_noise finite and ≥ 0")
        if (self.gamma not in ("semi-cooperative", "own") or self.noise_on not in ("others", "all")
                or not self.dt >= 0 or self.starts not in START_READINGS):
            raise ParameterError("readings: gamma semi-cooperative|own, noise_on others|all, "
                                 "dt ≥ 0, starts shared|per-level")

    def readings(self) -> dict:
        return {"gamma": self.gamma, "noise_on": self.noise_on, "dt": self.dt}

    def figure(self) -> tuple:
        """(x label, metrics, x column) of this sweep's figure."""
        return XLABEL[self.experiment], ("nrl", "nrc") if "noise" in self.experiment else ("nrl",), "value"

    KIND = "robots-independent"
    DEFAULTS = {"tightness": TIGHTNESS_LEVELS, "noise": NOISE_LEVELS, "range": RANGE_FACTORS,
                "range-noise": RANGE_FACTORS}


COLUMNS = ["run", "value", "start", "seed", "status", "steps", "success", "nrl", "nrc",
           "collisions", "min_gap", "min_boundary_gap", "tightness"]


def _task(spec: ExperimentSpec, scen: Scenario, index: int) -> tuple[int, str]:
    values = spec.swept()
    level, start = divmod(index, spec.runs)
    value = values[level]
    ss = np.random.SeedSequence(spec.seed, spawn_key=(index,))
    seed = int(ss.generate_state(1)[0])
    if spec.experiment == "tightness":
        g = scen.goals[level]
        kw = {}
        t = scen.achieved[level]
    else:
        g = scen.goals[0]
        t = scen.achieved[0]
        kw = {"noise": {"noise_variance": value},
              "range": {"sensing": value * float(scen.radii[0])},
              "range-noise": {"sensing": value * float(scen.radii[0]), "noise_variance": spec.medium_noise}}[spec.experiment]
    m = run_one(g, scen.start(level if spec.experiment == "tightness" else 0, start), scen.radii,
                scen.workspace_radius, seed=seed, max_steps=spec.max_steps, step=spec.step,
                **kw, **spec.readings())
    cells = [index, value, start, seed, m["status"], m["steps"], int(m["success"]), f"{m['nrl']:.6f}",
             f"{m['nrc']:.6f}", m["collisions"], f"{m['min_gap']:.6f}", f"{m['min_boundary_gap']:.6f}", f"{t:.4f}"]
    return index, ",".join(str(c) for c in cells) + "\n"


def scenario_for(spec: ExperimentSpec) -> Scenario:
    levels = spec.swept() if spec.experiment == "tightness" else (spec.base_tightness,)
    return make_scenarios(spec.p, spec.runs, spec.seed, levels, starts=spec.starts)


def run_sweep(task, spec, scen, out, columns, summarize, workers=None, client=None,
              scheduler=None, progress=True, desc="robots", figures=None, warm=None) -> Path:
    """Every (swept value, start) pair of ``spec`` through the shared resumable executor; then
    summary.csv, and ``figures(out, spec, summary)`` if given (the CLI passes
    ``foldpath.plot.write_sweep_figure``). ``warm``: what the workers compile, compiled here
    before they start (the executor's default: every specialization)."""
    from ..executor import check_identity, new_folder, run_indexed

    out = Path(out)
    n = len(spec.swept()) * spec.runs
    with new_folder(out, "runs.csv"):
        check_identity(out, spec.identity(), "experiment.json")
        run_indexed(task, (spec, scen), n, out / "runs.csv", ",".join(columns) + "\n",
                    workers=workers, client=client, scheduler=scheduler, progress=progress,
                    desc=desc, warm=warm)
    summ = summarize(out, spec)
    if figures is not None:
        figures(out, spec, summ)
    return out


def summary_table(out: Path, metrics, first=(), lowest=()):
    """Per swept value: runs, success rate, mean and std of each metric, collisions, steps."""
    import pandas as pd

    df = pd.read_csv(out / "runs.csv")
    g = df.groupby("value")
    cols = {"runs": g.size(), "success_rate": g["success"].mean()}
    for m in metrics:
        cols[f"{m}_mean"] = g[m].mean()
        cols[f"{m}_std"] = g[m].std(ddof=1)
    cols["collisions_mean"] = g["collisions"].mean()
    cols["steps_mean"] = g["steps"].mean()
    for k in lowest:
        cols[k] = g[k].min()
    for k in first:
        cols[k] = g[k].first()
    summ = pd.DataFrame(cols).reset_index()
    summ.to_csv(out / "summary.csv", index=False, float_format="%.6g")
    return summ


def run_experiment(spec: ExperimentSpec, out: str | Path, workers=None, client=None,
                   scheduler=None, progress=True, figures=None) -> Path:
    """Run (or resume) an experiment into ``out``: runs.csv, summary.csv (and, through
    ``figures``, <experiment>.png)."""
    return run_sweep(_task, spec, scenario_for(spec), out, COLUMNS, summarize, workers, client,
                     scheduler, progress, "robots", figures, warm=compile_free_bodies)


XLABEL = {"tightness": "tightness (eq. 2.7)", "noise": "noise variance", "range": "sensing range n (μ = nρ)",
          "range-noise": "sensing range n (μ = nρ), noise variance 0.10"}


def summarize(out: Path, spec: ExperimentSpec):
    return summary_table(out, ("nrl", "nrc"), first=("tightness",), lowest=("min_gap",))
