"""The numba settings of the controller's kernels: those of ``edt_sim_ros.core.jit`` (cached,
no fastmath so results are IEEE-reproducible; ``NUMBA_DISABLE_JIT=1`` gives plain Python back),
repeated here because the controller does not depend on the simulator's package."""

import numba

__all__ = ["kernel"]


def kernel(func):
    """Compile ``func`` as a cached, no-Python numba kernel."""
    return numba.njit(cache=True, nogil=True, error_model="numpy")(func)
