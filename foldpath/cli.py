"""Command line: parse arguments → call the library → write files. Thin on purpose.

Bad input never shows a traceback: one line on stderr naming the file and the problem, exit 2.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

from . import __version__
from .errors import FoldpathError, ParameterError

EXAMPLES = """examples:
  foldpath fold data/1BDD.pdb --preset thesis      protein A, Table 4.1
  foldpath fold 1UBQ --out runs/ubq --frames 5      an ID from data/, the cache or RCSB
  foldpath fold my.cif --chain B --residues 5-60 --regions "a1=9-18,b1=24-30"
"""


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number")
    if v < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be ≥ 0")
    return v


def _add_selection(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("structure and regions")
    g.add_argument("--chain", help="chain ID (default: the first chain holding amino acids); "
                                   "several, e.g. A,B, are folded as one chain joined by virtual links")
    g.add_argument("--gaps", choices=["bridge", "refuse", "longest"], default="bridge",
                   help="chain breaks (C-alpha > 4.2 Å apart): bridge them with a virtual link of the "
                        "observed length (default), refuse, or fold the longest unbroken segment")
    g.add_argument("--model", type=_positive_int, help="model number, 1-based (default 1)")
    g.add_argument("--residues", metavar="START-END",
                   help="fold only these residues (PDB numbering, inclusive), e.g. 5-60")
    g.add_argument("--regions", metavar="SPEC",
                   help='secondary-structure elements, e.g. "a1=9-18,a2=24-38" (PDB numbers); '
                        "default: the file's HELIX/SHEET records")
    g.add_argument("--preset", choices=["thesis"],
                   help="the thesis's own regions (1BDD, 1GB1) and its contact rule |i-j| >= 2")
    c = p.add_argument_group("contacts")
    c.add_argument("--cutoff", type=float, default=7.0, help="contact distance, Å (default 7)")
    c.add_argument("--min-separation", type=_positive_int, default=None,
                   help="native contacts need |i-j| >= this (default 3; 2 with --preset thesis)")


def _add_run(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("run")
    g.add_argument("--max-steps", type=_positive_int, default=20000,
                   help="step limit (default 20000)")
    g.add_argument("--rule", choices=["normalized", "fixed", "clipped", "lever"], default="normalized",
                   help="normalized: max 1° per angle per step, 0.2·√γ° near the goal (default); "
                        "fixed: the literal first-order rule Δw = -dt ∇φ̌; clipped: each angle "
                        "clipped to the cap (long chains); lever: clipped, caps shrunk by the lever "
                        "arm each angle swings (very long chains)")
    g.add_argument("--dt", type=float, default=1.0, help="time step of --rule fixed (radians)")
    g.add_argument("--motion", choices=["continuous", "thesis"], default=None,
                   help="continuous (default): no bead moves more than --bead-cap per step "
                        "(superposed) and every step's whole motion is checked free of overlap, "
                        "so the path is a motion the chain can make; thesis: the thesis's rule, "
                        "which checks only the end of each step (default with --preset thesis)")
    g.add_argument("--bead-cap", type=float, default=None, metavar="Å",
                   help="largest bead move per step with --motion continuous (default 1.0 Å)")
    g.add_argument("--radius", type=float, default=1.5, help="C-alpha radius ρ, Å (default 1.5)")
    g.add_argument("--wrap-phi", action="store_true",
                   help="take φ differences on the shortest arc (default: plain, as the thesis)")
    g.add_argument("--escape", choices=["flip", "random-walk", "auto", "k", "none"], default=None,
                   help="local-minimum escape when a run stalls (γ fell < 1%% over the stall "
                        "window): flip turns the most blocked φ the other way round the circle; "
                        "random-walk walks 60 guarded random steps; k doubles k, so attraction "
                        "outweighs the repulsion of all pairs; auto (default) tries flip, then a "
                        "random walk, then k at a stall where the previous attempts failed; none "
                        "stops with status 'stalled'")
    g.add_argument("--stall-window", type=_positive_int, default=None,
                   help="a run is stalled when γ fell < 1%% over this many steps while the "
                        "collision guard left most steps whole (default 100)")
    g.add_argument("--max-escapes", type=_positive_int, default=None,
                   help="escape attempts at most (default 100)")
    g.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")


def _params(args, preset_sep: bool, residues: int = 0):
    """FoldParams from the options: every default is the library's own (FoldParams), the same
    for `fold`, `batch` and `compare` and for chains of any length."""
    from .protein.fold import FoldParams

    sep = args.min_separation
    if sep is None:
        sep = 2 if preset_sep else 3
    escape = args.escape or FoldParams.escape
    motion = getattr(args, "motion", None) or ("thesis" if getattr(args, "preset", None) == "thesis"
                                                else "continuous")
    bead_cap = getattr(args, "bead_cap", None)
    if bead_cap is not None and not bead_cap > 0:
        raise ParameterError("--bead-cap must be > 0 Å (use --motion thesis for the thesis's rule)")
    if motion == "thesis":
        bead_cap = 0.0
    elif bead_cap is None:
        bead_cap = FoldParams.bead_cap
    window = args.stall_window or FoldParams.stall_window
    return FoldParams(
        max_steps=args.max_steps, cutoff=args.cutoff, min_separation=sep, radius=args.radius,
        wrap_phi=args.wrap_phi, rule=args.rule, dt=args.dt, escape=escape,
        max_escapes=args.max_escapes if args.max_escapes is not None else FoldParams.max_escapes,
        stall_window=window, seed=args.seed, bead_cap=bead_cap,
        frame_stride=getattr(args, "frames", 0),
    )


def _load(args, what=None):
    from .protein import apply_regions, load_chain, resolve

    path = resolve(what or args.structure)
    chain = load_chain(path, chain=args.chain, model=args.model, residues=args.residues,
                       gaps=getattr(args, "gaps", "bridge"))
    return apply_regions(chain, regions=args.regions, preset=args.preset)


def cmd_fold(args) -> int:
    from .protein.contacts import pretty
    from .protein.fold import fold
    from .protein.output import fold_line, format_table, summary_dict, write_fold

    if args.cutoff <= 0:
        raise ParameterError("--cutoff must be > 0 Å")
    chain = _load(args)
    start = None
    if args.start_pdb:
        from .protein import load_chain, resolve

        start = load_chain(resolve(args.start_pdb), chain=args.chain, residues=args.residues,
                           gaps=args.gaps)
    params = _params(args, preset_sep=args.preset == "thesis", residues=chain.n_residues)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = fold(chain, params, start=start)
    out = Path(args.out) if args.out else Path("foldpath-out") / chain.pdb_id
    phi = None
    if args.phi:  # checked before anything is written
        from .api import Pathway

        phi = Pathway.from_result(res).phi_correlation(args.phi)
    write_fold(res, out, plots=args.plots)
    if phi:
        (out / "phi_correlation.json").write_text(json.dumps(phi, indent=2) + "\n")
    if args.json:
        print(json.dumps(summary_dict(res), indent=2))
        return 0
    if not args.quiet:
        for note in res.notes:
            print(f"note: {note}", file=sys.stderr)
        print(f"{chain.pdb_id} chain {chain.chain_id}, residues {chain.residue_ids[0]}-"
              f"{chain.residue_ids[-1]} (p = {chain.n_residues}, {chain.n_dof} DOF), "
              f"elements from {chain.sse_source}, contacts |i-j| >= {params.min_separation} "
              f"under {params.cutoff:g} Å: {len(res.contacts)}")
        print()
        print("Formation table (mean first-formation step of native contacts):")
        print(format_table(res))
        print()
        print("Sequence: " + ", ".join(pretty(s) for s in res.sequence))
        print(fold_line(res))
        if phi:
            print(f"Formation profile at Q = 0.5 against Φ ({phi['n']} residues): Spearman "
                  f"{phi['spearman']:+.2f}, Pearson {phi['pearson']:+.2f}")
        print(f"Wrote {out}/")
    return 0


def cmd_warm_up(args) -> int:
    from .protein.fold import warm_up

    seconds = warm_up(announce=False)
    print(f"foldpath: kernels ready ({seconds:.1f} s)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="foldpath",
        description="Protein folding pathways on artificial potential functions (Ulutaş 2008): "
                    "fold a native structure's C-alpha chain from an extended or perturbed start "
                    "and report the order in which its secondary and tertiary structure forms.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"foldpath {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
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
    _add_selection(f)
    s = f.add_argument_group("start")
    s.add_argument("--start", choices=["extended"], default="extended",
                   help="start conformation (default extended: θ = 170°, φ = 180°)")
    s.add_argument("--start-pdb", metavar="FILE", help="start from this conformation of the same chain")
    _add_run(f)
    o = f.add_argument_group("output")
    o.add_argument("--out", metavar="DIR", help="output folder (default foldpath-out/<ID>/)")
    o.add_argument("--frames", type=_positive_int, default=0, metavar="N",
                   help="keep every N-th step in trajectory.pdb (default: every step while the "
                        "file holds at most 10 million C-alphas, i.e. up to 499 residues at 20000 "
                        "steps; else the smallest stride that keeps that)")
    o.add_argument("--json", action="store_true", help="print summary.json instead of the tables")
    o.add_argument("--phi", metavar="FILE",
                   help="experimental Φ-values (CSV: residue, phi): correlate them with the "
                        "per-residue formation profile at Q = 0.5 (profile.csv)")
    o.add_argument("--plots", action="store_true",
                   help="also draw contact_map, snapshots, time_series and contact_formation "
                        "(PNG and SVG, Figs. 4.1-4.4) and the formation profile")
    o.add_argument("--quiet", action="store_true", help="print nothing (files are still written)")
    f.set_defaults(func=cmd_fold)
    w = sub.add_parser("warm-up", help="compile the numba kernels now (once after an install)",
                       description="Compile (or load from the on-disk cache) the numba kernels, so "
                                   "the first fold does not wait 20-40 s for them.")
    w.set_defaults(func=cmd_warm_up)
    from .cli_commands import add_batch_commands

    add_batch_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except FoldpathError as e:
        print(f"foldpath: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("foldpath: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
