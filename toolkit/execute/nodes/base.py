"""Node base classes with BehaviorTree.CPP 4.10's tick, halt and reset rules.

:meth:`TreeNode.execute_tick` is BT.CPP's ``executeTick``: pre-condition
scripts first (``_failureIf``, ``_successIf``, ``_skipIf`` only while the node
is IDLE, ``_while`` also while RUNNING, halting the node when it turns false),
then ``tick()``, then the post-condition scripts on SUCCESS or FAILURE; a
returned SKIPPED is passed to the parent but never stored. Halting goes
through :meth:`TreeNode.halt_node`, which runs ``_onHalted``.

Control and decorator bases reproduce ``resetChildren``/``haltChild``: a child
is halted only if it is RUNNING, and its status is reset to IDLE either way.
Leaf bases reproduce ``SyncActionNode`` (must never return RUNNING) and
``StatefulActionNode`` (``on_start`` / ``on_running`` / ``on_halted``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Iterator

from ...palette import NodeModel
from ...porttypes import blackboard_key
from ..blackboard import Blackboard, BlackboardError, convert
from ..errors import TickError
from ..script import ScriptRuntimeError
from ..status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Status, parse_status

if TYPE_CHECKING:  # pragma: no cover
    from ..tree import ExecTree

#: pre-condition attributes in BT.CPP's evaluation order, and post-conditions.
PRE_CONDITIONS = ("_failureIf", "_successIf", "_skipIf", "_while")
POST_CONDITIONS = ("_onHalted", "_onFailure", "_onSuccess", "_post")


class PortError(TickError):
    """``getInput``/``setOutput`` failed (missing port, missing entry, bad value)."""


class TreeNode:
    """One instantiated node. Subclasses implement :meth:`tick` and :meth:`halt`."""

    kind = "action"

    def __init__(self, name: str, registration_id: str, *, ports: dict[str, str] | None = None,
                 model: NodeModel | None = None, blackboard: Blackboard | None = None,
                 tree: "ExecTree | None" = None, path: str = "", full_path: str = "", uid: int = 0,
                 line: int | None = None):
        self.name = name
        self.registration_id = registration_id
        self.ports = ports or {}
        self.model = model
        self.blackboard = blackboard if blackboard is not None else Blackboard()
        self.tree = tree
        self.path = path or name
        self.full_path = full_path or name
        self.uid = uid
        self.line = line
        #: the parsed element this node was built from (:class:`toolkit.tree.model.Node`), when built from XML
        self.element = None
        self.status: Status = IDLE
        self.children: list[TreeNode] = []
        self.parent: TreeNode | None = None
        #: parsed scripts by condition index, or None when the node has none
        self.pre_scripts: list | None = None
        self.post_scripts: list | None = None

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.path} {self.status}>"

    def ancestors(self) -> Iterator["TreeNode"]:
        """The nodes above this one, its parent first."""
        parent = self.parent
        while parent is not None:
            yield parent
            parent = parent.parent

    def subtree(self) -> Iterator["TreeNode"]:
        """This node and every node below it, depth first."""
        yield self
        for child in self.children:
            yield from child.subtree()

    # --- the tick ---------------------------------------------------------------
    def execute_tick(self) -> Status:
        tree = self.tree
        hooks = tree.node_hooks if tree is not None else None
        if hooks:
            for hook in hooks:
                hook.node_entered(self)
        new = None
        if self.pre_scripts is not None:
            new = self._check_pre_conditions()
        if new is None and self.status is RUNNING and tree is not None and tree.watchdog is not None \
                and not self.children:
            new = tree.watchdog(self)    # a stalled leaf abandoned by the runtime validator: FAILURE
        if new is None:
            try:
                new = self.tick()
            except TickError:
                raise
            except (BlackboardError, ScriptRuntimeError, ValueError) as error:
                raise TickError(str(error), self.path, self.line) from error
        if self.post_scripts is not None and (new is SUCCESS or new is FAILURE):
            self._check_post_conditions(new)
        if new is not SKIPPED:
            self.set_status(new)
        if hooks:
            for hook in hooks:
                hook.node_returned(self, new)
        if new is FAILURE and tree is not None and tree.failure_interceptor is not None:
            # the runtime validator may splice a regenerated subtree in here and answer with its status
            replaced = tree.failure_interceptor(self)
            if replaced is not None:
                return replaced
        return new

    def tick(self) -> Status:  # pragma: no cover - abstract
        raise NotImplementedError

    def halt(self) -> None:
        """Stop whatever the node is doing; subclasses extend."""

    def halt_node(self) -> None:
        self.halt()
        if self.post_scripts is not None and self.post_scripts[0] is not None:
            self._run_script(self.post_scripts[0])

    # --- status -----------------------------------------------------------------
    def set_status(self, new: Status) -> None:
        if new is IDLE:
            raise TickError("a node may not set its own status to IDLE (a child returned IDLE?)",
                            self.path, self.line)
        prev = self.status
        self.status = new
        if prev is not new and self.tree is not None and self.tree.transition_observers:
            self.tree.notify_transition(self, prev, new)

    def reset_status(self) -> None:
        prev = self.status
        self.status = IDLE
        if prev is not IDLE and self.tree is not None and self.tree.transition_observers:
            self.tree.notify_transition(self, prev, IDLE)

    # --- wake-up (tickOnce re-ticks the root while a wake-up is pending) ---------
    def requires_wake_up(self) -> bool:
        return self.tree is not None

    def emit_wake_up_signal(self) -> None:
        if self.tree is not None:
            self.tree.wake_up = True

    # --- pre/post conditions -----------------------------------------------------
    def _run_script(self, script) -> Any:
        try:
            return script.evaluate(self.blackboard)
        except ScriptRuntimeError as error:
            raise TickError(f"script {script.source!r}: {error}", self.path, self.line) from error

    def _script_bool(self, script) -> bool:
        from ..script import to_bool

        try:
            return to_bool(self._run_script(script))
        except ScriptRuntimeError as error:
            raise TickError(f"script {script.source!r}: {error}", self.path, self.line) from error

    def _check_pre_conditions(self) -> Status | None:
        status = self.status
        for index, script in enumerate(self.pre_scripts):
            if script is None:
                continue
            if status is IDLE or status is SKIPPED:
                if self._script_bool(script):
                    if index == 0:
                        return FAILURE
                    if index == 1:
                        return SUCCESS
                    if index == 2:
                        return SKIPPED
                elif index == 3:
                    return SKIPPED
            elif status is RUNNING and index == 3:
                if not self._script_bool(script):
                    self.halt_node()
                    return SKIPPED
        return None

    def _check_post_conditions(self, status: Status) -> None:
        scripts = self.post_scripts
        if status is SUCCESS and scripts[2] is not None:
            self._run_script(scripts[2])
        elif status is FAILURE and scripts[1] is not None:
            self._run_script(scripts[1])
        if scripts[3] is not None:
            self._run_script(scripts[3])

    # --- ports --------------------------------------------------------------------
    def _port_type(self, port: str) -> str | None:
        if self.model is None:
            return None
        model_port = self.model.ports.get(port)
        return None if model_port is None else model_port.type

    def raw_port(self, port: str) -> str | None:
        """The attribute as written, else the manifest default, else None."""
        raw = self.ports.get(port)
        if raw is None and self.model is not None:
            model_port = self.model.ports.get(port)
            if model_port is not None:
                raw = model_port.default
        return raw

    def get_input(self, port: str, type_name: str | None = "") -> Any:
        """BT.CPP's ``getInput``: a literal converted to the port type, or the entry a ``{key}`` names.

        Raises :class:`PortError` where ``getInput`` returns an error.
        """
        raw = self.ports.get(port)
        if raw is None:
            model_port = self.model.ports.get(port) if self.model is not None else None
            if model_port is None:
                raise PortError(f"getInput(): the node has no port [{port}]", self.path, self.line)
            if model_port.default is None:
                raise PortError(f"missing input port [{port}]: neither the XML nor the model gives a value",
                                self.path, self.line)
            raw = model_port.default
        if type_name == "":
            type_name = self._port_type(port)
        key = _pointer_key(raw, port)
        try:
            if key is None:
                return _convert_port(raw, type_name)
            entry = self.blackboard.find(key)
            if entry is None or entry.value is None:
                raise PortError(f"getInput() failed: the blackboard has no value for [{port}] remapped to [{key}]",
                                self.path, self.line)
            value = entry.value
            if isinstance(value, str) and type_name not in (None, "any", "string"):
                return _convert_port(value, type_name)
            return value
        except (BlackboardError, ValueError) as error:
            raise PortError(f"getInput() of port [{port}]: {error}", self.path, self.line) from error

    def input_or(self, port: str, fallback: Any) -> Any:
        """The port's value, or ``fallback`` where BT.CPP ignores a failed ``getInput``."""
        try:
            return self.get_input(port)
        except PortError:
            return fallback

    def set_output(self, port: str, value: Any) -> bool:
        """BT.CPP's ``setOutput``; False where it returns an error."""
        raw = self.raw_port(port)
        if raw is None:
            return False
        if raw in ("{=}", "="):
            key = port
        else:
            key = blackboard_key(raw)
            if key is None:
                return False
        try:
            self.blackboard.set(key, value, self._port_type(port))
        except BlackboardError as error:
            raise PortError(f"setOutput() of port [{port}]: {error}", self.path, self.line) from error
        return True


def _pointer_key(raw: str, port: str) -> str | None:
    if raw == "{=}":
        return port
    return blackboard_key(raw)


def _convert_port(text: str, type_name: str | None) -> Any:
    if type_name == "NodeStatus":
        return parse_status(text)
    if type_name is None or type_name == "any":
        return text
    return convert(text, type_name if type_name in ("int", "unsigned", "double", "bool") else "string")


# --- kinds -------------------------------------------------------------------------
class ControlNode(TreeNode):
    kind = "control"

    def halt(self) -> None:
        self.reset_children()
        self.reset_status()

    def reset_children(self) -> None:
        for child in self.children:
            if child.status is RUNNING:
                child.halt_node()
            child.reset_status()

    def halt_child(self, index: int) -> None:
        child = self.children[index]
        if child.status is RUNNING:
            child.halt_node()
        child.reset_status()

    def halt_children(self, first: int = 0) -> None:
        for index in range(first, len(self.children)):
            self.halt_child(index)


class DecoratorNode(TreeNode):
    kind = "decorator"

    @property
    def child(self) -> TreeNode:
        return self.children[0]

    def halt(self) -> None:
        self.reset_child()
        self.reset_status()

    def reset_child(self) -> None:
        child = self.children[0]
        if child.status is RUNNING:
            child.halt_node()
        child.reset_status()

    halt_child = reset_child

    def execute_tick(self) -> Status:
        status = TreeNode.execute_tick(self)
        child = self.children[0]
        if child.status is SUCCESS or child.status is FAILURE:
            child.reset_status()
        return status


class SyncActionNode(TreeNode):
    """A leaf that finishes within its tick (BT.CPP refuses RUNNING from it)."""

    kind = "action"

    def execute_tick(self) -> Status:
        status = TreeNode.execute_tick(self)
        if status is RUNNING and self.status is RUNNING:   # (a subtree spliced in for it may run)
            raise TickError("a synchronous action must never return RUNNING", self.path, self.line)
        return status

    def halt(self) -> None:
        pass


class ConditionNode(TreeNode):
    kind = "condition"

    def halt(self) -> None:
        pass


class StatefulActionNode(TreeNode):
    """A leaf with ``on_start`` / ``on_running`` / ``on_halted`` (BT.CPP's StatefulActionNode)."""

    kind = "action"

    def tick(self) -> Status:
        prev = self.status
        if prev is IDLE:
            new = self.on_start()
            if new is IDLE:
                raise TickError("on_start() must not return IDLE", self.path, self.line)
            return new
        if prev is RUNNING:
            new = self.on_running()
            if new is IDLE:
                raise TickError("on_running() must not return IDLE", self.path, self.line)
            return new
        return prev

    def halt(self) -> None:
        if self.status is RUNNING:
            self.on_halted()
        self.reset_status()

    def on_start(self) -> Status:  # pragma: no cover - abstract
        raise NotImplementedError

    def on_running(self) -> Status:  # pragma: no cover - abstract
        raise NotImplementedError

    def on_halted(self) -> None:
        pass
