"""The robot chapters figure by figure: Figs. 2.3-2.8 and 3.4-3.7, and beyond the thesis the
success rate and collisions against the number of robots and the sensing range.

``run_figures(out, runs)`` runs every sweep it needs into ``out/sweeps/`` (resumable folders of
the shared executor), then writes for each figure a PNG and an SVG with 95 % intervals of the mean
(t·s/√n) as error bars, ``figures.csv`` (every plotted point), ``trends.csv`` (each figure's
stated trend, the measured slope with its interval and the verdict of
:mod:`foldpath.robotics.trends`) and ``index.html`` (one page, images embedded).
"""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .core.integrate import compile_free_bodies
from .errors import ParameterError
from .robotics.independent import (
    SweepSpec, goals_at_tightness, packed_configuration, run_one, run_sweep, sphere_starts,
)
from .robotics.trends import level_means, slope, trend

__all__ = ["FIGURES", "run_figures", "ScalingSpec", "SWEEPS"]

# sweep name → (kind, experiment)
SWEEPS = {
    "independent-tightness": ("independent", "tightness"),
    "independent-noise": ("independent", "noise"),
    "independent-range": ("independent", "range"),
    "independent-range-noise": ("independent", "range-noise"),
    "chain-tightness": ("chain", "tightness"),
    "chain-noise": ("chain", "noise"),
    "chain-range": ("chain", "range"),
    "robots": ("scaling", "robots"),
}

# (file, sweep, metric, x column, x label, what the thesis says)
FIGURES = [
    ("fig2_3", "independent-tightness", "nrl", "tightness", "tightness (eq. 2.7)",
     "nrl and its spread fall as goals get tighter"),
    ("fig2_4", "independent-noise", "nrl", "value", "noise variance", "nrl rises with noise"),
    ("fig2_5", "independent-noise", "nrc", "value", "noise variance", "nrc rises with noise"),
    ("fig2_6", "independent-range", "nrl", "value", "sensing range n (μ = nρ)",
     "nrl falls as the sensing range grows"),
    ("fig2_7", "independent-range-noise", "nrc", "value", "sensing range n, noise variance 0.10",
     "nrc rises with the sensing range"),
    ("fig2_8", "independent-range-noise", "nrl", "value", "sensing range n, noise variance 0.10",
     "nrl like Fig. 2.6 (falls)"),
    ("fig3_4", "chain-tightness", "nal", "tightness", "tightness × 0.1 (eq. 2.7)",
     "nal falls as goals get tighter, the loosest an exception"),
    ("fig3_5", "chain-noise", "nrc", "value", "noise variance (rad²)", "nrc rises with noise"),
    ("fig3_6", "chain-noise", "nal", "value", "noise variance (rad²)", "nal rises with noise"),
    ("fig3_7", "chain-range", "nal", "value", "sensing range n (μ = nρ)",
     "nal rises with the sensing range"),
    ("robots_success", "robots", "success", "value", "number of robots", "(not in the thesis)"),
    ("robots_collisions", "robots", "collisions", "value", "number of robots, noise variance 0.05",
     "(not in the thesis)"),
    ("range_success", "independent-range-noise", "success", "value",
     "sensing range n, noise variance 0.10", "(not in the thesis)"),
    ("range_collisions", "independent-range-noise", "collisions", "value",
     "sensing range n, noise variance 0.10", "(not in the thesis)"),
]

ROBOT_COUNTS = (10, 25, 50, 100, 200, 400)


@dataclass(frozen=True)
class ScalingSpec(SweepSpec):
    """Independent robots against their number: goals packed at the density of the thesis's
    50-robot goals of tightness ``base_tightness``, starts on a sphere 3ρ beyond them, Gaussian
    noise of variance ``noise_variance`` on the readings (so that collisions can happen)."""

    experiment: str = "robots"
    runs: int = 20
    seed: int = 0
    base_tightness: float = 5.485
    noise_variance: float = 0.05
    max_steps: int = 5000
    values: tuple = field(default=())
    gamma: str = "own"  # the readings of ExperimentSpec's defaults
    noise_on: str = "all"

    KIND = "robots-scaling"
    DEFAULTS = {"robots": ROBOT_COUNTS}

    def __post_init__(self):
        if self.runs < 1 or any(int(v) < 2 for v in self.swept()):
            raise ParameterError("runs must be ≥ 1 and every robot count ≥ 2")


def _scaling_scenarios(spec: ScalingSpec) -> dict:
    ones50 = np.ones(50)
    base50 = packed_configuration(50, 1.0, spec.seed)
    g50, _ = goals_at_tightness(base50, ones50, spec.base_tightness)
    scale = float(np.linalg.norm(g50[0] - g50[1]) / np.linalg.norm(base50[0] - base50[1]))
    out = {}
    for p in spec.swept():
        p = int(p)
        goals = packed_configuration(p, 1.0, spec.seed) * scale
        enclose = float(np.max(np.linalg.norm(goals, axis=1))) + 3.0
        starts = sphere_starts(p, enclose, np.ones(p), spec.runs, spec.seed + 1)
        out[p] = (goals, starts, np.ones(p), enclose + 4.0)
    return out


SCALING_COLUMNS = ["run", "value", "start", "seed", "status", "steps", "success", "nrl", "nrc",
                   "collisions", "min_gap"]


def _scaling_task(spec: ScalingSpec, scen: dict, index: int) -> tuple[int, str]:
    level, k = divmod(index, spec.runs)
    p = int(spec.swept()[level])
    goals, starts, radii, ws = scen[p]
    seed = int(np.random.SeedSequence(spec.seed, spawn_key=(index,)).generate_state(1)[0])
    m = run_one(goals, starts[k], radii, ws, noise_variance=spec.noise_variance, seed=seed,
                max_steps=spec.max_steps, gamma=spec.gamma, noise_on=spec.noise_on)
    cells = [index, p, k, seed, m["status"], m["steps"], int(m["success"]), f"{m['nrl']:.6f}",
             f"{m['nrc']:.6f}", m["collisions"], f"{m['min_gap']:.6f}"]
    return index, ",".join(str(c) for c in cells) + "\n"


def _summarize_scaling(out: Path, spec) -> None:
    from .robotics.independent import summary_table

    summary_table(out, ("nrl", "nrc"))


def _run_sweep(name: str, out: Path, runs: int, workers, progress: bool) -> pd.DataFrame:
    kind, experiment = SWEEPS[name]
    folder = out / "sweeps" / name
    if kind == "independent":
        from .robotics.independent import ExperimentSpec, run_experiment

        run_experiment(ExperimentSpec(experiment=experiment, runs=runs), folder, workers=workers,
                       progress=progress)
    elif kind == "chain":
        from .robotics.chain import ChainExperimentSpec, run_chain_experiment

        run_chain_experiment(ChainExperimentSpec(experiment=experiment, runs=runs), folder,
                             workers=workers, progress=progress)
    else:
        spec = ScalingSpec(runs=runs)
        run_sweep(_scaling_task, spec, _scaling_scenarios(spec), folder, SCALING_COLUMNS,
                  _summarize_scaling, workers=workers, progress=progress, desc=name,
                  warm=compile_free_bodies)
    return pd.read_csv(folder / "runs.csv")


def _plot(df: pd.DataFrame, metric: str, x: str, xlabel: str, title: str, path: Path) -> None:
    from .plot import interval_figure

    fig = interval_figure(level_means(df, metric, x), x, metric, xlabel, title)
    for ext in ("png", "svg"):
        fig.savefig(path.with_suffix(f".{ext}"))


def run_figures(out: str | Path, runs: int = 20, workers: int | None = None, progress: bool = True,
                only: tuple = ()) -> Path:
    """Every figure (or those named in ``only``) into ``out``; see the module docstring."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError("exists and is not a folder", str(out))
    if runs < 2:
        raise ParameterError("--runs must be ≥ 2 (an interval needs two runs)")
    figures = [f for f in FIGURES if not only or f[0] in only]
    if not figures:
        raise ParameterError(f"no such figure (choose from {', '.join(f[0] for f in FIGURES)})")
    out.mkdir(parents=True, exist_ok=True)
    data = {}
    for name in dict.fromkeys(f[1] for f in figures):
        data[name] = _run_sweep(name, out, runs, workers, progress)
    points, trends = [], []
    for fid, sweep, metric, x, xlabel, claim in figures:
        df = data[sweep]
        _plot(df, metric, x, xlabel, f"{fid}: {claim}", out / f"{fid}.png")
        m = level_means(df, metric, x)
        for _, r in m.iterrows():
            points.append({"figure": fid, "x": r[x], "n": int(r["n"]), "mean": r["mean"],
                           "std": r["std"], "ci95": r["ci"]})
        b, lo, hi = slope(df[x], df[metric])
        trends.append({"figure": fid, "thesis": claim, "verdict": trend(df, metric, x),
                       "slope": b, "slope_low": lo, "slope_high": hi, "runs": runs,
                       "success_rate": float(df["success"].mean())})
    pd.DataFrame(points).to_csv(out / "figures.csv", index=False, float_format="%.6g")
    tr = pd.DataFrame(trends)
    tr.to_csv(out / "trends.csv", index=False, float_format="%.6g")
    _html(out, figures, tr, runs)
    return out


def _html(out: Path, figures, trends: pd.DataFrame, runs: int) -> None:
    rows = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in (
            r.figure, r.thesis, r.verdict, f"{r.slope:.3g} [{r.slope_low:.3g}, {r.slope_high:.3g}]",
            f"{100 * r.success_rate:.0f} %")) + "</tr>"
        for r in trends.itertuples())
    imgs = "".join(
        f'<figure><img alt="{f[0]}" src="data:image/png;base64,'
        f'{base64.b64encode((out / f"{f[0]}.png").read_bytes()).decode()}"><figcaption>{f[0]}</figcaption></figure>'
        for f in figures)
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>foldpath robot figures</title>"
            "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}td,th{border:1px solid #bbb;"
            "padding:3px 8px;font-size:13px}table{border-collapse:collapse}img{max-width:48%;float:left}"
            "figure{margin:0}</style></head><body><h1>Robot chapters, figure by figure</h1>"
            f"<p>{runs} random starts per swept value; error bars: 95 % interval of the mean.</p>"
            "<table><tr><th>figure</th><th>thesis</th><th>here</th><th>slope [95 % CI]</th>"
            f"<th>converged</th></tr>{rows}</table>{imgs}</body></html>\n")
    tmp = out / "index.html.tmp"
    tmp.write_text(page)
    tmp.replace(out / "index.html")
