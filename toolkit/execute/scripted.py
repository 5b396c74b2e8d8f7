"""Scripted leaves: stand-ins whose outcomes are a string of letters.

This is how control flow is unit-tested without a robot (the idea of BT.CPP's
TestNode substitution): a node named ``detect`` with the script ``"RRS"``
returns RUNNING, RUNNING, SUCCESS on its first three ticks and SUCCESS from
then on, since the last letter repeats. Letters are S (SUCCESS), F (FAILURE),
R (RUNNING) and K (SKIPPED). Nodes that share a name share one script.

A :class:`ScriptBook` holds the scripts and the event log that ``btgen tick``
prints: ``name=<letter>`` each time a scripted leaf is ticked and
``name:halt`` each time one is halted while RUNNING.
"""

from __future__ import annotations

from typing import Mapping

from .nodes.base import StatefulActionNode
from .status import LETTERS, Status


class OutcomeScriptError(ValueError):
    pass


def check_outcomes(outcomes: Mapping[str, object]) -> dict[str, str]:
    """Validate a name -> letters mapping, as read from an OUTCOMES.json file."""
    if not isinstance(outcomes, Mapping):
        raise OutcomeScriptError("the outcomes file must hold a JSON object mapping node names to letters")
    checked: dict[str, str] = {}
    for name, letters in outcomes.items():
        if not isinstance(letters, str) or not letters:
            raise OutcomeScriptError(f"outcomes for {name!r} must be a non-empty string of S, F, R, K")
        bad = sorted(set(letters) - set(LETTERS))
        if bad:
            raise OutcomeScriptError(f"outcomes for {name!r} contain {', '.join(map(repr, bad))}; "
                                     "use S (SUCCESS), F (FAILURE), R (RUNNING), K (SKIPPED)")
        checked[str(name)] = letters
    return checked


class ScriptBook:
    """Per-name cursors over outcome letters, and the log of ticks and halts."""

    def __init__(self, outcomes: Mapping[str, str]):
        self.outcomes = check_outcomes(outcomes)
        self._cursor = {name: 0 for name in self.outcomes}
        self.events: list[str] = []

    def __contains__(self, name: str) -> bool:
        return name in self.outcomes

    def next(self, name: str) -> tuple[str, Status]:
        letters = self.outcomes[name]
        index = self._cursor[name]
        letter = letters[min(index, len(letters) - 1)]
        self._cursor[name] = index + 1
        self.events.append(f"{name}={letter}")
        return letter, LETTERS[letter]

    def halted(self, name: str) -> None:
        self.events.append(f"{name}:halt")

    def take_events(self) -> list[str]:
        events, self.events = self.events, []
        return events

    def stub(self):
        """A node factory for the tree builder (see ``build_tree(stubs=...)``)."""
        return lambda *args, **kwargs: ScriptedLeaf(*args, book=self, **kwargs)

    def stubs(self) -> dict:
        factory = self.stub()
        return {name: factory for name in self.outcomes}


class ScriptedLeaf(StatefulActionNode):
    def __init__(self, *args, book: ScriptBook, **kwargs):
        super().__init__(*args, **kwargs)
        self.book = book

    def on_start(self) -> Status:
        return self.book.next(self.name)[1]

    def on_running(self) -> Status:
        return self.book.next(self.name)[1]

    def on_halted(self) -> None:
        self.book.halted(self.name)
