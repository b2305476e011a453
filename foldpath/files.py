"""A file written whole: into a fresh name beside its target, then moved onto it.

The files foldpath writes one at a time into a folder others may read while it runs (the
cache's downloads, synthetic natives, a batch's tables and identity) go through here, so a
reader never sees one half-written; a fold's folder is written whole as a folder instead
(``protein.output.atomic_dir``).
``tempfile.mkstemp`` would make the file 0600, unreadable to the other users and tools a cache
or a PDB file is for; a plain ``open`` of a guessable name could follow a link planted there in a
folder others may write to. The name here is random, created exclusively (never an existing
file or link) with the usual permissions (0666 less the umask).
"""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path

__all__ = ["exclusive_beside"]


@contextlib.contextmanager
def exclusive_beside(target: str | Path):
    """Yield the path of a new empty file beside ``target``; when the block ends without an
    error it replaces ``target``, else it is removed. OSError if the folder cannot take it."""
    target = Path(os.path.abspath(target))
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    tmp = target.parent / f".{target.name[:200]}.{secrets.token_hex(6)}.part"
    os.close(os.open(tmp, flags, 0o666))
    try:
        yield tmp
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
