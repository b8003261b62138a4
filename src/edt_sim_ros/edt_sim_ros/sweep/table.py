"""The sweep's table: rows to CSV and back, and its bar charts.

CSV encoding (one row per run, a header row first):

- columns: ``run``, ``label``, ``controller``, one column per grid key (its value), ``overrides``,
  ``status``, ``error``, ``wall_time_s``, ``bag`` (what the run kept, relative to the sweep's
  folder: its bag, or its ``.npz`` series file with ``keep: series``), ``worker`` (the Dask
  worker's address; empty for a run in the sweep's own process), then every metric in the order
  the rows first give them;
- a text column (label, controller, status, error, bag, worker) holds its text;
- every other cell holds its value as JSON: numbers with all their digits (``repr``, so a float
  reads back exactly), ``true``/``false``, ``NaN``/``Infinity``, and a list-valued metric (e.g.
  ``libration_amplitude_deg_per_orbit``) or the ``overrides`` list as a JSON array, e.g.
  ``[2.38, 2.36]``;
- an empty cell is a missing value (null: a failed run's metrics, ``settle_time_s`` never
  reached).
"""

import csv
import json
from pathlib import Path

#: the columns of :func:`edt_sim_ros.sweep.runner.execute_run` that hold text
TEXT_COLUMNS = ("label", "controller", "status", "error", "bag", "worker")
#: the columns before the grid's keys, and those between them and the metrics
LEAD_COLUMNS = ("run", "label", "controller")
RUN_COLUMNS = ("overrides", "status", "error", "wall_time_s", "bag", "worker")


def columns(rows, grid_keys=()):
    """The table's columns for these rows: identity, grid keys, run columns, then metrics."""
    head = list(LEAD_COLUMNS) + [k for k in grid_keys if k not in LEAD_COLUMNS] + list(RUN_COLUMNS)
    seen = set(head)
    for row in rows:
        for key in row:
            if key not in seen:
                seen.add(key)
                head.append(key)
    return head


def encode_cell(column, value):
    """One CSV cell (see the module docstring)."""
    if value is None:
        return ""
    if column in TEXT_COLUMNS and isinstance(value, str):
        return value
    return json.dumps(value)


def decode_cell(column, cell):
    """The value of one CSV cell, as :func:`encode_cell` wrote it."""
    if cell == "":
        return None
    if column in TEXT_COLUMNS:
        return cell
    try:
        return json.loads(cell)
    except ValueError:
        return cell  # a grid value that was text


def write_table(rows, path, grid_keys=()):
    """Write the rows as CSV to ``path``; the columns it wrote.

    Parameters
    ----------
    rows : list of dict
    path : str or Path
    grid_keys : sequence of str
        The grid's keys, placed after the identity columns.

    Returns
    -------
    list of str
    """
    head = columns(rows, grid_keys)
    with Path(path).open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(head)
        for row in rows:
            writer.writerow(encode_cell(key, row.get(key)) for key in head)
    return head


def read_table(path):
    """The rows of a table written by :func:`write_table` (empty cells are None).

    A missing value is None, also in a row whose column did not exist when it was made.
    """
    with Path(path).open(newline="") as stream:
        return [{key: decode_cell(key, cell) for key, cell in row.items()}
                for row in csv.DictReader(stream)]

