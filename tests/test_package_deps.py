"""Each package's package.xml declares exactly what its modules import at run time.

Oracle: the modules themselves (an AST walk of every top-level and nested ``import``, the
standard library excluded by ``sys.stdlib_module_names``) mapped to rosdep keys by the table
below: a ROS package is its own key, a Python distribution its rosdep key (``python3-<name>``,
or ``python3-<name>-pip`` for the pip-only ones).
"""

import ast
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src"
PACKAGES = ("edt_validation", "edt_msgs_py", "edt_controller_ros", "edt_sim_ros")
#: import name -> rosdep key, for what is not a ROS package of the same name
PYTHON_KEYS = {
    "numpy": "python3-numpy", "numba": "python3-numba", "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib", "zstandard": "python3-zstandard",
    "mcap": "python3-mcap-pip", "rosbags": "python3-rosbags-pip",
    "backports": "python3-backports-zstd-pip",  # backports.zstd, what rosbags' zstd raises
    "distributed": "python3-distributed-pip",  # dask's scheduler (sweeps, reproduce)
    "foxglove": "python3-foxglove-sdk-pip",  # foxglove-sdk: the live view (--foxglove)
    "PyIRI": "python3-pyiri-pip",  # IRI-2020, environment.plasma: iri (issue 18)
    "pymsis": "python3-pymsis-pip",  # NRLMSIS 2.1: drag, ./edt environment (issue 18)
    "sgp4": "python3-sgp4-pip",  # the initial orbit from a TLE (issue 18)
    "scipy": "python3-scipy",  # solve_ivp of the averaged deorbit model (issue 18)
}


def imported(package):
    """Top-level names of the non-standard modules ``package``'s modules import."""
    names = set()
    for path in (SRC / package / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names.add(node.module.split(".")[0])
    return {name for name in names if name not in sys.stdlib_module_names and name != package}


def exec_depends(package):
    root = ElementTree.parse(SRC / package / "package.xml").getroot()
    return {element.text for element in root.iter("exec_depend")}


@pytest.mark.parametrize("package", PACKAGES)
def test_package_xml_declares_exactly_the_run_time_imports(package):
    wanted = {PYTHON_KEYS.get(name, name) for name in imported(package)}
    declared = exec_depends(package)
    assert wanted - declared == set(), f"{package}/package.xml lacks {sorted(wanted - declared)}"
    assert declared - wanted == set(), f"{package}/package.xml declares unused " \
                                       f"{sorted(declared - wanted)}"
