"""Nav2's control nodes and decorators, with the semantics of navigation2's sources.

Nav2 trees are what mobile robots run, so RecoveryNode, PipelineSequence,
RoundRobin, RateController, DistanceController and SingleTrigger are ticked
here exactly as ``nav2_behavior_tree/plugins`` does. RateController reads the
tree's simulated clock; DistanceController asks the tree for the robot's
position (``ExecTree.robot_position``, supplied by the simulator) and, like
Nav2 when no transform is available, fails when there is none.
"""

from __future__ import annotations

import math

from ..errors import TickError
from ..status import FAILURE, RUNNING, SKIPPED, SUCCESS, Status, is_active
from ...palette import NodeModel, PortModel
from .base import ControlNode, DecoratorNode


class RecoveryNode(ControlNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.current = 0
        self.retries = 0

    def halt(self) -> None:
        ControlNode.halt(self)
        self.retries = 0
        self.current = 0

    def tick(self) -> Status:
        allowed = int(self.input_or("number_of_retries", 1))
        if len(self.children) != 2:
            raise TickError("RecoveryNode must have exactly 2 children", self.path, self.line)
        self.set_status(RUNNING)
        while self.current < 2 and self.retries <= allowed:
            result = self.children[self.current].execute_tick()
            if self.current == 0:
                if result is SKIPPED:
                    self.halt()
                    return SKIPPED
                if result is SUCCESS:
                    self.halt_child(1)
                    self.halt()
                    return SUCCESS
                if result is RUNNING:
                    return RUNNING
                if result is FAILURE:
                    if self.retries < allowed:
                        self.halt_child(0)
                        self.current += 1
                        continue
                    self.halt()
                    return FAILURE
                raise TickError("a child returned IDLE", self.path, self.line)
            if result is SKIPPED:
                self.current = 0
                self.halt_child(1)
                return FAILURE
            if result is RUNNING:
                return RUNNING
            if result is SUCCESS:
                self.halt_child(1)
                self.retries += 1
                self.current = 0
                continue
            if result is FAILURE:
                self.halt()
                return FAILURE
            raise TickError("a child returned IDLE", self.path, self.line)
        self.halt()
        return FAILURE


class PipelineSequence(ControlNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.last_ticked = 0

    def halt(self) -> None:
        ControlNode.halt(self)
        self.last_ticked = 0

    def tick(self) -> Status:
        skipped = 0
        for index, child in enumerate(self.children):
            result = child.execute_tick()
            if result is FAILURE:
                self.halt_children()
                self.last_ticked = 0
                return FAILURE
            if result is SKIPPED:
                skipped += 1
            elif result is RUNNING:
                if index >= self.last_ticked:
                    self.last_ticked = index
                    return RUNNING
            elif result is not SUCCESS:
                raise TickError(f"invalid status {result} from child {child.name}", self.path, self.line)
        self.halt_children()
        self.last_ticked = 0
        return SKIPPED if skipped == len(self.children) else SUCCESS


class RoundRobin(ControlNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.current = 0
        self.failed = 0
        self.wrap_around = bool(self.input_or("wrap_around", False))

    def halt(self) -> None:
        ControlNode.halt(self)
        self.current = 0
        self.failed = 0

    def tick(self) -> Status:
        count = len(self.children)
        self.set_status(RUNNING)
        skipped = 0
        while self.failed + skipped < count:
            result = self.children[self.current].execute_tick()
            if result is not RUNNING:
                self.current += 1
                if self.current == count:
                    if self.wrap_around:
                        self.current = 0
                    else:
                        if result is SKIPPED:
                            skipped += 1
                        elif result is FAILURE:
                            self.failed += 1
                        break
            if result is SUCCESS:
                self.failed = 0
                self.halt_children()
                return SUCCESS
            if result is FAILURE:
                self.failed += 1
            elif result is SKIPPED:
                skipped += 1
            elif result is RUNNING:
                return RUNNING
            else:
                raise TickError("a child returned IDLE", self.path, self.line)
        all_skipped = skipped == count
        self.halt()
        return SKIPPED if all_skipped else FAILURE


class RateController(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.first_time = False
        self.period_s = 0.1
        self.start_s = 0.0

    def tick(self) -> Status:
        clock = self.tree.clock
        if not is_active(self.status):
            hz = float(self.input_or("hz", 1.0))
            self.period_s = 1.0 / hz if hz else math.inf
            self.start_s = clock.now_s()
            self.first_time = True
        self.set_status(RUNNING)
        elapsed = clock.now_s() - self.start_s
        if self.first_time or self.child.status is RUNNING or elapsed >= self.period_s:
            self.first_time = False
            result = self.child.execute_tick()
            if result is SUCCESS:
                self.start_s = clock.now_s()
            return result
        return self.status


class DistanceController(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.first_time = False
        self.start = None
        self.distance = float(self.input_or("distance", 1.0))

    def _pose(self):
        provider = getattr(self.tree, "robot_position", None)
        return provider() if provider is not None else None

    def tick(self) -> Status:
        if not is_active(self.status):
            self.start = self._pose()
            if self.start is None:
                return FAILURE
            self.first_time = True
        self.set_status(RUNNING)
        current = self._pose()
        if current is None:
            return FAILURE
        travelled = math.dist(self.start, current)
        if self.first_time or self.child.status is RUNNING or travelled >= self.distance:
            self.first_time = False
            result = self.child.execute_tick()
            if result is SKIPPED or result is RUNNING:
                return result
            if result is SUCCESS:
                self.start = self._pose()
                return SUCCESS if self.start is not None else FAILURE
            return FAILURE
        return self.status


class SingleTrigger(DecoratorNode):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.first_time = True

    def tick(self) -> Status:
        if not is_active(self.status):
            self.first_time = True
        self.set_status(RUNNING)
        if self.first_time:
            result = self.child.execute_tick()
            if result is SKIPPED or result is RUNNING:
                return result
            self.first_time = False
            return result if result is SUCCESS or result is FAILURE else FAILURE
        return FAILURE


NAV2: dict[str, type] = {
    "RecoveryNode": RecoveryNode,
    "PipelineSequence": PipelineSequence,
    "RoundRobin": RoundRobin,
    "RateController": RateController,
    "DistanceController": DistanceController,
    "SingleTrigger": SingleTrigger,
}


def _model(name: str, kind: str, *ports: PortModel, children: tuple[int, int | None] | None = None) -> NodeModel:
    low, high = children or ((1, 1) if kind == "decorator" else (1, None))
    return NodeModel(name, kind, {p.name: p for p in ports}, "", low, high)


#: the ports each class declares in Nav2's ``providedPorts()``, used when no palette describes the node
NAV2_MODELS: dict[str, NodeModel] = {
    "RecoveryNode": _model("RecoveryNode", "control", PortModel("number_of_retries", "input", "int", default="1"),
                           children=(2, 2)),
    "PipelineSequence": _model("PipelineSequence", "control"),
    "RoundRobin": _model("RoundRobin", "control", PortModel("wrap_around", "input", "bool", default="false")),
    "RateController": _model("RateController", "decorator", PortModel("hz", "input", "double", default="10.0")),
    "DistanceController": _model("DistanceController", "decorator",
                                 PortModel("distance", "input", "double", default="1.0"),
                                 PortModel("global_frame", "input", "string"),
                                 PortModel("robot_base_frame", "input", "string")),
    "SingleTrigger": _model("SingleTrigger", "decorator"),
}
