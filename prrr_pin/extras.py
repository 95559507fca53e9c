"""The optional parts of prrr_pin and the pip extra that installs each. The solver core (robot,
tasks, objective, limits, methods, step loop, energy account, result files) needs none of
them; a part whose package is missing says so in one line, naming its extra, before anything
runs."""

from __future__ import annotations

from collections.abc import Sequence
from importlib.util import find_spec

from .errors import PrrrPinError

#: extra -> the packages it installs that prrr_pin imports (pyproject.toml lists them)
EXTRAS = {
    "viz": ("matplotlib", "meshcat"),  # the figures; the browser replay
    "robots": ("example_robot_data",),  # the robots of example-robot-data
    "inspect": ("yourdfpy",),  # ``prrr-pin inspect``: a second reading of a URDF
    # ``prrr-pin sweep``: Dask, the table, the Pareto figure ([sweep] brings [viz])
    "sweep": ("distributed", "pandas", "pyarrow", "matplotlib"),
    "optimal": ("crocoddyl",),  # ``prrr-pin optimal``: the least-energy motion of a path
}


class MissingExtraError(PrrrPinError, ImportError):
    """An optional part asked for whose package is not installed."""


def require(extra: str, needs: Sequence[tuple[str, str, str]]) -> None:
    """Raise MissingExtraError if a package of ``needs`` cannot be imported: (what needs it, its
    module, one of ``extra``'s, how to do without it: a flag, or "" for no way)."""
    missing = [need for need in needs if find_spec(need[1]) is None]
    if not missing:
        return
    assert all(module in EXTRAS[extra] for _, module, _ in missing)
    parts = " and ".join(dict.fromkeys(what for what, _, _ in missing))
    modules = " and ".join(module for _, module, _ in missing)
    instead = " ".join(flag for _, _, flag in missing if flag)
    hint = f", or without: {instead}" if instead else ""
    raise MissingExtraError(
        f"{parts}: {modules} not installed (pip install 'prrr_pin[{extra}]'{hint})")
