"""The numerical core never imports ROS (STYLE.md: a core that knows nothing of ROS)."""

import ast
import subprocess
import sys
from pathlib import Path

import edt_sim_ros.core

ROS_MODULES = {"rclpy", "edt_msgs_py", "std_msgs", "geometry_msgs", "nav_msgs", "rosgraph_msgs",
               "visualization_msgs", "ament_index_python", "builtin_interfaces"}


def test_no_core_module_imports_ros():
    core = Path(edt_sim_ros.core.__file__).parent
    offenders = []
    for path in core.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            offenders += [f"{path.name}: {n}" for n in names if n.split(".")[0] in ROS_MODULES]
    assert not offenders


def test_importing_and_running_the_core_loads_no_ros_module():
    code = ("import sys, edt_sim_ros.core.simulation as s, edt_sim_ros.core.scenario_loader as l;"
            "sim = s.Simulation(l.load_scenario(None, ['model=dumbbell'])); sim.advance(1.0);"
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {sorted(ROS_MODULES)!r}))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
