"""Secondary-structure regions: from the file, from ``--regions``, or from the thesis preset."""

from __future__ import annotations

import json
import re

from ..errors import SelectionError
from .shipped import data_dir
from .structure import SSE, Chain, _rkey, residue_run

__all__ = ["parse_regions", "apply_regions", "thesis_preset", "PRESETS"]

PRESETS = ("thesis",)
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


_RANGE = r"(-?\d+[A-Za-z]?)-(-?\d+[A-Za-z]?)"  # START-END, PDB numbers with insertion codes


def parse_regions(text: str, chain: Chain) -> list[SSE]:
    """``"a1=9-18,a2=24-38"`` (PDB residue numbers, inclusive) → SSEs of ``chain``."""
    return _regions(text, chain)[0]


def _regions(text: str, chain: Chain) -> tuple[list[SSE], list[str]]:
    """:func:`parse_regions`, and the regions that reach beyond the chain's residues, each as
    "NAME=ASKED as FIRST-LAST" (the residues taken)."""
    out, cut = [], []
    seen = set()
    keys = [_rkey(r) for r in chain.residue_ids]
    for item in filter(None, (t.strip() for t in (text or "").split(","))):
        if "=" not in item:
            raise SelectionError(f"region {item!r} is not NAME=START-END (e.g. a1=9-18)")
        name, rng = (t.strip() for t in item.split("=", 1))
        if not _NAME.match(name) or "-" in name:
            raise SelectionError(f"region name {name!r}: letters, digits and _ only (a1, b2, …)")
        if name in seen:
            raise SelectionError(f"region {name!r} given twice")
        seen.add(name)
        m = re.fullmatch(_RANGE, rng)
        if not m:
            raise SelectionError(f"region {item!r}: range must be START-END")
        lo, hi = _rkey(m.group(1)), _rkey(m.group(2))
        run = residue_run(keys, lo, hi)
        if not run:  # (numbers need not rise along a chain: the order is the file's)
            why = "ends before it starts" if hi < lo else "holds no residue of the chain"
            raise SelectionError(f"region {item!r} {why}", chain.source)
        out.append(SSE(name, *run))
        if (keys[run[0]], keys[run[1]]) != (lo, hi):
            ids = chain.residue_ids
            cut.append(f"{name}={rng} as {ids[run[0]]}-{ids[run[1]]}")
    if not out:
        raise SelectionError("--regions is empty")
    return out, cut  # the user's order names the table's rows


def overlaps(sses, residue_ids) -> list[str]:
    """Each run of residues that lies in several regions, as "A and B share FIRST-LAST (B's)":
    such a residue belongs to the last region that holds it (``contacts.element_of``)."""
    holders = [[] for _ in residue_ids]
    for s in sses:
        for i in range(s.start, s.end + 1):
            holders[i].append(s.name)
    out, i = [], 0
    while i < len(holders):
        names = holders[i]
        j = i
        while j + 1 < len(holders) and holders[j + 1] == names:
            j += 1
        if len(names) > 1:
            who = " and ".join([", ".join(names[:-1]), names[-1]])
            out.append(f"{who} share {residue_ids[i]}-{residue_ids[j]} ({names[-1]}'s)")
        i = j + 1
    return out


def thesis_preset() -> dict:
    return json.loads((data_dir() / "presets" / "thesis.json").read_text())


def apply_regions(chain: Chain, regions: str | None = None, preset: str | None = None) -> Chain:
    """Return ``chain`` with the SSEs the user asked for; notes say where they came from."""
    if regions is not None:  # given, even empty: an empty one is an error, not the records
        sses, cut = _regions(regions, chain)
        notes = []
        if cut:
            notes.append(f"--regions beyond the chain's residues, taken as the residues there: "
                         f"{', '.join(cut)}")
        shared = overlaps(sses, chain.residue_ids)
        if shared:
            notes.append(f"--regions overlap, a residue in several counts for the last of them: "
                         f"{', '.join(shared)}")
        return chain.with_sses(sses, "--regions", "; ".join(notes) or None)
    if preset is None:
        return chain
    if preset not in PRESETS:
        raise SelectionError(f"unknown preset {preset!r} (known: {', '.join(PRESETS)})")
    table = thesis_preset()
    entry = table.get(chain.pdb_id.upper())
    if entry is None:
        return chain.with_sses(
            chain.sses,
            "file records",
            f"the thesis gives no regions for {chain.pdb_id}; using the file's HELIX/SHEET records",
        )
    sses = []
    for name, (a, b) in entry.items():
        if not (1 <= a <= b <= chain.n_residues):
            raise SelectionError(
                f"thesis region {name}={a}-{b} does not fit the {chain.n_residues}-residue chain",
                chain.source,
            )
        sses.append(SSE(name, a - 1, b - 1))
    return chain.with_sses(sses, "thesis preset")  # the thesis's own order (α first)
