"""A run kept as a series (no bag) gives the series and the metrics of its bag, bit for bit.

Oracle: the bag itself. The same deterministic run is made twice through the in-process closed
loop, once recorded to an MCAP bag and read back by ``load_run`` (the messages' CDR bytes), once
kept by :class:`SeriesRecorder` in memory and written to, then read from, a series file; every
array must be equal exactly (``numpy.array_equal``, not a tolerance), so must the orbit records
and every metric but the machine's (the real-time factor). A sweep with ``keep: series`` must give
the rows of the same sweep with bags.
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from edt_sim_ros.analysis.metrics import metrics
from edt_sim_ros.analysis.series import load_run
from edt_sim_ros.analysis.series_file import read_series, write_series
from edt_sim_ros.analysis.series_recorder import SeriesRecorder
from edt_sim_ros.closed_loop import run_in_process
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.scenarios import load
from edt_sim_ros.sweep import load_sweep, run_sweep

ARRAYS = ("t_s", "in_plane_rad", "out_of_plane_rad", "paper_rad", "current_a",
          "force_closed_eci_n", "switch_closed", "r_com_eci_m", "v_com_eci_mps", "nodes_eci_m",
          "torque_closed_eci_nm")
#: columns that measure the machine, not the run
TIMING = {"wall_time_s", "real_time_factor", "worker"}
#: a 4-element tether, captured, switched by a law that changes its mind: the switch, the
#: current and the Lorentz force all vary; 1.05 orbits so that an /edt/orbit record is made
SCENARIO = ("case1", ["tether.elements=4", "capture.node=main", "electro.update_period_s=1"])


def _runs(tmp_path, record_period_s=0.0):
    scenario = load(*SCENARIO)
    bag = tmp_path / "run.mcap"
    kwargs = dict(orbits=1.05, record_period_s=record_period_s)
    bag_summary = run_in_process(scenario, "energy_rate", bag=bag, **kwargs)
    recorder = SeriesRecorder()
    summary = run_in_process(load(*SCENARIO), "energy_rate", recorder=recorder, **kwargs)
    return load_run(bag), bag_summary, recorder, summary


@pytest.mark.parametrize("record_period_s", [0.0, 60.0])
def test_the_series_kept_in_memory_and_its_file_are_the_bag_s_bit_for_bit(tmp_path,
                                                                         record_period_s):
    from_bag, bag_summary, recorder, summary = _runs(tmp_path, record_period_s)
    assert bag_summary["switch_on_fraction"] == summary["switch_on_fraction"]
    kept = recorder.series(summary, "memory")
    from_file = read_series(write_series(kept, tmp_path / "run.npz"))
    assert from_bag.switch_closed.any() and not from_bag.switch_closed.all()  # it switches
    assert len(from_bag.orbit_records) == 1
    for series in (kept, from_file):
        for name in ARRAYS:
            a, b = getattr(series, name), getattr(from_bag, name)
            assert a.dtype == b.dtype and np.array_equal(a, b), name
        assert series.orbit_records == from_bag.orbit_records
        assert series.missed_commands == from_bag.missed_commands == 0
    assert from_file.real_time_factor == kept.real_time_factor == summary["real_time_factor"]
    expected = {k: v for k, v in metrics(from_bag).items() if k not in TIMING}
    assert {k: v for k, v in metrics(from_file).items() if k not in TIMING} == expected


def test_a_sweep_kept_as_series_gives_the_rows_of_the_sweep_with_bags(tmp_path):
    tree = {"name": "s", "scenario": SCENARIO[0], "duration_s": 300, "set": SCENARIO[1],
            "grid": {"model": ["ancf", "dumbbell"]}, "controllers": ["on_off", "energy_rate"]}
    (tmp_path / "bag.yaml").write_text(yaml.safe_dump(tree))
    (tmp_path / "series.yaml").write_text(yaml.safe_dump({**tree, "keep": "series"}))
    with_bags = run_sweep(load_sweep(tmp_path / "bag.yaml"), tmp_path / "b", workers=0)
    as_series = run_sweep(load_sweep(tmp_path / "series.yaml"), tmp_path / "s", workers=0)
    assert [r["status"] for r in as_series] == ["ok"] * 4
    assert not (tmp_path / "s" / "bags").exists()
    for bag_row, row in zip(with_bags, as_series):
        assert row["bag"] == bag_row["bag"].replace("bags/", "series/").replace(".mcap", ".npz")
        assert (tmp_path / "s" / row["bag"]).is_file()
        assert ({k: v for k, v in row.items() if k not in TIMING | {"bag"}}
                == {k: v for k, v in bag_row.items() if k not in TIMING | {"bag"}})


def test_keep_series_is_refused_for_a_graph_sweep_and_a_bad_keep_value(tmp_path):
    tree = {"name": "s", "scenario": "reference", "duration_s": 10, "controllers": ["passive"]}
    (tmp_path / "a.yaml").write_text(yaml.safe_dump({**tree, "keep": "series"}))
    with pytest.raises(InputError, match="keep: series runs in process only"):
        run_sweep(load_sweep(tmp_path / "a.yaml"), tmp_path / "a", workers=0, graph=True)
    (tmp_path / "b.yaml").write_text(yaml.safe_dump({**tree, "keep": "nothing"}))
    with pytest.raises(InputError, match=r"keep.*must be one of bag, series"):
        load_sweep(tmp_path / "b.yaml")


def test_a_file_that_is_not_a_series_is_one_clear_error(tmp_path):
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(InputError, match="not a series file .it lacks t_s"):
        read_series(tmp_path / "other.npz")
    with pytest.raises(InputError, match="not a readable series file"):
        read_series(Path(tmp_path / "missing.npz"))
