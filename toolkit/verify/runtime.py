"""The runtime validator: repair a running tree when a failure is about to reach its root.

BTGenBot-2 described this second validator but did not release it. Ours
attaches to an :class:`~toolkit.execute.tree.ExecTree` as its
``failure_interceptor``, so it sees every node that returns FAILURE, at the
moment it returns, before any parent has acted on it:

1. **Will a local recovery absorb it?** :func:`escapes` walks up from the node
   with the live state of each ancestor: a Fallback with a later child, a
   RetryUntilSuccessful or RecoveryNode with attempts left, an Inverter,
   ForceSuccess, IfThenElse/WhileDoElse condition with an else branch, a
   Parallel or RoundRobin that has not reached its failure count absorbs it; a
   Sequence, SubTree, Timeout, Repeat... passes it on. An absorbed failure
   triggers nothing: the tree's own recovery logic runs as written. The
   prediction is made when the failure happens, so two cases are out of its
   sight: a Fallback whose remaining alternatives all turn out SKIPPED, and a
   ParallelAll that fails only once its last child finishes; there the control
   node's own failure is offered the repair (2).
2. **Only a failure that would make the root FAIL is repaired.** Leaves
   (actions and conditions) are offered the repair first. A control node's
   failure is offered one only when nothing below it was offered one in the
   same tick: it failed on its own (a RoundRobin without ``wrap_around`` that
   reached its last child, a Timeout that ran out, a Fallback whose remaining
   alternatives were all SKIPPED, a ParallelAll that failed when its last
   child finished); then the control node, finished and halted, is what is
   replaced.
3. **The repair.** The failure record (node path, ancestors, resolved ports,
   blackboard snapshot, the reason the skill gave, e.g. "corridor
   north_passage blocked") and the task context go to the generator as a
   ``repair`` request (:class:`~toolkit.generators.base.GenerationRequest`),
   with the current tree as XML. The answer is a document whose main tree
   holds one subtree; it must pass the inference-time validator against the
   prompt's action list.
4. **What is replaced (the policy).** The smallest subtree that contains the
   failure and is safe to replace is the failing leaf itself: it has just
   finished, so no RUNNING state is lost, and no sibling is touched (a
   Parallel's other branches keep running, a ReactiveSequence keeps its
   checks). The new subtree is built in the leaf's place with the leaf's
   blackboard (:func:`toolkit.execute.build.graft`), ticked at once, and its
   status is what the parent sees instead of the FAILURE. The world is not
   reset and nothing before the leaf runs again. The tree's XML is updated
   the same way, so a second repair sees the first.
5. **Stalls (optional).** A leaf that stays RUNNING never fails, so nothing
   above would see it. With ``stall_s`` set, a watchdog halts a leaf that has
   been RUNNING for longer than ``stall_s`` simulated seconds and makes it
   return FAILURE (reason ``stalled: RUNNING for ...``); from there the
   failure is treated like any other: absorbed by the tree's own recovery, or
   repaired. Off by default, since it changes what the tree does (it acts as
   an implicit Timeout around every leaf): set it above the longest
   legitimate action (a long drive), as a robot's watchdog would be.
6. **Bounded and logged.** At most ``max_repairs`` repairs per episode (default
   2); every attempt, accepted or not, is a :class:`Repair` with the reason,
   the XML before and after, the validator's diagnostics and the time the
   generator took. A refused repair lets the FAILURE propagate as it would
   have.
"""

from __future__ import annotations

import copy
import time
from dataclasses import asdict, dataclass, field
from typing import Any

from ..execute.nodes.base import TreeNode
from ..execute.status import FAILURE, RUNNING, Status
from ..execute.trace import ancestor_paths, resolved_ports
from ..tree.model import Document, Node
from ..tree.parse import parse_document
from ..tree.serialize import serialize, serialize_node

SEQUENCE_LIKE = frozenset({"Sequence", "SequenceWithMemory", "ReactiveSequence", "AsyncSequence",
                           "PipelineSequence"})
FALLBACK_LIKE = frozenset({"Fallback", "ReactiveFallback", "AsyncFallback"})
#: decorators and controls that hand a child's FAILURE to their own parent unchanged
PASS_THROUGH = frozenset({"SubTree", "Timeout", "Delay", "Repeat", "KeepRunningUntilFailure", "RunOnce",
                          "Precondition", "ForceFailure", "RateController", "DistanceController", "SingleTrigger",
                          "Switch2", "Switch3", "Switch4", "Switch5", "Switch6", "LoopInt", "LoopDouble",
                          "LoopString", "LoopBool", "SkipUnlessUpdated", "WaitValueUpdate"})
ABSORBING = frozenset({"Inverter", "ForceSuccess"})
DEFAULT_MAX_REPAIRS = 2


def _child_index(parent: TreeNode, child: TreeNode) -> int:
    for index, node in enumerate(parent.children):
        if node is child:
            return index
    return -1


def _absorbs(parent: TreeNode, child: TreeNode) -> bool:
    """Does ``parent`` turn ``child``'s FAILURE, returned now, into something other than FAILURE?"""
    kind = parent.registration_id
    index = _child_index(parent, child)
    count = len(parent.children)
    if kind in SEQUENCE_LIKE or kind in PASS_THROUGH:
        return False
    if kind in FALLBACK_LIKE:
        return index < count - 1
    if kind in ABSORBING:
        return True
    if kind == "RetryUntilSuccessful":
        attempts = int(parent.input_or("num_attempts", 1))
        return attempts == -1 or getattr(parent, "tries", 0) + 1 < attempts
    if kind == "RecoveryNode":
        return index == 0 and getattr(parent, "retries", 0) < int(parent.input_or("number_of_retries", 1))
    if kind in ("IfThenElse", "WhileDoElse"):
        return index == 0 and count == 3
    if kind == "RoundRobin":
        return getattr(parent, "failed", 0) + 1 < count
    if kind == "Parallel":
        from ..execute.nodes.controls import _threshold

        required_success = _threshold(int(parent.input_or("success_count", -1)), count)
        required_failure = _threshold(int(parent.input_or("failure_count", 1)), count)
        failures = getattr(parent, "failure_count", 0) + 1
        if getattr(parent, "success_count", 0) >= required_success:
            return True
        return not (count - failures < required_success or failures == required_failure)
    if kind == "ParallelAll":
        from ..execute.nodes.controls import _threshold

        threshold = _threshold(int(parent.input_or("max_failures", 1)), count)
        completes = len(getattr(parent, "completed", ())) + 1 >= count
        return not (completes and getattr(parent, "failure_count", 0) + 1 >= threshold)
    if kind == "TryCatch":
        return index < count - 1
    return True   # a node we cannot reason about: leave its failure to the tree


def escapes(node: TreeNode) -> bool:
    """Would ``node``'s FAILURE, returned now, make the root return FAILURE?"""
    child, parent = node, node.parent
    while parent is not None:
        if _absorbs(parent, child):
            return False
        child, parent = parent, parent.parent
    return True


@dataclass
class Repair:
    """One repair attempt, accepted or not."""

    tick: int
    time_ms: float
    path: str
    node: str
    reason: str | None
    before: str
    after: str | None = None
    accepted: bool = False
    error: str | None = None
    diagnostics: list[dict] = field(default_factory=list)
    generation_seconds: float = 0.0
    #: the tree's XML once the repair was spliced in
    tree: str | None = None

    def to_json(self) -> dict:
        return asdict(self)


def _find_parent(document: Document, target: Node) -> tuple[Node | None, int]:
    """The element holding ``target`` as a child (by identity), and its index there."""
    stack = [tree for tree in document.trees]
    while stack:
        element = stack.pop()
        for index, child in enumerate(element.children):
            if child is target:
                return element, index
            stack.append(child)
    return None, -1


def failure_record(node: TreeNode, tree) -> dict[str, Any]:
    """What a repair request's ``### Failure:`` block says about ``node``'s failure in ``tree``; a control
    node has no skill to say why, so its reason says that it failed on its own."""
    reason = getattr(node, "failure_reason", None)
    if reason is None and node.children:
        reason = f"{node.registration_id} returned FAILURE on its own: no node below it failed in this tick"
    return {"path": node.path, "node": node.registration_id, "name": node.name,
            "ancestors": ancestor_paths(node), "ports": resolved_ports(node),
            "blackboard": node.blackboard.snapshot(), "reason": reason,
            "tick": tree.tick_count, "time_ms": tree.clock.now_ms()}


def replacement_of(answer_xml: str) -> tuple[Document, Node]:
    """The repair answer's document and the single subtree its main tree holds."""
    document = parse_document(answer_xml)
    tree_id = "Repair" if document.tree("Repair") is not None else document.main_tree_id()
    tree = document.tree(tree_id) if tree_id else document.trees[0]
    if tree is None or len(tree.children) != 1:
        raise ValueError("the repair's main tree must hold exactly one subtree")
    return document, tree.children[0]


class RuntimeValidator:
    """Attach to a running tree; repair failures that would reach the root (see the module docstring)."""

    def __init__(self, generator, task, *, max_repairs: int = DEFAULT_MAX_REPAIRS, time_budget_s: float = 120.0,
                 seed: int = 0, temperature: float = 0.0, stall_s: float | None = None):
        if stall_s is not None and not stall_s > 0:
            raise ValueError("stall_s must be a positive number of seconds")
        self.generator = generator
        self.task = task
        self.max_repairs = max_repairs
        self.stall_s = stall_s
        #: leaf -> simulated time (ms) it started RUNNING, for the stall watchdog
        self._running_since: dict[int, float] = {}
        self.stalls = 0
        self.time_budget_s = time_budget_s
        self.seed = seed
        self.temperature = temperature
        self.repairs: list[Repair] = []
        self.tree = None
        self.document: Document | None = None
        self.palette = None
        self.skills = None
        self.request = None
        #: the nodes offered a repair in tick ``_offered_tick`` (a failure is offered once, where it starts)
        self._offered: list[TreeNode] = []
        self._offered_tick = -1

    # --- wiring ----------------------------------------------------------------------
    def attach(self, tree, document: Document, palette, skills) -> None:
        from ..generators.base import request_for_task

        self.tree, self.document, self.palette, self.skills = tree, copy.deepcopy(document), palette, skills
        # nodes point at their elements in the document they were built from; keep the copy in step
        self._elements = dict(zip(map(id, _walk_document(document)), _walk_document(self.document)))
        self.request = request_for_task(self.task, seed=self.seed, temperature=self.temperature,
                                        time_budget_s=self.time_budget_s)
        tree.failure_interceptor = self.intercept
        if self.stall_s is not None:
            tree.watchdog = self.watch
            tree.transition_observers.append(self._on_transition)

    def detach(self) -> None:
        if self.tree is None:
            return
        if self.tree.failure_interceptor == self.intercept:
            self.tree.failure_interceptor = None
        if self.tree.watchdog == self.watch:
            self.tree.watchdog = None
        if self._on_transition in self.tree.transition_observers:
            self.tree.transition_observers.remove(self._on_transition)

    # --- the stall watchdog ----------------------------------------------------------
    def _on_transition(self, node: TreeNode, prev: Status, new: Status) -> None:
        if node.children:
            return
        if new is RUNNING:
            self._running_since.setdefault(id(node), self.tree.clock.now_ms())
        else:
            self._running_since.pop(id(node), None)

    def watch(self, node: TreeNode) -> Status | None:
        since = self._running_since.get(id(node))
        now = self.tree.clock.now_ms()
        if since is None or now - since <= self.stall_s * 1000.0:
            return None
        node.halt_node()
        node.failure_reason = (f"stalled: RUNNING for {(now - since) / 1000.0:.1f} s "
                               f"(the watchdog allows {self.stall_s:g} s)")
        self.stalls += 1
        return FAILURE

    # --- the splice point --------------------------------------------------------------
    def intercept(self, node: TreeNode) -> Status | None:
        if len(self.repairs) >= self.max_repairs or not escapes(node):
            return None
        if self._offered_tick != self.tree.tick_count:
            self._offered, self._offered_tick = [], self.tree.tick_count
        if node.children and any(node is above for offered in self._offered for above in offered.ancestors()):
            return None   # the failure started in a node below, which was offered the repair
        self._offered.append(node)
        element = self._elements.get(id(node.element)) if node.element is not None else None
        if element is None:
            return None
        failure = failure_record(node, self.tree)
        repair = Repair(self.tree.tick_count, self.tree.clock.now_ms(), node.path, node.registration_id,
                        failure["reason"], before=serialize_node(element))
        self.repairs.append(repair)
        new = self._regenerate(node, element, repair, failure)
        if new is None:
            return None
        node.repaired = True
        return new.execute_tick()

    def _regenerate(self, node: TreeNode, element: Node, repair: Repair, failure: dict) -> TreeNode | None:
        from dataclasses import replace

        from ..bench.attempt import call_with_budget
        from ..execute.build import graft
        from ..execute.errors import ExecutionError
        from .validator import ValidationOptions, validate_text

        current = serialize(self.document)
        request = replace(self.request, kind="repair", failure=failure, tree=current,
                          seed=self.seed + len(self.repairs), prompt=None)
        request.prompt = request.rendered_prompt()
        started = time.perf_counter()
        result, error = call_with_budget(lambda: self.generator(request), self.time_budget_s)
        repair.generation_seconds = time.perf_counter() - started
        if error is None and result is not None and result.error and not result.candidates:
            error = result.error
        candidate = None if error or result is None else next((c for c in result.candidates if c.xml), None)
        if candidate is None:
            repair.error = error or "R002: the generator returned no tree"
            return None
        repair.after = candidate.xml
        report = validate_text(candidate.xml, self.palette,
                               options=ValidationOptions(actions=set(self.task.actions)))
        if not report.valid:
            repair.error = "the repair is not a valid tree over the offered actions"
            repair.diagnostics = [d.to_dict() for d in report.errors]
            return None
        try:
            answer, subtree = replacement_of(candidate.xml)
            new = graft(self.tree, node, answer, subtree, self.palette, skills=self.skills)
        except (ValueError, ExecutionError) as exc:
            repair.error = f"the repair cannot be spliced in: {exc}"
            return None
        repair.after = serialize_node(subtree)
        holder, index = _find_parent(self.document, element)
        if holder is not None:
            spliced = copy.deepcopy(subtree)
            holder.children[index] = spliced
            for old_new in zip(_walk(subtree), _walk(spliced)):
                self._elements[id(old_new[0])] = old_new[1]
        repair.tree = serialize(self.document)
        repair.accepted = True
        return new


def _walk(element: Node):
    yield element
    for child in element.children:
        yield from _walk(child)


def _walk_document(document: Document):
    for tree in document.trees:
        yield from _walk(tree)
