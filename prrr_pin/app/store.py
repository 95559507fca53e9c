"""Where a sweep keeps what it keeps: a local folder, or a storage URL that fsspec opens
(``s3://bucket/sweep``, ``gcs://...``, ``file:///...``; the protocol's own package, such as
s3fs, installed). Files are named by their path under it, ``/``-separated."""

from __future__ import annotations

import io
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

from .results import ResultsError, write_whole


def is_url(where: str) -> bool:
    """A storage URL (``PROTOCOL://...``), not a local path."""
    return "://" in where


class Store:
    """A sweep's folder: :meth:`write` a file whole, :meth:`read` it back (None where there
    is none), list the names under a folder."""

    def __init__(self, where: str | Path):
        self.where = str(where)
        self.root: Path | None = None if is_url(self.where) else Path(where).expanduser()
        self._fs: Any = None
        if self.root is None:
            import fsspec

            try:
                self._fs, self._path = fsspec.core.url_to_fs(self.where)
            except (ImportError, ValueError) as exc:  # an unknown protocol, its package absent
                raise ResultsError(f"--out {self.where}: cannot open this URL ({exc})") from None
            self._path = self._path.rstrip("/")

    def __str__(self) -> str:
        return self.where

    def _at(self, name: str) -> str:
        return f"{self._path}/{name}"

    def write(self, name: str, write: Callable[[BinaryIO], object]) -> None:
        """The file ``name`` written through ``write(f)``: whole or not at all on a local
        folder (:func:`~prrr_pin.app.results.write_whole`), in one upload at a URL. Raises
        ResultsError."""
        if self.root is not None:
            target = self.root / name
            try:
                target.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise ResultsError(f"{target.parent}: cannot write ({exc.strerror or exc})"
                                   ) from None
            write_whole(target, write)
            return
        buffer = io.BytesIO()
        write(buffer)
        try:
            self._fs.pipe_file(self._at(name), buffer.getvalue())
        except OSError as exc:
            raise ResultsError(f"{self.where}/{name}: cannot write ({exc})") from None

    def put(self, name: str, data: bytes) -> None:
        self.write(name, lambda f: f.write(data))

    def read(self, name: str) -> bytes | None:
        """The file ``name``, None where it is not there or cannot be read."""
        try:
            if self.root is not None:
                return (self.root / name).read_bytes()
            return self._fs.cat_file(self._at(name))
        except (OSError, ValueError):
            return None

    def names(self, folder: str = "") -> list[str]:
        """The names of the entries in ``folder`` (none where it does not exist)."""
        try:
            if self.root is not None:
                return sorted(p.name for p in (self.root / folder).iterdir())
            listed = self._fs.ls(self._at(folder) if folder else self._path, detail=False)
        except (OSError, ValueError):
            return []
        return sorted(str(entry).rstrip("/").rsplit("/", 1)[-1] for entry in listed)
