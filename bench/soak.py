"""Soak benchmark (issue 10): twenty orbits of the closed loop through the graph, recording on.

The run is ``./edt run case1 --controller on_off --orbits 20 --bag <tmp>/soak.mcap --json`` (ANCF
N = 20, the electrodynamics every step, lockstep 1 s, recorded to MCAP) in a domain no test
uses.  Its stderr is a pseudo-terminal, so ``./edt run`` shows its progress line (sim time,
twice a second); the wall time at which each orbit ends is interpolated between two progress
lines, and the resident memory (``VmRSS`` of ``/proc/PID/status``) of the sim and of the
controller is read there.  Per orbit: the real-time factor (orbital period / its wall time) and
the memory of each process.  Targets: after the first orbit, memory grows by less than 10 %
(largest RSS of orbits 2..20 against orbit 1's) and each orbit's real-time factor stays within
10 % of the first orbit's.

Run from the repository root: ``python -m bench.soak`` (20 orbits take about 7 minutes here).
"""

import json
import os
import pty
import re
import subprocess
import tempfile
import threading
import time
from pathlib import Path

from bench.common import Target

EDT = Path(__file__).resolve().parent.parent / "edt"
SCENARIO = "case1"
CONTROLLER = "on_off"
ORBITS = 20
ROS_DOMAIN_ID = "179"  # a domain no test uses
LIMIT_MEMORY_GROWTH_PCT = 10.0
LIMIT_RTF_CHANGE_PCT = 10.0
_PROGRESS = re.compile(r"t =\s*([0-9.]+) / ([0-9.]+) s")
#: how the two nodes show in /proc/PID/cmdline
#: (a registered law runs in the generic controller executable under ./edt run)
_NODES = {"sim": "lib/edt_sim_ros/sim", "controller": "lib/edt_controller_ros/controller"}


def _rss_kib(pid):
    """Resident memory of ``pid``, KiB (None once it is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def _node_pids(parent):
    """{"sim": pid, "controller": pid} among the children of ``parent``."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            command = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except (OSError, ValueError, IndexError):
            continue
        for name, mark in _NODES.items():
            if ppid == parent and mark in command:
                found[name] = int(entry.name)
    return found


class _Progress(threading.Thread):
    """Reads the progress lines from the pseudo-terminal: [(wall s, sim s), ...], end time."""

    def __init__(self, master_fd):
        super().__init__(daemon=True)
        self.fd, self.samples, self.end_s = master_fd, [], None
        self.text = ""

    def run(self):
        buffer = ""
        while True:
            try:
                chunk = os.read(self.fd, 4096).decode(errors="replace")
            except OSError:
                return
            if not chunk:
                return
            now = time.monotonic()
            buffer += chunk
            *done, buffer = re.split(r"[\r\n]", buffer)
            for line in done:
                match = _PROGRESS.search(line)
                if match:
                    self.samples.append((now, float(match.group(1))))
                    self.end_s = float(match.group(2))
                elif line.strip():
                    self.text += line + "\n"


def _soak(scratch):
    """Run the soak; per orbit (wall s at its end, {node: RSS KiB}), and the summary."""
    master, slave = pty.openpty()
    env = dict(os.environ, ROS_DOMAIN_ID=ROS_DOMAIN_ID)
    run = subprocess.Popen(
        [str(EDT), "run", SCENARIO, "--controller", CONTROLLER, "--orbits", str(ORBITS),
         "--bag", str(Path(scratch) / "soak.mcap"), "--json"],
        env=env, stdout=subprocess.PIPE, stderr=slave, text=True)
    os.close(slave)
    progress = _Progress(master)
    progress.start()
    orbits = []  # (wall s at the orbit's end, {node: RSS KiB})
    pids, latest = {}, {}
    try:
        while run.poll() is None:
            time.sleep(0.2)
            if len(pids) < len(_NODES):
                pids = _node_pids(run.pid)
            rss = {name: _rss_kib(pid) for name, pid in pids.items()}
            if len(rss) == len(_NODES) and None not in rss.values():
                latest = rss  # the last orbit ends with the run: its memory is the last seen
            if progress.end_s is None or len(progress.samples) < 2:
                continue
            period_s = progress.end_s / ORBITS
            (w0, t0), (w1, t1) = progress.samples[-2:]
            boundary_s = (len(orbits) + 1) * period_s
            if t1 >= boundary_s and t1 > t0:  # interpolate the wall time of the orbit's end
                wall = w0 + (boundary_s - t0) * (w1 - w0) / (t1 - t0)
                orbits.append((wall, latest))
        stdout, _ = run.communicate()
    finally:
        if run.poll() is None:
            run.terminate()
            run.wait()
        os.close(master)
    if run.returncode != 0:
        raise RuntimeError(f"./edt run exited with status {run.returncode}:\n{progress.text}")
    summary = json.loads(stdout.strip().splitlines()[-1])
    start_wall = progress.samples[0][0] - progress.samples[0][1] / summary["real_time_factor"]
    if len(orbits) < ORBITS:  # the last orbit ended with the run
        orbits.append((start_wall + summary["wall_time_s"], latest))
    return start_wall, orbits[:ORBITS], summary


def run():
    """Print the per-orbit table and return the soak targets."""
    with tempfile.TemporaryDirectory(prefix="edt-soak-") as scratch:
        start_wall, orbits, summary = _soak(scratch)
    period_s = summary["orbital_period_s"]
    walls = [start_wall] + [wall for wall, _ in orbits]
    rtf = [period_s / (b - a) for a, b in zip(walls, walls[1:])]
    print(f"{ORBITS} orbits of {SCENARIO} (ANCF N=20, ED every step), {CONTROLLER} in its own "
          f"process, lockstep 1 s, recorded to MCAP; memory = VmRSS when the orbit ends.")
    print()
    print("| orbit | real-time factor | sim RSS, MiB | controller RSS, MiB |")
    print("|---:|---:|---:|---:|")
    for k, (factor, (_, rss)) in enumerate(zip(rtf, orbits), start=1):
        print(f"| {k} | {factor:.0f} | {rss.get('sim', 0) / 1024:.1f} | "
              f"{rss.get('controller', 0) / 1024:.1f} |")
    print()
    print(f"commands {summary['commands']}, missed {summary['missed_commands']}, late "
          f"{summary['late_commands']}, whole run's real-time factor "
          f"{summary['real_time_factor']:.0f}")
    growth = max(100.0 * (rss[name] / orbits[0][1][name] - 1.0)
                 for _, rss in orbits[1:] for name in _NODES)
    change = max(100.0 * abs(factor / rtf[0] - 1.0) for factor in rtf[1:])
    return [
        Target(f"soak: memory growth after the first orbit ({ORBITS} orbits, sim and controller)",
               growth, "%", LIMIT_MEMORY_GROWTH_PCT),
        Target("soak: largest change of an orbit's real-time factor from the first orbit's",
               change, "%", LIMIT_RTF_CHANGE_PCT),
    ]


if __name__ == "__main__":
    for target in run():
        print(target.line())
