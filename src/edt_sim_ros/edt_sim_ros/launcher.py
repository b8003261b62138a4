"""Start ROS 2 executables the way ``ros2 run`` does, and stop them cleanly.

``ros2 run PKG EXE`` looks the package up in the ament index (the ``packages`` resources under
each prefix of AMENT_PREFIX_PATH) and runs ``<prefix>/lib/<pkg>/<exe>``; :func:`resolve` does
exactly that, so ``./edt run`` starts the same files a full ROS install would.
"""

import os
import signal
import subprocess
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_prefix

from edt_sim_ros.core.errors import InputError


def resolve(package, executable):
    """Path of ``executable`` of ``package``: ``<prefix>/lib/<package>/<executable>``.

    Raises
    ------
    InputError
        The package is not in the ament index, or it has no such executable (the message lists
        the executables it has).
    """
    try:
        prefix = Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise InputError(f"package {package!r} is not in the ament index (AMENT_PREFIX_PATH="
                         f"{os.environ.get('AMENT_PREFIX_PATH', '')!r}); build and source the "
                         "workspace first") from None
    folder = prefix / "lib" / package
    path = folder / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        available = sorted(p.name for p in folder.iterdir() if os.access(p, os.X_OK)) \
            if folder.is_dir() else []
        raise InputError(f"package {package!r} has no executable {executable!r} in {folder} "
                         f"(it has: {', '.join(available) or 'none'})")
    return path


def start(package, executable, ros_args=(), **popen):
    """Start an executable as its own process (and process group) with ROS arguments."""
    command = [str(resolve(package, executable))]
    if ros_args:
        command += ["--ros-args", *ros_args]
    return subprocess.Popen(command, start_new_session=True, **popen)


def stop(process, timeout_s=10.0):
    """Stop a process started by :func:`start`: SIGINT, then SIGTERM, then SIGKILL."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if process.poll() is not None:
            return process.returncode
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            break
        try:
            return process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            continue
    return process.wait()
