"""The data shipped inside the package (structures, presets, experiments and Φ files, the
thesis's tables), and the ``data/…`` names the README and the help give them.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["data_dir", "shipped"]


def data_dir() -> Path:
    """The shipped data inside the package, so a wheel works anywhere (``FOLDPATH_DATA``
    overrides)."""
    from importlib.resources import files

    env = os.environ.get("FOLDPATH_DATA")
    return Path(env) if env else Path(str(files("foldpath") / "data"))


def shipped(path: str | Path) -> Path:
    """``path`` itself when it exists; else, for a path ``data/…`` (how the README and the help
    name the shipped files), that file of the shipped data, so the commands work from any folder
    and from a wheel; else ``path`` unchanged (the caller says it is missing). Where the current
    folder has a ``data`` of its own, its names are the user's and are never replaced; no ``..``
    leads out of the shipped folder."""
    p = Path(path)
    if (p.exists() or len(p.parts) < 2 or p.parts[0] != "data" or ".." in p.parts
            or Path(p.parts[0]).exists()):
        return p
    alt = data_dir().joinpath(*p.parts[1:])
    return alt if alt.is_file() else p
