"""An instantiated tree and BT.CPP's three ways of ticking it.

``tick_exactly_once`` ticks the root once. ``tick_once`` ticks it again at
once for as long as it is RUNNING and a wake-up signal is pending (emitted by
SequenceWithMemory, the Async controls, Repeat and Retry when a child finished
within the tick, and by timers). ``tick_while_running`` loops until the root
finishes, sleeping between ticks on the simulated clock; a sleep ends early
when a timer emits a wake-up. As in BT.CPP the signal is a single flag that
outlives a tick: one left pending by ``tick_exactly_once`` makes the next
``tick_once`` re-tick.
"""

from __future__ import annotations

from typing import Callable, Iterable, Protocol

from .blackboard import Blackboard
from .clock import SimClock
from .nodes.base import TreeNode
from .errors import TickError
from .status import IDLE, RUNNING, Status, is_completed

EXACTLY_ONCE = "exactly"
ONCE = "once"
WHILE_RUNNING = "while_running"
MODES = (EXACTLY_ONCE, ONCE, WHILE_RUNNING)
#: wake-up re-ticks allowed within one tick_once before we call it a livelock
MAX_WAKE_UP_RETICKS = 10_000


class WakeUpLoopError(TickError):
    """The root kept emitting wake-ups (``Repeat num_cycles=-1`` over an instant child).

    BT.CPP's ``tickOnce`` would spin forever on such a tree; we stop and say so.
    """


class TickObserver(Protocol):
    def tick_started(self, tree: "ExecTree") -> None: ...
    def tick_finished(self, tree: "ExecTree", status: Status) -> None: ...


class NodeHook(Protocol):
    def node_entered(self, node: TreeNode) -> None: ...
    def node_returned(self, node: TreeNode, status: Status) -> None: ...


class ExecTree:
    """Nodes in BT.CPP's UID order, the root blackboard, the clock and the wake-up flag."""

    def __init__(self, clock: SimClock | None = None, blackboard: Blackboard | None = None):
        self.clock = clock if clock is not None else SimClock()
        self.blackboard = blackboard if blackboard is not None else Blackboard(clock=self.clock)
        self.root: TreeNode | None = None
        self.nodes: list[TreeNode] = []
        #: (BehaviorTree ID, instance path, root node) per instantiated (sub)tree, main first
        self.subtrees: list[tuple[str, str, TreeNode]] = []
        self.main_tree_id: str = ""
        self.wake_up = False
        self.transition_observers: list[Callable[[TreeNode, Status, Status], None]] = []
        #: objects with node_entered(node) / node_returned(node, status), around every executeTick
        self.node_hooks: list[NodeHook] = []
        self.tick_observers: list[TickObserver] = []
        #: called with a node that just returned FAILURE; a Status it returns replaces that FAILURE
        #: (the runtime validator's splice point, :mod:`toolkit.verify.runtime`); None: no interception
        self.failure_interceptor: Callable[[TreeNode], Status | None] | None = None
        #: asked before a RUNNING leaf is ticked again; a Status it returns is the leaf's answer instead
        #: (the runtime validator's stall watchdog halts the leaf and answers FAILURE); None: tick as usual
        self.watchdog: Callable[[TreeNode], Status | None] | None = None
        #: callable returning the robot's (x, y[, z]) position, for DistanceController
        self.robot_position: Callable[[], tuple] | None = None
        #: how many times tick_* was called, and how many root executeTicks that made
        self.tick_count = 0
        self.root_ticks = 0
        self.max_wake_up_reticks = MAX_WAKE_UP_RETICKS

    # --- observers ----------------------------------------------------------------
    def notify_transition(self, node: TreeNode, prev: Status, new: Status) -> None:
        for observer in self.transition_observers:
            observer(node, prev, new)

    def node_by_path(self, path: str) -> TreeNode | None:
        for node in self.nodes:
            if node.path == path:
                return node
        return None

    def leaves(self) -> Iterable[TreeNode]:
        return (node for node in self.nodes if not node.children)

    # --- ticking --------------------------------------------------------------------
    def _consume_wake_up(self) -> bool:
        pending, self.wake_up = self.wake_up, False
        return pending

    def _tick_root(self) -> Status:
        self.root_ticks += 1
        return self.root.execute_tick()

    def tick(self, mode: str = ONCE, sleep_ms: float = 0.0) -> Status:
        """BT.CPP's ``tickRoot``; ``mode`` is one of :data:`MODES`."""
        if self.root is None:
            raise RuntimeError("empty tree")
        if mode not in MODES:
            raise ValueError(f"unknown tick mode {mode!r}; use one of {', '.join(MODES)}")
        self.tick_count += 1
        for observer in self.tick_observers:
            observer.tick_started(self)
        try:
            status = self._tick_loop(mode, sleep_ms)
        except Exception as error:
            for observer in self.tick_observers:
                aborted = getattr(observer, "tick_aborted", None)
                if aborted is not None:
                    aborted(self, error)
            raise
        for observer in self.tick_observers:
            observer.tick_finished(self, status)
        return status

    def _tick_loop(self, mode: str, sleep_ms: float) -> Status:
        status = IDLE
        while status is IDLE or (mode == WHILE_RUNNING and status is RUNNING):
            status = self._tick_root()
            reticks = 0
            while mode != EXACTLY_ONCE and status is RUNNING and self._consume_wake_up():
                reticks += 1
                if reticks > self.max_wake_up_reticks:
                    raise WakeUpLoopError(f"the tree re-requested a tick {reticks - 1} times within one tickOnce: "
                                          "a loop (Repeat/Retry with -1) over children that finish instantly "
                                          "never yields", self.root.path)
                status = self._tick_root()
            if is_completed(status):
                self.root.reset_status()
            if status is RUNNING and sleep_ms > 0:
                self.sleep(sleep_ms)
        return status

    def tick_exactly_once(self) -> Status:
        return self.tick(EXACTLY_ONCE)

    def tick_once(self) -> Status:
        return self.tick(ONCE)

    def tick_while_running(self, sleep_ms: float = 10.0) -> Status:
        return self.tick(WHILE_RUNNING, sleep_ms)

    def sleep(self, ms: float) -> bool:
        """Advance the clock by ``ms``, or less if a wake-up arrives; True if woken."""
        if self._consume_wake_up():
            return True
        self.clock.advance(ms, stop=lambda: self.wake_up)
        return self._consume_wake_up()

    def advance(self, ms: float) -> None:
        """Let simulated time pass between ticks (timers fire, signals are kept)."""
        self.clock.advance(ms)

    def halt_tree(self) -> None:
        """BT.CPP's ``haltTree``: halt the root, then every node (a no-op for idle ones)."""
        if self.root is None:
            return
        self.root.halt_node()
        for node in self.nodes:
            node.halt_node()
