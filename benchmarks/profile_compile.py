"""Where the first run's compile time goes: every numba function compiled, with its own time.

Runs in a fresh, empty numba cache (a temporary NUMBA_CACHE_DIR, so nothing is loaded) and
records numba's compile events; a function's own time is its compile time less that of the
functions compiled inside it (its callees), in CPU seconds of this process; "LLVM" is the part of
it spent holding numba's LLVM lock (optimising, linking and emitting machine code: a function's
library links in, optimises again and emits the code of every callee it calls), the rest is
numba's Python side (type inference, lowering).

    python benchmarks/profile_compile.py            # warm-up (every kernel), then 1BDD's fold
    python benchmarks/profile_compile.py --fold-only  # what `foldpath fold data/1BDD.pdb` compiles
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fold-only", action="store_true", help="skip the warm-up's own run")
    ap.add_argument("--top", type=int, default=25)
    args = ap.parse_args(argv)
    # one process compiles everything, so each function's own time is seen (a first compile
    # otherwise hands the guarded and sliding steps to a second process: core/_split.py)
    os.environ.setdefault("FOLDPATH_COMPILE_SPLIT", "0")
    if "NUMBA_CACHE_DIR" not in os.environ:
        os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="foldpath-numba-")
    import numba.core.event as ev

    spans = []  # (name, signature, t_start, t_end, cpu_start, cpu_end, depth)
    stack = []
    llvm = defaultdict(float)  # CPU s holding the LLVM lock while the function was innermost
    locks = []

    class Listener(ev.Listener):
        def on_start(self, event):
            stack.append((time.perf_counter(), time.process_time(), [0.0]))

        def on_end(self, event):
            t0, c0, held = stack.pop()
            d = event.data or {}
            disp = d.get("dispatcher")
            name = getattr(disp, "__qualname__", None) or getattr(getattr(disp, "py_func", None),
                                                                  "__qualname__", str(disp))
            mod = getattr(getattr(disp, "py_func", None), "__module__", "")
            spans.append((f"{mod.rsplit('.', 1)[-1]}.{name}", str(d.get("args")), t0,
                          time.perf_counter(), c0, time.process_time(), len(stack)))
            llvm[spans[-1][0]] += held[0]

    class LockListener(ev.Listener):
        def on_start(self, event):
            locks.append(time.process_time())

        def on_end(self, event):
            held = time.process_time() - locks.pop()
            if stack and not locks:  # the outermost hold only, for the innermost compilation
                stack[-1][2][0] += held

    ev.register("numba:compile", Listener())
    ev.register("numba:llvm_lock", LockListener())
    from foldpath.protein.fold import FoldParams, fold, warm_up

    c0, t0 = time.process_time(), time.perf_counter()
    if not args.fold_only:
        warm_up(announce=False)
    c1, t1 = time.process_time(), time.perf_counter()
    from foldpath.api import load
    chain = load(str(ROOT / "data" / "1BDD.pdb"))
    fold(chain, FoldParams())
    c2, t2 = time.process_time(), time.perf_counter()

    own = defaultdict(float)
    count = defaultdict(int)
    # exclusive CPU time: subtract each span's direct children
    spans.sort(key=lambda s: s[2])
    children = defaultdict(float)
    for i, s in enumerate(spans):
        # parent: the latest-starting span that contains s at depth − 1
        for q in range(i - 1, -1, -1):
            p = spans[q]
            if p[6] == s[6] - 1 and p[2] <= s[2] and p[3] >= s[3]:
                children[q] += s[5] - s[4]
                break
    for i, s in enumerate(spans):
        own[s[0]] += (s[5] - s[4]) - children[i]
        count[s[0]] += 1
    total = sum(own.values())
    print(f"warm-up: {c1 - c0:.1f} s CPU ({t1 - t0:.1f} s wall); 1BDD fold after it: "
          f"{c2 - c1:.1f} s CPU ({t2 - t1:.1f} s wall)")
    print(f"{len(spans)} compilations of {len(own)} functions, {total:.1f} s CPU in all, "
          f"{sum(llvm.values()):.1f} s of it LLVM")
    print(f"{'function':44s} {'n':>3s} {'own CPU s':>9s} {'LLVM':>6s}")
    for name, sec in sorted(own.items(), key=lambda kv: -kv[1])[: args.top]:
        print(f"{name:44s} {count[name]:3d} {sec:9.2f} {llvm[name]:6.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
