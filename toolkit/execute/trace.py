"""The tracing logger: every status transition, every failure, and an episode summary.

:class:`Tracer` attaches to an :class:`~.tree.ExecTree` and records

* a **transition** each time a node's status changes (tick number, simulated
  time, UID, node path, previous and new status) -- the same events BT.CPP's
  loggers see, including the resets to IDLE;
* a **failure record** each time a node *originates* a FAILURE (a leaf or
  condition failing, a Timeout expiring, a ``_failureIf``, a Parallel giving
  up -- not a parent merely passing a child's failure on), with its ancestors,
  its resolved ports, a snapshot of the blackboard, and, once the tick is over,
  which ancestor absorbed it (``absorbed_by``) and whether that was a local
  recovery (Fallback, RetryUntilSuccessful, RecoveryNode, TryCatch, RoundRobin)
  or the failure reached the root;
* a **summary** per episode: ticks, failures, the failure that reached the
  root, and how many failures were absorbed by a local recovery.

Output is JSON Lines (one object per line, ``"type"`` first) and, optionally,
a ``.btlog`` file that Groot2 replays (BT.CPP's FileLogger2 format, see
:mod:`.btlog`), with simulated time as the timestamps.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from typing import IO, Any

from .blackboard import _jsonable
from .nodes.base import PortError, TreeNode
from .status import FAILURE, Status
from .tree import ExecTree

#: node types whose absorbing a child's failure counts as a local recovery
RECOVERY_TYPES = frozenset({"Fallback", "AsyncFallback", "ReactiveFallback", "RetryUntilSuccessful",
                            "RecoveryNode", "TryCatch", "RoundRobin"})


@dataclass
class FailureRecord:
    tick: int
    time_ms: float
    uid: int
    path: str
    node: str
    name: str
    ancestors: list[str]
    ports: dict[str, Any]
    blackboard: dict[str, Any]
    #: filled when the tick ends: the first ancestor that did not fail in turn
    absorbed_by: str | None = None
    absorber: str | None = None
    recovered: bool = False
    reached_root: bool = False
    #: why a skill failed, when it says (``node.failure_reason``: "cube slipped", "path blocked"...)
    reason: str | None = None
    #: the runtime validator replaced the node with a regenerated subtree instead of passing the failure on
    repaired: bool = False

    def to_json(self) -> dict:
        return {"type": "failure", **asdict(self)}


@dataclass
class EpisodeSummary:
    ticks: int = 0
    root_ticks: int = 0
    time_ms: float = 0.0
    status: str | None = None
    transitions: int = 0
    failures: int = 0
    absorbed: int = 0
    recovered_locally: int = 0
    #: the failure record whose failure reached the root (the last one, if several)
    root_failure: dict | None = None
    error: str | None = None
    failure_paths: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return {"type": "summary", **asdict(self)}


def resolved_ports(node: TreeNode) -> dict[str, Any]:
    """Each port's value as the node would read it now (or why it cannot be read)."""
    names = list(node.model.ports) if node.model is not None else []
    names += [name for name in node.ports if name not in names]
    out: dict[str, Any] = {}
    for name in names:
        port = node.model.ports.get(name) if node.model is not None else None
        if port is not None and not port.is_input:
            out[name] = {"output": node.raw_port(name)}
            continue
        try:
            out[name] = _jsonable(node.get_input(name))
        except PortError as error:
            out[name] = {"error": error.message}
        except Exception as error:  # a port value the node itself could not read
            out[name] = {"error": str(error)}
    return out


def ancestor_paths(node: TreeNode) -> list[str]:
    """The paths of ``node``'s ancestors, root first."""
    return [ancestor.path for ancestor in node.ancestors()][::-1]


class Tracer:
    """Observe a tree; write JSONL (and a .btlog) as it runs; keep records for the summary."""

    def __init__(self, tree: ExecTree, *, jsonl: str | os.PathLike | IO[str] | None = None,
                 btlog: str | os.PathLike | None = None, palette=None, keep_transitions: bool = True,
                 snapshot_blackboard: bool = True):
        self.tree = tree
        self.keep_transitions = keep_transitions
        self.snapshot_blackboard = snapshot_blackboard
        self.transitions: list[dict] = []
        #: the last status other than IDLE each node reached (path -> status), for diagrams
        self.last_status: dict[str, str] = {}
        self.failures: list[FailureRecord] = []
        self.summary = EpisodeSummary()
        self._transition_count = 0
        self._stack: list[list] = []          # [node, a child failed]
        self._returns: list[tuple[TreeNode, Status]] = []
        self._pending: list[tuple[FailureRecord, TreeNode, int]] = []
        self._own_file = False
        self._out: IO[str] | None = None
        if jsonl is not None:
            if hasattr(jsonl, "write"):
                self._out = jsonl
            else:
                self._out = open(jsonl, "w", encoding="utf-8")
                self._own_file = True
        self._btlog = None
        if btlog is not None:
            from .btlog import BtlogWriter, log_tree

            self._btlog = BtlogWriter(btlog, log_tree(tree, palette), 0)
        tree.transition_observers.append(self._on_transition)
        tree.node_hooks.append(self)
        tree.tick_observers.append(self)

    # --- output ----------------------------------------------------------------------
    def _emit(self, record: dict) -> None:
        if self._out is not None:
            self._out.write(json.dumps(record, separators=(",", ":")) + "\n")

    def _on_transition(self, node: TreeNode, prev: Status, new: Status) -> None:
        time_ms = self.tree.clock.now_ms()
        record = {"type": "transition", "tick": self.tree.tick_count, "time_ms": time_ms, "uid": node.uid,
                  "path": node.path, "prev": prev.value, "status": new.value}
        self._transition_count += 1
        if new.value != "IDLE":
            self.last_status[node.path] = new.value
        if self.keep_transitions:
            self.transitions.append(record)
        self._emit(record)
        if self._btlog is not None:
            self._btlog.transition(int(round(time_ms * 1000)), node.uid, prev.value, new.value)

    # --- node hooks --------------------------------------------------------------------
    def node_entered(self, node: TreeNode) -> None:
        self._stack.append([node, False])

    def node_returned(self, node: TreeNode, status: Status) -> None:
        frame = self._stack.pop() if self._stack else [node, False]
        self._returns.append((node, status))
        if status is FAILURE:
            if self._stack:
                self._stack[-1][1] = True
            if not frame[1]:
                self._record_failure(node)

    def _record_failure(self, node: TreeNode) -> None:
        ancestors = ancestor_paths(node)
        record = FailureRecord(self.tree.tick_count, self.tree.clock.now_ms(), node.uid, node.path,
                               node.registration_id, node.name, ancestors, resolved_ports(node),
                               node.blackboard.snapshot() if self.snapshot_blackboard else {},
                               reason=getattr(node, "failure_reason", None))
        self.failures.append(record)
        self._pending.append((record, node, len(self._returns) - 1))

    # --- tick boundaries --------------------------------------------------------------------
    def tick_started(self, tree: ExecTree) -> None:
        self._stack.clear()
        self._returns.clear()

    def tick_finished(self, tree: ExecTree, status: Status) -> None:
        self._resolve_pending()
        self.summary.status = status.value
        self._refresh_summary()

    def tick_aborted(self, tree: ExecTree, error: Exception) -> None:
        self._resolve_pending()
        self.summary.error = str(error)
        self._refresh_summary()

    def _resolve_pending(self) -> None:
        for record, node, index in self._pending:
            self._absorb(record, node, index)
            self._emit(record.to_json())
        self._pending.clear()

    def _absorb(self, record: FailureRecord, node: TreeNode, index: int) -> None:
        """Walk up from the failing node: the first ancestor not to return FAILURE absorbed it."""
        if getattr(node, "repaired", False):
            record.repaired = record.recovered = True
            record.absorbed_by, record.absorber = node.path, "runtime repair"
            return
        parent = node.parent
        position = index
        while parent is not None:
            answer = None
            for later in range(position + 1, len(self._returns)):
                if self._returns[later][0] is parent:
                    answer, position = self._returns[later][1], later
                    break
            if answer is None:       # the ancestor did not return (the tick was aborted)
                return
            if answer is not FAILURE:
                record.absorbed_by = parent.path
                record.absorber = parent.registration_id
                record.recovered = parent.registration_id in RECOVERY_TYPES
                return
            parent = parent.parent
        record.reached_root = True

    def _refresh_summary(self) -> None:
        summary = self.summary
        summary.ticks = self.tree.tick_count
        summary.root_ticks = self.tree.root_ticks
        summary.time_ms = self.tree.clock.now_ms()
        summary.transitions = self._transition_count
        summary.failures = len(self.failures)
        summary.absorbed = sum(1 for f in self.failures if f.absorbed_by is not None)
        summary.recovered_locally = sum(1 for f in self.failures if f.recovered)
        summary.failure_paths = [f.path for f in self.failures]
        reached = [f for f in self.failures if f.reached_root]
        summary.root_failure = reached[-1].to_json() if reached else None

    # --- end ---------------------------------------------------------------------------------
    def close(self) -> EpisodeSummary:
        """Write the summary line, close files, detach from the tree."""
        self._refresh_summary()
        self._emit(self.summary.to_json())
        if self._out is not None:
            self._out.flush()
            if self._own_file:
                self._out.close()
            self._out = None
        if self._btlog is not None:
            self._btlog.close()
            self._btlog = None
        tree = self.tree
        if self._on_transition in tree.transition_observers:
            tree.transition_observers.remove(self._on_transition)
        if self in tree.node_hooks:
            tree.node_hooks.remove(self)
        if self in tree.tick_observers:
            tree.tick_observers.remove(self)
        return self.summary

    def __enter__(self) -> "Tracer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
