"""Which reading of the thesis's robot chapters gives its stated trends? Prints markdown tables.

    python benchmarks/study_robot_readings.py [--runs 40] [--out DIR]

For each trend the text states (Figs. 2.3, 2.4, 2.6, 3.4), every reading the text leaves open
is run with ``--runs`` random starts per swept value; the table gives the per-value means with
their 95 % intervals, the least-squares slope with its interval, and the verdict
(foldpath.robotics.trends). The sweeps are resumable folders under DIR (default a temporary one).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import pandas as pd

from foldpath.robotics.chain import ChainExperimentSpec, run_chain_experiment
from foldpath.robotics.independent import ExperimentSpec, run_experiment
from foldpath.robotics.trends import level_means, slope, trend

# (name, thesis's statement, kind, experiment, metric, readings to try)
INDEPENDENT_READINGS = {
    "default": {},
    "own γ": {"gamma": "own"},
    "noisy own reading": {"noise_on": "all"},
    "fixed dt 0.05": {"dt": 0.05},
    "per-level starts": {"starts": "per-level"},
    "own γ, noisy own reading": {"gamma": "own", "noise_on": "all"},
}
TRENDS = [
    ("Fig. 2.3", "nrl falls as goals get tighter", "independent", "tightness", "nrl",
     ["default", "own γ", "fixed dt 0.05", "per-level starts"]),
    ("Fig. 2.4", "nrl rises with noise", "independent", "noise", "nrl",
     ["default", "own γ", "noisy own reading", "own γ, noisy own reading", "fixed dt 0.05"]),
    ("Fig. 2.5", "nrc rises with noise", "independent", "noise", "nrc",
     ["default", "noisy own reading", "own γ, noisy own reading"]),
    ("Fig. 2.6", "nrl falls as the sensing range grows", "independent", "range", "nrl",
     ["default", "own γ", "fixed dt 0.05"]),
    ("Fig. 2.7", "nrc rises with the sensing range (noisy)", "independent", "range-noise", "nrc",
     ["default", "noisy own reading", "own γ, noisy own reading"]),
    ("Fig. 2.8", "nrl vs range with noise like Fig. 2.6", "independent", "range-noise", "nrl",
     ["default", "own γ", "noisy own reading", "own γ, noisy own reading"]),
    ("Fig. 3.4", "nal falls as goals get tighter (loosest an exception)", "chain", "tightness", "nal",
     ["random", "open", "compact"]),
    ("Fig. 3.5", "nrc rises with noise", "chain", "noise", "nrc", ["random"]),
    ("Fig. 3.6", "nal rises with noise", "chain", "noise", "nal", ["random"]),
    ("Fig. 3.7", "nal rises with the sensing range", "chain", "range", "nal", ["random"]),
]


def run(kind, experiment, reading, runs, root: Path):
    folder = root / f"{kind}-{experiment}-{reading.replace(' ', '_').replace(',', '')}"
    if kind == "independent":
        spec = ExperimentSpec(experiment=experiment, runs=runs, **INDEPENDENT_READINGS[reading])
        run_experiment(spec, folder, progress=False)
    else:
        spec = ChainExperimentSpec(experiment=experiment, runs=runs, starts=reading)
        run_chain_experiment(spec, folder, progress=False)
    return pd.read_csv(folder / "runs.csv")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--out", default=None)
    ap.add_argument("--only", default=None, help="comma-separated figure names, e.g. 'Fig. 2.3'")
    args = ap.parse_args()
    root = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="foldpath-readings-"))
    print(f"{args.runs} runs per value; folders in {root}\n")
    print("| figure | thesis | reading | per value: mean ± 95 % CI | slope [95 % CI] | verdict | converged |")
    print("|---|---|---|---|---|---|---|")
    for fig, claim, kind, experiment, metric, readings in TRENDS:
        if args.only and fig not in args.only.split(","):
            continue
        for reading in readings:
            t0 = time.perf_counter()
            df = run(kind, experiment, reading, args.runs, root)
            x = "tightness" if experiment == "tightness" else "value"
            m = level_means(df, metric, x)
            cells = " / ".join(f"{r['mean']:.3g}±{r['ci']:.2g}" for _, r in m.iterrows())
            b, lo, hi = slope(df[x], df[metric])
            print(f"| {fig} | {claim} | {reading} | {cells} | {b:.3g} [{lo:.3g}, {hi:.3g}] | "
                  f"{trend(df, metric, x)} | {100 * df['success'].mean():.0f} % |"
                  f"  <!-- {time.perf_counter() - t0:.0f} s -->", flush=True)


if __name__ == "__main__":
    main()
