"""An experiment file's settings (``--set``, a sweep's points): each dotted key set in a copy
of the parsed file, the file itself left as it was."""

from __future__ import annotations

import copy

import pytest

from prrr_pin.config import ConfigError, with_settings

DATA = {"ik": {"wt": 300.0, "K": [1.0, 2.0]},
        "limits": [{"type": "velocity", "qdot_max": [1.0, 1.0]}, {"type": "position"}],
        "trajectory": {"center": [0.5, 0.5]}}


def test_settings_are_set_in_a_copy_and_the_file_is_kept() -> None:
    data = copy.deepcopy(DATA)
    settings = {"ik.wt": 30.0, "ik.K.1": 5.0, "limits.0.qdot_max.0": 2.0,
                "limits.1.gain": 0.25, "robot.q0": [0.0, 0.1], "robot.srdf": "arm.srdf"}
    out = with_settings(data, settings)
    assert data == DATA  # nothing of the file changed, however deep the key
    assert out == {"ik": {"wt": 30.0, "K": [1.0, 5.0]},
                   "limits": [{"type": "velocity", "qdot_max": [2.0, 1.0]},
                              {"type": "position", "gain": 0.25}],
                   "trajectory": {"center": [0.5, 0.5]},
                   "robot": {"q0": [0.0, 0.1], "srdf": "arm.srdf"}}
    # a setting's own value is copied before a later key goes into it
    given = {"a": 1}
    out = with_settings(data, {"robot": given, "robot.b": 2})
    assert given == {"a": 1} and out["robot"] == {"a": 1, "b": 2}


@pytest.mark.parametrize(("key", "message"), [
    ("ik.wt.x", "--set ik.wt.x: ik.wt is 300.0, not a mapping"),
    ("limits.2.gain", "--set limits.2.gain: limits is a list of 2, not a mapping"),
])
def test_a_key_through_a_value_is_refused(key, message) -> None:
    data = copy.deepcopy(DATA)
    with pytest.raises(ConfigError, match=f"^{message}$"):
        with_settings(data, {key: 1.0})
    assert data == DATA
