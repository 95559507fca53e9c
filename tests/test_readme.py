"""The README's Python examples run as written, from any folder."""

from __future__ import annotations

import re

import pytest
from conftest import ROOT


def test_readme_examples_run(monkeypatch: pytest.MonkeyPatch, capsys, tmp_path) -> None:
    text = (ROOT / "README.md").read_text()
    one_step, whole_run = re.findall(r"```python\n(.*?)```", text, re.S)
    monkeypatch.chdir(tmp_path)  # the shipped files, not the checkout's
    exec(compile(one_step, "README.md", "exec"), {})
    printed = [line.split() for line in capsys.readouterr().out.split("\n") if line]
    # the paper's command at t = 0 is more than the URDF's speed limits allow: qp scales it
    assert [line[:2] for line in printed] == [
        ["Analytic", "SOLVED"], ["BoundedQP", "SCALED"], ["DriftQP", "SOLVED"],
    ]
    assert 0.5 < float(printed[1][3]) < 1.0 and printed[0][3] == printed[2][3] == "1.000"
    exec(compile(whole_run, "README.md", "exec"), {})
    # the figure the README's energy table gives for case 2
    assert capsys.readouterr().out.startswith("kinetic integral 13.1 J s, peak torque ")
