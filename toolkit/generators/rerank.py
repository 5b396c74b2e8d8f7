"""Choosing one tree among several candidates for the same request (``btgenbot2``'s ``rerank``).

Sampling finds trees that greedy decoding misses: on the benchmark, greedy decoding plus eight
samples at temperature 0.7 hold a tree that passes for 24 of the 52 tasks, greedy alone for 15.
Only the prompt may decide which candidate is the answer (never the task's goal or its world),
so the candidates are ranked by what the description and the model say about them, in turn,
each breaking the ties of the one before:

1. ``named``: how many of the values the description names the tree uses
   (:func:`~toolkit.generators.coverage.coverage`), since a tree that leaves out a named place
   or object leaves out a step;
2. ``order``: how many of them it uses in the order the description names them
   (:func:`~toolkit.generators.coverage.order_agreement`), since "reception, then the open-plan
   area, then back to the dock" is not a tree that docks first;
3. ``likelihood``: the model's own log-probability of the tree without the grammar
   (:meth:`~toolkit.model.decode.Decoder.log_likelihood`): among trees that agree as well with
   the description, the one the model finds likeliest;

and the earliest candidate (the greedy one) wins what is left. Scored offline on the stage-3
adapter's greedy tree plus eight samples per task, this order chose a passing tree for 18 of the
52 tasks (greedy decoding alone: 15); run in the suite with samples of its own
(``--generator-option rerank=9``) it passed 15, at ten times the time per tree, which is why
``rerank`` is off by default: nothing in the prompt tells the passing samples apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from .coverage import coverage, order_agreement


@dataclass(frozen=True)
class Agreement:
    """How one candidate agrees with its request; :meth:`key` ranks candidates (larger is better)."""

    named: int
    order: int
    likelihood: float

    def key(self) -> tuple:
        return self.named, self.order, self.likelihood

    def as_dict(self) -> dict:
        return {"named": self.named, "order": self.order, "likelihood": round(self.likelihood, 3)}


def agreement(tree: str, description: str, named: Sequence[str], likelihood: float = 0.0) -> Agreement:
    """The :class:`Agreement` of ``tree`` with ``description``, whose named values are ``named``."""
    return Agreement(coverage(tree, named), order_agreement(tree, description, named), float(likelihood))


def best_candidate(found: Sequence[Agreement]) -> int:
    """Index of the best-agreeing candidate; the earliest wins a tie (0 when there are none)."""
    return max(range(len(found)), key=lambda i: (found[i].key(), -i)) if found else 0
