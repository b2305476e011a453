"""Resolve ``PDB_OR_ID``: a path, an ID shipped in ``data/``, the user cache, or RCSB.

Downloads: only IDs matching ``^[0-9][A-Za-z0-9]{3}$``, HTTPS to files.rcsb.org only, a timeout,
a size cap, written atomically into the cache (a partial file is never read as a structure).
``FOLDPATH_CACHE`` sets the cache folder (default ``~/.cache/foldpath``); ``FOLDPATH_OFFLINE=1``
forbids downloads.
"""

from __future__ import annotations

import os
import re
import urllib.error
import urllib.request
from pathlib import Path

from ..errors import FetchError, StructureError
from ..files import exclusive_beside
from .shipped import data_dir, shipped

__all__ = ["resolve", "cache_dir", "download", "ID_PATTERN"]

ID_PATTERN = re.compile(r"^[0-9][A-Za-z0-9]{3}$")
RCSB = "https://files.rcsb.org/download/{id}.{ext}"
TIMEOUT = 30.0
MAX_BYTES = 64 * 2**20
SUFFIXES = (".pdb", ".cif", ".pdb.gz", ".cif.gz", ".ent", ".ent.gz", ".mmcif")


def cache_dir() -> Path:
    env = os.environ.get("FOLDPATH_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "foldpath"


def _local(pid: str) -> Path | None:
    for folder in (data_dir(), cache_dir()):
        for name in (pid.upper(), pid.lower()):
            for suf in SUFFIXES:
                f = folder / f"{name}{suf}"
                if f.is_file():
                    return f
    return None


def _get(url: str) -> bytes:
    if not url.startswith("https://files.rcsb.org/"):
        raise FetchError(f"refusing to download from {url}")
    req = urllib.request.Request(url, headers={"User-Agent": "foldpath"})
    with urllib.request.urlopen(req, timeout=TIMEOUT) as resp:  # noqa: S310 - https only
        data = resp.read(MAX_BYTES + 1)
    if len(data) > MAX_BYTES:
        raise FetchError(f"{url} is larger than {MAX_BYTES // 2**20} MiB")
    return data



def offline() -> bool:
    """Downloads are off: ``FOLDPATH_OFFLINE`` set to anything but "", "0", "false" or "no"."""
    from ..meta import env_flag

    return env_flag("FOLDPATH_OFFLINE")


def download(pid: str) -> Path:
    """Download ``pid`` from RCSB into the cache (PDB format, else mmCIF) and return its path."""
    if not ID_PATTERN.match(pid):
        raise FetchError(f"{pid!r} is not a PDB ID (four characters, starting with a digit)")
    if offline():
        raise FetchError("not in data/ nor in the cache, and downloads are off (FOLDPATH_OFFLINE)", pid)
    pid = pid.upper()
    last = None
    for ext in ("pdb", "cif"):
        url = RCSB.format(id=pid, ext=ext)
        try:
            data = _get(url)
        except urllib.error.HTTPError as e:
            last = f"RCSB answered {e.code} for {pid}.{ext}"
            if e.code == 404:
                continue
            raise FetchError(last, pid)
        except (urllib.error.URLError, TimeoutError, OSError) as e:
            reason = getattr(e, "reason", e)
            raise FetchError(f"cannot reach RCSB to download it (offline? {reason})", pid)
        folder = cache_dir()
        try:
            folder.mkdir(parents=True, exist_ok=True)
            final = folder / f"{pid}.{ext}"
            with exclusive_beside(final) as tmp:
                tmp.write_bytes(data)
        except OSError as e:
            raise FetchError(f"cannot write to the cache {folder} ({e.strerror})", pid)
        return final
    raise FetchError(last or "not found at RCSB", pid)


def resolve(arg: str) -> Path:
    """A structure path for ``arg``: an existing file, else a shipped ``data/…`` file as the
    docs name them (``shipped.shipped``), else a PDB ID (data/, cache, RCSB)."""
    path = shipped(arg)
    if path.exists():
        return path
    if ID_PATTERN.match(arg):
        found = _local(arg)
        return found if found is not None else download(arg)
    raise StructureError("a link to nothing (or a loop of links)" if path.is_symlink()
                         else "file not found", arg)
