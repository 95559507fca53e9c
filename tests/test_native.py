"""The compiled core is loaded only beside the pin and proxsuite it was built against."""

from __future__ import annotations

from importlib.metadata import version

from prrr_pin import native


def test_a_core_built_for_other_releases_is_refused_in_one_line() -> None:
    """Its libraries carry no version in their names: beside other releases it would load and
    misbehave, so prrr_pin says what to reinstall instead."""
    assert native.mismatch(native.built_for()) is None
    assert native.mismatch(None) == "prrr_pin's compiled core is not built"
    assert native.mismatch({"pin": "0.0.1", "proxsuite": "0.8.0"}) == (
        f"prrr_pin's compiled core was built against pin 0.0.1, and pin {version('pin')} is "
        "installed")
