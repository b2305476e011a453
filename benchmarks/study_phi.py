"""Per-residue Φ-values against the formation profile: every shipped data/phi/<ID>.csv, per
attraction, beside the contact-count baseline (docs/experiments.md).

For each Φ file the structure data/<ID>.pdb (or .cif) is folded from the extended start with
each candidate (a set of FoldParams fields, as in study_attraction.py) and the Q = 0.5 profile's
Spearman correlation with Φ is printed beside that of another reading of the same path (each
residue's mean first-formation step of its native contacts, earlier read as higher Φ) and each
residue's native-contact count's, with n and the pathway's route; the last row is the mean over
the files. Asserts nothing.

    python benchmarks/study_phi.py                                    # default and γ alone
    python benchmarks/study_phi.py --set angle_burial=0,angle_span=1  # a candidate of your own
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import foldpath
from foldpath.protein.energetics import THESIS
from study_attraction import parse_set  # the same FIELD=V[,FIELD=V] candidates

ROOT = Path(__file__).resolve().parents[1]


def structure(pdb_id: str) -> Path:
    for ext in (".pdb", ".cif"):
        path = ROOT / "data" / f"{pdb_id}{ext}"
        if path.exists():
            return path
    raise FileNotFoundError(f"no structure data/{pdb_id}.pdb or .cif")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=V[,FIELD=V]")
    args = ap.parse_args()
    cands = ({s: parse_set(s) for s in args.set}
             or {"default": {}, "γ alone (--angle-burial 0)": dict(THESIS)})
    files = sorted((ROOT / "data" / "phi").glob("*.csv"))
    for name, kw in cands.items():
        print(f"\n{name}:\n")
        print("| Φ file | n | route | Spearman, profile | Spearman, mean formation step | "
              "Spearman, contact count |")
        print("|---|---|---|---|---|---|")
        prof, step, base = [], [], []
        for f in files:
            pw = foldpath.fold(structure(f.stem.split("-")[0]), **kw)
            r = {k: (math.nan if v is None else v)  # None: undefined (a constant profile)
                 for k, v in pw.phi_correlation(f).items()}
            prof.append(r["spearman"])
            step.append(mean_step_spearman(pw, f))
            base.append(r["contact_count_spearman"])
            print(f"| {f.stem} | {r['n']} | {pw.result.route['kind']} | {r['spearman']:+.2f} | "
                  f"{step[-1]:+.2f} | {r['contact_count_spearman']:+.2f} |", flush=True)
        ok = [v for v in prof if math.isfinite(v)]
        print(f"| mean over {len(ok)} | | | {np.mean(ok):+.2f} | {np.nanmean(step):+.2f} | "
              f"{np.nanmean(base):+.2f} |")


def mean_step_spearman(pw, phi_file) -> float:
    """Spearman correlation of Φ with minus each residue's mean first-formation step of its
    formed native contacts, over the residues the Q = 0.5 profile scores."""
    import pandas as pd
    from scipy import stats

    res = pw.result
    first, c = res.run.first_step, res.contacts
    t = np.full(len(res.chain.residue_ids), np.nan)
    for k in range(len(t)):
        steps = first[(c[:, 0] == k) | (c[:, 1] == k)]
        if (steps >= 0).any():
            t[k] = -steps[steps >= 0].mean()
    prof = pw.profile().assign(minus_step=t)
    phi = pd.read_csv(phi_file, comment="#", dtype={"residue": str})
    m = prof.merge(phi, on="residue").dropna(subset=["fraction", "phi", "minus_step"])
    return float(stats.spearmanr(m["minus_step"], m["phi"])[0])


if __name__ == "__main__":
    main()
