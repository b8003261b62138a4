"""The numerical core and the closed loop never import ROS (STYLE.md: a core that knows nothing
of ROS; SI values at the loop's seam, messages only at the ROS edge, ``nodes/``)."""

import ast
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import edt_sim_ros.core
import edt_sim_ros.loop

ROS_MODULES = {"rclpy", "edt_msgs_py", "std_msgs", "geometry_msgs", "nav_msgs", "rosgraph_msgs",
               "visualization_msgs", "ament_index_python", "builtin_interfaces"}
#: the contract's values without ROS (stamps, the command fraction): the loop may use them
ROS_FREE_CONTRACT = {"edt_msgs_py.values"}


def ros_imports(package):
    """``file: module`` of every import of a ROS module in the package's own files."""
    folder = Path(package.__file__).parent
    offenders = []
    for path in folder.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            offenders += [f"{path.name}: {n}" for n in names
                          if n.split(".")[0] in ROS_MODULES and n not in ROS_FREE_CONTRACT]
    return offenders


def test_no_core_module_imports_ros():
    assert not ros_imports(edt_sim_ros.core)


def test_no_loop_module_imports_ros():
    assert not ros_imports(edt_sim_ros.loop)


def test_importing_and_running_the_core_loads_no_ros_module():
    code = ("import sys, edt_sim_ros.core.simulation as s, edt_sim_ros.core.scenario_loader as l;"
            "sim = s.Simulation(l.load_scenario(None, ['model=dumbbell'])); sim.advance(1.0);"
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {sorted(ROS_MODULES)!r}))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


#: rclpy and every message package (ament_index_python, plain Python, finds shipped scenarios)
BLOCKED_ROS = {"rclpy", "std_msgs", "geometry_msgs", "nav_msgs", "rosgraph_msgs",
               "visualization_msgs", "builtin_interfaces", "sensor_msgs", "rcl_interfaces",
               "diagnostic_msgs", "rosidl_runtime_py", "rpyutils"}
#: a meta-path hook that makes rclpy, every message package and the contract's message modules
#: unimportable, then ./edt simulate with a controller, in-process, without a bag
BLOCKED_RUN = textwrap.dedent("""
    import importlib.abc, json, sys

    BLOCKED = {ros!r}

    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            top = name.split(".")[0]
            if top in BLOCKED or (top == "edt_msgs_py" and name not in
                                  ("edt_msgs_py", "edt_msgs_py.values")):
                raise ImportError(f"blocked: {{name}}")
            return None

    sys.meta_path.insert(0, Block())
    from edt_sim_ros.cli.main import main
    status = main(["simulate", "reference", "--set", "model=dumbbell", "--duration-s", "5",
                   "--controller", {law!r}, "--json"])
    loaded = sorted(m for m in sys.modules if m.split(".")[0] in BLOCKED | {{"edt_msgs_py"}})
    print(json.dumps({{"status": status, "loaded": loaded}}))
""")


def test_an_in_process_run_without_a_bag_works_with_rclpy_not_importable(tmp_path):
    """Oracle: the import system itself.  rclpy, the message packages and edt_msgs_py's
    message modules raise ImportError; the run prints its summary and exits 0, and the only
    contract module loaded is the ROS-free ``edt_msgs_py.values``.  The law is loaded by the
    plug-in loader from a file, as any user's law would be.  Mutation caught: building the
    sample's stamp with edt_msgs_py.convert (a message module) instead of edt_msgs_py.values."""
    law = tmp_path / "flip.py"
    law.write_text("class Flip:\n    def __init__(self):\n        self.u = False\n"
                   "    def command(self, state):\n        self.u = not self.u\n"
                   "        return self.u\n")
    code = BLOCKED_RUN.format(ros=BLOCKED_ROS, law=f"{law}:Flip")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    summary, verdict = map(json.loads, result.stdout.strip().splitlines()[-2:])
    assert verdict == {"status": 0, "loaded": ["edt_msgs_py", "edt_msgs_py.values"]}
    assert summary["commands"] == 5 and summary["switch_on_fraction"] == 0.6  # 1, 0, 1, 0, 1
