"""The one numba decorator of the core's kernels: compiled lazily, cached on disk."""

import numba

jit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")

# the driver loop's pieces: inlined into the loop at numba-IR level, so cutting the loop into
# named functions costs no call overhead (no copies or reference counts of their arrays per step)
piece = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy", inline="always")
