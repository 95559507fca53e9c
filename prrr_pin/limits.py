"""The joint-velocity box qd_min <= qd <= qd_max of one step (paper eq. 24).

The box is the velocity bounds, narrowed near the joint position limits so that q stays inside
them. For a joint with limits [q_lo, q_hi], a step of length dt obeys

    gain (q_lo - q) / dt  <=  qd  <=  gain (q_hi - q) / dt

so one step covers at most ``gain`` (0 < gain <= 1) of the distance left to either limit: the
joint approaches its limit geometrically and never crosses it (the rule pink uses, gain 0.5).
Both sides are then clipped into [qd_min, qd_max], so a joint already outside its limits is
driven back at its speed limit and the box is never empty.
"""

from __future__ import annotations

import numpy as np

from .model import PositionLimits


class VelocityBox:
    """Per-step velocity box for steps of ``dt`` seconds, written into preallocated arrays."""

    def __init__(
        self,
        qdot_min: np.ndarray,
        qdot_max: np.ndarray,
        dt: float,
        position_limits: PositionLimits | None = None,
        gain: float = 0.5,
    ):
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"position-limit gain must be in (0, 1], got {gain}")
        self.qdot_min = np.array(qdot_min, dtype=float)
        self.qdot_max = np.array(qdot_max, dtype=float)
        if np.any(self.qdot_min > self.qdot_max):
            raise ValueError("qdot_min must not exceed qdot_max")
        self.gain = gain
        self.lower = self.qdot_min.copy()
        self.upper = self.qdot_max.copy()
        lim = position_limits
        self._active = lim is not None and lim.q_index.size > 0
        if self._active:
            # one entry per velocity row: the q entry it limits (any, where none) and
            # gain/dt times its limits (-inf, +inf where the row has none)
            nv = self.lower.size
            self._scale = gain / dt
            self._q_of_row = np.zeros(nv, dtype=int)
            self._q_of_row[lim.v_index] = lim.q_index
            self._scaled_lower = np.full(nv, -np.inf)
            self._scaled_upper = np.full(nv, np.inf)
            self._scaled_lower[lim.v_index] = self._scale * np.asarray(lim.lower, dtype=float)
            self._scaled_upper[lim.v_index] = self._scale * np.asarray(lim.upper, dtype=float)

    def update(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The box at q: (lower, upper), (nv,) each; the same two arrays every call."""
        if not self._active:
            return self.lower, self.upper
        scaled_q = self._scale * q[self._q_of_row]
        np.subtract(self._scaled_lower, scaled_q, out=self.lower)
        np.subtract(self._scaled_upper, scaled_q, out=self.upper)
        for side in (self.lower, self.upper):
            np.maximum(side, self.qdot_min, out=side)
            np.minimum(side, self.qdot_max, out=side)
        return self.lower, self.upper
