"""The benchmark of docs/benchmarks.md: ``python scripts/bench.py [--steps N] [--reps N]``
(the same as ``prrr-pin bench``). Needs the bench extra for pink: pip install -e ".[bench]"."""

import sys

from prrr_pin.benchmark import main

if __name__ == "__main__":
    sys.exit(main())
