"""Where a fold's run time goes, kernel by kernel: Linux perf's samples named after the numba
functions they fall in.

perf sees numba's machine code as anonymous memory. This script compiles the kernels in a
fresh, empty cache (a temporary NUMBA_CACHE_DIR: a kernel compiled in this process keeps its
LLVM module, whose functions numba can locate), folds the structure once, writes perf's symbol
map for this process (/tmp/perf-PID.map: each function's address, its extent taken up to the
next function's), then folds it again REPEAT times while ``perf record`` samples the process,
and prints the share of samples per function (numba's kernels by their Python names, libm's and
the interpreter's as perf names them). The first fold compiles, so a run takes a minute or two.
Needs ``perf`` (linux-tools) and permission to sample this process.

    python benchmarks/profile_kernels.py data/1BDD.pdb --repeat 1500 --seconds 10
    python benchmarks/profile_kernels.py 3ENL.pdb --param unfold_alongside=-1 --seconds 45
"""

from __future__ import annotations

import argparse
import gc
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time


def readable(symbol: str) -> str:
    """foldpath.core._pairs._row for numba's mangled ``_ZN8foldpath4core6_pairs4_rowB…``."""
    if not symbol.startswith("_ZN"):
        return symbol
    parts, i = [], 3
    while i < len(symbol) and symbol[i].isdigit():
        j = i
        while symbol[j].isdigit():
            j += 1
        n = int(symbol[i:j])
        parts.append(symbol[j:j + n])
        i = j + n
    return ".".join(parts) or symbol


def symbol_map(path: str) -> int:
    """Write perf's map of every function of every numba library loaded in this process."""
    import numba

    found = {}
    for obj in gc.get_objects():
        if not isinstance(obj, numba.core.dispatcher.Dispatcher):
            continue
        for cres in list(obj.overloads.values()):
            lib = cres.library
            module = getattr(lib, "_final_module", None)
            if module is None:
                continue
            for fn in module.functions:
                if fn.is_declaration:
                    continue
                try:
                    address = lib.get_pointer_to_function(fn.name)
                except Exception:  # noqa: BLE001 (a function the engine did not emit)
                    continue
                if address:
                    found[address] = readable(fn.name)
    addresses = sorted(found)
    with open(path, "w") as fh:
        for k, a in enumerate(addresses):
            size = min(addresses[k + 1] - a if k + 1 < len(addresses) else 1 << 16, 1 << 20)
            fh.write(f"{a:x} {size:x} {found[a]}\n")
    return len(addresses)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("structure", help="a PDB/mmCIF file")
    ap.add_argument("--repeat", type=int, default=1, help="folds sampled (default 1)")
    ap.add_argument("--seconds", type=float, default=20.0, help="how long perf samples")
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                    help="a FoldParams field, e.g. unfold_alongside=-1 (repeatable)")
    ap.add_argument("--top", type=int, default=25)
    args = ap.parse_args(argv)
    if shutil.which("perf") is None:
        print("profile_kernels: perf is not installed (linux-tools)", file=sys.stderr)
        return 2
    cache = tempfile.mkdtemp(prefix="foldpath-profile-")
    os.environ["NUMBA_CACHE_DIR"] = cache
    from foldpath.protein import load_chain
    from foldpath.protein.fold import fold
    from foldpath.protein.params import FoldParams

    params = {}
    for item in args.param:
        name, _, value = item.partition("=")
        kind = type(getattr(FoldParams(), name))
        params[name] = kind(value) if kind is not bool else value.lower() in ("1", "true", "yes")
    chain = load_chain(args.structure)
    t0 = time.perf_counter()
    first = fold(chain, FoldParams(**params))
    print(f"first fold (compiles): {time.perf_counter() - t0:.1f} s, {first.steps} steps, "
          f"{first.status}, route {first.route['kind']}")
    n = symbol_map(f"/tmp/perf-{os.getpid()}.map")
    data = os.path.join(cache, "perf.data")
    rec = subprocess.Popen(["perf", "record", "-F", "4999", "-p", str(os.getpid()), "-o", data,
                            "--", "sleep", str(args.seconds)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.5)
    t0 = time.perf_counter()
    for _ in range(args.repeat):
        fold(chain, FoldParams(**params))
    print(f"{args.repeat} fold(s) sampled: {time.perf_counter() - t0:.1f} s; {n} functions mapped")
    rec.wait()
    report = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "sym",
                             "-g", "none", "--stdio"], capture_output=True, text=True).stdout
    rows = [m.groups() for m in re.finditer(r"^\s+([\d.]+)%\s+\[[.k]\]\s+(\S+)", report, re.M)]
    print(f"{'share':>7s}  function")
    for share, sym in rows[: args.top]:
        print(f"{float(share):6.2f} %  {readable(sym)}")
    os.unlink(f"/tmp/perf-{os.getpid()}.map")
    shutil.rmtree(cache, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
