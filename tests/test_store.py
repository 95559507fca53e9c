"""Where a sweep keeps its files: a local folder (each file written whole) or an fsspec URL,
read back the same way; a URL fsspec cannot open is one line."""

from __future__ import annotations

import pytest

from prrr_pin.app.results import ResultsError
from prrr_pin.app.store import Store, is_url


@pytest.mark.parametrize("where", ["folder", "memory"])
def test_a_file_written_reads_back_and_is_listed(tmp_path, where) -> None:
    store = Store(tmp_path / "out" if where == "folder" else f"memory://{tmp_path.name}/out")
    assert store.names() == [] and store.read("rows/a.json") is None
    store.put("rows/a.json", b"[1]")
    store.write("runs/p/summary.json", lambda f: f.write(b"{}"))
    assert store.read("rows/a.json") == b"[1]"
    assert store.names() == ["rows", "runs"] and store.names("runs") == ["p"]
    assert store.names("runs/p") == ["summary.json"]
    if where == "folder":  # written whole: no temporary file left beside it
        assert sorted(p.name for p in (tmp_path / "out" / "rows").iterdir()) == ["a.json"]


def test_an_unknown_protocol_is_one_line() -> None:
    assert is_url("s3://bucket/sweep") and not is_url("/tmp/sweep")
    with pytest.raises(ResultsError, match=r"--out nosuch://x: cannot open this URL"):
        Store("nosuch://x")
