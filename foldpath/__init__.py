"""foldpath: protein folding pathways on artificial potential functions (Ulutaş 2008).

Units everywhere inside: Å and radians; γ, the attractive term, in squared degrees (SPEC §2).
Degrees appear only at the user-facing edge (command line, printed tables).

Subpackages: ``foldpath.core`` (shared numerics), ``foldpath.protein`` (PDB → fold → formation
order), ``foldpath.robotics`` (robot scenarios on the same core).
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
