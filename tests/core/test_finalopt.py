"""The chain driver's final LLVM module gets one module pipeline, not numba's two
(foldpath/core/_finalopt.py): counted on small kernels, with the same results either way."""

import numba
import numpy as np
import pytest

from foldpath.core import _finalopt


def _callee(x):
    s = 0.0
    for i in range(x.shape[0]):
        s += np.sin(x[i]) * x[i] / (1.0 + x[i] * x[i])
    return s


callee = numba.njit(_callee)


def _caller(x):
    y = np.empty_like(x)
    for i in range(x.shape[0]):
        y[i] = callee(x[i:]) - 0.5 * x[i]
    return y


light_caller = numba.njit(_caller)  # the library numba makes is named after the function
full_caller = numba.njit(_caller)


def test_a_library_named_light_is_optimised_once_and_computes_the_same(monkeypatch):
    from numba.core import codegen

    if not _finalopt.INSTALLED:
        pytest.skip("numba's internals differ: the driver gets numba's own pipelines")
    runs = []  # (library name, [cost of each module pipeline built for its final module])
    final = codegen.CPUCodeLibrary._optimize_final_module
    build = codegen.CPUCodegen._module_pass_manager

    def optimize(self):
        runs.append((self.name, []))
        return final(self)

    def pipeline(self, **kw):
        if runs:
            runs[-1][1].append(kw.get("cost"))
        return build(self, **kw)

    monkeypatch.setattr(codegen.CPUCodeLibrary, "_optimize_final_module", optimize)
    monkeypatch.setattr(codegen.CPUCodegen, "_module_pass_manager", pipeline)
    x = np.linspace(-3.0, 3.0, 257)
    monkeypatch.setattr(_finalopt, "LIGHT", frozenset())
    full = full_caller(x)
    full_runs = [c for n, c in runs if n == "_caller"]
    runs.clear()
    monkeypatch.setattr(_finalopt, "LIGHT", frozenset({"_caller"}))
    light = light_caller(x)
    light_runs = [c for n, c in runs if n == "_caller"]
    assert full_runs == [["cheap", None]]  # numba's two: cheap, then the full one
    assert light_runs == [["cheap"]]
    assert np.array_equal(light, full)  # bit for bit
    y = np.empty_like(x)  # and both are the plain loop's numbers
    for i in range(x.shape[0]):
        y[i] = _callee(x[i:]) - 0.5 * x[i]
    np.testing.assert_allclose(light, y, rtol=1e-12, atol=1e-12)


def test_setting_it_off_leaves_numba_alone(tmp_path):
    import os
    import subprocess
    import sys

    code = ("from numba.core.codegen import CPUCodeLibrary as L; import foldpath.core._jit; "
            "print(getattr(L._optimize_final_module, '_foldpath_light', False))")
    out = {}
    for v in ("0", "1"):
        env = dict(os.environ, FOLDPATH_LIGHT_DRIVER=v, NUMBA_CACHE_DIR=str(tmp_path))
        out[v] = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                text=True, check=True).stdout.strip()
    assert out == {"0": "False", "1": "True"}
