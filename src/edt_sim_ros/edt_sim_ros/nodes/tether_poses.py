"""The tether's poses for ``/edt/tether/nodes`` as a kernel: each node's position and the
quaternion turning x toward the next node, written into one flat array.

:func:`write_tether_poses` gives bit for bit what :func:`edt_msgs_py.convert.pose_array`
builds with numpy (:func:`~edt_msgs_py.convert.along_tether_quaternions`; tests/test_contract.py
compares them), in about a microsecond instead of the numpy version's tens: the sim encodes
this every control period.
"""

import math

from edt_sim_ros.core.jit import kernel


@kernel
def write_tether_poses(r_nodes_m, poses):
    """Write ``(x, y, z, qx, qy, qz, qw)`` of each node into ``poses`` (n, 7).

    Row k's quaternion is the shortest rotation of x onto the direction of
    ``r_nodes_m[k + 1] - r_nodes_m[k]`` (the last row: the last element's), as
    :func:`~edt_msgs_py.convert.along_tether_quaternions` defines it with the same floating
    point operations in the same order: ``1 + d_x`` as ``(d_y^2 + d_z^2) / (1 - d_x)`` when
    ``d_x < 0``, exactly ``-x`` half a turn about z, a zero-length or non-finite element (or
    a single node) the identity.

    Parameters
    ----------
    r_nodes_m : ndarray (n, 3), float64
        Node positions, m (any frame).
    poses : ndarray (n, 7), float64
        Written.
    """
    n = r_nodes_m.shape[0]
    for k in range(n):
        poses[k, 0] = r_nodes_m[k, 0]
        poses[k, 1] = r_nodes_m[k, 1]
        poses[k, 2] = r_nodes_m[k, 2]
        poses[k, 3] = 0.0
        poses[k, 4] = 0.0
        poses[k, 5] = 0.0
        poses[k, 6] = 1.0
    if n < 2:
        return
    for k in range(n):
        j = min(k, n - 2)
        dx = r_nodes_m[j + 1, 0] - r_nodes_m[j, 0]
        dy = r_nodes_m[j + 1, 1] - r_nodes_m[j, 1]
        dz = r_nodes_m[j + 1, 2] - r_nodes_m[j, 2]
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        if not (math.isfinite(length) and length > 0.0):
            continue
        dx /= length
        dy /= length
        dz /= length
        one_plus_dx = 1.0 + dx if dx >= 0.0 else (dy * dy + dz * dz) / (1.0 - dx)
        if one_plus_dx > 0.0:
            norm = math.sqrt(0.0 + dz * dz + dy * dy + one_plus_dx * one_plus_dx)
            poses[k, 3] = 0.0 / norm
            poses[k, 4] = -dz / norm
            poses[k, 5] = dy / norm
            poses[k, 6] = one_plus_dx / norm
        else:  # d = -x: half a turn about z
            poses[k, 5] = 1.0
            poses[k, 6] = 0.0
