"""The one numba decorator of the core's kernels: compiled lazily, cached on disk.

numba checks only a kernel's own source file before it loads the kernel from its cache: a kernel
that calls into another module keeps the callee it was compiled with after that module changed
(an update, an edit), which gives stale results or a crash. So the caches are dropped whenever any
kernel source changes: ``drop_stale_caches`` compares a hash of every ``*.py`` here (and numba's
and numpy's versions) with the one recorded beside the caches: an editable install compiles
the caches in its build environment (``foldpath._build``), whose numba and numpy may differ
from those the package then runs with. Skipped when ``NUMBA_CACHE_DIR`` moves the
caches elsewhere.
"""

import hashlib
import os
from pathlib import Path

# The parallel pair loop (PAIRS_PARALLEL) is an OpenMP region per pair term, about a millisecond
# apart. OpenMP's default lets idle threads spin between regions; on a machine whose cores are
# shared with other work a spinning thread takes a core from them and the region waits on a
# descheduled one (1AKE: 12.4 s of CPU and 43 s of wall spinning, 2.0 s and 5.8 s passive; the
# same sums either way). Threads sleep instead unless the user chose otherwise. Read by the OpenMP
# runtime when numba first loads it, at the first parallel kernel call, after this import.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numba  # noqa: E402
import numba.extending  # noqa: E402
from numba.experimental import structref  # noqa: E402

from . import _finalopt  # noqa: E402,F401  (the driver's final LLVM pipeline)

STAMP = "foldpath-kernels.sha256"


def sources_digest(src: Path) -> str:
    """A hash of every ``*.py`` in ``src`` (names and contents) and of numba's and numpy's
    versions."""
    import numpy

    h = hashlib.sha256(f"{numba.__version__} {numpy.__version__}".encode())
    for f in sorted(src.glob("*.py")):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def drop_stale_caches(src: Path, cache: Path, digest: str | None = None) -> bool:
    """Delete numba's cache files in ``cache`` unless they were written for the current sources
    in ``src`` (``digest``: their :func:`sources_digest`, if known); returns True when they were
    dropped. Never raises (a read-only install keeps whatever it has)."""
    digest = digest or sources_digest(src)
    stamp = cache / STAMP
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    try:
        for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        return False
    return True


# the kernel sources as this process imported them (``_split``: a second process that compiles
# for this one must have imported the same)
SOURCES = sources_digest(Path(__file__).parent)
if not os.environ.get("NUMBA_CACHE_DIR"):
    drop_stale_caches(Path(__file__).parent, Path(__file__).parent / "__pycache__", SOURCES)

jit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")

# set_threads(n): the calling thread's thread count for the parallel loops it launches from now
# on. It is the threading layer's own setter, called by its symbol name (numba registers the
# symbol when it starts its threads, which get_num_threads does), so a kernel that calls it is
# still cached; numba.set_num_threads inside a kernel would be a ctypes pointer, which is not
numba.get_num_threads()
set_threads = numba.types.ExternalFunction("set_num_threads", numba.types.void(numba.types.intc))

# the driver loop's pieces: inlined into the loop at numba-IR level, so cutting the loop into
# named functions costs no call overhead (no copies or reference counts of their arrays per step)
piece = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy", inline="always")

# kernels that only other kernels call: no CPython or C wrapper. numba compiles one for every
# signature, and the wrapper of a kernel that takes the driver's records unboxes every field of
# every record (hundreds of array fields); it is most of such a kernel's compile time and is
# never used
inner = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy",
                   no_cpython_wrapper=True, no_cfunc_wrapper=True)


def given(fn, otherwise):
    """A kernel-side call ``stub(key, *args)`` that is ``fn(*args)`` when ``key`` is anything but
    None, and the constant ``otherwise`` when ``key`` is None, decided when numba types the call:
    with a None key ``fn`` (and all it calls) is never compiled. The driver keys the robots' and
    the contact tier's code on it (``_driver.Features``), so a protein fold compiles neither."""

    def off(key, *args):
        return otherwise

    return _key_stub("given", fn, off)


def keyed(fn, fallback):
    """A kernel-side call ``stub(key, *args)`` that is ``fn(*args)`` when ``key`` is anything but
    None and ``fallback(*args)`` when it is None, decided when numba types the call (as
    :func:`given`): with a None key ``fn`` is never compiled. The driver keys the pair loop's
    blocks on it, so a chain under ``integrate.PARALLEL_FROM`` beads compiles the plain loop only."""

    def off(key, *args):
        return fallback(*args)

    return _key_stub("keyed", fn, off)


def _key_stub(kind, fn, off):
    """The stub of :func:`given` and :func:`keyed`: ``off`` with a None key, else ``fn``."""

    def stub(key, *args):
        raise NotImplementedError("a kernel-side call")

    stub.__name__ = stub.__qualname__ = f"{kind}_{fn.__name__}"

    def on(key, *args):
        return fn(*args)

    # each implementation under a name of its own: numba names a compiled function by its
    # qualified name and a per-process counter, and a cached kernel links its callees by those
    # names, so two stubs' implementations named alike (two lambdas) would resolve to each
    # other's code in a process that compiled them in another order (a crash, or wrong results).
    # Not cached on their own: the kernels that call them are, with them linked in.
    off.__qualname__ = f"{kind}_{fn.__module__}_{fn.__name__}_off"
    on.__qualname__ = f"{kind}_{fn.__module__}_{fn.__name__}_on"

    @numba.extending.overload(stub, jit_options=dict(nogil=True, fastmath=False,
                                                     error_model="numpy"))
    def _typed(key, *args):
        return off if isinstance(key, numba.types.NoneType) else on

    return stub


# copies by explicit loops: a slice assignment ``a[:] = b`` makes numba compile a raiser of the
# shape mismatch (with its string formatting) for every kind of array it copies
@inner
def copy1(dst, src):
    for i in range(src.shape[0]):
        dst[i] = src[i]


@inner
def copy2(dst, src):
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, j] = src[i, j]


def heap_record(name: str, fields: tuple, module: str):
    """(its numba type class, its class, its converter) of a record of named fields held on the
    heap, for the records the driver's kernels pass to one another: a kernel takes it as one
    reference, where a named tuple is passed field by field (each array field as seven values,
    each reference counted), which made the driver's code, and its compile time, grow with every
    field and every call. Built in a kernel by ``name(field, …)`` (positional, in ``fields``
    order), or by ``converter(t)`` from anything with those attributes (a named tuple of the same
    fields: a field added to the tuple needs no edit here); its fields read and written as
    attributes. The classes are named ``<name>Type`` and ``<name>`` in ``module``, which must
    bind them under those names (numba's cache refers to them)."""
    tcls = type(f"{name}Type", (numba.types.StructRef,),
                {"preprocess_fields": _unliteral_fields, "__module__": module})
    structref.register(tcls)
    pcls = type(name, (structref.StructRefProxy,), {"__module__": module})
    params = ", ".join(fields)
    body = "".join(f"        r.{f} = {f}\n" for f in fields)
    # the constructor under a name of its own (see _key_stub: compiled functions named alike
    # resolve to each other's code across processes)
    src = (f"def {name}_new({params}):\n"
           f"    t = tcls(list(zip({list(fields)!r}, [{params}])))\n"
           f"    def {name}_new_impl({params}):\n"
           f"        r = new(t)\n{body}        return r\n"
           f"    return {name}_new_impl\n")
    src += (f"def {name}_of(t):\n"
            f"    return {name}({', '.join(f't.{f}' for f in fields)})\n")
    scope = {"tcls": tcls, "new": structref.new, "__name__": module, name: pcls}
    exec(src, scope)
    numba.extending.overload(pcls, jit_options=dict(nogil=True, fastmath=False,
                                                    error_model="numpy"))(scope[f"{name}_new"])
    # not cached on its own (its source is generated): the cached kernels that call it link it in
    convert = numba.njit(nogil=True, fastmath=False, error_model="numpy", no_cpython_wrapper=True,
                         no_cfunc_wrapper=True)(scope[f"{name}_of"])
    return tcls, pcls, convert


def _unliteral_fields(self, fields):
    return tuple((name, numba.types.unliteral(t)) for name, t in fields)
