"""The API reference (docs/api) builds from the docstrings with warnings as errors, and
documents every public name of the package."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import ROOT

import prrr_pin


def test_the_api_reference_builds_and_covers_the_public_names(tmp_path) -> None:
    pytest.importorskip("sphinx", minversion="8.2",
                        reason="the docs build with Sphinx 8.2 or later, on Python 3.11 or later")
    build = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
         str(ROOT / "docs" / "api"), str(tmp_path)],
        capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    pages = "".join(p.read_text() for p in tmp_path.glob("*.html"))
    for name in prrr_pin.__all__[1:]:
        module = getattr(prrr_pin, name).__module__
        assert f'id="{module}.{name}"' in pages, name
