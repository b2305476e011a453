"""The one numba decorator of the core's kernels: compiled lazily, cached on disk."""

import numba

jit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
