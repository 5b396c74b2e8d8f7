"""Training mixes: one-shot and repair records derived from a dataset's training split.

``btgen synth`` writes zero-shot records only, so a model trained on them has never seen the two
other prompts the suite sends: ``--shots 1`` (a worked example before the task) and the runtime
repair request of error recovery (``--er``). :func:`build_mix` adds both, from the same records:

* **one-shot**: a record's prompt with its nearest *other* training record as the worked example,
  chosen exactly as inference chooses it (:func:`toolkit.generators.corpus.nearest_examples`,
  same palette preferred), and never a record with the same tree;
* **repair**: the record's tree runs in the executor with leaves that succeed, except one action
  leaf whose failure would reach the root; it fails once, with a failure reason the simulator
  gives for that primitive (slipped grasp, stalled base, ...). The prompt is the repair request the
  runtime validator would send at that moment (the current tree and the failure record, built by
  the same :func:`toolkit.verify.runtime.failure_record`), and the answer is the recovery the
  suite's transient faults call for: the failing leaf inside a ``RetryUntilSuccessful``.

Records keep the source's fields; ``kind`` says ``one-shot`` or ``repair`` and ``derived_from``
names the source record. The test split is never read, so held-out text metrics stay zero-shot.
Randomness: record ``i`` of kind ``k`` uses ``random.Random(f"{seed}:{k}:{i}")``.
"""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Callable, Iterable

from ..errors import BtgenError, error
from ..generators.prompt import REPAIR_INSTRUCTION, parse_alpaca_input, repair_input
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


def _reason(name: str, ports: dict, rng: random.Random) -> str | None:
    options = REASONS.get(name)
    if not options:
        return None
    try:
        return rng.choice(options).format(**{k: v for k, v in ports.items()})
    except (KeyError, IndexError):
        return None


def repair_record(record: dict, palette, rng: random.Random) -> dict | None:
    """A repair record for one source record, or None when no action leaf's failure reaches the root."""
    from ..execute.build import build_tree
    from ..execute.errors import ExecutionError
    from ..execute.skills import Skill
    from ..execute.status import FAILURE, SUCCESS
    from ..verify.runtime import escapes, failure_record
    from .pipeline import leaf_skills, tick_to_end

    document = parse_document(record["output"])
    chosen: dict = {}

    class FailOnce(Skill):
        """Succeeds, except the chosen leaf the first time it is ticked."""

        def on_start(self, node):
            if node is chosen.get("node") and not chosen.get("failed"):
                chosen["failed"] = True
                node.failure_reason = chosen["reason"]
                return FAILURE
            return SUCCESS

    skills = leaf_skills(palette, FailOnce)
    try:
        tree = build_tree(document, palette, skills=skills)
    except ExecutionError:
        return None
    leaves = [n for n in tree.nodes if not n.children and n.model is not None and n.model.kind == "action"
              and not n.model.builtin and n.element is not None]
    rng.shuffle(leaves)
    for leaf in leaves[:3]:
        try:
            tree = build_tree(document, palette, skills=skills)
        except ExecutionError:
            return None
        node = next(n for n in tree.nodes if n.path == leaf.path)
        chosen.clear()
        chosen.update(node=node, reason=_reason(node.registration_id, node.ports, rng))
        captured: list[dict] = []

        def intercept(failed, tree=tree, captured=captured):
            if failed is chosen["node"] and escapes(failed):
                captured.append(failure_record(failed, tree))
            return None

        tree.failure_interceptor = intercept
        try:
            tick_to_end(tree)
        except ExecutionError:
            continue
        if not captured:
            continue
        failure = captured[0]
        before = serialize_node(node.element)
        answer = serialize(parse_document(
            '<root BTCPP_format="4"><BehaviorTree ID="Repair">'
            f'<RetryUntilSuccessful num_attempts="{REPAIR_ATTEMPTS}">{before}</RetryUntilSuccessful>'
            "</BehaviorTree></root>"))
        return {**record, "instruction": REPAIR_INSTRUCTION,
                "input": repair_input(record["input"], serialize(document), failure),
                "output": answer, "kind": "repair", "derived_from": record.get("id")}
    return None


def one_shot_record(record: dict, corpus: Path) -> dict | None:
    """A one-shot record: the nearest other training record as the worked example (None if none)."""
    from ..generators.corpus import nearest_examples

    description, names = parse_alpaca_input(record["input"])
    palette = None if record.get("palette") in (None, "inferred") else record["palette"]
    for example in nearest_examples(description, names, palette=palette, k=12, corpus=corpus):
        if example["output"].strip() != record["output"].strip() and example["input"].strip() != record["input"].strip():
            return {**record, "examples": [example], "kind": "one-shot", "derived_from": record.get("id")}
    return None


def build_mix(train: str | Path, *, repairs: int, one_shot: int, seed: int = 0,
              progress: Callable[[str], None] | None = None) -> list[dict]:
    """The training split's records followed by ``one_shot`` one-shot and ``repairs`` repair records."""
    from .pipeline import read_records, record_palette

    path = Path(train)
    if not path.is_file():
        raise BtgenError(error("L004", f"training split {path} not found", file=str(path),
                               hint="build it with btgen synth --out DIR, then pass DIR/train.jsonl"))
    if repairs < 0 or one_shot < 0:
        raise BtgenError(error("U001", "--repairs and --one-shot take a count of records, 0 or more"))
    records = read_records(path)
    out = [dict(r) for r in records]
    say = progress or (lambda message: None)
    for kind, wanted in (("one-shot", one_shot), ("repair", repairs)):
        made = 0
        order = list(range(len(records)))
        random.Random(f"{seed}:{kind}").shuffle(order)
        for i, index in enumerate(order):
            if made >= wanted:
                break
            rng = random.Random(f"{seed}:{kind}:{i}")
            record = records[index]
            if kind == "one-shot":
                new = one_shot_record(record, path)
            else:
                new = repair_record(record, record_palette(record), rng)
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
