"""Shared helpers of the test suite (the suite runs against the colcon install/ overlay)."""

import dataclasses
import importlib.util
import os
import time
from pathlib import Path

import numpy as np
import pytest

from edt_sim_ros.core.run import run
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.scenarios import load


def pytest_configure(config):
    """The suite's markers: ``make test-fast`` runs ``-m "not graph and not slow"``."""
    config.addinivalue_line("markers", "graph: starts ROS nodes or processes that talk DDS "
                                       "(run inside `tools/isolated` on a shared machine)")
    config.addinivalue_line("markers", "slow: a long simulation (more than about 5 s here)")


# Modules whose every test is slow but whose file another issue owns (issue 16: the energy-rate
# module fixture simulates 85 s of orbits): marked here instead of in the file.
SLOW_MODULES = {"test_energy_rate.py"}


def pytest_collection_modifyitems(items):
    for item in items:
        if item.path.name in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)
        # `make test` runs two pytest-xdist workers with --dist loadgroup: a work unit is a group
        # of tests that one worker runs in order. Every graph test is in one group, so the graph
        # tests run one after the other as in a serial run (no two at once can meet in a
        # ROS_DOMAIN_ID, whatever ids a new test file picks); every other test file is a group
        # of its own, so a module fixture runs once, not once per worker.
        group = "graph" if item.get_closest_marker("graph") else item.path.name
        item.add_marker(pytest.mark.xdist_group(group))


def pytest_sessionstart(session):
    """In a pytest-xdist worker: its own default ROS_DOMAIN_ID (1, 2, ...; the tests' own ids
    are from 61 up), so a process started with the inherited environment (no domain of its
    own) can meet no process of the other worker. In the controller of a run with workers,
    before they start: the sim's kernels compiled into numba's cache, once. The graph group
    starts at once, and on a cold cache (CI) each sim process it starts would otherwise
    compile them itself, for minutes on a loaded machine, inside the tests' timeouts; in a
    serial run the in-process tests before the graph files compile them."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")  # "gw0", "gw1", ...: set in a worker only
    if worker:
        os.environ["ROS_DOMAIN_ID"] = str(1 + int(worker.removeprefix("gw")))
    elif getattr(session.config.option, "numprocesses", None):
        for overrides in (["model=dumbbell"], ["model=ancf"],
                          ["model=ancf", "integrator.method=generalized_alpha"]):
            sim = Simulation(load("reference", overrides))
            sim.switch_closed = True
            sim.advance(2.0)
        # and the laws' kernels (edt_controller_ros): a controller process compiling them at
        # its first state misses the sim's 5 s command timeout on a cold cache (seen on a
        # fresh clone: one missed command of energy_rate in test_closed_loop)
        from edt_sim_ros.closed_loop import run_in_process
        for law in ("energy_rate", "libration_damper", "libration_modulator"):
            run_in_process(load("reference", ["tether.elements=4"]), law, duration_s=3.0)


# The shipped scenarios couple the Lorentz force (electro.enabled: true); a test whose oracle is
# the mechanics alone (Kepler, libration periods, conservation, ...) turns it off explicitly.
MECHANICS = ["electro.enabled=false"]


def simulate(scenario="reference", overrides=(), duration_s=100.0, sample_s=1.0):
    """Run a scenario; return the Simulation, the summary and the sampled rows (array)."""
    sim = Simulation(load(scenario, overrides))
    rows = []
    summary = run(sim, duration_s, sample_s, rows.append)
    return sim, summary, np.array(rows)


def crossing_times(t, signal):
    """Times of the upward zero crossings of ``signal``, linearly interpolated."""
    idx = np.nonzero((signal[:-1] < 0) & (signal[1:] >= 0))[0]
    return t[idx] - signal[idx] * (t[idx + 1] - t[idx]) / (signal[idx + 1] - signal[idx])


@pytest.fixture
def simulate_fn():
    return simulate


def scenario_leaves(instance, prefix=""):
    """(dotted key, value) of every leaf field of a scenario dataclass, e.g. tether.length_m."""
    for f in dataclasses.fields(instance):
        value = getattr(instance, f.name)
        if dataclasses.is_dataclass(value):
            yield from scenario_leaves(value, prefix + f.name + ".")
        else:
            yield prefix + f.name, value


EDT = str(Path(__file__).resolve().parent.parent / "edt")  # the repository's front door


def wait_until(condition, timeout_s, period_s=0.05):
    """Poll ``condition`` every ``period_s`` until true or ``timeout_s`` (wall clock) ran out."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(period_s)
    return condition()


def module_from_file(path):
    """The Python module in the file ``path`` (a law file of tests/data), imported by path."""
    spec = importlib.util.spec_from_file_location(Path(path).stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: the law file whose switching is known in advance (``--controller FILE:EveryFewPeriods``)
SWITCHING_LAW_FILE = Path(__file__).resolve().parent / "data" / "switching_law.py"
switching_law = module_from_file(SWITCHING_LAW_FILE)
