"""foldpath: protein folding pathways on artificial potential functions (Ulutaş 2008).

Units everywhere inside: Å and radians; γ, the attractive term, in squared degrees (method §2).
Degrees appear only at the user-facing edge (command line, printed tables).

Top level: :func:`load`, :func:`fold`, :func:`batch`, :func:`compare`, :func:`read` (see
``foldpath.api``). Subpackages: ``foldpath.core`` (shared numerics), ``foldpath.protein`` (PDB → fold → formation
order), ``foldpath.robotics`` (robot scenarios on the same core).
"""

__version__ = "0.1.0"

_API = ("load", "fold", "batch", "compare", "read", "Pathway", "BatchResult", "FoldParams")


def __getattr__(name):  # the API is imported on first use: `import foldpath.core` stays light
    if name in _API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'foldpath' has no attribute {name!r}")


__all__ = ["__version__", "load", "fold", "batch", "compare", "read", "Pathway", "BatchResult",
           "FoldParams"]
