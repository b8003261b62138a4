"""Benchmark of the IRI plasma kernel: one N_e evaluation from an ECEF point.

What the OML update pays per element with ``environment.plasma: iri``: the geodetic
conversion (ionosphere.geodetic, WGS-84) and the interpolated IRI profile
(ionosphere.electron_density).  Two sets of points: "along an orbit" is what a run asks for
(20 elements of a 10 km vertical tether at 450 km, every second of one inclined orbit:
neighbouring points, whose grid corners stay in the CPU's cache); "random" spreads the points
over 250-1000 km, all latitudes, longitudes and times of day, so that almost every one of the
64 grid rows an evaluation reads is a cache miss (the worst case, reported without a
target).  The grid is PyIRI's for 2024-03-10 at F10.7 = 150 (computed
once, or read from the cache).  Run: ``python -m bench.ionosphere`` from the repository root.
"""

from datetime import datetime, timezone

import numpy as np

from bench.common import Target, median_seconds
from edt_sim_ros.core.ionosphere import build_iri_grid, electron_density, geodetic
from edt_sim_ros.core.jit import kernel

POINTS = 20_000
REPEATS = 30
LIMIT_US = 2.0  # issue 18


@kernel
def _evaluate_all(grid, ecef_m, ut_h, scratch, out):
    for i in range(ecef_m.shape[0]):
        lat, lon, alt = geodetic(ecef_m[i, 0], ecef_m[i, 1], ecef_m[i, 2])
        out[i] = electron_density(grid, lat, lon, alt, ut_h[i], scratch)


def _orbit_points():
    """ECEF points (m) and UT (h) of 20 tether elements every second along one orbit."""
    elements, steps = 20, POINTS // 20
    t_s = np.repeat(np.arange(steps, dtype=float), elements)
    n = 1.1195e-3  # rad/s, 450 km (MODEL.md)
    radius = 6378137.0 + 450e3 - np.tile((np.arange(elements) + 0.5) * 500.0, steps)
    u = n * t_s
    inclination = 0.9
    eci = np.column_stack([np.cos(u), np.sin(u) * np.cos(inclination),
                           np.sin(u) * np.sin(inclination)]) * radius[:, None]
    theta = 7.2921159e-5 * t_s
    ecef = np.column_stack([np.cos(theta) * eci[:, 0] + np.sin(theta) * eci[:, 1],
                            np.cos(theta) * eci[:, 1] - np.sin(theta) * eci[:, 0], eci[:, 2]])
    return ecef, 10.0 + t_s / 3600.0


def _random_points():
    rng = np.random.default_rng(0)
    direction = rng.normal(size=(POINTS, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    ecef_m = direction * (6378137.0 + rng.uniform(250e3, 1000e3, POINTS))[:, None]
    return ecef_m, rng.uniform(0.0, 24.0, POINTS)


def run():
    """Return the target: microseconds per N_e evaluation along an orbit (and, reported,
    at random points)."""
    grid = build_iri_grid(datetime(2024, 3, 10, tzinfo=timezone.utc), 150.0)
    scratch = np.empty(11)
    out = np.empty(POINTS)
    targets = []
    for name, (ecef_m, ut_h), limit in (("along an orbit", _orbit_points(), LIMIT_US),
                                        ("random points", _random_points(), None)):
        _evaluate_all(grid, ecef_m, ut_h, scratch, out)  # compiles or loads the cache
        seconds = median_seconds(lambda: _evaluate_all(grid, ecef_m, ut_h, scratch, out),
                                 REPEATS)
        per_us = seconds / POINTS * 1e6
        if limit is None:
            print(f"IRI N_e at {name} (no target: the worst case of the cache): {per_us:.3g} us")
        else:
            targets.append(Target(f"IRI N_e, geodetic + interpolated profile, {name}",
                                  per_us, "us", limit))
    return targets


if __name__ == "__main__":
    for target in run():
        print(target.line())
