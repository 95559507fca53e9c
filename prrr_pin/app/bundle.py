"""The files an experiment reads, carried by content to Dask workers that share no disk with
the client: the files its resolved config names (a URDF, an SRDF, a limit's mesh files) and
the meshes a URDF names by a relative or ``package://`` path. A worker writes a bundle once,
under a folder of its own that mirrors the client's paths, so that a URDF's mesh names resolve
there as they did on the client. (A mesh named by an absolute path is read where it lies: the
workers must see it.)"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from ..config import ExperimentConfig

#: a URDF's file names (its meshes)
FILENAME = re.compile(r'filename\s*=\s*"([^"]+)"')
PACKAGE = "package://"


def paths_in(config: ExperimentConfig) -> list[Path]:
    """Every file a resolved config names, in order, each once (its paths are absolute)."""
    found: list[Path] = []
    _mapped(config, lambda path: found.append(path) or path, {})
    return list(dict.fromkeys(found))


def moved(config: ExperimentConfig, move: Callable[[Path], Path],
          known: Mapping[int, BaseModel] | None = None) -> ExperimentConfig:
    """``config`` with each file it names at ``move(path)``; what names no file is shared with
    ``config``, and nothing is validated again (a path stays a path). ``known``: models
    moved before, by identity (:func:`sections_moved`), taken as they were moved."""
    return _mapped(config, move, known or {})


def sections_moved(config: ExperimentConfig, moved: ExperimentConfig) -> dict[int, BaseModel]:
    """The ``known`` of :func:`moved` for configs that share sections with ``config`` (a
    sweep's points with their base): each section of it, and each entry of a list section,
    by identity -> the same in ``moved``, its moved form."""
    known = {}
    for name in type(config).model_fields:
        pairs = zip(*(_entries(getattr(c, name)) for c in (config, moved)), strict=True)
        known |= {id(old): new for old, new in pairs if isinstance(old, BaseModel)}
    return known


def _entries(section: Any) -> list[Any]:
    return list(section) if isinstance(section, list) else [section]


def _mapped(value: Any, move: Callable[[Path], Any], known: Mapping[int, BaseModel]) -> Any:
    """``value`` with each path in it (through models, mappings and sequences) replaced by
    ``move(path)``: a new container only where one of its items changed."""
    if isinstance(value, Path):
        return move(value)
    if isinstance(value, BaseModel):
        if id(value) in known:
            return known[id(value)]
        changed = {}
        for name in type(value).model_fields:
            old = getattr(value, name)
            new = _mapped(old, move, known)
            if new is not old:
                changed[name] = new
        return value.model_copy(update=changed) if changed else value
    if isinstance(value, dict):
        items = {key: _mapped(item, move, known) for key, item in value.items()}
        same = all(items[key] is item for key, item in value.items())
        return value if same else items
    if isinstance(value, list | tuple):
        listed = [_mapped(item, move, known) for item in value]
        same = all(new is old for new, old in zip(listed, value, strict=True))
        return value if same else type(value)(listed)
    return value


def meshes_of(urdf: Path) -> list[Path]:
    """The files a URDF names by a relative path (from its folder) or a ``package://`` one
    (found from its folder up, as the robot's geometry is read), those that exist."""
    found = []
    for name in FILENAME.findall(urdf.read_text(encoding="utf-8", errors="replace")):
        if name.startswith(PACKAGE):
            rest = name[len(PACKAGE):]
            found += [d / rest for d in urdf.resolve().parents if (d / rest).is_file()][:1]
        elif not Path(name.removeprefix("file://")).is_absolute():
            found.append((urdf.parent / name).resolve())
    return [path for path in found if path.is_file()]


def files_read(config: ExperimentConfig) -> list[Path]:
    """The files a run of ``config`` reads from the client's disk."""
    named = [path for path in paths_in(config) if path.is_file()]
    meshes = [mesh for path in named if path.suffix.lower() == ".urdf" for mesh in meshes_of(path)]
    return list(dict.fromkeys([*named, *meshes]))


@dataclass(frozen=True)
class Bundle:
    """Files by content: the client's absolute path of each -> its bytes."""

    files: dict[str, bytes] = field(default_factory=dict)

    @classmethod
    def of(cls, paths: Iterable[Path]) -> Bundle:
        return cls({str(path): path.read_bytes() for path in dict.fromkeys(paths)})

    @cached_property
    def digest(self) -> str:
        """What the bundle holds, names and contents, in 16 hex digits (hashed once: a worker
        keeps one bundle for every batch)."""
        h = hashlib.sha1()
        for name in sorted(self.files):
            h.update(name.encode() + b"\0" + hashlib.sha1(self.files[name]).digest())
        return h.hexdigest()[:16]

    def unpacked(self, under: Path | None = None) -> Path:
        """The folder that mirrors the client's paths, under ``under`` (default: the system's
        temporary folder), one per digest: written whole in a folder of this process's own,
        then renamed into place, so that workers on one machine never read each other's
        half-written files (the first rename wins; the others' copies go)."""
        root = (under or Path(tempfile.gettempdir())) / "prrr_pin-files" / self.digest
        if root.is_dir():
            return root
        own = root.with_name(f".{self.digest}.{os.getpid()}")
        shutil.rmtree(own, ignore_errors=True)
        for name, data in self.files.items():
            target = mirrored(own, Path(name))
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
        own.mkdir(parents=True, exist_ok=True)  # an empty bundle is a folder too
        try:
            own.rename(root)
        except OSError:  # another process's is in place
            shutil.rmtree(own, ignore_errors=True)
        return root

    def placed(self, config: ExperimentConfig, root: Path,
               known: Mapping[int, BaseModel] | None = None) -> ExperimentConfig:
        """``config`` reading its files from the bundle unpacked at ``root`` (a file the
        bundle does not hold is read where it is); ``known``: sections placed before
        (:func:`sections_moved`)."""
        return moved(config, lambda path: mirrored(root, path) if str(path) in self.files
                     else path, known)


def mirrored(root: Path, path: Path) -> Path:
    """Where the client's ``path`` lies under ``root``."""
    return root / path.relative_to(path.anchor)
