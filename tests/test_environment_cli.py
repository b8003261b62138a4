"""``./edt environment``: the point query of B, N_e and the neutral density (issue 18).

Oracles, each called directly at the same geodetic point: ppigrf 2.1.0's ``igrf`` (geodetic
input, its own IGRF13.shc and IGRF14.shc files: they equal the IGRF-13 table to 2015, so the
IGRF-13 check is at a 2012 date, tests/test_igrf.py), PyIRI 0.1.7's ``IRI_density_1day`` and
pymsis 0.13.0's ``calculate`` (NRLMSIS 2.1).
"""

import json
import subprocess
from datetime import datetime, timezone

import numpy as np
import ppigrf
import PyIRI
import PyIRI.main_library as pyiri
import pymsis
import pytest
from ppigrf.ppigrf import shc_fn_igrf13, shc_fn_igrf14

from conftest import EDT
from edt_sim_ros.cli.environment import point_environment
from edt_sim_ros.core.errors import InputError

UTC = timezone.utc
POINT = dict(lat_deg=51.6, lon_deg=-71.25, altitude_km=450.0)
SOLAR = dict(f107_sfu=120.0, f107a_sfu=110.0, ap=12.0)


def _ppigrf_ned(epoch, coeff_fn):
    east, north, up = ppigrf.igrf(POINT["lon_deg"], POINT["lat_deg"], POINT["altitude_km"],
                                  epoch.replace(tzinfo=None), coeff_fn=coeff_fn)
    return np.array([north.item(), east.item(), -up.item()])


@pytest.mark.slow  # a PyIRI call per date: 5-15 s
@pytest.mark.parametrize("when", [datetime(2012, 3, 4, 5, 0, tzinfo=UTC),
                                  datetime(2024, 9, 1, 18, 30, tzinfo=UTC)])
def test_point_query_matches_ppigrf_pyiri_and_pymsis(when):
    result = point_environment(when, **POINT, **SOLAR)
    assert np.abs(np.array(result["b_igrf14_ned_nt"]) - _ppigrf_ned(when, shc_fn_igrf14)).max() < 1.0
    if when.year < 2015:
        assert np.abs(np.array(result["b_igrf13_ned_nt"])
                      - _ppigrf_ned(when, shc_fn_igrf13)).max() < 1.0
    *_, edp = pyiri.IRI_density_1day(when.year, when.month, when.day,
                                     np.array([when.hour + when.minute / 60]),
                                     np.array([POINT["lon_deg"]]), np.array([POINT["lat_deg"]]),
                                     np.array([POINT["altitude_km"]]), SOLAR["f107_sfu"],
                                     PyIRI.coeff_dir, 0)
    assert result["electron_density_iri_m3"] == pytest.approx(edp.item(), rel=0.02)
    msis = pymsis.calculate(np.datetime64(when.replace(tzinfo=None)), POINT["lon_deg"],
                            POINT["lat_deg"], POINT["altitude_km"], f107s=SOLAR["f107_sfu"],
                            f107as=SOLAR["f107a_sfu"], aps=[[SOLAR["ap"]] * 7], version=2.1)
    assert result["neutral_density_msis_kg_m3"] == pytest.approx(np.ravel(msis)[0], rel=1e-12)
    assert result["electron_density_constant_m3"] == 1e11


@pytest.mark.slow  # ./edt environment: a PyIRI call
def test_json_has_the_documented_keys():
    done = subprocess.run([EDT, "environment", "--date", "2024-09-01", "--lat-deg", "10",
                           "--lon-deg", "20", "--altitude-km", "400", "--json"],
                          capture_output=True, text=True, timeout=300, check=True)
    assert set(json.loads(done.stdout)) == {
        "b_igrf13_ned_nt", "b_igrf14_ned_nt", "electron_density_constant_m3",
        "electron_density_iri_m3", "neutral_density_msis_kg_m3"}


@pytest.mark.parametrize("arguments, words", [
    (["--date", "2031-01-01"], "outside IGRF-14"),
    (["--date", "1899-06-01"], "outside IGRF-14"),
    (["--date", "2024-02-30"], "is not a date-time"),
    (["--date", "2024-01-01", "--f107-sfu", "20"], "--f107-sfu: 20 sfu is outside"),
    (["--date", "2024-01-01", "--ap", "401"], "--ap: 401  is outside"),
    (["--date", "2024-01-01", "--altitude-km", "5"], "--altitude-km: 5 km is outside"),
])
def test_bad_input_is_one_line_and_exit_2(arguments, words):
    base = {"--lat-deg": "10", "--lon-deg": "20", "--altitude-km": "400"}
    given = dict(zip(arguments[::2], arguments[1::2]))
    argv = [EDT, "environment"] + [x for k, v in {**base, **given}.items() for x in (k, v)]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0, done.stderr
    assert words in done.stderr


@pytest.mark.slow  # two PyIRI calls, one through ./edt environment
def test_a_date_inside_igrf14_only_gives_igrf14_and_no_igrf13():
    """2027 (the deorbit study's epoch): IGRF-13's span ended in 2025, IGRF-14's holds it."""
    when = datetime(2027, 1, 1, tzinfo=UTC)
    result = point_environment(when, **POINT, **SOLAR)
    assert result["b_igrf13_ned_nt"] is None
    assert np.abs(np.array(result["b_igrf14_ned_nt"]) - _ppigrf_ned(when, shc_fn_igrf14)).max() < 1.0
    done = subprocess.run([EDT, "environment", "--date", "2027-01-01", "--lat-deg", "10",
                           "--lon-deg", "20", "--altitude-km", "400"],
                          capture_output=True, text=True, timeout=300, check=True)
    assert "IGRF-13            (the date is outside its span)" in done.stdout
