"""Progress on a terminal, silence when piped (issue 11: simulate, run, sweep, reproduce, play).

Oracles: a pseudo-terminal (``pty``) as stderr of the real ``./edt simulate`` process, against a
pipe; and the line's own rules on an in-memory terminal.
"""

import io
import os
import pty
import subprocess

import pytest

from conftest import EDT
from edt_sim_ros.progress import StatusLine, sim_time_text

MECHANICS = ["--set", "electro.enabled=false", "--set", "tether.elements=4"]


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_status_line_redraws_in_place_throttled_and_ends_with_one_newline():
    terminal = Terminal()
    line = StatusLine(terminal, min_interval_s=3600.0)
    line.show("a")
    line.show("b")  # too soon: not drawn
    line.show("c", force=True)
    line.show("c", force=True)  # unchanged: not drawn
    line.close()
    line.close()
    assert terminal.getvalue() == "\ra \rc \n"


def test_status_line_is_silent_on_a_pipe_and_a_closed_line_adds_nothing():
    pipe = io.StringIO()
    line = StatusLine(pipe, min_interval_s=0.0)
    line.show("a")
    line.close()
    assert pipe.getvalue() == ""
    terminal = Terminal()
    StatusLine(terminal).close()  # nothing shown: no newline either
    assert terminal.getvalue() == ""


def test_sim_time_text_gives_the_real_time_factor():
    assert sim_time_text(500.0, 1000.0, 2.0) == "t =     500.0 / 1000.0 s   real-time factor     250"


def stderr_of(args, on_terminal):
    """The stderr of ``args`` run on a pseudo-terminal, or on a pipe."""
    env = dict(os.environ, ROS_DOMAIN_ID="232")  # ./edt run's graph
    if not on_terminal:
        result = subprocess.run(args, capture_output=True, text=True, timeout=300, env=env)
        assert result.returncode == 0, result.stderr
        return result.stderr
    leader, follower = pty.openpty()
    try:
        process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=follower, env=env)
        os.close(follower)
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:  # the follower side closed: the process is done with stderr
                break
            if not chunk:
                break
            chunks.append(chunk)
        process.stdout.read()
        assert process.wait(timeout=300) == 0
    finally:
        os.close(leader)
    return b"".join(chunks).decode()


@pytest.mark.slow
def test_simulate_shows_progress_on_a_terminal_and_nothing_when_piped():
    args = [EDT, "simulate", "reference", *MECHANICS, "--duration-s", "20000", "--json"]
    shown = stderr_of(args, on_terminal=True)
    assert "real-time factor" in shown and "/ 20000.0 s" in shown and shown.endswith("\n")
    assert stderr_of(args, on_terminal=False) == ""


@pytest.mark.graph
def test_run_shows_the_sims_progress_on_a_terminal_only():
    """./edt run passes the terminal on to the sim node (its ``progress`` parameter)."""
    args = [EDT, "run", "reference", *MECHANICS, "--controller", "passive", "--duration-s", "30",
            "--json"]
    progress_line = "\rt = "  # the line redrawn in place (the sim's closing log is not it)
    assert progress_line in stderr_of(args, on_terminal=True)
    assert progress_line not in stderr_of(args, on_terminal=False)
