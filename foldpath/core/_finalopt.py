"""One LLVM module pipeline, not two, for the chain driver's final module.

numba compiles every kernel into a library of its own, fully optimised. A kernel that calls
others then links their LLVM IR into its own module and optimises the whole again, twice: a
"cheap" O3 module pipeline (inlining, so that reference counts can be pruned), then the O3
pipeline again on the pruned module. For the chain driver (``_driver._drive``: the loop that calls about
ninety kernels once per step) the second pipeline is 2-3 s of its first compile, in the serial
tail that no second process can share (``_split``), and buys no measurable run time: the
driver's own code is the loop's bookkeeping, and the arithmetic that matters lives in callees
already vectorised in their own libraries. The libraries named in ``LIGHT`` (the driver;
``_driver.compile_half``, which is compiled only to put its callees in the cache; the guarded and
the sliding step, whose own code is bookkeeping round kernels compiled on their own; the stall
test and the escape's kernels, called once per stall window or escape) get the first pipeline
only. Not every library: with all of them on one pipeline the compile is 1-5 s shorter but
1BDD's and tenascin's runs 10-25 % longer: for the kernels a step spends its time in, the
second pipeline still pays. No floating-point result changes: without fastmath neither pipeline
reassociates or contracts arithmetic (the golden outputs hold it). numba names a library after
its function alone, so another package's numba function of one of these names, in the same
process, gets one pipeline too: the same results, its code optimised once.

This reaches into numba's ``CPUCodeLibrary._optimize_final_module``; with a numba whose
internals differ, nothing is changed and every library gets numba's own two pipelines, as with
``FOLDPATH_LIGHT_DRIVER=0`` (for measurements; it acts when a library is compiled, not on one
loaded from the cache).
"""

from __future__ import annotations

import os

ENV = "FOLDPATH_LIGHT_DRIVER"
# numba library names (the functions' names): the driver; its compile-only twin; the guarded
# and the sliding step, which the second process compiles (bookkeeping round callees compiled
# on their own); the rare path, called once per stall window or escape
LIGHT = frozenset({"_drive", "compile_half", "_guarded_step", "_slide", "_stall_test",
                   "_begin_escape", "_judge_escape", "_roll_back"})


def _install() -> bool:
    if os.environ.get(ENV) == "0":
        return False
    try:
        from numba.core import config
        from numba.core.codegen import CPUCodeLibrary
        from numba.core.runtime.nrtopt import remove_redundant_nrt_refct
        full = CPUCodeLibrary._optimize_final_module
    except (ImportError, AttributeError):
        return False
    if getattr(full, "_foldpath_light", False):  # installed already
        return True

    def optimize_final_module(self):
        if self.name not in LIGHT:
            return full(self)
        try:
            cg = self._codegen
            mpm, mpb = cg._module_pass_manager(loop_vectorize=cg._loopvect, slp_vectorize=False,
                                               opt=cg._opt_level, cost="cheap")
        except (AttributeError, TypeError):
            return full(self)
        mpm.run(self._final_module, mpb)
        if not config.LLVM_REFPRUNE_PASS:
            self._final_module = remove_redundant_nrt_refct(self._final_module)
        return None

    optimize_final_module._foldpath_light = True
    CPUCodeLibrary._optimize_final_module = optimize_final_module
    return True


INSTALLED = _install()
