"""Early and late units read from per-residue Φ-values, and how well that reading agrees with
the rows of an experiments file that were mapped from the papers' own words.

A unit is a helix of the structure file's HELIX records (right-handed α only, as the loader
reads them) or the pairing of two consecutive strands of a SHEET (the native contacts between
them). Its Φ is the mean of the Φ-values, clipped to [0, 1], of the residues inside its ranges
that have a usable value (``reliable`` = 1 where the file has that column, else Φ within
[−0.5, 1.5]); a unit needs two such residues. Φ-values are read within a protein (a
transition state is structured in some parts more than in others), so the rule, fixed before
any pathway's unit order was scored on the four proteins without paper-mapped rows, is relative: with m the mean Φ of the protein's units,
a unit is **early** when its Φ is at least m + DELTA and **late** when at most m − DELTA
(DELTA = 0.05); units between are left out.

Two tables:

1. *Validation*, on every protein that has both a Φ file and rows mapped from its paper: the
   score of "higher Φ is earlier" (a unit's time is minus its Φ) on those rows' (early, late)
   pairs, scored as a pathway is (docs/experiments.md), and how many of those rows' stages the
   rule gives (the rule applied to the rows' own units, m from the file's units).
2. *Rows*: for every Φ file of a protein without rows, the units, their Φ and the stage the rule
   gives. ``--csv`` prints instead the rule's rows of every Φ file as an experiments file
   (``data/experiments_phi.csv`` is that output).

    python benchmarks/rows_from_phi.py [--experiments FILE] [--csv]

Asserts nothing. Its output is in docs/experiments.md.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from foldpath.api import read_phi
from foldpath.protein import load_chain, native_contacts, resolve
from foldpath.protein.experiments import (Unit, _inside, agreement, read_experiments,
                                          unit_contacts)
from foldpath.protein.structure import (_is_mmcif, _partners, _rkey, _sse_records_cif,
                                        _sse_records_pdb, read_structure_text)

ROOT = Path(__file__).resolve().parents[1]
DELTA = 0.05
HEADER = ("# Early and late units read from per-residue Φ-values (data/phi/*.csv) by one fixed rule, "
          "not from the papers' words: see benchmarks/rows_from_phi.py and docs/experiments.md.\n"
          "# Regenerate: python benchmarks/rows_from_phi.py --csv > data/experiments_phi.csv. Columns "
          "as data/experiments.csv; every row unchecked (eleven of the Φ files come from one secondary "
          "compilation, 1AYI's from its paper's table).\n"
          "pdb,chain,unit,residues,stage,evidence,source,checked\n")
MIN_RESIDUES = 2


def usable_phi(phi_file: Path) -> dict:
    """{residue key: Φ clipped to [0, 1]} of the rows with a usable value."""
    t = read_phi(phi_file).dropna(subset=["phi"])
    if "reliable" in t.columns:
        t = t[t["reliable"] == 1]
    else:
        t = t[(t["phi"] >= -0.5) & (t["phi"] <= 1.5)]
    return {_rkey(r): min(max(float(v), 0.0), 1.0) for r, v in zip(t["residue"], t["phi"])}


def unit_phi(keys: list, unit: Unit, phi: dict) -> tuple[float, int]:
    """(mean Φ, residues with a value) over the residues inside the unit's ranges."""
    inside = np.zeros(len(keys), dtype=bool)
    for rng in unit.ranges:
        inside |= _inside(keys, rng)
    vals = [phi[k] for k, i in zip(keys, inside) if i and k in phi]
    return (float(np.mean(vals)) if len(vals) >= MIN_RESIDUES else math.nan), len(vals)


def sse_units(path: Path, chain_id: str) -> list[Unit]:
    """Helices and consecutive-strand pairings of the file's HELIX/SHEET records (mmCIF:
    ``_struct_conf``/``_struct_sheet_range``) for ``chain_id``; none for a file without them."""
    text = read_structure_text(path)
    recs = (_sse_records_cif if _is_mmcif(text) else _sse_records_pdb)(text, chain_id)
    rng = {i: ((lo[0], lo[1]), (hi[0], hi[1])) for i, (_, lo, hi, _) in enumerate(recs)}
    out = [Unit(path.stem, chain_id, f"helix{lo[0]}-{hi[0]}", (rng[i],), "")
           for i, (kind, lo, hi, _) in enumerate(recs) if kind == "a"]
    strands = [i for i, r in enumerate(recs) if r[0] == "b"]
    seen = set()  # a pairing listed in two sheets (a barrel, a bifurcated sheet) is one unit
    for a in strands:
        for b in strands:
            if a < b and _partners(recs[a][3], recs[b][3]) and \
                    frozenset((rng[a], rng[b])) not in seen:
                seen.add(frozenset((rng[a], rng[b])))
                out.append(Unit(path.stem, chain_id,
                                f"{recs[a][1][0]}-{recs[a][2][0]}/{recs[b][1][0]}-{recs[b][2][0]}",
                                (rng[a], rng[b]), ""))
    return out


def rule_stage(f: float, m: float) -> str:
    """The rule's stage of a unit of Φ ``f`` in a protein whose units average ``m``."""
    if not math.isfinite(f):
        return ""
    return "early" if f >= m + DELTA else "late" if f <= m - DELTA else ""


def staged(units, keys, contacts, residue_ids, phi) -> tuple[list, float]:
    """Every unit with native contacts, with its Φ, its count and the rule's stage ("" between),
    and m, the units' mean Φ."""
    found = []
    for u in units:
        if len(unit_contacts(residue_ids, contacts, u)):
            found.append((u, *unit_phi(keys, u, phi)))
    m = float(np.mean([f for _, f, _ in found if math.isfinite(f)] or [math.nan]))
    return [(Unit(u.pdb, u.chain, u.name, u.ranges, rule_stage(f, m)), f, n)
            for u, f, n in found], m


def citation(phi_file: Path) -> str:
    """The paper a Φ file names in its ``# Citation`` header line, up to its journal reference."""
    for line in phi_file.read_text().splitlines():
        if line.startswith("# Citation"):
            text = line.split(":", 1)[1].strip()
            return text.split(", PMID")[0].replace('"', "'")
    raise SystemExit(f"{phi_file}: no '# Citation' header line (every row cites its paper)")


def _range_text(unit: Unit) -> str:
    return ";".join(f"{lo[0]}{lo[1]}-{hi[0]}{hi[1]}" for lo, hi in unit.ranges)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--experiments", default=str(ROOT / "data" / "experiments.csv"))
    ap.add_argument("--csv", action="store_true", help="print the derived rows as CSV rows")
    a = ap.parse_args()
    rows = read_experiments(a.experiments)
    with_rows = {u.pdb for u in rows}
    total, pairs = 0.0, 0
    if not a.csv:
        print(f"Φ rule: early ≥ m + {DELTA}, late ≤ m − {DELTA} (m: the protein's mean unit Φ), "
              f"≥ {MIN_RESIDUES} residues per unit\n")
        print("| protein | pairs | higher Φ earlier, on the paper-mapped rows | rows whose stage the rule gives |")
        print("|---|---|---|---|")
    derived = []
    same_total = staged_total = 0
    for phi_file in sorted((ROOT / "data" / "phi").glob("*.csv")):
        pid = phi_file.stem
        ch = load_chain(resolve(pid))
        keys = [_rkey(r) for r in ch.residue_ids]
        contacts = native_contacts(ch.coords)
        phi = usable_phi(phi_file)
        mine, m = staged(sse_units(resolve(pid), ch.chain_id), keys, contacts, ch.residue_ids, phi)
        if not any(u.stage for u, _, _ in mine):
            print(f"{pid}: no unit staged (HELIX/SHEET records of chain {ch.chain_id}: "
                  f"{len(mine)} units with contacts)", file=sys.stderr)
        derived.append((pid, phi_file, mine))
        if pid not in with_rows:
            continue
        units = [u for u in rows if u.pdb == pid]
        f = {u.name: unit_phi(keys, u, phi)[0] for u in units}
        s, n = agreement(units, {k: (-v, 0) for k, v in f.items()})
        if n:
            total, pairs = total + s * n, pairs + n
        given = [(u.stage, rule_stage(f[u.name], m)) for u in units if rule_stage(f[u.name], m)]
        same = sum(1 for want, got in given if want == got)
        same_total, staged_total = same_total + same, staged_total + len(given)
        if not a.csv:
            print(f"| {pid} | {n} | {f'{s:.2f}' if n else '–'} | {same} of {len(given)} |")
    if not a.csv:
        score = f"{total / pairs:.2f}" if pairs else "–"
        print(f"| overall | {pairs} | {score} | {same_total} of {staged_total} |\n")
        for pid, _, mine in derived:
            if pid in with_rows:
                continue
            print(f"{pid}: " + "; ".join(f"{u.name} Φ {f:.2f} ({n}) {u.stage or '–'}"
                                          for u, f, n in mine))
        return
    print(HEADER, end="")
    for pid, phi_file, mine in derived:
        cite = citation(phi_file)
        for u, f, n in mine:
            if u.stage:
                print(f"{pid},{u.chain},{u.name},{_range_text(u)},{u.stage},phi,"
                      f"\"{cite} (mean Φ {f:.2f} over {n} residues of data/phi/{phi_file.name}; "
                      f"stage by the rule of benchmarks/rows_from_phi.py)\",unchecked")


if __name__ == "__main__":
    main()
