"""Node statuses and the one-letter outcome alphabet used by scripted leaves.

BT.CPP has five statuses. SKIPPED is never stored on a node: a skipped node
keeps its previous status (IDLE) and only *returns* SKIPPED to its parent.
"""

from __future__ import annotations

from enum import Enum


class Status(Enum):
    IDLE = "IDLE"
    RUNNING = "RUNNING"
    SUCCESS = "SUCCESS"
    FAILURE = "FAILURE"
    SKIPPED = "SKIPPED"

    def __str__(self) -> str:  # so f-strings print SUCCESS, not Status.SUCCESS
        return self.value


IDLE = Status.IDLE
RUNNING = Status.RUNNING
SUCCESS = Status.SUCCESS
FAILURE = Status.FAILURE
SKIPPED = Status.SKIPPED

#: outcome letters of ``btgen tick`` scripts (S, F, R, K) and back.
LETTERS = {"S": SUCCESS, "F": FAILURE, "R": RUNNING, "K": SKIPPED}
LETTER_OF = {status: letter for letter, status in LETTERS.items()}


def is_completed(status: Status) -> bool:
    """SUCCESS or FAILURE (BT.CPP's ``isStatusCompleted``)."""
    return status is SUCCESS or status is FAILURE


def is_active(status: Status) -> bool:
    """Neither IDLE nor SKIPPED (BT.CPP's ``isStatusActive``)."""
    return status is not IDLE and status is not SKIPPED


def parse_status(text: str) -> Status:
    """A NodeStatus port value (``else="SKIPPED"``), as BT.CPP's converter reads it."""
    try:
        return Status(text.strip())
    except ValueError:
        raise ValueError(f"cannot convert {text!r} to a NodeStatus") from None
