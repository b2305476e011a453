"""A kernel's first compile on two cores: a second process compiles some of its callees.

numba compiles one function at a time, and a kernel compiles every kernel it calls before itself,
so the chain driver's first compile (about ninety functions) keeps one core busy for half a
minute while the other idles. :func:`second_core` starts a second Python process that compiles
the callees named to it (``_half``) into a numba cache directory of its own, while this process
compiles the kernel. When this process first needs one of those callees (numba asks its disk
cache before it compiles anything), it waits for the second process to end, copies the cache
files of every function it has none of into its own cache, and numba loads them from there.

Two cache directories, not one: numba numbers a function's cached signatures in the order one
process saved them, so two processes saving the same function at once could give two signatures
one data file. A function this process already has in its cache is not copied (the callees loaded
carry the code of everything they call, so nothing needs it).

Whatever goes wrong (one core, no disk cache, a numba whose internals differ, the second process
failing) leaves this process compiling everything itself, as it would without this; the compiled
code is the same either way (the same sources, compiler and machine).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ENV = "FOLDPATH_COMPILE_SPLIT"  # "0": never start a second process
TIMEOUT = 600.0  # s this process waits for the second one (it takes 10-30 s) before going alone


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def is_cold(dispatcher, args) -> bool:
    """True when ``dispatcher`` has neither a compiled nor a cached version for ``args``' types
    (read from its cache index, nothing loaded); False when it has, or when that cannot be told."""
    try:
        sig = tuple(dispatcher.typeof_pyval(a) for a in args)
        if sig in dispatcher.overloads:
            return False
        cache = dispatcher._cache
        key = cache._index_key(sig, dispatcher.targetctx.codegen())
        return key not in cache._cache_file._load_index()
    except Exception:  # noqa: BLE001 - any numba without these internals: compile as usual
        return False


class _Awaited:
    """A dispatcher's disk cache that, asked for a compiled version, first lets the second
    process finish (``join``)."""

    def __init__(self, cache, join):
        self._inner = cache
        self._join = join

    def load_overload(self, sig, target_context):
        self._join()
        return self._inner.load_overload(sig, target_context)

    def __getattr__(self, name):
        return getattr(self._inner, name)


@contextlib.contextmanager
def second_core(kernel, args, callees, child_argv):
    """Within the block, ``kernel``'s first compile for ``args`` takes a second core: when the
    kernel is cold, more than one core is free and ``FOLDPATH_COMPILE_SPLIT`` is not "0",
    ``child_argv`` (the arguments of a Python command that compiles ``callees`` into the cache
    NUMBA_CACHE_DIR names and prints, last, a JSON map of their source directories to the cache
    directories it wrote) runs alongside, and ``callees`` (dispatchers) wait for it before they
    look in their cache. Yields True when a second process was started."""
    if os.environ.get(ENV) == "0" or cores() < 2 or not is_cold(kernel, args):
        yield False
        return
    try:
        mine = {_source_dir(d): Path(d._cache._cache_path) for d in callees}
    except Exception:  # noqa: BLE001 - no disk cache (or other internals): compile as usual
        yield False
        return
    tmp = tempfile.mkdtemp(prefix="foldpath-compile-")
    package_root = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ, NUMBA_CACHE_DIR=tmp,
               PYTHONPATH=os.pathsep.join(filter(None, [package_root,
                                                        os.environ.get("PYTHONPATH")])))
    proc = subprocess.Popen([sys.executable, *child_argv], env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    joined = []

    def join():
        if joined:
            return
        joined.append(True)
        try:
            out, _ = proc.communicate(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:  # stuck: this process compiles the callees itself
            proc.kill()
            proc.communicate()
            return
        if proc.returncode != 0 or not out.strip():
            return
        try:
            _adopt(json.loads(out.strip().splitlines()[-1]), mine)
        except (ValueError, OSError):  # nothing usable, or a cache this process cannot write
            pass

    saved = [(d, d._cache) for d in callees]
    try:
        for d, cache in saved:
            d._cache = _Awaited(cache, join)
        yield True
    finally:
        for d, cache in saved:
            d._cache = cache
        if proc.poll() is None:
            proc.kill()
        if not joined:
            proc.communicate()  # reaps it (killed above if it was still running)
        shutil.rmtree(tmp, ignore_errors=True)


def _source_dir(dispatcher) -> str:
    return str(Path(dispatcher.py_func.__code__.co_filename).resolve().parent)


def _adopt(theirs: dict, mine: dict) -> None:
    """Copy into each of ``mine`` (source directory → this process's cache directory) the cache
    files of the functions it has no index for from ``theirs`` (the same, of the second
    process). An index is read before its data files are listed and written after them, each
    file by a rename, so no index is seen before the data it names."""
    for src, their_dir in theirs.items():
        own = mine.get(src)
        if own is None:
            continue
        own.mkdir(parents=True, exist_ok=True)
        for index in Path(their_dir).glob("*.nbi"):
            if (own / index.name).exists():
                continue
            text = index.read_bytes()
            stem = index.name[: -len(".nbi")]
            for f in Path(their_dir).glob(f"{stem}.*.nbc"):
                _write(own / f.name, f.read_bytes())
            _write(own / index.name, text)


def _write(path: Path, data: bytes) -> None:
    part = path.with_name(f".{path.name}.part")
    part.write_bytes(data)
    os.replace(part, path)
