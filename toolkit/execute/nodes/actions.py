"""BT.CPP 4.10's built-in leaves: constants, scripts, blackboard edits, Sleep, WasEntryUpdated."""

from __future__ import annotations

from ...porttypes import blackboard_key
from ..blackboard import ANY_ALLOWED, ANY_VALUE, convert
from ..errors import TickError, TreeBuildError
from ..status import FAILURE, RUNNING, SUCCESS, Status
from .base import ConditionNode, PortError, StatefulActionNode, SyncActionNode
from .decorators import _required


class AlwaysSuccess(SyncActionNode):
    def tick(self) -> Status:
        return SUCCESS


class AlwaysFailure(SyncActionNode):
    def tick(self) -> Status:
        return FAILURE


class _ScriptLeaf:
    """Parses the ``code`` port once per distinct text, as BT.CPP's loadExecutor does."""

    def _init_script(self) -> None:
        self._source = None
        self._script = None
        raw = self.ports.get("code")
        if raw is not None and blackboard_key(raw) is None:
            self._load(raw, TreeBuildError)

    def _load(self, source: str, error_type=TickError):
        from ..script import ScriptSyntaxError, parse_script

        if source != self._source:
            try:
                self._script = parse_script(source)
            except ScriptSyntaxError as error:
                raise error_type(f"invalid script {source!r}: {error}", self.path, self.line) from error
            self._source = source
        return self._script

    def _current_script(self):
        return self._load(str(_required(self, "code", "string")))


class Script(_ScriptLeaf, SyncActionNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._init_script()

    def tick(self) -> Status:
        self._run_script(self._current_script())
        return SUCCESS


class ScriptCondition(_ScriptLeaf, ConditionNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._init_script()

    def tick(self) -> Status:
        return SUCCESS if self._script_bool(self._current_script()) else FAILURE


class SetBlackboard(SyncActionNode):
    def tick(self) -> Status:
        output_key = str(_required(self, "output_key", "string"))
        if "value" not in self.ports:
            raise TickError("missing port [value]", self.path, self.line)
        value_text = self.ports["value"]
        board = self.blackboard
        destination = board.find(output_key)
        source_key = blackboard_key(value_text)
        if source_key is not None:
            source = board.find(source_key)
            if source is None:
                raise TickError("cannot find the entry referred to by [value]", self.path, self.line)
            if destination is None:
                destination = board.create(output_key, source.type_name)
            value = source.value
        else:
            value = value_text
        if value is None:
            return FAILURE
        if destination is not None and isinstance(value, str) and destination.type_name not in (None, "string"):
            if destination.type_name == ANY_ALLOWED:
                value = None      # BT.CPP: an untyped entry has no string converter, so nothing is stored
            elif destination.type_name == ANY_VALUE:
                raise TickError(f"cannot convert the string {value!r} for the BT::Any entry [{output_key}]",
                                self.path, self.line)
            else:
                value = convert(value, destination.type_name)
        if destination is None:
            destination = board.create(output_key, "string" if isinstance(value, str) else None)
        board.write(destination, value)
        return SUCCESS


class UnsetBlackboard(SyncActionNode):
    def tick(self) -> Status:
        self.blackboard.unset(str(_required(self, "key", "string")))
        return SUCCESS


class Sleep(StatefulActionNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.waiting = False
        self.timer: int | None = None

    def _done(self, aborted: bool) -> None:
        if not aborted:
            self.emit_wake_up_signal()
        self.waiting = False

    def on_start(self) -> Status:
        msec = int(_required(self, "msec"))
        if msec <= 0:
            return SUCCESS
        self.set_status(RUNNING)
        self.waiting = True
        self.timer = self.tree.clock.add_timer(msec, self._done)
        return RUNNING

    def on_running(self) -> Status:
        return RUNNING if self.waiting else SUCCESS

    def on_halted(self) -> None:
        self.waiting = False
        if self.timer is not None:
            self.tree.clock.cancel(self.timer)
            self.timer = None


class WasEntryUpdated(SyncActionNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        raw = self.ports.get("entry")
        if not raw:
            raise TreeBuildError("missing port [entry]", self.path, self.line)
        self.key = blackboard_key(raw) or raw
        self.sequence_id = 0

    def tick(self) -> Status:
        entry = self.blackboard.find(self.key)
        if entry is None:
            return FAILURE
        previous, self.sequence_id = self.sequence_id, entry.sequence_id
        return SUCCESS if previous != entry.sequence_id else FAILURE


ACTIONS: dict[str, type] = {
    "AlwaysSuccess": AlwaysSuccess,
    "AlwaysFailure": AlwaysFailure,
    "Script": Script,
    "ScriptCondition": ScriptCondition,
    "SetBlackboard": SetBlackboard,
    "UnsetBlackboard": UnsetBlackboard,
    "Sleep": Sleep,
    "WasEntryUpdated": WasEntryUpdated,
}

__all__ = ["ACTIONS", "PortError"]
