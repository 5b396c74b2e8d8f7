"""Training mixes: one-shot and repair records derived from a dataset's training split.

``btgen synth`` writes zero-shot records only, so a model trained on them has never seen the two
other prompts the suite sends: ``--shots 1`` (a worked example before the task) and the runtime
repair request of error recovery (``--er``). :func:`build_mix` adds both, from the same records:

* **one-shot**: a record's prompt with its nearest *other* training record as the worked example,
  chosen exactly as inference chooses it (:func:`toolkit.generators.corpus.nearest_examples`,
  same palette preferred), and never a record with the same tree;
* **repair** (``repair: retry``): the record's tree runs in the executor with leaves that succeed,
  except one action leaf whose failure would reach the root; it fails once, with a failure reason
  the simulator gives for that primitive (slipped grasp, stalled base, ...). The prompt is the
  repair request the runtime validator would send at that moment (the current tree and the failure
  record, built by the same :func:`toolkit.verify.runtime.failure_record`), and the answer is the
  recovery transient faults call for: the failing leaf inside a ``RetryUntilSuccessful``;
* **repair** (``repair: recovery``): retrying does not get a robot through a jammed door or past a
  missing object; the dataset's own trees know what does. A record whose tree holds a ``Fallback``
  (or ``ReactiveFallback``) whose first child is an action leaf loses that fallback: the leaf stands
  alone in its place. That leaf then fails in the executor as above, and the answer is the fallback
  the record's author wrote, so splicing the answer in gives back the original tree.
* **repair** (``repair: precondition``): a step that fails because the step before it is missing:
  ``Place`` or ``Stack`` without the ``Pick`` of the same cube ("the gripper does not hold ..."),
  ``Charge`` without ``GoToDock`` ("not at the dock"), ``OpenDoor`` without the ``MoveTo`` that
  brings the robot to it ("out of reach"). A record whose tree has such a pair in a sequence loses
  the first step; the second fails with the simulator's reason, and the answer is the pair, a
  ``Sequence``, so splicing it in gives back the original tree. Retries and fallbacks cannot
  answer these failures, and the adapter trained without such records answered them so.

Records keep the source's fields; ``kind`` says ``one-shot`` or ``repair`` (``repair`` says which of
the two) and ``derived_from`` names the source record. The test split is never read, so held-out text metrics stay zero-shot.
Randomness: record ``i`` of kind ``k`` uses ``random.Random(f"{seed}:{k}:{i}")``.
"""

from __future__ import annotations

import copy
import json
import random
from pathlib import Path
from typing import Callable, Iterable

from ..errors import BtgenError, error
from ..generators.prompt import REPAIR_INSTRUCTION, parse_alpaca_input, repair_input
from ..tree.model import Document, Node
from ..tree.parse import parse_document
from ..tree.serialize import serialize, serialize_node

#: attempts in the repair answer's RetryUntilSuccessful
REPAIR_ATTEMPTS = 3
#: failure reasons by primitive, in the simulator's words; ``{port}`` is the leaf's port value
REASONS: dict[str, tuple[str, ...]] = {
    "Pick": ("{object} slipped from the gripper (rose 0.0 cm of 23.1 cm)",
             "the fingers closed without grasping {object}"),
    "Place": ("{object} did not come to rest on {target} (it is on table)",),
    "Stack": ("{object} did not stay on {on} (the stack toppled)",),
    "MoveArmTo": ("timed out while moving to {pose}",),
    "DetectObject": ("no matching object in view",),
    "MoveTo": ("the base has not moved for 3 s", "timed out after 60.0 s"),
    "GoToDock": ("the base has not moved for 3 s",),
    "FollowPath": ("the base has not moved for 3 s",),
    "OpenDoor": ("timed out after 20.0 s",),
}


#: failures a retry cannot get past, in the simulator's own words (``toolkit/sim``), for recovery
#: records: the tree's fallback is the answer because the first way is shut, not because it slipped
PERSISTENT_REASONS: dict[str, tuple[str, ...]] = {
    "Pick": ("{object} is not on the table (not found)",),
    "Place": ("{target} is full",),
    "Stack": ("{on} is not on the table (not found)",),
    "DetectObject": ("no matching object in view",),
    "MoveTo": ("no path to {location}: no path: every way to the goal is blocked in the costmap",
               "no path to {location}: the planner failed (planner_failure fault)",
               "path blocked 1.8 m ahead: corridor 2 is blocked"),
    "GoToDock": ("no path to dock: the planner failed (planner_failure fault)",),
    "FollowPath": ("path blocked 1.8 m ahead: corridor 2 is blocked",),
    "OpenDoor": ("door {door} is jammed",),
}


#: a failing step -> the simulator's reason when its set-up step (the palette's ``after``: ``Pick``
#: before ``Place``, ``GoToDock`` before ``Charge``) is missing: ``{port}`` is the failing leaf's
#: port value, ``{distance}`` a distance in metres
PRECONDITIONS: dict[str, str] = {
    "Place": "the gripper does not hold {object}",
    "Stack": "the gripper does not hold {object}",
    "Charge": "not at the dock ({distance} m away)",
    "OpenDoor": "door {door} is out of reach ({distance} m away, reach 1.5 m)",
}


def _reason(name: str, ports: dict, rng: random.Random, table: dict[str, tuple[str, ...]] = REASONS) -> str | None:
    options = table.get(name)
    if not options:
        return None
    try:
        return rng.choice(options).format(**{k: v for k, v in ports.items()})
    except (KeyError, IndexError):
        return None


#: controls whose first child's failure the later children recover from (the recovery records' source)
RECOVERY_CONTROLS = ("Fallback", "ReactiveFallback")


def _escaping_failure(document: Document, palette, is_chosen: Callable, reason: str | None) -> dict | None:
    """Tick ``document`` with leaves that succeed, except the leaf ``is_chosen(tree_node)`` picks,
    which fails once with ``reason``; the failure record at that moment if the failure would reach
    the root (what the runtime validator sends), else None (absorbed, never ticked, or not buildable)."""
    from ..execute.build import build_tree
    from ..execute.errors import ExecutionError
    from ..execute.skills import Skill
    from ..execute.status import FAILURE, SUCCESS
    from ..verify.runtime import escapes, failure_record
    from .pipeline import leaf_skills, tick_to_end

    state: dict = {}

    class FailOnce(Skill):
        """Succeeds, except the chosen leaf the first time it is ticked."""

        def on_start(self, node):
            if is_chosen(node) and not state.get("failed"):
                state["failed"] = True
                node.failure_reason = reason
                return FAILURE
            return SUCCESS

    try:
        tree = build_tree(document, palette, skills=leaf_skills(palette, FailOnce))
    except ExecutionError:
        return None
    captured: list[dict] = []

    def intercept(failed):
        if is_chosen(failed) and escapes(failed) and not captured:
            captured.append(failure_record(failed, tree))
        return None

    tree.failure_interceptor = intercept
    try:
        tick_to_end(tree)
    except ExecutionError:
        return None
    return captured[0] if captured else None


def _repair_answer(subtree: Node) -> str:
    """The repair document holding ``subtree`` (the runtime validator's answer format)."""
    return serialize(parse_document('<root BTCPP_format="4"><BehaviorTree ID="Repair">'
                                    f"{serialize_node(subtree)}</BehaviorTree></root>"))


def _repair_record(record: dict, current: Document, failure: dict, answer: Node, kind: str) -> dict:
    """The repair record derived from ``record``: the request the runtime validator would send for
    ``failure`` in the ``current`` tree, answered with the subtree ``answer``; ``kind`` names the repair."""
    return {**record, "instruction": REPAIR_INSTRUCTION,
            "input": repair_input(record["input"], serialize(current), failure),
            "output": _repair_answer(answer), "kind": "repair", "repair": kind, "derived_from": record.get("id")}


def _is_action_leaf(node: Node, palette) -> bool:
    model = palette.get(node.type_id or "")
    return not node.children and not node.is_subtree and model is not None and model.kind == "action" \
        and not model.builtin


def repair_record(record: dict, palette, rng: random.Random) -> dict | None:
    """A retry repair record for one source record, or None when no action leaf's failure reaches the root."""
    from ..execute.build import build_tree
    from ..execute.errors import ExecutionError
    from ..execute.skills import Skill
    from .pipeline import leaf_skills

    document = parse_document(record["output"])
    try:
        tree = build_tree(document, palette, skills=leaf_skills(palette, Skill))
    except ExecutionError:
        return None
    leaves = [n for n in tree.nodes if not n.children and n.model is not None and n.model.kind == "action"
              and not n.model.builtin and n.element is not None]
    rng.shuffle(leaves)
    for leaf in leaves[:3]:
        failure = _escaping_failure(document, palette, lambda node, path=leaf.full_path: node.full_path == path,
                                    _reason(leaf.registration_id, leaf.ports, rng))
        if failure is None:
            continue
        retry = Node("RetryUntilSuccessful", {"num_attempts": str(REPAIR_ATTEMPTS)}, [leaf.element])
        return _repair_record(record, document, failure, retry, "retry")
    return None


def recovery_record(record: dict, palette, rng: random.Random) -> dict | None:
    """A recovery repair record: one of the tree's fallbacks around an action leaf is taken away,
    the bare leaf fails, and the answer is that fallback. None when the tree has no such fallback
    whose bare leaf's failure would reach the root."""
    document = parse_document(record["output"])
    sites = [(tree_index, path) for tree_index, tree in enumerate(document.trees)
             for path in _recovery_sites(tree.children, ())
             if _is_action_leaf(_at(tree.children, path).children[0], palette)]
    rng.shuffle(sites)
    for tree_index, path in sites[:3]:
        ablated = copy.deepcopy(document)
        siblings = _siblings(ablated.trees[tree_index].children, path)
        recovery = siblings[path[-1]]
        leaf = recovery.children[0]
        siblings[path[-1]] = leaf
        failure = _escaping_failure(ablated, palette, lambda node, leaf=leaf: node.element is leaf,
                                    _reason(leaf.type_id, leaf.port_attributes(), rng, PERSISTENT_REASONS))
        if failure is None:
            continue
        return _repair_record(record, ablated, failure, recovery, "recovery")
    return None


def precondition_record(record: dict, palette, rng: random.Random) -> dict | None:
    """A precondition repair record: a sequence's set-up step (``Pick`` before ``Place``, ...) is
    taken away, the step after it fails for want of it, and the answer is the two in a ``Sequence``.
    None when the tree has no such pair whose failure would reach the root."""
    document = parse_document(record["output"])
    sites = [(tree_index, path) for tree_index, tree in enumerate(document.trees)
             for path in _precondition_sites(tree.children, (), palette)]
    rng.shuffle(sites)
    for tree_index, path in sites[:3]:
        ablated = copy.deepcopy(document)
        siblings = _siblings(ablated.trees[tree_index].children, path)
        setup, step = siblings[path[-1]], siblings[path[-1] + 1]
        try:
            reason = PRECONDITIONS[step.type_id].format(**step.port_attributes(),
                                                           distance=f"{rng.uniform(2.0, 9.0):.1f}")
        except KeyError:   # the step lacks the port its reason names
            continue
        del siblings[path[-1]]
        failure = _escaping_failure(ablated, palette, lambda node, step=step: node.element is step, reason)
        if failure is None:
            continue
        return _repair_record(record, ablated, failure, Node("Sequence", {}, [setup, step]), "precondition")
    return None


def _precondition_sites(children: list[Node], prefix: tuple[int, ...], palette):
    """Index paths of set-up steps that a later sibling in the same sequence needs (the palette's
    ``after``, for the steps :data:`PRECONDITIONS` has a reason for)."""
    from ..model.repeats import SEQUENCES

    for index, node in enumerate(children):
        path = prefix + (index,)
        if node.type_id in SEQUENCES:
            kids = node.children
            for i in range(len(kids) - 1):
                setup, step = kids[i], kids[i + 1]
                model = palette.get(step.type_id or "") if step.type_id in PRECONDITIONS else None
                shared = model.after.get(setup.type_id or "") if model is not None else None
                if shared is not None and _is_action_leaf(setup, palette) and _is_action_leaf(step, palette) \
                        and all(setup.port_attributes().get(p) == step.port_attributes().get(p) for p in shared):
                    yield path + (i,)
        yield from _precondition_sites(node.children, path, palette)


def _recovery_sites(children: list[Node], prefix: tuple[int, ...]):
    """Index paths (child positions from a tree's top) of the recovery controls below ``children``."""
    for index, node in enumerate(children):
        path = prefix + (index,)
        if node.type_id in RECOVERY_CONTROLS and len(node.children) >= 2:
            yield path
        yield from _recovery_sites(node.children, path)


def _at(children: list[Node], path: tuple[int, ...]) -> Node:
    return _siblings(children, path)[path[-1]]


def _siblings(children: list[Node], path: tuple[int, ...]) -> list[Node]:
    """The list holding the node at ``path`` (so the node can be replaced in place)."""
    for index in path[:-1]:
        children = children[index].children
    return children


def one_shot_record(record: dict, corpus: Path) -> dict | None:
    """A one-shot record: the nearest other training record as the worked example (None if none)."""
    from ..generators.corpus import nearest_examples

    description, names = parse_alpaca_input(record["input"])
    palette = None if record.get("palette") in (None, "inferred") else record["palette"]
    for example in nearest_examples(description, names, palette=palette, k=12, corpus=corpus):
        if example["output"].strip() != record["output"].strip() and example["input"].strip() != record["input"].strip():
            return {**record, "examples": [example], "kind": "one-shot", "derived_from": record.get("id")}
    return None


def build_mix(train: str | Path, *, repairs: int, one_shot: int, recoveries: int = 0, preconditions: int = 0,
              seed: int = 0, focus: str | None = None, replay: int = 0, derived_only: bool = False,
              progress: Callable[[str], None] | None = None) -> list[dict]:
    """The training split's records followed by ``one_shot`` one-shot records, ``repairs`` retry
    repair records, ``recoveries`` recovery repair records and ``preconditions`` precondition repair
    records. With ``derived_only`` the split's own records are left out (the data of an adapter
    that only answers repairs).

    With ``focus`` (a record ``source``, e.g. ``motif``), the split is first narrowed to that source's
    records plus ``replay`` records drawn (seeded) from the others: a later training stage on new data
    that keeps rehearsing the old, so the adapter does not forget it."""
    from .pipeline import read_records, record_palette

    path = Path(train)
    if not path.is_file():
        raise BtgenError(error("L004", f"training split {path} not found", file=str(path),
                               hint="build it with btgen synth --out DIR, then pass DIR/train.jsonl"))
    if min(repairs, one_shot, recoveries, preconditions) < 0:
        raise BtgenError(error("U001", "--one-shot, --repairs, --recoveries and --preconditions take a count of "
                                       "records, 0 or more"))
    records = read_records(path)
    if focus is not None:
        focused = [r for r in records if r.get("source") == focus]
        if not focused:
            sources = sorted({str(r.get("source")) for r in records})
            raise BtgenError(error("U001", f"no record of {path} has source {focus!r}", file=str(path),
                                   hint=f"its sources: {', '.join(sources)}"))
        others = [r for r in records if r.get("source") != focus]
        rehearsed = random.Random(f"{seed}:replay").sample(others, min(max(replay, 0), len(others)))
        records = focused + rehearsed
        (progress or (lambda message: None))(f"focus on {focus}: {len(focused)} records, {len(rehearsed)} replayed")
    out = [] if derived_only else [dict(r) for r in records]
    say = progress or (lambda message: None)
    makers = {"one-shot": lambda record, rng: one_shot_record(record, path),
              "repair": lambda record, rng: repair_record(record, record_palette(record), rng),
              "recovery": lambda record, rng: recovery_record(record, record_palette(record), rng),
              "precondition": lambda record, rng: precondition_record(record, record_palette(record), rng)}
    for kind, wanted in (("one-shot", one_shot), ("repair", repairs), ("recovery", recoveries),
                         ("precondition", preconditions)):
        made = 0
        order = list(range(len(records)))
        random.Random(f"{seed}:{kind}").shuffle(order)
        for i, index in enumerate(order):
            if made >= wanted:
                break
            rng = random.Random(f"{seed}:{kind}:{i}")
            new = makers[kind](records[index], rng)
            if new is not None:
                out.append(new)
                made += 1
                if made % 200 == 0:
                    say(f"{kind}: {made} of {wanted}")
        say(f"{kind}: {made} records" + ("" if made >= wanted else f" (only {made} of {len(records)} sources qualified)"))
    return out


def write_mix(records: Iterable[dict], out: str | Path) -> Path:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    with tmp.open("w", encoding="utf-8") as handle:
        for record in records:
            handle.write(json.dumps(record, ensure_ascii=False, sort_keys=False) + "\n")
    tmp.replace(out)
    return out
