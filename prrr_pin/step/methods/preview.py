"""A method that plans ahead: the drift-corrected step over H stages of the known path ahead,
S samples each, the joint velocities of the whole horizon solved together and the first
applied (cpp/src/methods/preview.cpp). Each later stage is the step's own problem (its tasks,
objective terms and limits) at the state the last plan predicts, its task error linear in the
stages before it; H = 1 is ``drift_qp``."""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

from pydantic import Field, Strict

from ...native import core
from . import MethodOptions
from .drift_qp import DriftQP


class Preview(core.Preview):
    """``Preview(nv, m, n_in, stages, stride)``: the drift QP of ``stages`` stages of
    ``stride`` samples."""

    def __init__(self, nv: int, m: int, n_in: int, stages: int, stride: int = 1):
        super().__init__(nv, m, n_in, stages, stride,
                         DriftQP(stages * nv, stages * m, stages * n_in))


class PreviewOptions(MethodOptions):
    method: Literal["preview"]
    stages: Annotated[int, Strict(), Field(ge=1, le=100)] = 10
    """H, the stages each step plans over (its own included); 1: drift_qp."""
    stride: Annotated[int, Strict(), Field(ge=1)] = 1
    """S, the samples a stage spans: the step sees (H - 1) S dt seconds ahead."""

    refused_limits: ClassVar[dict[str, str]] = {
        "collision": "its rows keep each pair's last witnesses from step to step, which the "
                     "later stages' predicted states would move"}

    def build(self, nv: int, m: int, n_in: int) -> Preview:
        return Preview(nv, m, n_in, self.stages, self.stride)
