"""A :class:`~edt_sim_ros.analysis.series.RunSeries` as a file of arrays (NumPy ``.npz``).

A sweep run kept as a series instead of a bag (``keep: series``, :mod:`edt_sim_ros.sweep.spec`)
writes one with :func:`write_series`; :func:`read_series` gives back the same series, every
array bit for bit (float64, bool), in a few milliseconds where decoding the bag's messages takes
seconds.  The file holds one array per :class:`RunSeries` field; ``real_time_factor`` and
``missed_commands`` as 0-d arrays (nan and -1: absent), the orbit records as one row of
:data:`~edt_sim_ros.core.orbit_record.ORBIT_FIELDS` values each.
"""

import math
from pathlib import Path

import numpy as np

from edt_sim_ros.analysis.series import RunSeries
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.orbit_record import ORBIT_FIELDS, record_from_values

_ARRAYS = ("t_s", "in_plane_rad", "out_of_plane_rad", "paper_rad", "current_a",
           "force_closed_eci_n", "switch_closed", "r_com_eci_m", "v_com_eci_mps")
_OPTIONAL = ("nodes_eci_m", "torque_closed_eci_nm")


def write_series(series, path):
    """Write ``series`` to ``path`` (an ``.npz`` file, uncompressed); the path."""
    values = {name: getattr(series, name) for name in _ARRAYS}
    values.update({name: getattr(series, name) for name in _OPTIONAL
                   if getattr(series, name) is not None})
    rtf, missed = series.real_time_factor, series.missed_commands
    values["real_time_factor"] = np.float64(math.nan if rtf is None else rtf)
    values["missed_commands"] = np.int64(-1 if missed is None else missed)
    values["orbit_records"] = np.array([[float(v) for v in record] for record in
                                        series.orbit_records], dtype=np.float64).reshape(
                                            -1, len(ORBIT_FIELDS))
    path = Path(path)
    with path.open("wb") as stream:  # a file object: numpy adds no ".npz" to the name
        np.savez(stream, **values)
    return path


def read_series(path):
    """The :class:`RunSeries` :func:`write_series` wrote to ``path`` (its ``source``: the path).

    Raises
    ------
    InputError
        The file is missing or not a series file.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            values = {name: data[name] for name in data.files}
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: not a readable series file ({error})") from None
    missing = [name for name in _ARRAYS + ("real_time_factor", "missed_commands",
                                           "orbit_records") if name not in values]
    if missing:
        raise InputError(f"{path}: not a series file (it lacks {', '.join(missing)})")
    rtf = float(values["real_time_factor"])
    missed = int(values["missed_commands"])
    records = tuple(record_from_values(dict(zip(ORBIT_FIELDS, (float(v) for v in row))))
                    for row in values["orbit_records"])
    return RunSeries(source=str(path), **{name: values[name] for name in _ARRAYS},
                     **{name: values.get(name) for name in _OPTIONAL},
                     real_time_factor=None if math.isnan(rtf) else rtf,
                     missed_commands=None if missed < 0 else missed, orbit_records=records)
