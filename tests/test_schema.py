"""The experiment files' JSON Schema (``prrr-pin schema``): every key described, and an
independent validator (jsonschema) accepts every shipped file and refuses what the config
refuses."""

from __future__ import annotations

import json
from typing import Any

import jsonschema
import pytest
import yaml
from conftest import ROOT

from prrr_pin.app.cli import main
from prrr_pin.config import ConfigError, experiment_model, parse_config, respelled
from prrr_pin.schema import json_schema

CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))


@pytest.fixture(scope="module")
def schema() -> dict[str, Any]:
    return json_schema(experiment_model())


def test_the_command_prints_the_schema(capsys, schema) -> None:
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out) == schema


def test_every_key_has_a_description(schema) -> None:
    models = {"ExperimentConfig": schema, **schema["$defs"]}
    undescribed = [f"{model}.{key}" for model, body in models.items()
                   for key, field in body.get("properties", {}).items()
                   if not field.get("description", "").strip()]
    assert undescribed == []
    assert sum(len(body.get("properties", {})) for body in models.values()) > 60


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_every_shipped_file_is_valid_against_it(config, schema) -> None:
    jsonschema.validate(yaml.safe_load(config.read_text()), schema)


@pytest.mark.parametrize("change", [
    {"ik": {"method": "qp", "K": "1"}},  # a string for a number
    {"ik": {"method": "qp", "KK": 1.0}},  # an unknown key
    {"ik": {"method": "drift_qp", "scaling": "exact"}},  # another method's key
    {"objective": [{"type": "kinetic", "wk": -1.0}]},  # out of range
    {"limits": [{"type": "jerk"}]},  # an unknown limit
    {"ik": {"method": "newton"}},  # an unknown method
    {"trajectory": {"type": "spiral"}},  # an unknown trajectory
    {"robot": {"urdf": "a.urdf", "frame": 3}},
])
def test_what_the_config_refuses_the_schema_refuses(change, schema) -> None:
    data = yaml.safe_load((ROOT / "configs" / "bounded_qp.yaml").read_text()) | change
    with pytest.raises(ConfigError):
        parse_config(data, "test")
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, schema)


#: case2_smooth.yaml and a torque-limited, postured run as a summary.json of the spelling before
#: the objective's terms and the limits had entries of their own held them (every key dumped)
EARLIER = {
    "case2_smooth": {"method": "prioritized", "K": 10.0, "wt": 300.0, "metric": "mass",
                     "wk": 1.0, "wp": 0.5, "posture": None, "qdot_min": None, "qdot_max": None,
                     "position_limits": True, "limit_gain": 0.5, "qddot_max": 5.0,
                     "torque_limits": False, "torque_limit_scale": 1.0, "scaling": "smooth",
                     "singular_tol": 1e-4, "backend": "auto"},
    "torque": {"method": "qp", "K": 0.0, "wt": 300.0, "metric": "identity", "wk": 2.0,
               "wp": 0.0, "posture": {"weight": 0.2, "gain": 2.0, "q_ref": None},
               "qdot_min": [-1.0] * 4, "qdot_max": [1.0] * 4, "position_limits": False,
               "limit_gain": 0.3, "qddot_max": None, "torque_limits": True,
               "torque_limit_scale": 0.5, "scaling": "exact", "singular_tol": 1e-4},
}
TODAY = {
    "case2_smooth": {
        "ik": {"method": "prioritized", "K": 10.0, "wt": 300.0},
        "objective": [{"type": "kinetic", "metric": "mass", "wk": 1.0},
                      {"type": "potential", "wp": 0.5}],
        "limits": [{"type": "velocity", "qdot_min": None, "qdot_max": None},
                   {"type": "position", "gain": 0.5},
                   {"type": "acceleration", "qddot_max": 5.0}]},
    "torque": {
        "ik": {"method": "qp", "K": 0.0, "wt": 300.0, "scaling": "exact"},
        "objective": [{"type": "kinetic", "metric": "identity", "wk": 2.0},
                      {"type": "posture", "weight": 0.2, "gain": 2.0, "q_ref": None}],
        "limits": [{"type": "velocity", "qdot_min": [-1.0] * 4, "qdot_max": [1.0] * 4},
                   {"type": "torque", "scale": 0.5}]},
}


@pytest.mark.parametrize("name", EARLIER)
def test_an_earlier_spelling_reads_as_todays_from_a_summary(name) -> None:
    """respelled (what read_run applies to a summary) gives the entries written out by hand,
    and a file of today's spelling is left as it is."""
    data = yaml.safe_load((ROOT / "configs" / "case2_smooth.yaml").read_text())
    data = {key: value for key, value in data.items() if key not in ("objective", "limits")}
    read = parse_config(respelled(data | {"ik": EARLIER[name]}), "summary").model_dump()
    assert {key: read[key] for key in TODAY[name]} == TODAY[name]
    shipped = parse_config(yaml.safe_load((ROOT / "configs" / "case2_smooth.yaml").read_text()),
                           "today")
    assert respelled(shipped.model_dump()) == shipped.model_dump()
    if name == "case2_smooth":
        assert read == shipped.model_dump()


def test_an_earlier_spelling_in_a_file_is_one_line_naming_todays() -> None:
    data = yaml.safe_load((ROOT / "configs" / "case2_smooth.yaml").read_text())
    data = {key: value for key, value in data.items() if key not in ("objective", "limits")}
    with pytest.raises(ConfigError) as caught:
        parse_config(data | {"ik": EARLIER["torque"]}, "old.yaml")
    assert str(caught.value) == (
        "old.yaml: ik.metric: the objective's terms have entries of their own now: write "
        "objective: [{type: kinetic, metric: identity, wk: 2.0}, {type: posture, weight: 0.2, "
        "gain: 2.0, q_ref: null}] (and delete ik.metric, ik.wk, ik.wp, ik.posture)")
