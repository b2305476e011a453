"""`foldpath fold` and `foldpath warm-up`."""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

from ..errors import ParameterError
from .options import add_params, add_run, add_selection, fold_params, group, load

SHORT_ABOVE_HELP = 12  # protein.output.SHORT_ABOVE (not imported here: the parser loads fast)

EXAMPLES = """examples:
  foldpath fold data/1BDD.pdb --preset thesis      protein A, Table 4.1
  foldpath fold 1UBQ --out runs/ubq --frames 5      an ID from data/, the cache or RCSB
  foldpath fold my.cif --chain B --residues 5-60 --regions "a1=9-18,b1=24-30"
"""


def cmd_fold(args) -> int:
    from ..protein.contacts import pretty
    from ..protein.fold import fold
    from ..protein.io import write_fold
    from ..protein.output import (SHORT_ABOVE, check_replaceable, fold_line, format_table,
                                  short_summary, summary_dict)
    from .options import ProgressLine

    if args.cutoff is not None and args.cutoff <= 0:
        raise ParameterError("--cutoff must be > 0 Å")
    chain = load(args)
    start = None
    if args.start_pdb:
        from ..protein import load_chain, resolve

        start = load_chain(resolve(args.start_pdb), chain=args.chain, residues=args.residues,
                           gaps=args.gaps)
    params = fold_params(args, preset_sep=args.preset == "thesis", residues=chain.n_residues)
    out = Path(args.out) if args.out else Path("foldpath-out") / chain.pdb_id
    from ..protein.shipped import shipped

    inputs = [shipped(f) for f in (chain.source, args.phi, args.start_pdb) if f]
    inputs = [f for f in inputs if f.exists()]
    check_replaceable(out, "fold", inputs)  # before the fold; never a folder holding its input
    if args.phi:
        from ..api import phi_rows_in, read_phi

        phi_rows = read_phi(args.phi)  # a Φ file that cannot be read: before the fold too
        inside = phi_rows_in(phi_rows, chain.residue_ids)
        if len(inside) < 3:  # the correlation needs three; the numbering is the usual cause
            ids = set(chain.residue_ids)
            away = [r for r in phi_rows["residue"].dropna() if r not in ids]
            raise ParameterError(f"only {len(inside)} of its residues with a Φ-value are in the chain "
                                 f"({chain.residue_ids[0]} to {chain.residue_ids[-1]}); need 3"
                                 + (f" ({len(away)} of the file's residues are not in the chain, "
                                    f"e.g. {away[0]})" if away else ""), str(args.phi))
    with warnings.catch_warnings(), ProgressLine(enabled=not (args.quiet or args.json)) as line:
        warnings.simplefilter("ignore")
        res = fold(chain, params, start=start, progress=line)
    phi = None
    if args.phi:  # checked before anything is written
        from ..api import Pathway

        phi = Pathway.from_result(res).phi_correlation(args.phi)
    def extra(res, folder):  # inside the folder before it is moved into place
        if phi:
            (folder / "phi_correlation.json").write_text(json.dumps(phi, indent=2) + "\n")
        if args.plots:
            _figures(res, folder)

    write_fold(res, out, extra=extra)
    if args.json:
        print(json.dumps(summary_dict(res), indent=2))
        return 0
    if not args.quiet:
        for note in res.notes:
            print(f"note: {note}", file=sys.stderr)
        print(f"{chain.pdb_id} chain {chain.chain_label}, residues {chain.residue_ids[0]}-"
              f"{chain.residue_ids[-1]} (p = {chain.n_residues}, {chain.n_dof} DOF), "
              f"{'elements from ' + chain.sse_source if chain.sses else 'no elements'}, "
              f"contacts |i-j| >= {params.min_separation} "
              f"under {params.cutoff:g} Å: {len(res.contacts)}")
        print()
        if args.full or len(chain.sses) <= SHORT_ABOVE:
            print("Formation table (mean first-formation step of native contacts):")
            print(format_table(res))
            print()
            print("Sequence: " + ", ".join(pretty(s) for s in res.sequence))
        else:
            print("\n".join(short_summary(summary_dict(res), out)))
        print(fold_line(res))
        if phi:
            print(f"Formation profile at Q = 0.5 against Φ ({phi['n']} residues): Spearman "
                  f"{_signed(phi['spearman'])}, Pearson {_signed(phi['pearson'])}; contact-count "
                  f"baseline Spearman {_signed(phi['contact_count_spearman'])}, two-segment "
                  f"model {_signed(phi['segments_spearman'])}")
        print(f"Wrote {out}/")
    return 0


def _signed(x) -> str:
    """A correlation with its sign; "undefined" where it is None (a constant profile)."""
    return "undefined" if x is None else f"{x:+.2f}"


def _figures(res, folder) -> None:
    from ..plot import FoldRecord, save_fold_figures

    save_fold_figures(FoldRecord.from_result(res), folder)


def cmd_warm_up(args) -> int:
    from ..protein.fold import warm_up

    seconds = warm_up(announce=False, everything=True)
    print(f"foldpath: kernels ready ({seconds:.1f} s)")
    return 0


def register(sub) -> None:
    f = sub.add_parser(
        "fold", help="fold one structure and print its formation-order table",
        description="Fold PDB_OR_ID from the extended start (θ = 170°, φ = 180°) or --start-pdb "
                    "to its native C-alpha torsions on the order-constrained APF, track when each "
                    "native contact (C-alpha < cutoff) first forms, and print the formation table "
                    "(Table 4.1 layout) and sequence. Writes summary.json, formation_table.csv, "
                    "contacts.csv, series.csv and trajectory.pdb to --out.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    f.add_argument("structure", metavar="PDB_OR_ID",
                   help="a PDB/mmCIF file (.gz too), or an ID found in data/, the cache "
                        "(FOLDPATH_CACHE) or downloaded from RCSB")
    add_selection(f)
    s = group(f, "start")
    s.add_argument("--start", choices=["extended"], default="extended",
                   help="start conformation (default extended: θ = 170°, φ = 180°)")
    s.add_argument("--start-pdb", metavar="FILE", help="start from this conformation of the same chain")
    add_run(f)
    o = group(f, "output")
    o.add_argument("--out", metavar="DIR", help="output folder (default foldpath-out/<ID>/)")
    add_params(f, ("output",))  # --frames
    o.add_argument("--json", action="store_true", help="print summary.json instead of the tables")
    o.add_argument("--phi", metavar="FILE",
                   help="experimental Φ-values (CSV: residue, phi): correlate them with the "
                        "per-residue formation profile at Q = 0.5 (profile.csv)")
    o.add_argument("--plots", action="store_true",
                   help="also draw contact_map, snapshots, time_series and contact_formation "
                        "(PNG and SVG, Figs. 4.1-4.4) and the formation profile")
    o.add_argument("--full", action="store_true",
                   help=f"print the whole formation table and sequence also for more than "
                        f"{SHORT_ABOVE_HELP} elements (default: their counts, the first and last "
                        f"events and where the files are)")
    o.add_argument("--quiet", action="store_true",
                   help="print nothing (files are still written); without it, a fold that takes "
                        "more than 3 s shows one progress line on a terminal")
    f.set_defaults(func=cmd_fold)
    w = sub.add_parser("warm-up", help="compile the numba kernels now (once after an install)",
                       description="Compile (or load from the on-disk cache) the numba kernels, so "
                                   "the first fold does not wait for them (docs/performance.md: "
                                   "about 35-40 s of CPU); also those only the fallback unfolding "
                                   "uses.")
    w.set_defaults(func=cmd_warm_up)
