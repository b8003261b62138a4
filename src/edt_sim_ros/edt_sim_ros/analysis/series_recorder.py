"""A run's :class:`~edt_sim_ros.analysis.series.RunSeries` kept in memory while it runs: no bag.

:class:`SeriesRecorder` is a :class:`~edt_sim_ros.loop.protocol.Recorder` of the closed loop
that keeps, of every state the loop records, the values a bag's contract topics would carry:
the same :class:`~edt_sim_ros.loop.sample.Sample` fields the message encoder
(:mod:`edt_sim_ros.nodes.messages`) writes, which :func:`~edt_sim_ros.analysis.series.load_run`
reads back bit for bit (float64 throughout; ``/edt/switch_state`` is ``switch_fraction > 0``).
So :meth:`SeriesRecorder.series` is the :class:`RunSeries` that ``load_run`` gives of the bag
the same run would have written (tests/test_series_recorder.py), without encoding, writing or
decoding a message: a sweep run that needs only its metrics and figures skips the bag.
"""

import numpy as np

from edt_msgs_py.values import ns_to_seconds
from edt_sim_ros.analysis.series import RunSeries, summary_values


class SeriesRecorder:
    """Keeps the states, orbit records and error of one run (commands are not kept: a
    :class:`RunSeries` has none)."""

    def __init__(self):
        self._states = {}  # stamp ns -> Sample (a stamp recorded twice keeps the later, as a bag)
        self._orbits = []
        self.error_text = None  #: the error that stopped the run, if any

    def state(self, sample, with_marker):
        """Keep one state (its arrays are read-only: kept, not copied)."""
        self._states[sample.stamp_ns] = sample

    def orbit(self, record, stamp_ns):
        """Keep an orbit's record."""
        self._orbits.append(record)

    def command(self, item, stamp_ns):
        """A command received: not part of a :class:`RunSeries`."""

    def error(self, text, stamp_ns):
        """Keep the error that stopped the run."""
        self.error_text = text

    def __len__(self):
        return len(self._states)

    def series(self, summary, source=""):
        """The :class:`RunSeries` of the states kept, with ``real_time_factor`` and
        ``missed_commands`` from the run's ``summary`` (:meth:`ClosedLoop.run`'s dict).

        Parameters
        ----------
        summary : dict
        source : str
            Where the run came from (the series' ``source``).

        Raises
        ------
        ValueError
            Fewer than two states were kept (:func:`~edt_sim_ros.analysis.series.load_run`
            refuses such a bag too), or the node count changed.
        """
        stamps = sorted(self._states)
        if len(stamps) < 2:
            raise ValueError(f"{len(stamps)} state(s) recorded; a series needs at least 2")
        samples = [self._states[s] for s in stamps]

        def stacked(field, dtype=np.float64):
            return np.array([getattr(s, field) for s in samples], dtype=dtype)

        if len({s.r_nodes_eci_m.shape for s in samples}) != 1:
            raise ValueError("the tether's node count changed during the run; one tether per "
                             "series")
        real_time_factor, missed_commands = summary_values(summary)
        return RunSeries(
            source=str(source), t_s=np.array([ns_to_seconds(s) for s in stamps]),
            in_plane_rad=stacked("libration_in_plane_rad"),
            out_of_plane_rad=stacked("libration_out_of_plane_rad"),
            paper_rad=stacked("libration_rad"), current_a=stacked("current_a"),
            force_closed_eci_n=stacked("f_lorentz_closed_eci_n"),
            switch_closed=np.array([s.switch_fraction > 0.0 for s in samples], dtype=bool),
            r_com_eci_m=stacked("r_com_eci_m"), v_com_eci_mps=stacked("v_com_eci_mps"),
            nodes_eci_m=stacked("r_nodes_eci_m"),
            torque_closed_eci_nm=stacked("tau_lorentz_closed_eci_nm"),
            real_time_factor=real_time_factor, missed_commands=missed_commands,
            orbit_records=tuple(self._orbits))
