"""Start ROS 2 executables the way ``ros2 run`` does, and stop them cleanly.

``ros2 run PKG EXE`` looks the package up in the ament index (the ``packages`` resources under
each prefix of AMENT_PREFIX_PATH) and runs ``<prefix>/lib/<pkg>/<exe>``; :func:`resolve` does
exactly that, so ``./edt run`` starts the same files a full ROS install would.

Children die with their parent: :func:`start` asks Linux to send each child SIGTERM when its
parent dies (``prctl(PR_SET_PDEATHSIG, SIGTERM)``, set between fork and exec), so even a
SIGKILL of ``./edt run`` leaves no sim or controller behind; the nodes stop on that SIGTERM as
on Ctrl-C (rclpy's handler wakes their wait, the sim closes its bag).  Caveat: Linux sends the
signal when the *thread* that forked the child exits, not when the process does.  Call
:func:`start` from a thread that lives as long as the children should (``./edt run`` calls it
from its main thread); a child started from a short-lived worker thread is killed when that
thread ends.
"""

import ctypes
import os
import signal
import subprocess
import sys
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


PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_prctl = ctypes.CDLL(None, use_errno=True).prctl if sys.platform.startswith("linux") else None


def _die_with_parent(parent_pid, sig=signal.SIGTERM):
    """A ``preexec_fn``: the child gets ``sig`` when the thread that forked it exits.

    Runs in the child between fork and exec (the setting survives exec).  If the parent died
    before the setting took effect, the child's parent is no longer ``parent_pid`` and it
    signals itself.
    """
    def preexec():
        if _prctl is not None:
            _prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
        if os.getppid() != parent_pid:
            os.kill(os.getpid(), sig)
    return preexec


def start(package, executable, ros_args=(), **popen):
    """Start an executable as its own process (and process group) with ROS arguments.

    The child gets SIGTERM when the calling thread dies (see the module's doc for the caveat).
    """
    command = [str(resolve(package, executable))]
    if ros_args:
        command += ["--ros-args", *ros_args]
    return subprocess.Popen(command, start_new_session=True,
                            preexec_fn=_die_with_parent(os.getpid()), **popen)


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


#: the signals that stop ``./edt run``: Ctrl-C, ``kill``, the terminal going away
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Stopped(Exception):
    """A stop signal arrived while :class:`StopSignals` was armed.

    Parameters
    ----------
    signum : int
        The signal's number (the exit status is ``128 + signum``, as a shell reports it).
    """

    def __init__(self, signum):
        super().__init__(f"stopped by {signal.Signals(signum).name}")
        self.signum = signum


class StopSignals:
    """Turn SIGINT, SIGTERM and SIGHUP into :class:`Stopped` at a point of the caller's choice.

    Inside ``with StopSignals() as stop:`` the first signal is remembered; it is raised as
    :class:`Stopped` at once while armed (:meth:`arm` ... :meth:`disarm`, e.g. around the wait
    for the sim), else at the next :meth:`arm`.  Further signals are ignored, so the cleanup
    that follows (:func:`stop` of each child) cannot be cut short.  The old handlers come back on
    exit.  Main thread only (Python runs signal handlers there).
    """

    def __init__(self, signals=STOP_SIGNALS):
        self.signals = tuple(signals)
        self.signum = None
        self._armed = False
        self._old = {}

    def __enter__(self):
        for sig in self.signals:
            self._old[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc):
        self._armed = False
        for sig, old in self._old.items():
            signal.signal(sig, old)
        return False

    def _handle(self, signum, _frame):
        if self.signum is not None:
            return
        self.signum = signum
        if self._armed:
            self._armed = False
            raise Stopped(signum)

    def arm(self):
        """From now on a signal raises :class:`Stopped`; raise it now if one came already."""
        if self.signum is not None:
            raise Stopped(self.signum)
        self._armed = True

    def disarm(self):
        """From now on a signal is only remembered."""
        self._armed = False
