"""Progress of long work on a terminal: one line redrawn in place, nothing when piped.

:class:`StatusLine` is the line (``simulate``, ``run``, ``play``, ``sweep``, ``reproduce`` use it);
:func:`sim_time_text` the text of a run's progress (simulated time and real-time factor).
Nothing is written unless the stream is a terminal, so logs and pipes stay clean.
"""

import sys
import time


class StatusLine:
    """One line on ``stream`` (default stderr), redrawn at most every ``min_interval_s``.

    Parameters
    ----------
    stream : file, optional
        Where the line goes; nothing is written unless ``stream.isatty()`` (or ``enabled``).
    min_interval_s : float
        Least wall-clock time between two redraws, s (0: every change).
    enabled : bool, optional
        Force the line on or off (default: whether ``stream`` is a terminal).
    """

    def __init__(self, stream=None, min_interval_s=0.5, enabled=None):
        self._stream = stream if stream is not None else sys.stderr
        self.enabled = self._stream.isatty() if enabled is None else bool(enabled)
        self._min_interval_s = min_interval_s
        self._last_text = ""
        self._last_s = -float("inf")
        self._shown = False

    def show(self, text, force=False):
        """Redraw the line with ``text`` (unless too soon after the last redraw, or unchanged)."""
        now = time.monotonic()
        if not self.enabled or text == self._last_text or \
                (not force and now - self._last_s < self._min_interval_s):
            return
        self._stream.write(f"\r{text} ")
        self._stream.flush()
        self._last_text, self._last_s, self._shown = text, now, True

    def close(self):
        """End the line (a newline if anything was shown)."""
        if self._shown:
            self._stream.write("\n")
            self._stream.flush()
            self._shown = False


def sim_time_text(sim_time_s, end_s, wall_s):
    """``t = SIM / END s   real-time factor RTF`` of a run ``wall_s`` wall seconds in."""
    rtf = sim_time_s / max(wall_s, 1e-9)
    return f"t = {sim_time_s:9.1f} / {end_s:.1f} s   real-time factor {rtf:7.0f}"
