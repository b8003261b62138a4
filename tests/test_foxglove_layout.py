"""The shipped viewer configurations name only the graph contract (issue 11).

Oracle: the contract (``edt_msgs_py.topics`` and ``frames``) and the generated message classes
(``get_fields_and_field_types``): every topic a panel names is a contract topic, every message
path a plot or a raw-message panel reads walks existing fields of that topic's message, and
the frames are the contract's.  Checked for foxglove/edt.json and rviz/edt.rviz.
"""

import json
import re
from pathlib import Path

import pytest
import yaml

from edt_msgs_py import frames
from edt_msgs_py.topics import (DIAGNOSTICS, LIBRATION, LORENTZ_FORCE, ORBIT, SCENARIO,
                                SWITCH_STATE, CURRENT, TETHER_MARKER, topic_by_name)
from edt_sim_ros.core.orbit_record import ORBIT_FIELDS

REPO = Path(__file__).resolve().parent.parent
FOXGLOVE = REPO / "foxglove" / "edt.json"
RVIZ = REPO / "rviz" / "edt.rviz"
CONTRACT_FRAMES = {frames.ECI_FRAME, frames.COM_FRAME, frames.LVLH_FRAME}


def strings(value):
    """Every string of a parsed JSON / YAML document, dictionary keys included."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from strings(key)
            yield from strings(item)
    elif isinstance(value, list):
        for item in value:
            yield from strings(item)
    elif isinstance(value, str):
        yield value


def topic_paths(document):
    """(topic, field path) of every string that starts with '/' (a topic, maybe with fields)."""
    for text in strings(document):
        if text.startswith("/"):
            topic, _, path = text.partition(".")
            yield topic, path


def check_path(topic_name, path):
    """The topic is the contract's and ``path`` (dotted, a field may be indexed: ``data[7]``)
    walks fields of its message; an index must name a sequence field."""
    topic = topic_by_name(topic_name)  # KeyError names the known topics
    value = topic.msg_type()
    for part in filter(None, path.split(".")):
        name, index = re.fullmatch(r"(\w+)(\[\d+\])?", part).groups()
        fields = value.get_fields_and_field_types()
        assert name in fields, f"{topic_name}.{path}: {type(value).__name__} has no field " \
                               f"{name!r} (it has {', '.join(fields)})"
        assert index is None or fields[name].startswith("sequence<"), \
            f"{topic_name}.{path}: {name!r} is a {fields[name]}, not a sequence to index"
        value = getattr(value, name)


def test_every_foxglove_topic_and_message_path_is_the_contracts():
    layout = json.loads(FOXGLOVE.read_text())
    named = list(topic_paths(layout))
    for topic, path in named:
        check_path(topic, path)
    topics = {topic for topic, _ in named}
    # what the issue asks the layout to show: the tether in 3D, libration, current, force,
    # switch; and the diagnostics and the scenario
    assert topics >= {TETHER_MARKER.name, LIBRATION.name, CURRENT.name, LORENTZ_FORCE.name,
                      SWITCH_STATE.name, DIAGNOSTICS.name, SCENARIO.name, ORBIT.name}
    assert layout["configById"]["3D!tether"]["followTf"] in CONTRACT_FRAMES
    assert set(placed(layout["layout"])) == set(layout["configById"])  # each panel placed once


def test_each_per_orbit_plot_reads_the_field_its_label_names():
    """A per-orbit record is a bare array (``data``) whose order is ORBIT_FIELDS: the layout
    labels every ``/edt/orbit.data[i]`` line with the field it means, which must be field i."""
    layout = json.loads(FOXGLOVE.read_text())
    lines = [line for panel in layout["configById"].values() for line in panel.get("paths", ())
             if line["value"].startswith(ORBIT.name + ".")]
    assert lines, "no panel plots the per-orbit records"
    for line in lines:
        index = int(re.fullmatch(re.escape(ORBIT.name) + r"\.data\[(\d+)\]", line["value"])[1])
        assert line["label"] == ORBIT_FIELDS[index], line


def placed(node):
    """The panel ids of a Foxglove layout tree ({first, second, direction} or a panel id)."""
    if isinstance(node, str):
        yield node
    else:
        yield from placed(node["first"])
        yield from placed(node["second"])


def test_every_rviz_topic_and_the_fixed_frame_are_the_contracts():
    config = yaml.safe_load(RVIZ.read_text())
    named = list(topic_paths(config))
    assert named, "the RViz config names no topic"
    for topic, path in named:
        check_path(topic, path)
    assert {topic for topic, _ in named} == {TETHER_MARKER.name}
    assert config["Visualization Manager"]["Global Options"]["Fixed Frame"] == frames.COM_FRAME


@pytest.mark.parametrize("path, words", [
    ("/edt/libration.vector.w", "has no field 'w'"),
    ("/edt/nope.data", "not a topic of the contract"),
    ("/edt/libration.header[0]", "not a sequence to index"),
])
def test_the_check_catches_a_wrong_path(path, words):
    topic, _, fields = path.partition(".")
    with pytest.raises((AssertionError, KeyError), match=words):
        check_path(topic, fields)
