"""What a figure shows of a long run: the envelope keeps every slice's extremes, as samples
of the series, and no more than two a slice; a short series is drawn whole."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from prrr_pin.app.plots import joint_velocities
from prrr_pin.app.shown import envelope, evenly
from prrr_pin.step.recording import Recording


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 5000), buckets=st.integers(1, 300))
def test_the_envelope_keeps_each_slices_extremes(seed: int, n: int, buckets: int) -> None:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.1, 1.0, n))
    y = rng.standard_normal(n) * rng.choice([1.0, 1e3], n, p=[0.99, 0.01])  # with spikes
    shown_t, shown_y = envelope(t, y, buckets)
    if n <= 2 * buckets:
        assert shown_t is t and shown_y is y
        return
    assert len(shown_y) <= 2 * buckets + 2 and np.all(np.diff(shown_t) > 0)
    index = np.searchsorted(t, shown_t)
    assert np.array_equal(t[index], shown_t) and np.array_equal(y[index], shown_y)
    assert shown_t[0] == t[0] and shown_t[-1] == t[-1]
    edges = np.linspace(0, n, buckets + 1).astype(int)
    for a, b in itertools.pairwise(edges):
        inside = shown_y[(index >= a) & (index < b)]
        assert inside.min() == y[a:b].min() and inside.max() == y[a:b].max()


def test_evenly_keeps_the_ends_and_at_most_the_limit() -> None:
    assert list(evenly(5, 10)) == [0, 1, 2, 3, 4]
    picked = evenly(10**6, 2000)
    assert len(picked) == 2000 and picked[0] == 0 and picked[-1] == 10**6 - 1


def test_a_long_runs_figure_draws_no_more_than_it_shows() -> None:
    n, nv = 200_000, 2
    t = np.arange(n + 1) * 1e-3
    qdot = np.sin(t[:-1, None] * [1.0, 3.0])
    qdot[12345, 1] = 50.0  # a spike the figure must still show
    fields = {name: np.zeros((n + 1, 0)) for name in Recording.PER_SAMPLE}
    fields |= {name: np.zeros(n) for name in Recording.PER_STEP}
    fields |= {"t": t, "qdot": qdot, "qdot_min": np.full((n, nv), -60.0),
               "qdot_max": np.full((n, nv), 60.0)}
    fig = joint_velocities([("run", Recording(**fields))], ["a", "b"])
    lines = [line for ax in fig.axes for line in ax.get_lines()]
    assert lines and all(len(line.get_xdata()) <= 2002 for line in lines)
    assert max(line.get_ydata().max() for line in fig.axes[1].get_lines()) == 60.0
    assert 50.0 in fig.axes[1].get_lines()[0].get_ydata()
