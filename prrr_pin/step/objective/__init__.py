"""The objective each step minimises, as a sum of terms (paper eq. 1 and beyond):

    min  1/2 qd^T W qd + c^T qd,   W = sum_i s_i A_i(q),   c = sum_i r_i b_i(q)

Each term gives its quadratic part s A (nv, nv) and its linear part r b (nv,) from the step's
kinematic state, as a scale and an array (either may be absent), and its value at the step's
joint velocity (the energy account's ``objective``, the term written out whole): the core's
terms (the built-in ones) in the core, which the step loop records step by step
(``value_at(state, qdot)`` from Python), a term of your own by its ``value`` at recorded steps.
A term is built by its options, an entry of the config's ``objective`` list chosen by its
``type`` tag; :mod:`prrr_pin.registry` lists the built-in ones.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...native import core
from ...schema import Section
from ..context import BuildContext
from ..state import KinematicState


@dataclass(frozen=True)
class RecordedSteps:
    """Recorded steps, as a term's value reads them: N rows, step k from q_k after qd_k-1."""

    q: np.ndarray  #: (N, nq) configurations
    qdot: np.ndarray  #: (N, nv) joint velocities qd_k
    qdot_previous: np.ndarray  #: (N, nv) qd_k-1 (zero before the first step: at rest)
    dt: float  #: the steps' length [s]
    kinetic: np.ndarray  #: (N,) kinetic energies 1/2 qd_k^T D(q_k) qd_k [J]
    gravity: np.ndarray  #: (N, nv) generalized gravity g(q_k)


class ObjectiveTerm(ABC):
    def quadratic(self, state: KinematicState) -> tuple[float, np.ndarray]:
        """Its part of W as (s, A (nv, nv) symmetric); a term without one does not define it."""
        raise NotImplementedError

    def linear(self, state: KinematicState) -> tuple[float, np.ndarray]:
        """Its part of c as (r, b (nv,)); a term without one does not define it."""
        raise NotImplementedError

    @abstractmethod
    def value(self, steps: RecordedSteps) -> np.ndarray:
        """The term's value at recorded steps (N,) (the core's terms have theirs in the core)."""


#: the core's terms (the built-in ones) are objective terms too
ObjectiveTerm.register(core.Term)


def defines(term: ObjectiveTerm, part: str) -> bool:
    """Whether ``term`` has a ``part``: "quadratic" or "linear"."""
    return getattr(type(term), part, None) not in (None, getattr(ObjectiveTerm, part))


class Objective:
    """The sum of ``terms`` (the core sums their parts each step: the first part of W and of c
    written, the others added)."""

    def __init__(self, terms: Sequence[ObjectiveTerm]):
        self.terms = tuple(terms)
        if not any(defines(term, "quadratic") for term in self.terms):
            raise InputError("an objective needs a term with a quadratic part (W > 0)")


class TermOptions(Section):
    """An ``objective`` entry: its ``type`` tag (a Literal in each subclass) and its keys."""

    type: str

    def build(self, context: BuildContext, key: str) -> ObjectiveTerm:
        """The term on the context's robot; ``key`` is this entry's key path, for errors.
        Raises ConfigError naming the key."""
        raise NotImplementedError
