"""Block-tridiagonal linear systems with 3x3 blocks: LU without pivoting (block Thomas), O(n).

The matrix has ``diag[k]`` on the diagonal, ``lower[k]`` at block (k, k-1) and ``upper[k]`` at
block (k, k+1) (``lower[0]`` and ``upper[n-1]`` are unused).  :func:`factor` writes the factors
into caller-owned arrays, :func:`solve` uses them; nothing is allocated.  No pivoting: meant for
matrices whose diagonal blocks dominate, such as the Newton matrix M + gamma' h C + beta' h^2 K
of a tether (Golub & Van Loan, Matrix Computations, 4th ed., Sec. 4.5.1, block tridiagonal
LU; it exists without pivoting when the matrix is block diagonally dominant).
"""

from edt_sim_ros.core.jit import kernel


@kernel
def invert3(a, out):
    """out = a^-1 for a 3x3 block, by cofactors; returns False (out untouched) if singular."""
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    if det == 0.0 or det != det:
        return False
    inv = 1.0 / det
    out[0, 0] = c00 * inv
    out[1, 0] = c01 * inv
    out[2, 0] = c02 * inv
    out[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) * inv
    out[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) * inv
    out[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) * inv
    out[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) * inv
    out[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) * inv
    out[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) * inv
    return True


@kernel
def factor(diag, lower, upper, inv_pivot, multiplier):
    """Block LU of the matrix, in place of ``diag`` (overwritten by the pivots).

    Parameters
    ----------
    diag, lower, upper : ndarray, shape (n, 3, 3)
        The blocks; ``diag`` is overwritten.
    inv_pivot : ndarray, shape (n, 3, 3)
        Receives the inverses of the pivot blocks P_k = D_k - W_k U_(k-1).
    multiplier : ndarray, shape (n, 3, 3)
        Receives W_k = L_k P_(k-1)^-1 (``multiplier[0]`` unused).

    Returns
    -------
    bool
        False if a pivot block is singular (the factors are then unusable).
    """
    if not invert3(diag[0], inv_pivot[0]):
        return False
    for k in range(1, diag.shape[0]):
        w = multiplier[k]
        p = inv_pivot[k - 1]
        low = lower[k]
        for i in range(3):
            for j in range(3):
                w[i, j] = low[i, 0] * p[0, j] + low[i, 1] * p[1, j] + low[i, 2] * p[2, j]
        up = upper[k - 1]
        d = diag[k]
        for i in range(3):
            for j in range(3):
                d[i, j] -= w[i, 0] * up[0, j] + w[i, 1] * up[1, j] + w[i, 2] * up[2, j]
        if not invert3(d, inv_pivot[k]):
            return False
    return True


@kernel
def solve(inv_pivot, multiplier, upper, rhs, out):
    """Solve A out = rhs with the factors of :func:`factor`; ``rhs``, ``out`` are (n, 3).

    ``out`` may be ``rhs`` itself.
    """
    n = rhs.shape[0]
    for j in range(3):
        out[0, j] = rhs[0, j]
    for k in range(1, n):
        w = multiplier[k]
        y0 = out[k - 1, 0]
        y1 = out[k - 1, 1]
        y2 = out[k - 1, 2]
        for i in range(3):
            out[k, i] = rhs[k, i] - (w[i, 0] * y0 + w[i, 1] * y1 + w[i, 2] * y2)
    for k in range(n - 1, -1, -1):
        y0 = out[k, 0]
        y1 = out[k, 1]
        y2 = out[k, 2]
        if k < n - 1:
            up = upper[k]
            x0 = out[k + 1, 0]
            x1 = out[k + 1, 1]
            x2 = out[k + 1, 2]
            y0 -= up[0, 0] * x0 + up[0, 1] * x1 + up[0, 2] * x2
            y1 -= up[1, 0] * x0 + up[1, 1] * x1 + up[1, 2] * x2
            y2 -= up[2, 0] * x0 + up[2, 1] * x1 + up[2, 2] * x2
        p = inv_pivot[k]
        for i in range(3):
            out[k, i] = p[i, 0] * y0 + p[i, 1] * y1 + p[i, 2] * y2
