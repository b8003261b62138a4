"""Central numba settings for every kernel of the core.

All kernels are compiled with ``cache=True`` so a second run starts without compiling, and
``fastmath`` is off so results are IEEE-reproducible.  Setting ``NUMBA_DISABLE_JIT=1`` in the
environment turns every kernel back into plain Python for coverage and debugging.

A kernel called from Python types every argument on every call (numba's dispatch): for the
core's records of arrays (a Stepper, an Electrodynamics) that is tens of microseconds, more
than a dumbbell's step.  :func:`entry_point` types the arguments once and returns the compiled
function, which a caller that passes arguments of the same types again calls directly.
"""

import numba

__all__ = ["entry_point", "kernel"]


def kernel(func):
    """Compile ``func`` as a cached, no-Python numba kernel."""
    return numba.njit(cache=True, nogil=True, error_model="numpy")(func)


def entry_point(func, args, typeof=numba.typeof):
    """The compiled function of the kernel ``func`` for the numba types of ``args``.

    Calling it skips numba's per-call typing of the arguments; it must be called with arguments
    of exactly those types (the same arrays and records, or ones of the same dtype, layout and
    fields; scalars of the same kind), which is the caller's to keep.  Compiles (or loads from
    the cache) on the first use of these types.  ``typeof``: numba's, or a caller's that
    remembers the types of its records (typing a record of many arrays takes a millisecond).
    With ``NUMBA_DISABLE_JIT=1``: ``func`` itself.
    """
    if not isinstance(func, numba.core.dispatcher.Dispatcher):
        return func
    return func.compile(tuple(typeof(arg) for arg in args))
