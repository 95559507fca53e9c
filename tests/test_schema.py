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

from prrr_pin.cli import main
from prrr_pin.config import ConfigError, ExperimentConfig, parse_config
from prrr_pin.schema import json_schema

CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))


@pytest.fixture(scope="module")
def schema() -> dict[str, Any]:
    return json_schema(ExperimentConfig)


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
    {"ik": {"method": "qp", "wk": "1"}},  # a string for a number
    {"ik": {"method": "qp", "wkk": 1.0}},  # an unknown key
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
