"""The paper's studies reproduced through the sweep machinery, and the claims report.

``./edt reproduce [--section 4.1|4.2|4.3|all]`` (``make reproduce``) runs the sweeps of
:mod:`~edt_sim_ros.reproduce.studies` (on a local Dask cluster, or an existing one), judges the
paper's claims from their rows and bags (:mod:`~edt_sim_ros.reproduce.claims`) and writes
``reproduction/REPORT.md`` with its figures and tables (:mod:`~edt_sim_ros.reproduce.report`).
"""

from edt_sim_ros.reproduce.claims import Claim, Verdict, judge
from edt_sim_ros.reproduce.report import reproduce
from edt_sim_ros.reproduce.studies import SECTIONS, sweeps

__all__ = ["Claim", "SECTIONS", "Verdict", "judge", "reproduce", "sweeps"]
