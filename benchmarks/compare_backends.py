"""The compiled core against the Python path on the shipped configs it runs: the largest
difference in q, whether statuses and iteration counts agree, and the step loop's cost per
step on each (the best of three runs, wall time of ``Experiment.simulate``). From the
checkout's root: ``python benchmarks/compare_backends.py``."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from prrr_pin.config import load_config
from prrr_pin.experiment import build
from prrr_pin.recording import Recording


def timed(path: Path, backend: str, runs: int = 3) -> tuple[Recording, float]:
    """The step loop's recording and its cost [us] per step, the best of ``runs``, each on a
    freshly built experiment (a method keeps its warm start from one run to the next)."""
    best = float("inf")
    for _ in range(runs):
        exp = build(load_config(path, {"ik.backend": backend})[0])
        start = time.perf_counter()
        rec = exp.simulate()
        best = min(best, time.perf_counter() - start)
    return rec, best / rec.n_steps * 1e6


def main() -> None:
    print("| config | steps | max abs q difference | statuses | iterations | Python [us/step] |"
          " compiled [us/step] |")
    print("|---|---|---|---|---|---|---|")
    for path in sorted(Path("configs").glob("*.yaml")):
        if build(load_config(path, {"ik.backend": "auto"})[0]).backend != "compiled":
            continue
        slow, slow_us = timed(path, "python")
        fast, fast_us = timed(path, "compiled")
        statuses, iterations = (
            "equal" if (getattr(fast, name) == getattr(slow, name)).all() else "differ"
            for name in ("status", "iterations"))
        print(f"| {path.stem} | {fast.n_steps} | {np.abs(fast.q - slow.q).max():.2g} | "
              f"{statuses} | {iterations} | {slow_us:.1f} | {fast_us:.2f} |")


if __name__ == "__main__":
    main()
