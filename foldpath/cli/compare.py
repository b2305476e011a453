"""`foldpath compare`: Table 4.5, and the agreement with experiment."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

from .options import add_params, add_run, check_workers, fold_params, read_list


def cmd_compare(args) -> int:
    from ..comparison import compare_proteins, markdown_table, write_compare
    from ..errors import ParameterError

    targets = list(args.targets)
    if args.list:
        targets += read_list(args.list)
    units = None
    if args.experiments:
        from ..comparison import experiment_targets
        from ..protein.experiments import read_experiments

        units = read_experiments(args.experiments)
        if not targets:
            targets = experiment_targets(units)
    if not targets:
        raise ParameterError("name at least one structure (or --list FILE, or --experiments FILE)")
    from ..errors import StructureError
    from ..protein.fetch import ID_PATTERN

    for t in targets:  # a path that is not there: refused before any fold, as fold refuses it
        name = str(t[0] if isinstance(t, tuple) else t)
        if not Path(name).exists() and not ID_PATTERN.match(name):
            raise StructureError("file not found", name)
    check_workers(args)
    params = fold_params(args, preset_sep=False)
    out = Path(args.out)
    from ..protein.output import check_folder_path

    check_folder_path(out)  # before the folds, not after them
    from ..protein.output import KINDS, written_kind

    have = written_kind(out) if out.is_dir() else None
    if have is not None:  # compare adds its files to a folder: never into other results
        raise ParameterError(f"the output folder holds {KINDS[have]}; give a new folder or a "
                             "comparison's own", str(out))
    log = (lambda m: print(m, file=sys.stderr)) if not args.quiet else None
    with warnings.catch_warnings():  # the folds' notes are logged as lines, as fold prints them
        warnings.simplefilter("ignore")
        rows = compare_proteins(targets, params, starts=args.starts, out=out, workers=args.workers,
                                progress=not args.quiet, log=log, units=units)
    if all(r.status == "unavailable" for r in rows):  # nothing compared: why, per input; no files
        for r in rows:
            note = " ".join(str(r.note).split())
            print(f"foldpath: error: {note if r.pdb in note else f'{r.pdb}: {note}'}", file=sys.stderr)
        return 2
    write_compare(rows, out)
    if not args.quiet:
        print(markdown_table(rows))
        print(f"Wrote {out}/compare.csv and {out}/compare.md")
    return 0


def register(sub) -> None:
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
                        "data/experiments.csv ships the rows mapped from papers, data/experiments_phi.csv "
                        "those read from Φ-values); without targets, every protein in it")
    c.add_argument("--starts", type=int, default=0, help="perturbed starts per protein (default none)")
    c.add_argument("--workers", type=int, default=None)
    c.add_argument("--out", default="foldpath-out/compare", metavar="DIR")
    c.add_argument("--quiet", action="store_true")
    add_params(c, ("contacts",))
    c.add_argument("--preset", choices=["thesis"],
                   help="the thesis's model: its attraction (γ alone) and step rule, as Table 4.5 "
                        "was made (contacts |i-j| >= 3 and the files' elements either way)")
    add_run(c)
    c.set_defaults(func=cmd_compare, frame_stride=1)  # no frames kept
