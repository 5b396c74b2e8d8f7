"""Tick a tree whose named leaves follow outcome scripts: the engine behind ``btgen tick``.

:func:`run_scripted` returns one :class:`TickLine` per tick until the root
returns SUCCESS or FAILURE or the tick budget is spent, or an error line
where BT.CPP would throw (at load time or during a tick). The same function
over BT.CPP itself lives in :mod:`.oracle`, so the two can be compared line
by line.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from ..palette import Palette
from ..tree.model import Document
from .build import build_tree
from .errors import ExecutionError
from .scripted import ScriptBook
from .status import FAILURE, SUCCESS
from .tree import EXACTLY_ONCE, ONCE, WakeUpLoopError

TICK_MODES = (EXACTLY_ONCE, ONCE)


@dataclass
class TickLine:
    tick: int
    status: str | None = None
    events: list[str] = field(default_factory=list)
    error: str | None = None
    #: BT.CPP would not return from this tick (see :class:`~.tree.WakeUpLoopError`)
    livelock: bool = False

    def render(self) -> str:
        if self.error is not None:
            return f"EXC {self.error}"
        line = f"{self.tick} {self.status} |"
        return f"{line} {' '.join(self.events)}" if self.events else line

    def comparable(self) -> tuple:
        """What must agree with BT.CPP (an error's wording may differ, its tick may not)."""
        return ("EXC", self.tick) if self.error is not None else (self.tick, self.status, tuple(self.events))


def run_scripted(document: Document, outcomes: Mapping[str, str], ticks: int, mode: str = EXACTLY_ONCE,
                 palette: Palette | None = None, period_ms: float = 0.0) -> list[TickLine]:
    """Tick ``document`` with scripted leaves; ``period_ms`` of simulated time pass between ticks."""
    if mode not in TICK_MODES:
        raise ValueError(f"unknown mode {mode!r}; use {' or '.join(TICK_MODES)}")
    book = ScriptBook(outcomes)
    try:
        tree = build_tree(document, palette, stubs=book.stubs())
    except ExecutionError as error:
        return [TickLine(0, error=str(error))]
    lines: list[TickLine] = []
    for number in range(1, ticks + 1):
        try:
            status = tree.tick(mode)
        except ExecutionError as error:
            lines.append(TickLine(number, error=str(error), livelock=isinstance(error, WakeUpLoopError)))
            return lines
        lines.append(TickLine(number, str(status), book.take_events()))
        if status is SUCCESS or status is FAILURE:
            break
        if period_ms:
            tree.advance(period_ms)
    return lines
