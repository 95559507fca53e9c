"""An experiment file's settings (``--set``, a sweep's points): each dotted key set in a copy
of the parsed file, the file itself left as it was, and a point's config validated where its
settings are."""

from __future__ import annotations

import copy
import re

import pytest
from conftest import ROOT

from prrr_pin.config import ConfigError, config_of, read_yaml, with_settings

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


SETTINGS = [{"ik.wt": 5.0}, {"ik.K": [1.0, 2.0]}, {"robot.q0": None}, {"name": "swept"},
            {"robot.srdf": "none.srdf"}, {"limits": [{"type": "velocity"}]},
            {"limits.0.type": "velocity"}, {"trajectory.duration": 0.2},
            {"objective.0.wk": 2.0, "ik.wt": 3.0}, {"tasks": None}, {}]


@pytest.mark.parametrize("name", ["drift_corrected", "panda_box", "solo12_squat",
                                  "talos_sway", "case1_pseudoinverse"])
def test_a_points_config_takes_the_sections_no_setting_is_in_from_its_base(name) -> None:
    """A sweep's point validates only the sections its settings are in: the same config as
    validated whole (its values and the keys it was given), the other sections the file gives
    its base's own, and the same error where the settings make one."""
    path = ROOT / "configs" / f"{name}.yaml"
    data, _ = read_yaml(path)
    base = config_of(data, path)
    for settings in SETTINGS:
        try:
            whole = config_of(data, path, settings)
        except ConfigError as exc:
            with pytest.raises(ConfigError, match=f"^{re.escape(str(exc))}$"):
                config_of(data, path, settings, base=base)
            continue
        point = config_of(data, path, settings, base=base)
        assert point == whole and point.model_fields_set == whole.model_fields_set
        assert point.model_dump() == whole.model_dump()
        touched = {key.split(".")[0] for key in settings}
        for field in type(base).model_fields:
            if field in data and field not in touched:
                assert _items(getattr(point, field)) == _items(getattr(base, field)), field


def _items(section: object) -> list[int]:
    """The identities of a section, or of a list section's entries."""
    return [id(item) for item in section] if isinstance(section, list) else [id(section)]
