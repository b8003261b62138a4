"""Shared helpers of the benchmark scripts: timing by median and one printed line per target."""

import statistics
import time
from dataclasses import dataclass


def median_seconds(func, repeats):
    """Run ``func()`` ``repeats`` times and return the median wall time in seconds."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


@dataclass(frozen=True)
class Target:
    """One benchmark target: a measured median against its limit."""

    name: str
    measured: float
    unit: str
    limit: float
    at_least: bool = False  # True when the target is a minimum (a rate), False for a maximum

    @property
    def met(self):
        return self.measured >= self.limit if self.at_least else self.measured <= self.limit

    def line(self):
        relation = ">=" if self.at_least else "<="
        verdict = "met" if self.met else "NOT MET"
        return (f"{self.name}: {self.measured:.4g} {self.unit} "
                f"(target {relation} {self.limit:g} {self.unit}) {verdict}")
