"""Run metadata: the versions that fix a result (written into every summary.json)."""

from __future__ import annotations

__all__ = ["versions"]


def versions() -> dict:
    import numba
    import numpy as np

    from . import __version__

    return {"foldpath": __version__, "numba": numba.__version__, "numpy": np.__version__}
