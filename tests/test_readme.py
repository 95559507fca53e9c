"""The README's Python examples run as written (from the repository root)."""

from __future__ import annotations

import re

import pytest
from conftest import ROOT


def test_readme_examples_run(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    text = (ROOT / "README.md").read_text()
    one_step, whole_run = re.findall(r"```python\n(.*?)```", text, re.S)
    monkeypatch.chdir(ROOT)
    exec(compile(one_step, "README.md", "exec"), {})
    printed = capsys.readouterr().out.split("\n")
    assert [line.split()[:2] for line in printed if line] == [
        ["analytic", "SOLVED"], ["qp", "SOLVED"], ["drift_qp", "SOLVED"],
    ]
    exec(compile(whole_run, "README.md", "exec"), {})
    # the figure the README's energy table gives for case 2
    assert capsys.readouterr().out.startswith("kinetic integral 13.1 J s, peak torque ")
