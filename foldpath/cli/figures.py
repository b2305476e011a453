"""`foldpath plot` and `foldpath report`."""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path


def cmd_plot(args) -> int:
    from ..plot import FoldRecord, save_batch_figures, save_fold_figures
    from ..protein.io import folder_kind, reading

    folder = Path(args.dir)
    kind = folder_kind(folder)
    tmp = Path(tempfile.mkdtemp(prefix=".plot-", dir=folder))  # all drawn, or none replaced
    try:
        with reading(folder):
            drawn = (save_fold_figures(FoldRecord.from_dir(folder), tmp) if kind == "fold"
                     else save_batch_figures(folder, tmp))
        files = [folder / f.name for f in drawn]
        for f, to in zip(drawn, files):
            os.replace(f, to)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if not args.quiet:
        print("Wrote " + ", ".join(str(f) for f in files))
    return 0


def cmd_report(args) -> int:
    from ..report import build_report

    dirs, seen = [], set()
    for d in args.dirs:  # a folder named twice is reported once
        key = os.path.realpath(d)
        if key in seen:
            print(f"foldpath: note: {d} is given twice; reported once", file=sys.stderr)
            continue
        seen.add(key)
        dirs.append(d)
    out = build_report(dirs, args.out)  # each folder read under io.reading, named alone
    print(f"Wrote {out}/report.html and {out}/report.md")
    return 0


def register(sub) -> None:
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
