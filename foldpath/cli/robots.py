"""`foldpath robots`: the thesis's robot experiments and the figure set."""

from __future__ import annotations

from pathlib import Path

from .options import values_list


def _check(args) -> None:
    """A ParameterError naming the first option out of range, before anything runs."""
    import math

    from ..errors import ParameterError

    least = 5 if args.scenario == "chain" else 2  # a chain's torsions need five beads
    checks = [
        (args.runs is None or 1 <= args.runs <= 10**6, "--runs must lie in 1…1 000 000"),
        (args.seed >= 0, "--seed must be ≥ 0"),
        (args.robots is None or least <= args.robots <= 10**4,
         f"--robots must lie in {least}…10 000 ({args.scenario})"),
        (1 <= args.max_steps <= 10**8, "--max-steps must lie in 1…100 000 000"),
        (args.workers is None or args.workers >= 1, "--workers must be ≥ 1"),
        (args.tightness is None or (math.isfinite(args.tightness) and args.tightness > 0),
         "--tightness must be finite and > 0"),
        (all(0 <= v <= 1e6 or v == math.inf for v in args.values or ()),  # NaN fails
         "--values must be numbers in 0…1e6, or inf (an unlimited range)"),
    ]
    for ok, message in checks:
        if not ok:
            raise ParameterError(message)


def cmd_robots(args) -> int:
    if args.scenario == "figures":
        from ..errors import ParameterError
        from ..robot_figures import run_figures

        unused = [o for o, v in (("--experiment", args.experiment), ("--robots", args.robots),
                                 ("--values", args.values), ("--tightness", args.tightness),
                                 ("--scheduler", args.scheduler)) if v is not None]
        if unused:  # the thesis's set has its own; taking them silently would mislead
            raise ParameterError(f"robots figures makes the thesis's set of figures: "
                                 f"{', '.join(unused)} do not apply (it takes --runs, --only, "
                                 "--workers, --out)")
        _check(args)

        out = Path(args.out) if args.out else Path("foldpath-out") / "robot-figures"
        only = tuple(v.strip() for v in args.only.split(",")) if args.only else ()
        run_figures(out, runs=args.runs or 100, workers=args.workers, progress=not args.quiet, only=only)
        if not args.quiet:
            print((out / "trends.csv").read_text().rstrip())
            print(f"Wrote {out}/ (index.html, figures.csv, trends.csv, fig*.png/.svg; sweeps/)")
        return 0
    _check(args)
    args.runs = args.runs or 100
    args.experiment = args.experiment or "tightness"
    if args.scenario == "independent":
        from ..robotics.independent import ExperimentSpec, run_experiment

        kw = {"base_tightness": args.tightness} if args.tightness else {}
        spec = ExperimentSpec(experiment=args.experiment, runs=args.runs, seed=args.seed, p=args.robots or 50,
                              max_steps=args.max_steps, values=args.values or (), **kw)
    else:
        from ..robotics.chain import ChainExperimentSpec as ExperimentSpec
        from ..robotics.chain import run_chain_experiment as run_experiment

        spec = ExperimentSpec(experiment=args.experiment, runs=args.runs, seed=args.seed, p=args.robots or 15,
                              max_steps=args.max_steps, values=args.values or ())
    out = Path(args.out) if args.out else Path("foldpath-out") / f"robots-{args.scenario}-{args.experiment}"
    from ..protein.output import check_folder_path

    check_folder_path(out)
    from ..plot import write_sweep_figure

    run_experiment(spec, out, workers=args.workers, scheduler=args.scheduler, progress=not args.quiet,
                   figures=write_sweep_figure)
    if not args.quiet:
        print((out / "summary.csv").read_text().rstrip())
        print(f"Wrote {out}/ (runs.csv, summary.csv, {args.experiment}.png)")
    return 0


def register(sub) -> None:
    rb = sub.add_parser(
        "robots", help="the thesis's robot experiments (Ch. 2 independent, Ch. 3 chains)",
        description="independent|chain: sweep one parameter over many random starts and write "
                    "runs.csv (one row per run), summary.csv (mean, std, success rate per value) "
                    "and a plot of the metric against the swept value. figures: every figure of "
                    "Chs. 2 and 3 (Figs. 2.3-2.8, 3.4-3.7) and success and collisions against the "
                    "number of robots and the sensing range, with 95 % intervals, as PNG/SVG, "
                    "figures.csv, trends.csv and index.html. Resumable and parallel like foldpath "
                    "batch.")
    rb.add_argument("scenario", choices=["independent", "chain", "figures"])
    rb.add_argument("--experiment", choices=["tightness", "noise", "range", "range-noise"],
                    default=None, help="the swept quantity (default tightness)")
    rb.add_argument("--runs", type=int, default=None,
                    help="random starts per swept value (default 100; the thesis: 100 for Ch. 2, "
                         "200 for Ch. 3)")
    rb.add_argument("--only", metavar="FIG,…", help="figures: only these (e.g. fig2_3,fig3_4)")
    rb.add_argument("--seed", type=int, default=0)
    rb.add_argument("--robots", type=int, default=None, help="number of robots (default 50; chain: 15)")
    rb.add_argument("--values", type=values_list, default=None,
                    help="comma-separated swept values instead of the thesis's")
    rb.add_argument("--tightness", type=float, default=None,
                    help="goal tightness of the noise and range sweeps (default: the thesis's 5.485 "
                         "for 50 robots; chains 10.001)")
    rb.add_argument("--max-steps", type=int, default=5000)
    rb.add_argument("--workers", type=int, default=None)
    rb.add_argument("--scheduler", metavar="ADDRESS")
    rb.add_argument("--out", metavar="DIR")
    rb.add_argument("--quiet", action="store_true")
    rb.set_defaults(func=cmd_robots)
