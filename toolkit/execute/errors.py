"""Exceptions raised while building or ticking a tree.

They mirror the two moments at which BT.CPP throws: :class:`TreeBuildError`
where ``createTreeFromText`` would refuse the tree, and
:class:`TickError` where a node throws during ``tick()`` (an impossible
Parallel threshold, a missing port, a script that assigns an unknown key).
Both carry the node path so the CLI can point at the culprit; neither is a
user-facing traceback.
"""

from __future__ import annotations


class ExecutionError(Exception):
    """Base class: ``message`` plus the path of the node concerned (may be empty)."""

    def __init__(self, message: str, path: str = "", line: int | None = None):
        super().__init__(message)
        self.message = message
        self.path = path
        self.line = line

    def __str__(self) -> str:
        return f"{self.path}: {self.message}" if self.path else self.message


class TreeBuildError(ExecutionError):
    """The tree cannot be instantiated (BT.CPP would throw while creating it)."""


class TickError(ExecutionError):
    """A node threw while being ticked (BT.CPP's RuntimeError / LogicError)."""
