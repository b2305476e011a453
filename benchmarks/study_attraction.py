"""Attraction candidates × proteins: agreement with experiment beside the cheap predictors.

For every candidate (a set of FoldParams fields) every protein of an experiments file is folded
from the extended start and, with --starts N, from N perturbed starts; prints one Markdown table
per measure (extended start; mean over starts) with a column per protein and the overall score
(pooled over pairs, with the 95 % bootstrap interval over starts), then the native-only
baselines (local-first, size-first, burial-first) on the same pairs. Asserts nothing.
docs/method.md §11 is its output.

    python benchmarks/study_attraction.py                         # the candidates below
    python benchmarks/study_attraction.py --starts 30             # and over 30 perturbed starts
    python benchmarks/study_attraction.py --experiments FILE --set angle_span=1 --set angle_span=1,angle_burial=0.5
    python benchmarks/study_attraction.py --details --set contact_scale=10,contact_range=4,contact_weights=burial
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
import warnings
from dataclasses import replace
from pathlib import Path

from foldpath.comparison import compare_proteins, experiment_targets, overall_agreement, overall_over_starts
from foldpath.protein.energetics import THESIS
from foldpath.protein.experiments import BASELINE_LABELS, read_experiments
from foldpath.protein.fold import FoldParams

ROOT = Path(__file__).resolve().parents[1]
CANDIDATES = {
    "γ alone (thesis's attraction)": dict(THESIS),
    "contact tier, uniform, scale 1": dict(THESIS, contact_scale=1.0),
    "contact tier, burial, scale 1": dict(THESIS, contact_scale=1.0, contact_weights="burial"),
    "angle weights, burial^1": dict(THESIS, angle_burial=1.0),
    "angle weights, span^1": dict(THESIS, angle_span=1.0),
    "angle weights, burial^1 · span^0.5": dict(THESIS, angle_burial=1.0, angle_span=0.5),
    "angle weights, stiffness^1": dict(THESIS, angle_stiffness=1.0),
}


def parse_set(text: str) -> dict:
    """``field=v,field=v``: a number where it reads as one (contact_scale=1, contact_range=2),
    else the text (contact_weights=burial, fallback=none)."""
    out = {}
    for part in text.split(","):
        k, v = part.split("=")
        try:
            out[k.strip()] = float(v)
        except ValueError:
            out[k.strip()] = v.strip()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--starts", type=int, default=0)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=V[,FIELD=V]",
                    help="a candidate of your own (FoldParams fields); repeat for several")
    ap.add_argument("--details", action="store_true",
                    help="also print, per candidate and protein, the path's steps and route "
                         "and each unit's stage and time")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    units = read_experiments(args.experiments)
    targets = experiment_targets(units)
    cands = {s: dict(THESIS, **parse_set(s)) for s in args.set} or CANDIDATES
    rows_by = {}
    for name, kw in cands.items():
        t0 = time.time()
        with tempfile.TemporaryDirectory() as tmp:
            rows = compare_proteins(targets, replace(FoldParams(), **kw), starts=args.starts,
                                    out=Path(tmp), workers=args.workers, units=units)
        rows_by[name] = rows
        print(f"<!-- {name}: {time.time() - t0:.0f} s -->", flush=True)
    scored = [r.pdb for r in next(iter(rows_by.values())) if r.exp_pairs]
    for measure in (["extended"] + (["starts"] if args.starts else [])):
        print_table(rows_by, scored, measure, args.starts)
    if args.details:
        print_details(rows_by, scored)


def print_table(rows_by: dict, scored: list, measure: str, starts: int) -> None:
    """One Markdown table, candidates × proteins, with the baselines under it. From the extended
    start a cell whose path is the fallback's unfolding read backwards (not the candidate's
    forward flow) is marked ᵘ, one whose path did not converge (fallback none) ʲ, and
    the last columns pool only the converged forward paths; over starts (nᵘ) says how many of a
    protein's scored starts the fallback made."""
    ext = measure == "extended"
    print(f"\n{'From the extended start' if ext else f'Mean over {starts} perturbed starts'}:\n")
    extra = (" forward paths | overall, forward paths only | size-first on them |" if ext
             else " converged starts |")
    print("| candidate | " + " | ".join(scored) + " | overall |" + extra)
    print("|---|" + "---|" * (len(scored) + 4 if ext else len(scored) + 2))
    for name, rows in rows_by.items():
        cells = []
        for r in rows:
            if r.pdb in scored:
                v = r.exp_score if ext else r.exp_score_starts
                if ext:
                    mark = "" if _forward(r) else ("ᵘ" if r.route == "reversed-unfolding" else "ʲ")
                else:  # how many of the protein's scored starts the fallback made
                    fb = r.exp_starts - r.exp_starts_forward
                    mark = f" ({fb}ᵘ)" if fb > 0 else ""
                cells.append("" if not math.isfinite(v) else f"{v:.2f}{mark}")
        if ext:
            fwd = [r for r in rows if r.pdb in scored and _forward(r)]
            total = f"{overall_agreement(rows)[0]:.2f} | {len(fwd)}/{len(scored)} | "
            total += f"{overall_agreement(fwd)[0]:.2f} ({sum(r.exp_pairs for r in fwd)} pairs) | "
            total += f"{overall_agreement(fwd, 'exp_size')[0]:.2f}"
        else:
            p, lo, hi = overall_over_starts(rows)
            n = sum(r.exp_starts for r in rows if r.pdb in scored)
            total = f"{p:.2f} [{lo:.2f}, {hi:.2f}] | {n}/{starts * len(scored)}"
        print(f"| {name} | " + " | ".join(cells) + f" | {total} |")
    rows = next(iter(rows_by.values()))
    pad = " | | |" if ext else " |"
    for kind, label in BASELINE_LABELS.items():
        field = f"exp_{kind}"
        cells = [f"{getattr(r, field):.2f}" for r in rows if r.pdb in scored]
        print(f"| *{label}* | " + " | ".join(cells) + f" | {overall_agreement(rows, field)[0]:.2f} |"
              + pad)
    print("| *pairs* | " + " | ".join(str(r.exp_pairs) for r in rows if r.pdb in scored)
          + f" | {sum(r.exp_pairs for r in rows if r.pdb in scored)} |" + pad)


def _forward(row) -> bool:
    """The path is the candidate's own forward flow, converged."""
    return row.route == "forward" and row.status == "converged"


def print_details(rows_by: dict, scored: list) -> None:
    """Per candidate: each protein's extended-start path (steps, route, status) and its units'
    stage:time (mean first-formation step), the reading behind every score."""
    for name, rows in rows_by.items():
        print(f"\nExtended-start paths, {name}:\n")
        print("| protein | steps | route | status | score | units (stage:time) |")
        print("|---|---|---|---|---|---|")
        for r in rows:
            if r.pdb in scored:
                print(f"| {r.pdb} | {r.steps} | {r.route} | {r.status} | {r.exp_score:.2f} | "
                      f"{r.exp_units} |")


if __name__ == "__main__":
    main()
