"""foldpath.protein: PDB → C-alpha chain → APF fold → contacts → formation order.

The only subpackage that imports Biopython (lazily, inside the loader).
"""

from .contacts import ContactTracker, formation_sequence, formation_table, native_contacts, pretty
from .fetch import resolve
from .fold import FoldParams, FoldResult, extended_start, fold
from .regions import apply_regions, parse_regions
from .structure import SSE, Chain, load_chain

__all__ = [
    "Chain", "SSE", "load_chain", "apply_regions", "parse_regions", "resolve",
    "FoldParams", "FoldResult", "fold", "extended_start",
    "native_contacts", "formation_table", "formation_sequence", "ContactTracker", "pretty",
]
