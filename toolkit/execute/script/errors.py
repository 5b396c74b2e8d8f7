"""The two ways a script can go wrong, kept apart because BT.CPP keeps them apart.

BT.CPP rejects some scripts when the tree is built (``ParseScript`` returns an
error, and the factory refuses the tree) and others only when they run (the
node throws during ``tick()``). Validators need the first kind without a
blackboard; the executor needs the second kind with the node that threw.
"""

from __future__ import annotations


class ScriptSyntaxError(Exception):
    """The code does not parse; ``position`` is a 0-based offset into it (best effort)."""

    def __init__(self, message: str, position: int = 0):
        super().__init__(message)
        self.message = message
        self.position = position

    def __str__(self) -> str:
        return self.message


class ScriptRuntimeError(Exception):
    """Evaluation failed where BT.CPP throws; ``script`` is the source when known."""

    def __init__(self, message: str, script: str | None = None):
        super().__init__(message)
        self.message = message
        self.script = script

    def __str__(self) -> str:
        return self.message
