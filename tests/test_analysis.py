"""Bag analysis: metrics against closed-form answers of synthetic bags, plots, bad files.

Oracles: bags written here hold a libration A0 exp(-t/tau) sin(w t), a circular centre-of-mass
orbit r = R(t) (cos n t, sin n t, 0) of known period with a radius shrinking at a known rate, and a
known switch, current and force pattern. The per-orbit extremes and the settle time come from the
critical points of that libration in closed form (tan(w t) = w tau), not from sampling it; the
means, fractions and altitude change are written out by hand; the libration energy H and the
osculating semi-major axis per orbit are the closed forms averaged by quadrature. A short in-process run of the core is
compared with the simulator's own exact integrals of current and force.
"""

import json
import math
import subprocess
from dataclasses import replace

import matplotlib.image
import numpy as np
import pytest
from scipy import integrate

from conftest import EDT
from edt_msgs_py import convert
from edt_msgs_py.topics import (COM, CURRENT, LIBRATION, LORENTZ_FORCE, SIM_PUBLISHES,
                                SWITCH_STATE, TETHER_NODES)
from edt_sim_ros.analysis import (METRIC_KEYS, RunSeries, load_run, metrics, plot_current,
                                  plot_libration, plot_shape, plot_sweep_bars)
from edt_sim_ros.bag import BagWriter
from edt_sim_ros.cli.main import main as edt_main
from edt_sim_ros.core.errors import InputError
from edt_sim_ros.core.simulation import Simulation
from edt_sim_ros.loop.sample import sample_of
from edt_sim_ros.nodes.messages import state_messages
from edt_sim_ros.scenarios import load

# The synthetic run: 3.5 orbits sampled each second from t0, a damped pitch oscillation (a fast
# orbit and libration keep the bag small; nothing in the analysis assumes the real ones).
T0_S = 100.0  # first stamp, s (not zero: times are measured from the record's start)
ORBIT_S = 498.7  # orbital period, s (not a whole number of samples)
N_RAD_S = 2.0 * math.pi / ORBIT_S
PHASE_RAD = 0.3  # angle of r_com at t0 (orbits start at the record's start, not at angle 0)
R0_M = 6.8e6
SINK_MPS = 0.01  # the orbit radius shrinks at this rate, m/s
STEPS = 1744  # K - 1 steps of 1 s: 3.497 orbits, a multiple of 4 (the switch pattern)
A0_DEG, TAU_S, W_RAD_S = 5.0, 400.0, 2.0 * math.pi / 100.0
OFFSET_DEG = 0.65  # a static pitch tilt the oscillation is centred on
I0_A, F_BIG_N, F_SMALL_N = 0.8, 3.0, 0.5
L_M = 10_000.0
SERIES_ARRAYS = ("t_s", "in_plane_rad", "out_of_plane_rad", "paper_rad", "current_a",
                 "force_closed_eci_n", "switch_closed", "r_com_eci_m", "v_com_eci_mps")


def pitch_deg(tr):
    """The oscillation about the tilt at time tr since the start, deg."""
    return A0_DEG * np.exp(-tr / TAU_S) * np.sin(W_RAD_S * tr)


def critical_times(a, b):
    """Times in [a, b] where the damped sine has zero slope: tan(w t) = w tau."""
    phase = math.atan(W_RAD_S * TAU_S)
    j = np.arange(math.floor((W_RAD_S * a - phase) / math.pi),
                  math.ceil((W_RAD_S * b - phase) / math.pi) + 1)
    t = (phase + j * math.pi) / W_RAD_S
    return t[(t >= a) & (t <= b)]


def extremes(f, a, b):
    """(min, max) of f over [a, b] from its critical points and the ends."""
    values = f(np.concatenate(([a, b], critical_times(a, b))))
    return values.min(), values.max()


def switch_on(k):
    """Closed over step k (the step ending at state k) when k = 1 mod 4."""
    return k % 4 == 1


def state(k):
    """The SI values of state k of the synthetic run."""
    tr = float(k)
    t = T0_S + tr
    angle = PHASE_RAD + N_RAD_S * tr
    radius = R0_M - SINK_MPS * tr
    radial = np.array([math.cos(angle), math.sin(angle), 0.0])
    along = np.array([-math.sin(angle), math.cos(angle), 0.0])
    r = radius * radial
    v = -SINK_MPS * radial + radius * N_RAD_S * along
    pitch = math.radians(OFFSET_DEG + pitch_deg(tr))
    closed = switch_on(k)
    force = (F_BIG_N if k % 4 == 0 else F_SMALL_N) * -along
    down = -radial
    nodes = r + np.outer(np.linspace(-0.2, 0.8, 5), L_M * (math.cos(pitch) * down
                                                         + math.sin(pitch) * along))
    return {"t": t, "libration": (pitch, 0.0, abs(pitch)), "r": r, "v": v, "force": force,
            "current": I0_A if closed else 0.0, "switch": closed, "nodes": nodes}


def write_bag(path, states, log_time_ns=None, skip=(), unstamped_first=False):
    """A bag of contract messages in the sim's order (a state's stamped messages, then its
    unstamped ones; ``unstamped_first``: the order of the sim before 2026-12-18); ``skip``:
    (k, topic name) pairs left out."""
    with BagWriter(path) as bag:
        for topic in SIM_PUBLISHES:
            bag.add_topic(topic.name, topic.type_string, [topic.qos])
        for k, s in enumerate(states):
            stamp = convert.stamp_from_seconds(s["t"])
            messages = [
                (TETHER_NODES, convert.pose_array(s["nodes"], stamp)),
                (COM, convert.odometry(s["r"], s["v"], stamp)),
                (LORENTZ_FORCE, convert.vector3_stamped(s["force"], stamp)),
                (LIBRATION, convert.libration(*s["libration"], stamp)),
                (CURRENT, convert.float64(s["current"])),
                (SWITCH_STATE, convert.boolean(s["switch"])),
            ]
            if unstamped_first:
                messages = messages[4:] + messages[:4]
            for j, (topic, message) in enumerate(messages):
                if (k, topic.name) in skip:
                    continue
                log_ns = (convert.seconds_to_ns(s["t"]) if log_time_ns is None
                          else log_time_ns(k, j))
                bag.write(topic.name, message, log_time_ns=log_ns)
    return path


@pytest.fixture(scope="module")
def synthetic_bag(tmp_path_factory):
    return write_bag(tmp_path_factory.mktemp("bags") / "damped.mcap",
                     [state(k) for k in range(STEPS + 1)])


@pytest.fixture(scope="module")
def synthetic(synthetic_bag):
    series = load_run(synthetic_bag)
    return series, metrics(series)


@pytest.fixture(scope="module")
def short_bag(tmp_path_factory):
    """The first 120 s of the synthetic run (for the command line and the bad-file cases)."""
    return write_bag(tmp_path_factory.mktemp("bags") / "short.mcap",
                     [state(k) for k in range(121)])


def test_orbit_period_count_and_partial_orbit_from_com(synthetic):
    _, result = synthetic
    assert result["orbital_period_s"] == pytest.approx(ORBIT_S, rel=1e-9)
    assert result["orbits"] == 3
    assert result["partial_orbit_fraction"] == pytest.approx(STEPS / ORBIT_S - 3, rel=1e-9)
    assert result["sim_time_s"] == pytest.approx(STEPS)


def test_libration_amplitude_and_oscillation_per_orbit(synthetic):
    _, result = synthetic
    paper = lambda tr: np.abs(OFFSET_DEG + pitch_deg(tr))  # noqa: E731
    pitch = lambda tr: OFFSET_DEG + pitch_deg(tr)  # noqa: E731
    amplitude, oscillation = [], []
    for m in range(3):
        a, b = m * ORBIT_S, (m + 1) * ORBIT_S
        # |offset + sine| peaks where the sine does (offset > 0 and the peaks exceed it)
        amplitude.append(max(extremes(pitch, a, b)[1], -extremes(pitch, a, b)[0]))
        low, high = extremes(pitch, a, b)
        oscillation.append((high - low) / 2)
        assert paper(a) < amplitude[-1]  # the window's largest angle is an interior peak
    # 1 s samples of a 100 s oscillation miss a peak by at most 1 - cos(pi/100) ~ 4.9e-4
    assert result["libration_amplitude_deg_per_orbit"] == pytest.approx(amplitude, rel=1e-3)
    assert result["libration_oscillation_deg_per_orbit"] == pytest.approx(oscillation, rel=1e-3)
    assert result["libration_amplitude_max_deg"] == pytest.approx(
        max(extremes(pitch, 0.0, STEPS)[1], -extremes(pitch, 0.0, STEPS)[0]), rel=1e-3)


def test_settle_time_is_the_last_peak_above_one_degree(synthetic):
    _, result = synthetic
    critical = critical_times(0.0, STEPS)
    swing = pitch_deg(critical)
    # |tilt + swing| peaks where the swing's extreme lies on the tilt's side of zero
    peaks = critical[np.sign(swing) == np.sign(OFFSET_DEG + swing)]
    values = np.abs(OFFSET_DEG + pitch_deg(peaks))
    above = peaks[values >= 1.0]
    assert np.all(np.abs(values - 1.0) > 0.03)  # no peak near the threshold: sampling cannot flip
    assert result["settle_time_s"] == pytest.approx(above[-1], abs=1.0)  # one sample


def test_means_fraction_and_altitude(synthetic):
    _, result = synthetic
    # steps k = 1, 5, 9, ... are closed: a quarter of the 1744 one-second steps
    assert result["switch_on_fraction"] == pytest.approx(0.25, rel=1e-12)
    # the current flows on the closed steps only
    assert result["current_mean_a"] == pytest.approx(I0_A / 4, rel=1e-12)
    # a closed step k = 1 mod 4 starts from state k - 1 = 0 mod 4, whose closed force is F_BIG
    assert result["force_mean_n"] == pytest.approx(F_BIG_N / 4, rel=1e-12)
    assert result["altitude_change_m"] == pytest.approx(-SINK_MPS * STEPS, rel=1e-6)
    assert result["real_time_factor"] is None and result["missed_commands"] is None
    assert list(result) == list(METRIC_KEYS)


def test_libration_energy_angle_and_semi_major_axis_per_orbit(synthetic):
    """Oracles: closed forms of the synthetic run, averaged over each orbit by quadrature.

    H of a pure pitch theta(t) (phi = 0) with the analytic rate, n = N_RAD_S (r x v is r^2 n
    exactly: the sink is radial); a = 1 / (2/r - v^2/mu) with r = R0 - c t, v^2 = c^2 + r^2 n^2.
    """
    mu = N_RAD_S ** 2 * R0_M ** 3  # the synthetic orbit's own mu (the metric's default is G M)
    series = synthetic[0]
    result = metrics(series, mu_m3_s2=mu)

    def theta(tr):
        return math.radians(OFFSET_DEG + pitch_deg(tr))

    def theta_dot(tr):
        envelope = math.radians(A0_DEG) * math.exp(-tr / TAU_S)
        return envelope * (W_RAD_S * math.cos(W_RAD_S * tr) - math.sin(W_RAD_S * tr) / TAU_S)

    def energy(tr):
        return 0.5 * theta_dot(tr) ** 2 + 1.5 * N_RAD_S ** 2 * math.sin(theta(tr)) ** 2

    def sma(tr):
        r = R0_M - SINK_MPS * tr
        return 1.0 / (2.0 / r - (SINK_MPS ** 2 + (r * N_RAD_S) ** 2) / mu)

    def orbit_mean(f, m):
        a, b = m * ORBIT_S, (m + 1) * ORBIT_S
        return integrate.quad(f, a, b, limit=400)[0] / (b - a)

    expected_h = [orbit_mean(energy, m) for m in range(3)]
    # central differences of a 100 s oscillation at 1 s: (w dt)^2 / 6 ~ 7e-4 in the rate
    assert result["libration_energy_per_orbit"] == pytest.approx(expected_h, rel=3e-3)
    assert result["angle_from_vertical_max_deg_per_orbit"] == result[
        "libration_amplitude_deg_per_orbit"]
    change = orbit_mean(sma, 2) - orbit_mean(sma, 0)
    # v = r n at a fixed n is faster than circular below R0: da/dr = 4 to first order
    assert change == pytest.approx(-4 * SINK_MPS * 2 * ORBIT_S, rel=1e-3)
    # a sample mean over a window whose ends fall between samples is off its integral mean by
    # at most da/dt dt / 2 = 4 c (1 s) / 2 = 0.02 m, per window
    assert result["semi_major_axis_change_m"] == pytest.approx(change, abs=0.04)
    assert result["deorbit_rate_m_per_orbit"] == pytest.approx(-change / 2, abs=0.02)


def test_the_semi_major_axis_needs_two_orbits(synthetic):
    series = synthetic[0]
    short = metrics(replace(series, **{f: getattr(series, f)[:700] for f in SERIES_ARRAYS}))
    assert short["orbits"] == 1
    assert short["semi_major_axis_change_m"] is None and short["deorbit_rate_m_per_orbit"] is None


def test_time_means_weight_unequal_steps():
    """Steps of 1, 2, 3 s; closed over steps 1 and 3 (the steps ending at states 1 and 3)."""
    t = np.array([0.0, 1.0, 3.0, 6.0])
    angle = t * 1e-3
    r = 7e6 * np.column_stack((np.cos(angle), np.sin(angle), np.zeros(4)))
    v = 7e3 * np.column_stack((-np.sin(angle), np.cos(angle), np.zeros(4)))
    zero = np.zeros(4)
    series = RunSeries(
        source="hand", t_s=t, in_plane_rad=zero, out_of_plane_rad=zero, paper_rad=zero,
        current_a=np.array([0.0, 4.0, 0.0, 6.0]),
        force_closed_eci_n=np.array([[2.0, 0, 0], [0, 5.0, 0], [0, 0, 7.0], [11.0, 0, 0]]),
        switch_closed=np.array([False, True, False, True]), r_com_eci_m=r, v_com_eci_mps=v)
    result = metrics(series)
    assert result["switch_on_fraction"] == pytest.approx((1 + 3) / 6)
    assert result["force_mean_n"] == pytest.approx((2 * 1 + 7 * 3) / 6)  # |F| at each step's start
    assert result["current_mean_a"] == pytest.approx((4 * 1 + 6 * 3) / 6)
    assert result["settle_time_s"] == 0.0 and result["orbits"] == 0


def _series_of(angle_deg):
    t = np.arange(angle_deg.size, dtype=float)
    r = 7e6 * np.column_stack((np.cos(t * 1e-3), np.sin(t * 1e-3), np.zeros(t.size)))
    v = 7e3 * np.column_stack((-np.sin(t * 1e-3), np.cos(t * 1e-3), np.zeros(t.size)))
    rad = np.radians(angle_deg)
    return RunSeries(source="hand", t_s=t, in_plane_rad=rad, out_of_plane_rad=0 * rad,
                     paper_rad=rad, current_a=0 * t, force_closed_eci_n=0 * r,
                     switch_closed=t < 0, r_com_eci_m=r, v_com_eci_mps=v)


def test_settle_time_at_the_end_of_the_record():
    t = np.arange(1000.0)
    # an undamped 2 deg oscillation never settles (no maximum below 1 deg follows the last one)
    assert metrics(_series_of(2.0 * np.abs(np.sin(t / 50))))["settle_time_s"] is None
    # a record that ends while the angle rises above 1 deg has not settled
    rising = np.where(t < 900, 0.5 * np.abs(np.sin(t / 50)), 0.5 + (t - 900) / 20)
    assert metrics(_series_of(rising))["settle_time_s"] is None
    # a peak of 3 deg at t = 300 s, then peaks of 0.5 deg: settled at that peak
    bump = 0.5 * np.abs(np.sin(t / 50)) + 2.5 * np.exp(-((t - 300) / 10) ** 2)
    assert metrics(_series_of(bump))["settle_time_s"] == pytest.approx(300.0, abs=1.0)


def test_unstamped_topics_join_their_state_whatever_the_log_times(tmp_path):
    """Wall-clock log times unrelated to the stamps, and a state with a topic lost."""
    states = [state(k) for k in range(40)]
    wall_ns = lambda k, j: 1_700_000_000_000_000_000 + k * 7_000_000 + j * 1_000  # noqa: E731
    path = write_bag(tmp_path / "wall.mcap", states, wall_ns, skip={(5, COM.name)})
    series = load_run(path)
    kept = [s for k, s in enumerate(states) if k != 5]
    assert series.t_s == pytest.approx([s["t"] for s in kept])
    assert series.current_a.tolist() == [s["current"] for s in kept]
    assert series.switch_closed.tolist() == [s["switch"] for s in kept]
    assert series.nodes_eci_m.shape == (39, 5, 3)
    assert load_run(path, with_nodes=False).nodes_eci_m is None


@pytest.mark.parametrize("unstamped_first", [False, True])
def test_in_the_sims_own_bag_unstamped_topics_join_the_state_of_their_log_time(tmp_path,
                                                                               unstamped_first):
    """Log time = sim time: the state is the log time's, in the sim's order of now and of
    before 2026-12-18 (its unstamped values first)."""
    states = [state(k) for k in range(40)]
    path = write_bag(tmp_path / "sim.mcap", states, skip={(7, LIBRATION.name)},
                     unstamped_first=unstamped_first)
    series = load_run(path)
    kept = [s for k, s in enumerate(states) if k != 7]
    assert series.t_s == pytest.approx([s["t"] for s in kept])
    assert series.current_a.tolist() == [s["current"] for s in kept]
    assert series.switch_closed.tolist() == [s["switch"] for s in kept]


def _png_ok(path):
    assert path.exists() and path.stat().st_size > 0
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100


def test_plots_are_written(tmp_path, synthetic):
    series, result = synthetic
    _png_ok(plot_libration([series, series], tmp_path / "lib.png", ["a", "b"]))
    _png_ok(plot_libration([series], tmp_path / "pitch.png", component="in_plane"))
    _png_ok(plot_current([series], tmp_path / "current.png"))
    _png_ok(plot_shape(series, tmp_path / "shape.png", snapshots=4))
    rows = [{"label": "5 km", **result}, {"label": "10 km", **result},
            {"label": "failed", "error": "boom"}]
    _png_ok(plot_sweep_bars(rows, "current_mean_a", tmp_path / "bars.png"))
    _png_ok(plot_sweep_bars(rows, "libration_amplitude_deg_per_orbit", tmp_path / "orbits.png"))
    with pytest.raises(InputError, match="no_such_metric"):
        plot_sweep_bars(rows, "no_such_metric", tmp_path / "none.png")


def test_cli_json_and_plots(tmp_path, short_bag, capsys):
    expected = metrics(load_run(short_bag))  # the command prints what the API computes
    plots = tmp_path / "plots"
    assert edt_main(["analyze", str(short_bag), str(short_bag), "--json",
                     "--plots", str(plots)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2  # JSON Lines: one object per bag given
    for line in lines:
        row = json.loads(line)
        assert row.pop("bag") == str(short_bag)
        assert row == expected
    assert expected["sim_time_s"] == 120.0 and expected["orbits"] == 0
    for name in ("libration.png", "current.png", "shape_short.png", "shape_short_2.png"):
        _png_ok(plots / name)
    assert edt_main(["analyze", str(short_bag)]) == 0
    text = capsys.readouterr().out
    assert text.startswith(f"bag: {short_bag}") and "settle_time_s" in text


def _bad_files(tmp_path, short_bag):
    data = short_bag.read_bytes()
    (tmp_path / "text.mcap").write_text("not a bag\n")
    (tmp_path / "truncated.mcap").write_bytes(data[: len(data) // 2])
    with BagWriter(tmp_path / "partial.mcap") as bag:
        bag.add_topic(CURRENT.name, CURRENT.type_string, [CURRENT.qos])
        bag.write(CURRENT.name, convert.float64(1.0), log_time_ns=1)
    return {"missing.mcap": "cannot open", "text.mcap": "not a complete MCAP",
            "truncated.mcap": "not a complete MCAP",
            "partial.mcap": f"{LIBRATION.name}, {COM.name}, {LORENTZ_FORCE.name}, "
                            f"{SWITCH_STATE.name}"}


def test_bad_files_exit_2_with_one_line(tmp_path, short_bag, capsys):
    for name, message in _bad_files(tmp_path, short_bag).items():
        assert edt_main(["analyze", str(tmp_path / name)]) == 2, name
        captured = capsys.readouterr()
        assert captured.out == ""
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("edt analyze: error: "), captured.err
        assert message in lines[0], lines[0]


def test_front_door_exit_2_without_traceback(tmp_path, short_bag):
    _bad_files(tmp_path, short_bag)
    result = subprocess.run([EDT, "analyze", str(tmp_path / "truncated.mcap")],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_bag_of_a_real_run_is_analysable(tmp_path):
    """60 s of the dumbbell with the circuit closed, recorded as the sim node records it."""
    sim = Simulation(load("reference", ["model=dumbbell", "electro.switch=true"]))
    path = tmp_path / "real.mcap"
    with BagWriter(path) as bag:
        for topic in SIM_PUBLISHES:
            bag.add_topic(topic.name, topic.type_string, [topic.qos])

        def record(switch):
            for topic, message in state_messages(sample_of(sim, switch)):
                bag.write(topic.name, message, log_time_ns=convert.seconds_to_ns(sim.time_s))

        record(False)
        r_first = np.linalg.norm(sim.center_of_mass()[0])
        for _ in range(60):
            sim.switch_closed = True
            sim.advance(1.0)
            record(True)
        bag.add_metadata("summary", {"real_time_factor": json.dumps(123.5),
                                     "missed_commands": json.dumps(2), "model": '"dumbbell"'})
    result = metrics(load_run(path))
    integrals = sim.electro_integrals()
    assert result["sim_time_s"] == pytest.approx(60.0)
    assert result["switch_on_fraction"] == 1.0
    # the simulator integrates current and |applied force| exactly; sample-and-hold is close
    assert result["current_mean_a"] == pytest.approx(integrals["current_as"] / 60.0, rel=1e-3)
    assert result["force_mean_n"] == pytest.approx(integrals["force_ns"] / 60.0, rel=1e-3)
    assert result["altitude_change_m"] == pytest.approx(
        np.linalg.norm(sim.center_of_mass()[0]) - r_first, abs=1e-6)
    assert result["orbital_period_s"] == pytest.approx(sim.orbital_period_s, rel=1e-3)
    assert result["orbits"] == 0 and result["libration_amplitude_deg_per_orbit"] == []
    assert result["real_time_factor"] == 123.5 and result["missed_commands"] == 2
