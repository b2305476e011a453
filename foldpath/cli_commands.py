"""`foldpath batch`, `stats`, `plot`, `report` and `compare`."""

from __future__ import annotations

import math
import sys
from pathlib import Path


def _magnitude(text: str) -> float:
    """Radians; accepts '4pi', '12.566', '20deg'."""
    import argparse

    t = text.strip().lower().replace("π", "pi")
    try:
        if t.endswith("deg"):
            return math.radians(float(t[:-3]))
        if t.endswith("pi"):
            return float(t[:-2] or 1) * math.pi
        return float(t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a magnitude (e.g. 4pi, 12.5, 720deg)")


def cmd_batch(args) -> int:
    from .cli import _load, _params
    from .errors import ParameterError
    from .protein.batch import BatchSpec, run_batch
    from .protein.stats import load_stats

    targets = ([args.structure] if args.structure else []) + (read_list(args.list) if args.list else [])
    if not targets:
        raise ParameterError("name a structure (PDB_OR_ID) or --list FILE")
    params = _params(args, preset_sep=args.preset == "thesis")
    spec = BatchSpec(starts=args.starts, seed=args.seed, magnitude=args.magnitude, params=params)
    many = len(targets) > 1
    for target in targets:
        chain = _load(args, target)
        if args.out:
            out = Path(args.out) / chain.pdb_id if many else Path(args.out)
        else:
            out = Path("foldpath-out") / f"{chain.pdb_id}-batch"
        run_batch(chain, spec, out, workers=args.workers, scheduler=args.scheduler,
                  progress=not args.quiet)
        if not args.quiet:
            table, summary = load_stats(out)
            print(f"{chain.pdb_id}: {args.starts} perturbed starts, magnitude {args.magnitude:.4g} rad, "
                  f"seed {args.seed}; status {summary.get('status_counts')}")
            print(table)
            print(f"Wrote {out}/")
    return 0


def cmd_stats(args) -> int:
    from .protein.stats import load_stats

    table, summary = load_stats(args.dir)
    print(table)
    if summary:
        print(f"status: {summary.get('status_counts')}, needing escapes: "
              f"{summary.get('fraction_needing_escapes', 0):.0%}")
    return 0


def cmd_plot(args) -> int:
    from .plot import FoldRecord, save_batch_figures, save_fold_figures
    from .report import folder_kind

    folder = Path(args.dir)
    kind = folder_kind(folder)
    files = save_fold_figures(FoldRecord.from_dir(folder), folder) if kind == "fold" else save_batch_figures(folder)
    if not args.quiet:
        print("Wrote " + ", ".join(str(f) for f in files))
    return 0


def cmd_report(args) -> int:
    from .report import build_report

    out = build_report(args.dirs, args.out)
    print(f"Wrote {out}/report.html and {out}/report.md")
    return 0


def read_list(path: str) -> list[str]:
    """IDs or paths, one per line; blank lines and # comments ignored."""
    from .errors import ParameterError

    try:
        lines = Path(path).read_text().splitlines()
    except OSError as e:
        raise ParameterError(f"cannot read the list ({e.strerror})", path)
    items = [ln.split("#", 1)[0].strip() for ln in lines]
    items = [i for i in items if i]
    if not items:
        raise ParameterError("the list is empty", path)
    return items


def cmd_compare(args) -> int:
    from .cli import _params
    from .compare import compare_proteins, markdown_table, write_compare
    from .errors import ParameterError

    targets = list(args.targets)
    if args.list:
        targets += read_list(args.list)
    units = None
    if args.experiments:
        from .compare import experiment_targets
        from .protein.experiments import read_experiments

        units = read_experiments(args.experiments)
        if not targets:
            targets = experiment_targets(units)
    if not targets:
        raise ParameterError("name at least one structure (or --list FILE, or --experiments FILE)")
    params = _params(args, preset_sep=False)
    out = Path(args.out)
    log = (lambda m: print(m, file=sys.stderr)) if not args.quiet else None
    rows = compare_proteins(targets, params, starts=args.starts, out=out, workers=args.workers,
                            progress=not args.quiet, log=log, units=units)
    write_compare(rows, out)
    if not args.quiet:
        print(markdown_table(rows))
        print(f"Wrote {out}/compare.csv and {out}/compare.md")
    return 0 if any(r.status != "unavailable" for r in rows) else 2


def _values(text):
    import argparse

    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers")


def cmd_robots(args) -> int:
    if args.scenario == "figures":
        from .robotics.figures import run_figures

        out = Path(args.out) if args.out else Path("foldpath-out") / "robot-figures"
        only = tuple(v.strip() for v in args.only.split(",")) if args.only else ()
        run_figures(out, runs=args.runs or 100, workers=args.workers, progress=not args.quiet, only=only)
        if not args.quiet:
            print((out / "trends.csv").read_text().rstrip())
            print(f"Wrote {out}/ (index.html, figures.csv, trends.csv, fig*.png/.svg; sweeps/)")
        return 0
    args.runs = args.runs or 100
    if args.scenario == "independent":
        from .robotics.independent import ExperimentSpec, run_experiment

        kw = {"base_tightness": args.tightness} if args.tightness else {}
        spec = ExperimentSpec(experiment=args.experiment, runs=args.runs, seed=args.seed, p=args.robots or 50,
                              max_steps=args.max_steps, values=args.values or (), **kw)
    else:
        from .robotics.chain import ChainExperimentSpec as ExperimentSpec
        from .robotics.chain import run_chain_experiment as run_experiment

        spec = ExperimentSpec(experiment=args.experiment, runs=args.runs, seed=args.seed, p=args.robots or 15,
                              max_steps=args.max_steps, values=args.values or ())
    out = Path(args.out) if args.out else Path("foldpath-out") / f"robots-{args.scenario}-{args.experiment}"
    run_experiment(spec, out, workers=args.workers, scheduler=args.scheduler, progress=not args.quiet)
    if not args.quiet:
        print((out / "summary.csv").read_text().rstrip())
        print(f"Wrote {out}/ (runs.csv, summary.csv, {args.experiment}.png)")
    return 0


def add_batch_commands(sub) -> None:
    from .cli import _add_run, _add_selection

    b = sub.add_parser(
        "batch", help="statistics over perturbed starts (Tables 4.3, 4.4, Fig. 4.9)",
        description="Fold many perturbed starts (docs/method.md §5: a member of the first 40% of the "
                    "extended run, N_P random angles perturbed by a total magnitude M) on every "
                    "core or on a Dask cluster, appending each finished start to DIR/starts.csv. "
                    "Rerun the same command to resume. Writes sequences.csv, formation_table.csv, "
                    "gamma_hist.png and summary.json when all starts are done.",
    )
    b.add_argument("structure", metavar="PDB_OR_ID", nargs="?")
    b.add_argument("--list", metavar="FILE",
                   help="IDs or paths, one per line: a batch for each, into DIR/<ID>/ (resumable)")
    _add_selection(b)
    _add_run(b)
    g = b.add_argument_group("batch")
    g.add_argument("--starts", type=int, default=250, help="number of perturbed starts (default 250)")
    g.add_argument("--magnitude", type=_magnitude, default=4 * math.pi,
                   help="total perturbation M in radians; '4pi' and '720deg' work (default 4pi)")
    g.add_argument("--workers", type=int, default=None, help="local processes (default: all cores)")
    g.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://host:8786")
    g.add_argument("--out", metavar="DIR", help="results folder (default foldpath-out/<ID>-batch/)")
    g.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    b.set_defaults(func=cmd_batch, frames=1)
    s = sub.add_parser("stats", help="re-print a batch's statistics from its files",
                       description="Print the sequence table of a batch folder without recomputing.")
    s.add_argument("dir", metavar="DIR")
    s.set_defaults(func=cmd_stats)
    pl = sub.add_parser("plot", help="draw the figures of a fold or batch folder",
                        description="Fold folder: contact_map, snapshots, time_series, contact_formation "
                                    "(Figs. 4.1-4.4); batch folder: sequence_bars (and gamma_hist). "
                                    "PNG and SVG, written into DIR.")
    pl.add_argument("dir", metavar="DIR")
    pl.add_argument("--quiet", action="store_true")
    pl.set_defaults(func=cmd_plot)
    r = sub.add_parser("report", help="one HTML page (and Markdown) for fold and batch folders",
                       description="Self-contained HTML (figures embedded) and Markdown report of one "
                                   "or more fold or batch folders.")
    r.add_argument("dirs", nargs="+", metavar="DIR")
    r.add_argument("--out", default="report", metavar="DIR", help="report folder (default report/)")
    r.set_defaults(func=cmd_report)
    rb = sub.add_parser(
        "robots", help="the thesis's robot experiments (Ch. 2 independent, Ch. 3 chains)",
        description="independent|chain: sweep one parameter over many random starts and write "
                    "runs.csv (one row per run), summary.csv (mean, std, success rate per value) "
                    "and a plot of the metric against the swept value. figures: every figure of "
                    "Chs. 2 and 3 (Figs. 2.3-2.8, 3.4-3.7) and success and collisions against the "
                    "number of robots and the sensing range, with 95%% intervals, as PNG/SVG, "
                    "figures.csv, trends.csv and index.html. Resumable and parallel like foldpath "
                    "batch.")
    rb.add_argument("scenario", choices=["independent", "chain", "figures"])
    rb.add_argument("--experiment", choices=["tightness", "noise", "range", "range-noise"], default="tightness")
    rb.add_argument("--runs", type=int, default=None,
                    help="random starts per swept value (default 100; the thesis: 100 for Ch. 2, "
                         "200 for Ch. 3)")
    rb.add_argument("--only", metavar="FIG,…", help="figures: only these (e.g. fig2_3,fig3_4)")
    rb.add_argument("--seed", type=int, default=0)
    rb.add_argument("--robots", type=int, default=None, help="number of robots (default 50; chain: 15)")
    rb.add_argument("--values", type=_values, default=None,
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
    c = sub.add_parser("compare", help="the comparative study of Table 4.5",
                       description="Fold each protein from the extended start (and, with --starts, "
                                   "a batch of perturbed starts) and set its formation sequence "
                                   "beside the thesis's APF and PRM sequences (data/thesis_table_4_5.csv) "
                                   "with Kendall's tau-b over the items both contain.")
    c.add_argument("targets", nargs="*", metavar="ID_OR_PDB")
    c.add_argument("--list", metavar="FILE", help="more IDs or paths, one per line")
    c.add_argument("--experiments", metavar="FILE",
                   help="score each path against experiment: a CSV of structural units called "
                        "early or late (pdb, chain, unit, residues, stage, evidence, source; "
                        "data/experiments.csv ships one); without targets, every protein in it")
    c.add_argument("--starts", type=int, default=0, help="perturbed starts per protein (default none)")
    c.add_argument("--workers", type=int, default=None)
    c.add_argument("--out", default="foldpath-out/compare", metavar="DIR")
    c.add_argument("--quiet", action="store_true")
    c.add_argument("--cutoff", type=float, default=7.0)
    c.add_argument("--min-separation", type=int, default=None)
    _add_run(c)
    c.set_defaults(func=cmd_compare, frames=1)
