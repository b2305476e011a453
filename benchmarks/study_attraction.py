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
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
import warnings
from dataclasses import replace
from pathlib import Path

from foldpath.compare import compare_proteins, experiment_targets, overall_agreement, overall_over_starts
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
    out = {}
    for part in text.split(","):
        k, v = part.split("=")
        out[k.strip()] = v.strip() if k.strip() == "contact_weights" else float(v)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--experiments", type=Path, default=ROOT / "data" / "experiments.csv")
    ap.add_argument("--starts", type=int, default=0)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=V[,FIELD=V]",
                    help="a candidate of your own (FoldParams fields); repeat for several")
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
        print(f"\n{'From the extended start' if measure == 'extended' else f'Mean over {args.starts} perturbed starts'}:\n")
        print("| candidate | " + " | ".join(scored) + " | overall |")
        print("|---|" + "---|" * (len(scored) + 1))
        for name, rows in rows_by.items():
            cells = []
            for r in rows:
                if r.pdb in scored:
                    v = r.exp_score if measure == "extended" else r.exp_score_starts
                    if measure == "extended":
                        mark = "*" if r.route != "forward" else ""
                    else:
                        fb = r.exp_starts - r.exp_starts_forward
                        mark = f" ({fb} fb)" if fb > 0 else ""
                    cells.append("" if not math.isfinite(v) else f"{v:.2f}{mark}")
            if measure == "extended":
                total = f"{overall_agreement(rows)[0]:.2f}"
            else:
                p, lo, hi = overall_over_starts(rows)
                total = f"{p:.2f} [{lo:.2f}, {hi:.2f}]"
            print(f"| {name} | " + " | ".join(cells) + f" | {total} |")
        rows = next(iter(rows_by.values()))
        for kind, label in BASELINE_LABELS.items():
            field = f"exp_{kind}"
            cells = [f"{getattr(r, field):.2f}" for r in rows if r.pdb in scored]
            print(f"| *{label}* | " + " | ".join(cells) + f" | {overall_agreement(rows, field)[0]:.2f} |")
        print("| *pairs* | " + " | ".join(str(r.exp_pairs) for r in rows if r.pdb in scored)
              + f" | {sum(r.exp_pairs for r in rows if r.pdb in scored)} |")
        if measure == "extended":
            print("\n\\* the forward flow did not converge: the cell scores the fallback's pathway "
                  "(the unfolding read backwards, γ alone), not the candidate's")
        else:
            print("\n(n fb): n of the protein's scored starts have the fallback's pathway")


if __name__ == "__main__":
    main()
