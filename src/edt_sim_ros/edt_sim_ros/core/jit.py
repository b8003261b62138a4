"""Central numba settings for every kernel of the core.

All kernels are compiled with ``cache=True`` so a second run starts without compiling, and
``fastmath`` is off so results are IEEE-reproducible.  Setting ``NUMBA_DISABLE_JIT=1`` in the
environment turns every kernel back into plain Python for coverage and debugging.
"""

import numba

__all__ = ["kernel"]


def kernel(func):
    """Compile ``func`` as a cached, no-Python numba kernel."""
    return numba.njit(cache=True, nogil=True, error_model="numpy")(func)
