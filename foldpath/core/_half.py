"""The second process of a cold driver compile (``_split.second_core``): compiles the driver's
callees named in ``_driver.HALF`` for one of ``integrate.compile_drivers``' tiny runs into the
cache directory ``NUMBA_CACHE_DIR`` names, prints a JSON map of their source directories to the
cache directories written, and ends (the kernel that calls them is never used).

    NUMBA_CACHE_DIR=DIR python -m foldpath.core._half '{"parallel": true}'

(the argument: ``tiny_driver_inputs``' keywords). It compiles nothing (exit 2) unless it imported
the kernel sources the first process did (``FOLDPATH_KERNEL_SOURCES``, ``_jit.SOURCES``), and it
ends (exit 3, its cache directory removed) when its stdin closes: the first process has gone.
"""

import json
import os
import shutil
import sys
import threading

from ._split import TMP_PREFIX


class _LastSaved:
    """A callee's disk cache that, once every callee in ``left`` has saved, prints ``written``
    and ends the process: what is left of the compile (the kernel calling them) is never used."""

    def __init__(self, name, cache, left, written):
        self._name, self._inner, self._left, self._written = name, cache, left, written

    def save_overload(self, sig, cres):
        self._inner.save_overload(sig, cres)
        self._left.discard(self._name)
        if not self._left:
            sys.stdout.write(json.dumps(self._written) + "\n")
            sys.stdout.flush()
            os._exit(0)

    def __getattr__(self, name):
        return getattr(self._inner, name)


def _end_with_stdin():
    """End this process, and remove its cache directory, when the first process has gone (its
    end of stdin): an orphan compiling for nobody would hold a core."""
    sys.stdin.buffer.read()
    cache = os.environ.get("NUMBA_CACHE_DIR", "")
    if os.path.basename(cache).startswith(TMP_PREFIX):
        shutil.rmtree(cache, ignore_errors=True)
    os._exit(3)


def main(argv) -> int:
    from . import _driver, _jit
    from ._split import DIGEST_ENV, _source_dir
    from .integrate import tiny_driver_inputs

    threading.Thread(target=_end_with_stdin, daemon=True).start()
    if os.environ.get(DIGEST_ENV) != _jit.SOURCES:
        return 2  # the kernel sources changed since the first process imported them
    args = _driver.drive_args(*tiny_driver_inputs(**json.loads(argv[0])))
    callees = [getattr(_driver, name) for name in _driver.HALF]
    written = {_source_dir(d): d._cache._cache_path for d in callees}
    left = set(_driver.HALF)
    for name, d in zip(_driver.HALF, callees):
        d._cache = _LastSaved(name, d._cache, left, written)
    half = _driver.compile_half
    half.compile(tuple(half.typeof_pyval(a) for a in args) + (half.typeof_pyval(True),))
    return 1  # a callee was already compiled (not saved here): nothing to hand over


if __name__ == "__main__":
    code = main(sys.argv[1:])
    sys.stdout.flush()
    os._exit(code)  # not through the interpreter's shutdown, with a thread reading stdin
