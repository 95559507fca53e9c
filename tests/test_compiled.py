"""The compiled core against the Python path, its oracle: every shipped config the core can
run gives the same statuses and iteration counts and q to 1e-9 at every step; what it cannot
run falls to the Python path, or is refused in one line when asked for by name."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from prrr_pin import compiled
from prrr_pin.cli import main
from prrr_pin.config import ConfigError, load_config
from prrr_pin.experiment import build

CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))
needs_core = pytest.mark.skipif(compiled.core() is None, reason="the compiled core is not built")


def on(config, backend: str):
    return build(load_config(config, {"ik.backend": backend})[0])


@needs_core
@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_the_compiled_run_is_the_python_run(config) -> None:
    exp = on(config, "auto")
    if exp.backend != "compiled":
        pytest.skip(f"the core cannot run it: {compiled.unsupported(exp)}")
    fast, slow = exp.simulate(), on(config, "python").simulate()
    assert (fast.status == slow.status).all() and (fast.iterations == slow.iterations).all()
    assert np.abs(fast.q - slow.q).max() < 1e-9
    for name in ("qdot", "qdot_min", "qdot_max", "task_error", "x", "x_des"):
        assert np.abs(getattr(fast, name) - getattr(slow, name)).max() < 1e-8, name


@needs_core
def test_the_shipped_paper_runs_are_compiled() -> None:
    backends = {p.stem: on(p, "auto").backend for p in CONFIGS}
    assert backends["drift_corrected"] == backends["line_point_to_point"] == "compiled"
    assert backends["bounded_qp"] == "python"  # qp is not in the core yet


def test_asking_for_the_core_where_it_cannot_run_is_one_line(capsys) -> None:
    with pytest.raises(ConfigError, match=r"ik\.backend: compiled, but the compiled core runs"):
        on(ROOT / "configs" / "bounded_qp.yaml", "compiled")
    assert main(["validate", "prrr:bounded_qp", "--set", "ik.backend=compiled"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_without_the_core_auto_is_the_python_path(monkeypatch) -> None:
    monkeypatch.setattr(compiled, "built_for", lambda: None)
    compiled.missing.cache_clear()
    try:
        exp = on(ROOT / "configs" / "drift_corrected.yaml", "auto")
        assert exp.backend == "python" and exp.backend_note == "the compiled core is not built"
    finally:
        compiled.missing.cache_clear()


def test_a_core_built_for_another_pin_is_not_loaded(monkeypatch, capsys) -> None:
    monkeypatch.setattr(compiled, "built_for", lambda: {"pin": "0.0.1", "proxsuite": "0.8.0"})
    compiled.missing.cache_clear()
    try:
        exp = on(ROOT / "configs" / "drift_corrected.yaml", "auto")
        assert exp.backend == "python" and compiled.core() is None
        assert exp.backend_note.startswith("the compiled core was built against pin 0.0.1")
        assert main(["validate", "prrr:drift_corrected"]) == 0
        assert capsys.readouterr().out.rstrip().endswith(
            "; python: the compiled core was built against pin 0.0.1, and pin "
            f"{compiled.version('pin')} is installed)")
    finally:
        compiled.missing.cache_clear()
