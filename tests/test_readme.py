"""The README's Python example runs as written (from the repository root)."""

from __future__ import annotations

import re

import pytest
from conftest import ROOT


def test_readme_example_runs(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    text = (ROOT / "README.md").read_text()
    example = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(ROOT)
    exec(compile(example, "README.md", "exec"), {})
    printed = capsys.readouterr().out.split("\n")
    assert [line.split()[:2] for line in printed if line] == [
        ["analytic", "SOLVED"], ["qp", "SOLVED"], ["drift_qp", "SOLVED"],
    ]
