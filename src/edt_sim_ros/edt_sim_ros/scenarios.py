"""Scenario files by path or by the name of a shipped one (``reference``, ``case1`` ...).

Shipped scenarios are installed in ``share/edt_sim_ros/config/`` and found through the ament
index, exactly where ``ros2 run`` users find package data.
"""

from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.scenario_loader import load_scenario


def shipped_dir():
    """The folder of the shipped scenario files."""
    try:
        return Path(get_package_share_directory("edt_sim_ros")) / "config"
    except PackageNotFoundError:
        raise InputError("package edt_sim_ros is not on AMENT_PREFIX_PATH: source tools/env.sh "
                         "(or install/setup.sh) first") from None


def shipped_names():
    """Names of the shipped scenarios."""
    return sorted(path.stem for path in shipped_dir().glob("*.yaml"))


def resolve(scenario):
    """Path of a scenario given as a file path or as a shipped name."""
    path = Path(scenario)
    if path.suffix in (".yaml", ".yml") or path.exists() or "/" in scenario:
        return path
    candidate = shipped_dir() / f"{scenario}.yaml"
    if not candidate.exists():
        raise InputError(f"scenario {scenario!r} is neither a file nor a shipped scenario "
                         f"(shipped: {', '.join(shipped_names())})")
    return candidate


def load(scenario, overrides=()):
    """Load a scenario by path or shipped name, with ``key=value`` overrides on top."""
    return load_scenario(resolve(scenario), overrides)
