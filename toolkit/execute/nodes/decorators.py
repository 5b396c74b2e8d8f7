"""BT.CPP 4.10's decorators, tick for tick.

Timeout, Delay (and the Sleep action) use the tree's :class:`~..clock.SimClock`
timers exactly where BT.CPP uses its timer thread: the timer fires between
ticks, a Timeout halts its running child from the timer callback and emits a
wake-up signal, and the next tick returns FAILURE.
"""

from __future__ import annotations

from collections import deque

from ...porttypes import blackboard_key
from ..blackboard import convert
from ..errors import TickError, TreeBuildError
from ..status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Status, is_completed
from .base import DecoratorNode, PortError


def _required(node, port: str, type_name: str | None = ""):
    try:
        return node.get_input(port, type_name)
    except PortError as error:
        raise TickError(f"missing parameter [{port}]: {error.message}", node.path, node.line) from error


class Inverter(DecoratorNode):
    def tick(self) -> Status:
        self.set_status(RUNNING)
        result = self.child.execute_tick()
        if result is SUCCESS:
            self.reset_child()
            return FAILURE
        if result is FAILURE:
            self.reset_child()
            return SUCCESS
        if result is RUNNING or result is SKIPPED:
            return result
        raise TickError("a child returned IDLE", self.path, self.line)


class ForceSuccess(DecoratorNode):
    forced = SUCCESS

    def tick(self) -> Status:
        self.set_status(RUNNING)
        result = self.child.execute_tick()
        if is_completed(result):
            self.reset_child()
            return self.forced
        return result


class ForceFailure(ForceSuccess):
    forced = FAILURE


class KeepRunningUntilFailure(DecoratorNode):
    def tick(self) -> Status:
        self.set_status(RUNNING)
        result = self.child.execute_tick()
        if result is FAILURE:
            self.reset_child()
            return FAILURE
        if result is SUCCESS:
            self.reset_child()
            return RUNNING
        if result is RUNNING:
            return RUNNING
        return self.status  # SKIPPED: BT.CPP returns its own (RUNNING) status


class Repeat(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.count = 0

    def halt(self) -> None:
        self.count = 0
        DecoratorNode.halt(self)

    def tick(self) -> Status:
        cycles = int(_required(self, "num_cycles"))
        loop = self.count < cycles or cycles == -1
        self.set_status(RUNNING)
        while loop:
            prev = self.child.status
            result = self.child.execute_tick()
            if result is SUCCESS:
                self.count += 1
                loop = self.count < cycles or cycles == -1
                self.reset_child()
                if prev is IDLE and loop and self.requires_wake_up():
                    self.emit_wake_up_signal()
                    return RUNNING
            elif result is FAILURE:
                self.count = 0
                self.reset_child()
                return FAILURE
            elif result is RUNNING:
                return RUNNING
            elif result is SKIPPED:
                self.reset_child()
                return SKIPPED
            else:
                raise TickError("a child returned IDLE", self.path, self.line)
        self.count = 0
        return SUCCESS


class RetryUntilSuccessful(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.tries = 0

    def halt(self) -> None:
        self.tries = 0
        DecoratorNode.halt(self)

    def tick(self) -> Status:
        attempts = int(_required(self, "num_attempts"))
        loop = self.tries < attempts or attempts == -1
        self.set_status(RUNNING)
        while loop:
            prev = self.child.status
            result = self.child.execute_tick()
            if result is SUCCESS:
                self.tries = 0
                self.reset_child()
                return SUCCESS
            if result is FAILURE:
                self.tries += 1
                attempts = int(self.input_or("num_attempts", attempts))
                loop = self.tries < attempts or attempts == -1
                self.reset_child()
                if prev is IDLE and loop and self.requires_wake_up():
                    self.emit_wake_up_signal()
                    return RUNNING
            elif result is RUNNING:
                return RUNNING
            elif result is SKIPPED:
                self.reset_child()
                return SKIPPED
            else:
                raise TickError("a child returned IDLE", self.path, self.line)
        self.tries = 0
        return FAILURE


class Timeout(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.started = False
        self.child_halted = False
        self.timer: int | None = None

    def _expired(self, aborted: bool) -> None:
        if aborted:
            return
        if self.child.status is RUNNING:
            self.child_halted = True
            self.halt_child()
            self.emit_wake_up_signal()

    def tick(self) -> Status:
        msec = int(_required(self, "msec"))
        clock = self.tree.clock
        if not self.started:
            self.started = True
            self.set_status(RUNNING)
            self.child_halted = False
            if msec > 0:
                self.timer = clock.add_timer(msec, self._expired)
        if self.child_halted:
            self.started = False
            return FAILURE
        result = self.child.execute_tick()
        if is_completed(result):
            self.started = False
            if self.timer is not None:
                clock.cancel(self.timer)
                self.timer = None
            self.reset_child()
        return result

    def halt(self) -> None:
        self.started = False
        if self.timer is not None:
            self.tree.clock.cancel(self.timer)
            self.timer = None
        DecoratorNode.halt(self)


class Delay(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.started = False
        self.complete = False
        self.aborted = False
        self.timer: int | None = None

    def _elapsed(self, aborted: bool) -> None:
        self.complete = not aborted
        if not aborted:
            self.emit_wake_up_signal()

    def halt(self) -> None:
        self.started = False
        if self.timer is not None:
            self.tree.clock.cancel(self.timer)
            self.timer = None
        DecoratorNode.halt(self)

    def tick(self) -> Status:
        msec = int(_required(self, "delay_msec"))
        if not self.started:
            self.complete = False
            self.aborted = False
            self.started = True
            self.set_status(RUNNING)
            self.timer = self.tree.clock.add_timer(msec, self._elapsed)
        if self.aborted:
            self.aborted = False
            self.started = False
            return FAILURE
        if self.complete:
            result = self.child.execute_tick()
            if is_completed(result):
                self.started = False
                self.aborted = False
                self.reset_child()
            return result
        return RUNNING


class RunOnce(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.already_ticked = False
        self.returned = IDLE

    def tick(self) -> Status:
        skip = bool(self.input_or("then_skip", True))
        if self.already_ticked:
            return SKIPPED if skip else self.returned
        self.set_status(RUNNING)
        result = self.child.execute_tick()
        if is_completed(result):
            self.already_ticked = True
            self.returned = result
            self.reset_child()
        return result


class Precondition(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.children_running = False
        self._source: str | None = None
        self._script = None

    def _load(self):
        from ..script import ScriptSyntaxError, parse_script

        source = str(_required(self, "if", "string"))
        if source != self._source:
            try:
                self._script = parse_script(source)
            except ScriptSyntaxError as error:
                raise TickError(f"invalid script in [if]: {error}", self.path, self.line) from error
            self._source = source
        return self._script

    def tick(self) -> Status:
        script = self._load()
        otherwise = _required(self, "else")
        if not self.children_running:
            self.children_running = self._script_bool(script)
        if not self.children_running:
            return otherwise
        result = self.child.execute_tick()
        if is_completed(result):
            self.reset_child()
            self.children_running = False
        return result


class _Loop(DecoratorNode):
    """LoopInt/LoopDouble/LoopString/LoopBool: pop ``queue`` into ``value``, tick the child per item."""

    item_type = "string"

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.child_running = False
        self.current: deque | None = None
        raw = self.raw_port("queue")
        self.static_queue = None
        if raw is not None and blackboard_key(raw) is None and raw != "{=}":
            self.static_queue = self._parse(raw)

    def _parse(self, text: str) -> deque:
        if text == "":
            return deque()
        try:
            return deque(convert(part, self.item_type) for part in text.split(";"))
        except ValueError as error:
            raise TreeBuildError(f"cannot read queue {text!r}: {error}", self.path, self.line) from error

    def tick(self) -> Status:
        popped = False
        if self.status is IDLE:
            self.child_running = False
            self.current = None
            if self.static_queue is not None:
                self.current = deque(self.static_queue)
        if not self.child_running:
            if self.static_queue is None:
                raw = self.raw_port("queue")
                key = "queue" if raw == "{=}" else (blackboard_key(raw) if raw else None)
                entry = self.blackboard.find(key) if key else None
                if entry is not None and entry.value is not None:
                    value = entry.value
                    if isinstance(value, deque):
                        self.current = value
                    elif self.current is None:
                        if isinstance(value, (list, tuple)):
                            self.current = deque(convert(v, self.item_type) for v in value)
                        elif isinstance(value, str):
                            self.current = self._parse(value)
                        else:
                            raise TickError("port [queue] must hold a queue, a list or a string",
                                            self.path, self.line)
            if self.current:
                item = self.current.popleft()
                popped = True
                self.set_output("value", item)
        if not popped and not self.child_running:
            return _required(self, "if_empty")
        if self.status is IDLE:
            self.set_status(RUNNING)
        result = self.child.execute_tick()
        self.child_running = result is RUNNING
        if is_completed(result):
            self.reset_child()
        if result is FAILURE:
            return FAILURE
        return RUNNING


def _loop_class(name: str, item_type: str) -> type:
    return type(name, (_Loop,), {"item_type": item_type})


class _EntryUpdated(DecoratorNode):
    """SkipUnlessUpdated / WaitValueUpdate: tick the child only after ``entry`` was written."""

    if_not_updated = SKIPPED

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        raw = self.ports.get("entry")
        if not raw:
            raise TreeBuildError("missing port [entry]", self.path, self.line)
        self.key = blackboard_key(raw) or raw
        self.sequence_id = 0
        self.still_running = False

    def tick(self) -> Status:
        if self.still_running:
            result = self.child.execute_tick()
            self.still_running = result is RUNNING
            return result
        entry = self.blackboard.find(self.key)
        if entry is None:
            return self.if_not_updated
        previous, self.sequence_id = self.sequence_id, entry.sequence_id
        if previous == entry.sequence_id:
            return self.if_not_updated
        result = self.child.execute_tick()
        self.still_running = result is RUNNING
        return result

    def halt(self) -> None:
        self.still_running = False
        DecoratorNode.halt(self)


class SkipUnlessUpdated(_EntryUpdated):
    if_not_updated = SKIPPED


class WaitValueUpdate(_EntryUpdated):
    if_not_updated = RUNNING


class SubTree(DecoratorNode):
    kind = "subtree"

    def tick(self) -> Status:
        if self.status is IDLE:
            self.set_status(RUNNING)
        result = self.child.execute_tick()
        if is_completed(result):
            self.reset_child()
        return result


DECORATORS: dict[str, type] = {
    "Inverter": Inverter,
    "ForceSuccess": ForceSuccess,
    "ForceFailure": ForceFailure,
    "KeepRunningUntilFailure": KeepRunningUntilFailure,
    "Repeat": Repeat,
    "RetryUntilSuccessful": RetryUntilSuccessful,
    "Timeout": Timeout,
    "Delay": Delay,
    "RunOnce": RunOnce,
    "Precondition": Precondition,
    "LoopInt": _loop_class("LoopInt", "int"),
    "LoopDouble": _loop_class("LoopDouble", "double"),
    "LoopString": _loop_class("LoopString", "string"),
    "LoopBool": _loop_class("LoopBool", "bool"),
    "SkipUnlessUpdated": SkipUnlessUpdated,
    "WaitValueUpdate": WaitValueUpdate,
    "SubTree": SubTree,
}
