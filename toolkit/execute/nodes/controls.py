"""BT.CPP 4.10's control nodes, tick for tick.

Each class follows the matching file in BT.CPP's ``src/controls``: where the
index of the current child is kept or reset, which children are halted on
which outcome, how SKIPPED children count, and where the Async variants (and
SequenceWithMemory) return RUNNING after a child that finished in the same
tick, so that ``tickOnce`` can re-tick at once while ``tickExactlyOnce``
yields to the caller.
"""

from __future__ import annotations

import re

from ..errors import TickError
from ..status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Status, is_active
from .base import ControlNode, PortError


def _idle_child(node) -> TickError:
    return TickError("a child returned IDLE", node.path, node.line)


class _Ordered(ControlNode):
    """Sequence, Fallback and SequenceWithMemory: tick children in order, remembering the current one.

    They differ only in which outcome moves on to the next child (``advance_on``),
    what the node returns once every child did (``finish_with``), whether an
    instant child makes the node yield (``asynch``), and, for
    SequenceWithMemory (``memory``), that a failure halts only the children from
    the current one on and keeps the index, and that a halt keeps it too.
    """

    advance_on = SUCCESS
    finish_with = SUCCESS
    asynch = False
    memory = False

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.current = 0
        self.skipped = 0

    def halt(self) -> None:
        if not self.memory:
            self.current = 0
            self.skipped = 0
        ControlNode.halt(self)

    def tick(self) -> Status:
        children = self.children
        count = len(children)
        if not is_active(self.status):
            self.skipped = 0
        self.set_status(RUNNING)
        while self.current < count:
            child = children[self.current]
            prev = child.status
            result = child.execute_tick()
            if result is RUNNING:
                return RUNNING
            if result is self.advance_on:
                self.current += 1
                if self.asynch and prev is IDLE and self.current < count and self.requires_wake_up():
                    self.emit_wake_up_signal()
                    return RUNNING
            elif result is SKIPPED:
                self.current += 1
                self.skipped += 1
            elif result is IDLE:
                raise _idle_child(self)
            else:  # the outcome that ends the node at once
                if self.memory:
                    self.halt_children(self.current)
                else:
                    self.reset_children()
                    self.current = 0
                return result
        all_skipped = self.skipped == count
        if self.current == count:
            self.reset_children()
            self.current = 0
            self.skipped = 0
        return SKIPPED if all_skipped else self.finish_with


class Sequence(_Ordered):
    pass


class AsyncSequence(_Ordered):
    asynch = True


class SequenceWithMemory(_Ordered):
    asynch = True   # it always yields after an instant child
    memory = True


class Fallback(_Ordered):
    advance_on = FAILURE
    finish_with = FAILURE


class AsyncFallback(Fallback):
    asynch = True


class _Reactive(ControlNode):
    """ReactiveSequence and ReactiveFallback: re-tick every child from the first."""

    stop_on = FAILURE  # the outcome that ends the node at once

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.running_child = -1

    def halt(self) -> None:
        self.running_child = -1
        ControlNode.halt(self)

    def tick(self) -> Status:
        all_skipped = True
        if self.status is IDLE:
            self.running_child = -1
        self.set_status(RUNNING)
        children = self.children
        for index, child in enumerate(children):
            result = child.execute_tick()
            all_skipped = all_skipped and result is SKIPPED
            if result is RUNNING:
                for other in range(len(children)):
                    if other != index:
                        self.halt_child(other)
                if self.running_child == -1:
                    self.running_child = index
                return RUNNING
            if result is self.stop_on:
                self.reset_children()
                return result
            if result is SKIPPED:
                self.halt_child(index)
            elif result is IDLE:
                raise _idle_child(self)
        self.reset_children()
        if all_skipped:
            return SKIPPED
        return SUCCESS if self.stop_on is FAILURE else FAILURE


class ReactiveSequence(_Reactive):
    stop_on = FAILURE


class ReactiveFallback(_Reactive):
    stop_on = SUCCESS


def _threshold(value: int, count: int) -> int:
    """A Parallel count: negative values count from the number of children (-1 = all)."""
    return max(count + value + 1, 0) if value < 0 else value


class Parallel(ControlNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.completed: set[int] = set()
        self.success_count = 0
        self.failure_count = 0

    def _clear(self) -> None:
        self.completed.clear()
        self.success_count = 0
        self.failure_count = 0

    def halt(self) -> None:
        self._clear()
        ControlNode.halt(self)

    def tick(self) -> Status:
        try:
            success_threshold = int(self.get_input("success_count"))
            failure_threshold = int(self.get_input("failure_count"))
        except PortError as error:
            raise TickError(f"missing parameter in Parallel: {error.message}", self.path, self.line) from error
        children = self.children
        count = len(children)
        required_success = _threshold(success_threshold, count)
        required_failure = _threshold(failure_threshold, count)
        if count < required_success:
            raise TickError("number of children is less than the success threshold: it can never succeed",
                            self.path, self.line)
        if count < required_failure:
            raise TickError("number of children is less than the failure threshold: it can never fail",
                            self.path, self.line)
        self.set_status(RUNNING)
        skipped = 0
        for index, child in enumerate(children):
            if index not in self.completed:
                result = child.execute_tick()
                if result is SKIPPED:
                    skipped += 1
                elif result is SUCCESS:
                    self.completed.add(index)
                    self.success_count += 1
                elif result is FAILURE:
                    self.completed.add(index)
                    self.failure_count += 1
                elif result is IDLE:
                    raise _idle_child(self)
            if self.success_count >= required_success or (
                    success_threshold < 0 and self.success_count + skipped >= required_success):
                self._clear()
                self.reset_children()
                return SUCCESS
            if count - self.failure_count < required_success or self.failure_count == required_failure:
                self._clear()
                self.reset_children()
                return FAILURE
        return SKIPPED if skipped == count else RUNNING


class ParallelAll(ControlNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.completed: set[int] = set()
        self.failure_count = 0

    def halt(self) -> None:
        self.completed.clear()
        self.failure_count = 0
        ControlNode.halt(self)

    def tick(self) -> Status:
        try:
            max_failures = int(self.get_input("max_failures"))
        except PortError as error:
            raise TickError(f"missing parameter in ParallelAll: {error.message}", self.path, self.line) from error
        children = self.children
        count = len(children)
        threshold = _threshold(max_failures, count)
        if count < threshold:
            raise TickError("number of children is less than max_failures: it can never fail",
                            self.path, self.line)
        self.set_status(RUNNING)
        skipped = 0
        for index, child in enumerate(children):
            if index in self.completed:
                continue
            result = child.execute_tick()
            if result is SUCCESS:
                self.completed.add(index)
            elif result is FAILURE:
                self.completed.add(index)
                self.failure_count += 1
            elif result is SKIPPED:
                skipped += 1
            elif result is IDLE:
                raise _idle_child(self)
        if skipped == count:
            return SKIPPED
        if skipped + len(self.completed) >= count:
            self.halt_children()
            self.completed.clear()
            status = FAILURE if self.failure_count >= threshold else SUCCESS
            self.failure_count = 0
            return status
        return RUNNING


class IfThenElse(ControlNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.child_index = 0

    def halt(self) -> None:
        self.child_index = 0
        ControlNode.halt(self)

    def tick(self) -> Status:
        count = len(self.children)
        if count not in (2, 3):
            raise TickError("IfThenElse must have either 2 or 3 children", self.path, self.line)
        self.set_status(RUNNING)
        if self.child_index == 0:
            condition = self.children[0].execute_tick()
            if condition is RUNNING:
                return RUNNING
            if condition is SUCCESS:
                self.child_index = 1
            elif condition is FAILURE:
                if count == 3:
                    self.child_index = 2
                else:
                    return FAILURE
        if self.child_index > 0:
            result = self.children[self.child_index].execute_tick()
            if result is RUNNING:
                return RUNNING
            self.reset_children()
            self.child_index = 0
            return result
        # BT.CPP throws here when the condition child returned SKIPPED.
        raise TickError("IfThenElse: the condition child returned SKIPPED", self.path, self.line)


class WhileDoElse(ControlNode):
    def tick(self) -> Status:
        count = len(self.children)
        if count not in (2, 3):
            raise TickError("WhileDoElse must have either 2 or 3 children", self.path, self.line)
        self.set_status(RUNNING)
        condition = self.children[0].execute_tick()
        if condition is RUNNING:
            return RUNNING
        status = IDLE
        if condition is SUCCESS:
            if count == 3:
                self.halt_child(2)
            status = self.children[1].execute_tick()
        elif condition is FAILURE:
            if count == 3:
                self.halt_child(1)
                status = self.children[2].execute_tick()
            else:
                status = FAILURE
        if status is RUNNING:
            return RUNNING
        self.reset_children()
        # With a SKIPPED condition BT.CPP returns IDLE, which its parent rejects.
        return status


class TryCatch(ControlNode):
    """BT.CPP 4.10: the try children run as a Sequence; on a failure the last child runs."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.current = 0
        self.skipped = 0
        self.in_catch = False

    def halt(self) -> None:
        catch_on_halt = bool(self.input_or("catch_on_halt", False))
        if catch_on_halt and not self.in_catch and is_active(self.status) and len(self.children) >= 2:
            for index in range(len(self.children) - 1):
                self.halt_child(index)
            if self.children[-1].execute_tick() is RUNNING:
                self.halt_child(len(self.children) - 1)
        self.current = 0
        self.skipped = 0
        self.in_catch = False
        ControlNode.halt(self)

    def tick(self) -> Status:
        count = len(self.children)
        if count < 2:
            raise TickError("TryCatch requires at least 2 children", self.path, self.line)
        if not is_active(self.status):
            self.skipped = 0
            self.in_catch = False
        self.set_status(RUNNING)
        tries = count - 1
        if self.in_catch:
            result = self.children[-1].execute_tick()
            if result is RUNNING:
                return RUNNING
            self.reset_children()
            self.current = 0
            self.in_catch = False
            return FAILURE
        while self.current < tries:
            result = self.children[self.current].execute_tick()
            if result is RUNNING:
                return RUNNING
            if result is FAILURE:
                self.reset_children()
                self.current = 0
                self.in_catch = True
                return self.tick()
            if result is SUCCESS:
                self.current += 1
            elif result is SKIPPED:
                self.current += 1
                self.skipped += 1
            else:
                raise _idle_child(self)
        all_skipped = self.skipped == tries
        self.reset_children()
        self.current = 0
        self.skipped = 0
        return SKIPPED if all_skipped else SUCCESS


class Switch(ControlNode):
    """Switch2..Switch6: tick the child whose ``case_N`` equals ``variable``, else the last."""

    cases = 0

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.running_child = -1

    def halt(self) -> None:
        self.running_child = -1
        ControlNode.halt(self)

    def tick(self) -> Status:
        if len(self.children) != self.cases + 1:
            raise TickError("wrong number of children in Switch: it must be the number of cases plus a default",
                            self.path, self.line)
        match = self.cases
        try:
            variable = self.get_input("variable", "string")
        except PortError:
            variable = None
        if variable is not None:
            for index in range(self.cases):
                try:
                    value = self.get_input(f"case_{index + 1}", "string")
                except PortError:
                    continue
                if switch_equal(str(variable), str(value), self.blackboard.enums):
                    match = index
                    break
        if self.running_child != -1 and self.running_child != match:
            self.halt_child(self.running_child)
        result = self.children[match].execute_tick()
        if result is SKIPPED:
            self.running_child = -1
            return SKIPPED
        if result is RUNNING:
            self.running_child = match
        else:
            self.reset_children()
            self.running_child = -1
        return result


def _switch_class(cases: int) -> type:
    return type(f"Switch{cases}", (Switch,), {"cases": cases})


_INT_TEXT = re.compile(r"-?[0-9]+", re.ASCII)
_REAL_TEXT = re.compile(r"-?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|-?(?:inf|infinity|nan)", re.I | re.ASCII)
_FLOAT_EPSILON = 1.1920928955078125e-07


def switch_equal(left: str, right: str, enums) -> bool:
    """BT.CPP's ``CheckStringEquality``: same text, same integer (or enum), or reals within float epsilon.

    Numbers must be the whole text, as BT.CPP 4.10's ``from_chars`` check requires.
    """
    if left == right:
        return True

    def as_int(text: str):
        if text in enums:
            return int(enums[text])
        if _INT_TEXT.fullmatch(text):
            number = int(text)
            return number if -(2**31) <= number < 2**31 else None
        return None

    a, b = as_int(left), as_int(right)
    if a is not None and b is not None and a == b:
        return True

    def as_real(text: str):
        if text in enums:
            return float(enums[text])
        return float(text) if _REAL_TEXT.fullmatch(text) else None

    x, y = as_real(left), as_real(right)
    return x is not None and y is not None and abs(x - y) <= _FLOAT_EPSILON


CONTROLS: dict[str, type] = {
    "Sequence": Sequence,
    "AsyncSequence": AsyncSequence,
    "SequenceWithMemory": SequenceWithMemory,
    "Fallback": Fallback,
    "AsyncFallback": AsyncFallback,
    "ReactiveSequence": ReactiveSequence,
    "ReactiveFallback": ReactiveFallback,
    "Parallel": Parallel,
    "ParallelAll": ParallelAll,
    "IfThenElse": IfThenElse,
    "WhileDoElse": WhileDoElse,
    "TryCatch": TryCatch,
    **{f"Switch{n}": _switch_class(n) for n in range(2, 7)},
}
