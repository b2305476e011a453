"""The build backend: setuptools', and an editable install that compiles the kernels a fold uses.

A fold's numba kernels take about half a minute of CPU to compile the first time
(docs/performance.md), and numba caches them beside their sources. An editable install
(``pip install -e .``) runs from the checkout, so the cache written there at install time is the
one the first ``foldpath fold`` loads: after ``build_editable`` this backend runs
``core.integrate.compile_drivers`` in the build environment (numpy and numba are added to its
requirements for that), which compiles the chain driver of chains under
``core.integrate.PARALLEL_FROM`` beads. The install takes that much longer; the first fold of a
small protein starts at once. A longer chain's first fold compiles the driver of the pair loop in
blocks, as every fold did before.

The cache is used only by the same numba, numpy and kernel sources it was compiled with
(``core._jit.sources_digest``): any other install finds it stale, drops it and compiles as
before. A reinstall into an environment that has numba and numpy compiles with those
(``compile_env``). A compile that fails does not fail the install (the first fold compiles);
``FOLDPATH_PRECOMPILE=0`` skips it, and with it the build environment's numpy and numba (for an
offline install without their wheels).
Wheels and sdists are setuptools' own (an installed wheel's sources are new files, which a cache
written here would not match).
"""

import os
import subprocess
import sys
from pathlib import Path

from setuptools import build_meta as _setuptools
from setuptools.build_meta import (  # the hooks this backend passes through
    build_sdist,
    build_wheel,
    get_requires_for_build_sdist,
    get_requires_for_build_wheel,
    prepare_metadata_for_build_editable,
    prepare_metadata_for_build_wheel,
)

__all__ = ["build_editable", "build_sdist", "build_wheel", "get_requires_for_build_editable",
           "get_requires_for_build_sdist", "get_requires_for_build_wheel",
           "prepare_metadata_for_build_editable", "prepare_metadata_for_build_wheel"]

ENV = "FOLDPATH_PRECOMPILE"  # "0": an editable install compiles nothing
ROOT = Path(__file__).resolve().parent.parent
TIMEOUT = 600.0  # s; a compile that takes longer is left to the first fold
# the child process: loads (or compiles) what a plain fold's warm-up loads, which is all that a
# fold of a chain under PARALLEL_FROM beads compiles
CHILD = ("import sys, time; from foldpath.core.integrate import compile_drivers; "
         "t0 = time.perf_counter(); compile_drivers(plain_only=True, blocks=False, serial=True); "
         "print(f'foldpath: kernels compiled in {time.perf_counter() - t0:.1f} s', "
         "file=sys.stderr)")


def get_requires_for_build_editable(config_settings=None):
    extra = [] if os.environ.get(ENV) == "0" else ["numpy>=1.24", "numba>=0.58"]
    return _setuptools.get_requires_for_build_editable(config_settings) + extra


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    name = _setuptools.build_editable(wheel_directory, config_settings, metadata_directory)
    if os.environ.get(ENV) != "0":
        precompile()
    return name


def precompile() -> bool:
    """Compile the kernels of a small chain's fold into the numba cache a fold from this
    checkout reads (beside the sources, or where ``NUMBA_CACHE_DIR`` says), in a child process;
    True when it succeeded. Never raises: the first fold compiles what is missing."""
    print("foldpath: compiling the kernels of a fold (about half a minute) ...", file=sys.stderr,
          flush=True)
    try:
        done = subprocess.run([sys.executable, "-c", CHILD], cwd=ROOT, env=compile_env(),
                              timeout=TIMEOUT)
    except (OSError, subprocess.SubprocessError):
        return False
    return done.returncode == 0


def compile_env() -> dict:
    """The child's environment. pip's build environment is this interpreter with its own
    packages put first (``PYTHONPATH``, ``PYTHONNOUSERSITE``): without them the child sees the
    target environment's own packages. When those include numba and numpy (a reinstall), the
    child uses them, the ones the package will run with; a cache compiled by the build
    environment's newer numba would be dropped by the first fold, and its compile would drop the
    valid one (``core._jit.drop_stale_caches``). Otherwise (a first install) the child compiles
    with the build environment's, which pip resolves as it resolves the install's."""
    outside = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONNOUSERSITE")}
    outside["PYTHONPATH"] = str(ROOT)
    try:
        probe = subprocess.run([sys.executable, "-c", "import numba, numpy"], env=outside,
                               capture_output=True, timeout=120)
        if probe.returncode == 0:
            return outside
    except (OSError, subprocess.SubprocessError):
        pass
    return dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [
        str(ROOT), os.environ.get("PYTHONPATH")])))
