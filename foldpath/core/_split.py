"""A kernel's first compile on two cores: a second process compiles some of its callees.

numba compiles one function at a time, and a kernel compiles every kernel it calls before itself,
so the chain driver's first compile (about ninety functions) keeps one core busy for half a
minute while the other idles. :func:`second_core` starts a second Python process that compiles
the callees named to it (``_half``) into a numba cache directory of its own, while this process
compiles the kernel. When this process first needs one of those callees (numba asks its disk
cache before it compiles anything), it waits for the second process to end, adds the second
process's cache entries it lacks to its own cache (:func:`_adopt`), and numba loads them from
there.

Two cache directories, not one: numba numbers a function's cached signatures in the order one
process saved them, so two processes saving the same function at once could give two signatures
one data file. Entries are added through numba's own index (``IndexDataCacheFile.save``), under
a lock that other adopting processes take too, so they get numbers of their own beside those this
cache has. The second process compiles for this one only if it imported the same kernel sources
(``_jit.SOURCES``); otherwise, and whenever anything else goes wrong (one core, no disk cache, a
numba whose internals differ, no second process, it failing or taking longer than ``TIMEOUT``),
this process compiles everything itself, as it would without this.
"""

from __future__ import annotations

import contextlib
import json
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

from . import _jit
from .cpus import cores

ENV = "FOLDPATH_COMPILE_SPLIT"  # "0": never start a second process; "verbose": show its stderr
DIGEST_ENV = "FOLDPATH_KERNEL_SOURCES"  # the sources this process imported, for the second one
TMP_PREFIX = "foldpath-compile-"
TIMEOUT = 300.0  # s this process waits for the second one (it takes 10-30 s) before going alone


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


def _seed(tmp: str, callees) -> None:
    """Copy the cache files this process has for ``callees``' source directories into the cache
    directory ``tmp`` where numba, given ``NUMBA_CACHE_DIR=tmp``, looks for them, so the second
    process loads what this one has already compiled (the plain driver's callees, when the
    driver of the pair loop in blocks is compiled after it) instead of compiling it again. Data
    files before indexes (numba replaces each file whole). Anything that fails is left out: the
    second process compiles what it lacks. The second process imports the package from its
    resolved path (``_Second``), so its sources' paths, and numba's cache subfolders named after
    them, are the resolved ones."""
    done = set()
    for d in callees:
        try:
            from numba.core.caching import _CacheLocator  # numba's name since 0.58 at least

            py_file = str(Path(d.py_func.__code__.co_filename).resolve())
            own = Path(d._cache._cache_path)
            if own in done:
                continue
            done.add(own)
            dst = Path(tmp, _CacheLocator.get_suitable_cache_subpath(py_file))
            dst.mkdir(parents=True, exist_ok=True)
            for pattern in ("*.nbc", "*.nbi"):
                for f in own.glob(pattern):
                    shutil.copyfile(f, dst / f.name)
        except Exception:  # noqa: BLE001 - no seed: the second process compiles it all
            continue


class _Second:
    """The second process, its output read on a thread (so waiting for it can time out), and
    its cache directory (seeded with this process's cache of the ``callees``' sources), removed
    when done."""

    def __init__(self, child_argv, digest, callees=()):
        self.tmp = tempfile.mkdtemp(prefix=TMP_PREFIX)
        try:
            self._start(child_argv, digest, callees)
        except BaseException:
            shutil.rmtree(self.tmp, ignore_errors=True)
            raise

    def _start(self, child_argv, digest, callees):
        _seed(self.tmp, callees)
        package_root = str(Path(__file__).resolve().parents[2])
        env = dict(os.environ, NUMBA_CACHE_DIR=self.tmp, **{DIGEST_ENV: digest},
                   PYTHONPATH=os.pathsep.join(filter(None, [package_root,
                                                            os.environ.get("PYTHONPATH")])))
        verbose = os.environ.get(ENV) == "verbose"
        # stdin stays open while this process lives: the second one ends at its end of file
        self.proc = subprocess.Popen([sys.executable, *child_argv], env=env,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=None if verbose else subprocess.DEVNULL)
        self.out = []
        self.reader = threading.Thread(target=lambda: self.out.append(self.proc.stdout.read()),
                                       daemon=True)
        self.reader.start()

    def result(self):
        """The JSON map the second process printed, or None (it failed or took too long)."""
        self.reader.join(TIMEOUT)
        if self.reader.is_alive():  # stuck: stop it taking the core this process now needs
            self.proc.kill()
            return None
        if self.proc.wait() != 0 or not self.out:
            return None
        lines = self.out[0].decode(errors="replace").strip().splitlines()
        try:
            return json.loads(lines[-1]) if lines else None
        except ValueError:
            return None

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        self.reader.join(10.0)  # its pipe is at its end: the reader is done reading
        for f in (self.proc.stdin, self.proc.stdout):
            try:
                f.close()
            except OSError:
                pass
        shutil.rmtree(self.tmp, ignore_errors=True)


@contextlib.contextmanager
def second_core(kernel, args, callees, child_argv):
    """Within the block, ``kernel``'s first compile for ``args`` takes a second core: when the
    kernel is cold, more than one core is free and ``FOLDPATH_COMPILE_SPLIT`` is not "0",
    ``child_argv`` (the arguments of a Python command that compiles ``callees`` into the cache
    NUMBA_CACHE_DIR names and prints, last, a JSON map of their source directories to the cache
    directories it wrote) runs alongside, and ``callees`` (dispatchers) wait for it before they
    look in their cache. Yields True when a second process was started."""
    if (os.environ.get(ENV) == "0" or cores() < 2 or getattr(sys, "frozen", False)
            or not is_cold(kernel, args)):
        yield False
        return
    try:
        mine = {_source_dir(d): Path(d._cache._cache_path) for d in callees}
        second = _Second(child_argv, _jit.SOURCES, callees)
    except Exception:  # noqa: BLE001 - no disk cache (or other internals), no process: as usual
        yield False
        return
    joined = []

    def join():
        if not joined:
            joined.append(True)
            theirs = second.result()
            if theirs:
                _adopt(theirs, mine)

    saved = [(d, d._cache) for d in callees]
    try:
        for d, cache in saved:
            d._cache = _Awaited(cache, join)
        yield True
    finally:
        for d, cache in saved:
            d._cache = cache
        second.close()


def _source_dir(dispatcher) -> str:
    return str(Path(dispatcher.py_func.__code__.co_filename).resolve().parent)


def _adopt(theirs: dict, mine: dict) -> None:
    """Add to each of ``mine`` (source directory → this process's cache directory) the entries
    of the second process's caches (``theirs``, the same map) that it lacks: each function's
    entries read from the second process's index and data files and saved through numba's own
    index of this cache, so they are numbered beside what it has. Under a lock on the cache
    directory; anything unreadable is left out (numba then compiles it)."""
    import numba
    from numba.core.caching import IndexDataCacheFile

    for src, their_dir in theirs.items():
        own = mine.get(src)
        if own is None:
            continue
        try:
            own.mkdir(parents=True, exist_ok=True)
            with _locked(own / ".foldpath-adopt.lock"):
                for index in sorted(Path(their_dir).glob("*.nbi")):
                    stem = index.name[: -len(".nbi")]
                    with open(index, "rb") as f:
                        if pickle.load(f) != numba.__version__:
                            continue
                        stamp, overloads = pickle.loads(f.read())
                    src_file = IndexDataCacheFile(str(their_dir), stem, stamp)
                    dst_file = IndexDataCacheFile(str(own), stem, stamp)
                    have = dst_file._load_index()
                    for key, name in overloads.items():
                        if key not in have:
                            dst_file.save(key, src_file._load_data(name))
        except Exception:  # noqa: BLE001 - a cache this process cannot read or write: as usual
            continue


@contextlib.contextmanager
def _locked(path: Path):
    """An exclusive lock on ``path`` (created) where the platform has ``fcntl``."""
    try:
        import fcntl
    except ImportError:  # no POSIX locks: numba's own saves take none either
        yield
        return
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)
