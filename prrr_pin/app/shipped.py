"""The experiment files and the PRRR arm's URDF that ship inside prrr_pin (package data read
through importlib.resources; in a checkout, the folders ``configs/`` and ``urdf/``). A shipped
file is named ``prrr:NAME`` wherever an experiment file is expected; ``prrr-pin examples``
lists them and ``prrr-pin init DIR`` copies them into a folder to edit."""

from __future__ import annotations

import shutil
from importlib.resources import files
from pathlib import Path

import yaml

from ..errors import ConfigError

PREFIX = "prrr:"  #: ``prrr:drift_corrected`` is the shipped ``drift_corrected.yaml``


def _folder(package: str) -> Path:
    # an installed wheel and an editable checkout both keep these files on disk
    return Path(str(files(package)))


def configs_folder() -> Path:
    """The folder of the shipped experiment files."""
    return _folder("prrr_pin.configs")


def prrr_urdf() -> Path:
    """The PRRR arm's URDF file (the configs name it as ``../urdf/prrr.urdf``)."""
    return _folder("prrr_pin.urdf") / "prrr.urdf"


def names() -> list[str]:
    """The shipped experiment files' names, sorted (``drift_corrected``, ...)."""
    return sorted(path.stem for path in configs_folder().glob("*.yaml"))


def title(name: str) -> str:
    """A shipped file's ``name``: what the experiment shows, in a line."""
    data = yaml.safe_load((configs_folder() / f"{name}.yaml").read_text(encoding="utf-8"))
    return str(data.get("name") or "")


def config_path(config: str | Path) -> Path:
    """The file an experiment argument names: ``prrr:NAME`` for a shipped file, else a path.
    Raises ConfigError for a name that is not shipped."""
    text = str(config)
    if not text.startswith(PREFIX):
        return Path(text).expanduser()
    name = text.removeprefix(PREFIX)
    if name not in names():
        raise ConfigError(f"{text}: no shipped experiment of that name "
                          f"(prrr-pin examples lists them: {', '.join(names())})")
    return configs_folder() / f"{name}.yaml"


def init(target: Path) -> list[Path]:
    """Copy the shipped experiment and sweep files into ``target/configs`` and the URDF into
    ``target/urdf``, so that their relative paths still hold; returns the files written.
    Refuses (ConfigError, nothing written) if any of them exists already."""
    folder = configs_folder()
    copies = [(path, target / "configs" / path.relative_to(folder))
              for path in sorted(folder.rglob("*.yaml"))]
    copies.append((prrr_urdf(), target / "urdf" / prrr_urdf().name))
    if target.exists() and not target.is_dir():
        raise ConfigError(f"{target}: is a file, not a folder")
    existing = next((dest for _, dest in copies if dest.exists()), None)
    if existing is not None:
        raise ConfigError(f"{existing}: exists already; init writes into a new or empty folder")
    written: list[Path] = []
    try:
        for source, dest in copies:
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, dest)
            written.append(dest)
    except OSError as exc:
        for dest in written:  # all or nothing
            dest.unlink(missing_ok=True)
        raise ConfigError(f"{exc.filename or target}: cannot write ({exc.strerror or exc})"
                          ) from None
    return written
