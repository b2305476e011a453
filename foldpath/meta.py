"""Run metadata: the versions that fix a result (written into every summary.json), and the
switches a run reads from the environment."""

from __future__ import annotations

import os

__all__ = ["versions", "env_flag"]


def env_flag(name: str) -> bool:
    """An environment switch: on for any value but "", "0", "false" or "no"."""
    return os.environ.get(name, "").strip().lower() not in ("", "0", "false", "no")


def versions() -> dict:
    import numba
    import numpy as np

    from . import __version__

    return {"foldpath": __version__, "numba": numba.__version__, "numpy": np.__version__}
