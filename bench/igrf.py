"""Benchmark of the batched IGRF-13 kernel (points per second on one core), and pyIGRF's rate.

Run from the repository root: ``python -m bench.igrf`` (or through ``python -m bench.run``).
"""

from datetime import datetime, timezone

import numpy as np
import pyIGRF.calculate

from bench.common import Target, median_seconds
from edt_sim_ros.core.frames import decimal_year
from edt_sim_ros.core.igrf import coefficients, field_eci_batch

EPOCH = datetime(2024, 1, 1, tzinfo=timezone.utc)
POINTS = 200_000  # batched kernel
REFERENCE_POINTS = 300  # pyIGRF, pure Python
REPEATS = 7
TARGET_POINTS_PER_S = 1e6


def _orbit_shell(count, seed=0):
    """``count`` ECI points uniform over directions, 300-1000 km above 6378.137 km [m]."""
    rng = np.random.default_rng(seed)
    r_eci = rng.normal(size=(count, 3))
    radius_m = 6378.137e3 + rng.uniform(300e3, 1000e3, count)
    return r_eci * (radius_m / np.linalg.norm(r_eci, axis=1))[:, None]


def run():
    g, h = coefficients(EPOCH)
    r_eci = _orbit_shell(POINTS)
    b_eci = np.empty_like(r_eci)
    field_eci_batch(r_eci[:1], 0.3, g, h, b_eci[:1])  # compile (or load the cache) first
    seconds = median_seconds(lambda: field_eci_batch(r_eci, 0.3, g, h, b_eci), REPEATS)

    year = decimal_year(EPOCH)
    r_km = np.linalg.norm(r_eci[:REFERENCE_POINTS], axis=1) / 1e3
    lat_deg = np.degrees(np.arcsin(r_eci[:REFERENCE_POINTS, 2] * 1e-3 / r_km))
    lon_deg = np.degrees(np.arctan2(r_eci[:REFERENCE_POINTS, 1], r_eci[:REFERENCE_POINTS, 0]))

    def reference():
        for r, lat, lon in zip(r_km, lat_deg, lon_deg):
            pyIGRF.calculate.igrf12syn(year, 2, r, lat, lon)  # geocentric synthesis

    reference_seconds = median_seconds(reference, 3)
    return [
        Target("IGRF-13 field_eci_batch", POINTS / seconds, "points/s", TARGET_POINTS_PER_S,
               at_least=True),
        Target("pyIGRF (reference, not a target)", REFERENCE_POINTS / reference_seconds,
               "points/s", 0.0, at_least=True),
    ]


if __name__ == "__main__":
    for target in run():
        print(target.line())
