"""The prompt: our instruction text, the Alpaca ``input`` format, and the exact text a model sees.

``input`` (the Alpaca field, as in the BTGenBot datasets) is the task
description, a blank line, and the action list::

    Bring the robot to the packing station. ...

    Actions: [MoveTo (parameters: location), IsDoorOpen (parameters: door), OpenDoor (parameters: door)]
    Values: location = dock, shelf_a, packing; door = door_a

Exact format of the lines after the blank line:

* ``Actions: [A, B, ...]``: one entry per offered node, in the task's order.
  An entry is the node name, then `` (parameters: p, q)`` listing its input
  (and inout) ports in palette order; a node with output ports adds
  ``; outputs: r`` inside the parentheses (``DetectObject (parameters: color,
  size; outputs: object)``), and a node with only outputs writes ``(outputs:
  r)``. A node without ports is its bare name (``ClearEntireCostmap``).
* ``Values: T = v1, v2; U = ...`` (only when some input port has a
  world-bound type, e.g. ``location``, ``door``, ``object``, ``place``,
  ``arm_pose``): for each such type, in order of first appearance, the names
  the task's world defines for it. When a type's values contain every value of
  a type listed before it, those are written ``or any U`` after the others
  (``arm_pose = home, ready or any place``), which keeps manipulation prompts
  short. Enum and scalar types are not listed.

:func:`render_prompt` gives the whole text, in an Alpaca-like layout::

    ### Instruction:
    <INSTRUCTION>

    ### Example input:          (one block per worked example, if any)
    <example input>

    ### Example output:
    <example tree>

    ### Input:
    <input>

    ### Response:

A repair request uses :data:`REPAIR_INSTRUCTION` and adds ``### Current
tree:`` and ``### Failure:`` (the failure record as one line of JSON) after
the input. The answer to a repair is a complete ``<root BTCPP_format="4">``
document whose main tree holds only the replacement for the failing subtree.
A generate request with ``feedback`` (the suite's inference-time loop) adds
``### Rejected answer:`` and ``### Problems:`` (the validator's messages, one
per line) before ``### Response:``.
"""

from __future__ import annotations

import json
import re
from typing import Iterable, Sequence

from ..porttypes import SCALARS, SPECIAL

INSTRUCTION = (
    "Write a behavior tree that makes the robot do the task below, as BehaviorTree.CPP v4 XML.\n"
    "Answer with the XML document and nothing else (no explanation, no Markdown fence): it starts with "
    "<root BTCPP_format=\"4\"> and ends with </root>. Put the tree in <BehaviorTree ID=\"MainTree\">; further "
    "<BehaviorTree> elements may define SubTrees, and then <root> names the main one with "
    "main_tree_to_execute=\"MainTree\".\n"
    "The robot can run only the nodes listed under \"Actions\", combined with BehaviorTree.CPP's built-in "
    "controls and decorators (Sequence, Fallback, ReactiveSequence, ReactiveFallback, Parallel, IfThenElse, "
    "Inverter, ForceSuccess, ForceFailure, RetryUntilSuccessful, Repeat, Timeout, KeepRunningUntilFailure).\n"
    "Write every node in compact form, its name as the tag and its parameters as attributes, e.g. "
    "<MoveTo location=\"dock\"/>. Give each node the parameters it needs. A parameter whose type is listed "
    "under \"Values\" takes one of those names, or a {key} blackboard entry that an earlier node writes; "
    "outputs are always written to a {key}.\n"
    "Use a Fallback where the task says what to do if something fails, and a retry or repeat decorator "
    "where it says how many times."
)

#: The instruction the shipped adapter is trained with and prompted by. Under grammar-constrained
#: decoding the format rules of :data:`INSTRUCTION` are enforced by the grammar, so a fine-tuned model
#: needs only the task; the long text would cost ~290 prompt tokens per training example and per tree
#: (half the sequence, measured on the synthetic dataset with SmolLM2's tokenizer).
COMPACT_INSTRUCTION = "Write the BehaviorTree.CPP v4 XML tree for the robot task below, using only the listed Actions."

REPAIR_INSTRUCTION = (
    "A behavior tree written for the robot task below failed while it ran. The failure record names the "
    "node that failed (its path in the tree), its ancestors, its port values and the blackboard.\n"
    "Write a replacement for the failing subtree so that the task can still succeed. Answer with the XML "
    "document and nothing else: <root BTCPP_format=\"4\"> holding one <BehaviorTree ID=\"Repair\"> whose only "
    "child is the new subtree.\n"
    "Use only the nodes listed under \"Actions\" and BehaviorTree.CPP's built-in controls and decorators, in "
    "compact form, with the names listed under \"Values\" or {key} blackboard entries as parameter values."
)

FEEDBACK_INSTRUCTION = ("### Problems:\nThe validator rejected that answer for the reasons below. "
                        "Write the whole tree again with these problems fixed.")

_NOT_WORLD_BOUND = frozenset(SCALARS) | frozenset(SPECIAL)


def _entry(action) -> str:
    inputs = [p.name for p in action.ports if p.is_input]
    outputs = [p.name for p in action.ports if p.direction == "output"]
    parts = []
    if inputs:
        parts.append("parameters: " + ", ".join(inputs))
    if outputs:
        parts.append("outputs: " + ", ".join(outputs))
    return f"{action.name} ({'; '.join(parts)})" if parts else action.name


def world_bound_values(actions: Iterable) -> dict[str, list[str]]:
    """type -> allowed values, for the world-bound input ports of ``actions`` (first appearance order)."""
    found: dict[str, list[str]] = {}
    for action in actions:
        for port in action.ports:
            if port.is_input and port.values and port.type not in _NOT_WORLD_BOUND and port.type not in found:
                found[port.type] = list(port.values)
    return found


def values_line(actions: Iterable) -> str | None:
    """The ``Values:`` line, or None when no offered port is world-bound."""
    found = world_bound_values(actions)
    if not found:
        return None
    parts = []
    listed: list[tuple[str, set[str]]] = []
    for type_name, values in found.items():
        covered = [(other, names) for other, names in listed if names and names <= set(values)]
        text_values = values
        suffix = ""
        if covered:
            other, names = max(covered, key=lambda item: len(item[1]))
            text_values = [v for v in values if v not in names]
            suffix = f"any {other}" if not text_values else f" or any {other}"
        parts.append(f"{type_name} = " + ", ".join(text_values) + suffix)
        listed.append((type_name, set(values)))
    return "Values: " + "; ".join(parts)


def alpaca_input(description: str, actions: Sequence, values: bool = True) -> str:
    """The Alpaca ``input`` field: description, blank line, ``Actions: [...]`` (and ``Values: ...``)."""
    text = " ".join(description.split()) + "\n\nActions: [" + ", ".join(_entry(a) for a in actions) + "]"
    line = values_line(actions) if values else None
    return text + ("\n" + line if line else "")


_ACTIONS_RE = re.compile(r"\n\s*\n\s*Actions:\s*\[(.*?)\]\s*(?:\n|$)", re.S)


def parse_alpaca_input(text: str) -> tuple[str, list[str]]:
    """``(description, action names)`` from an Alpaca ``input`` (names empty when there is no list)."""
    match = _ACTIONS_RE.search(text)
    if not match:
        return " ".join(text.split()), []
    listed = re.sub(r"\([^()]*\)", "", match.group(1))
    names = [part.strip().split(" ")[0] for part in listed.split(",") if part.strip()]
    return " ".join(text[:match.start()].split()), names


def layout_prompt(instruction: str, input_text: str, examples: Sequence[dict] = ()) -> str:
    """The prompt's blocks around an Alpaca ``input`` (which may already carry a repair's
    ``### Current tree:`` and ``### Failure:`` blocks): the one layout inference and training share."""
    blocks = ["### Instruction:\n" + instruction.strip()] if instruction.strip() else []
    for example in examples:
        blocks.append("### Example input:\n" + example["input"].strip())
        blocks.append("### Example output:\n" + example["output"].strip())
    blocks.append("### Input:\n" + input_text.strip())
    blocks.append("### Response:\n")
    return "\n\n".join(blocks)


def repair_input(task_input: str, tree: str | None, failure: dict | None) -> str:
    """A repair request's ``input``: the task's Alpaca input, then the current tree and the failure record."""
    return "\n\n".join([task_input.strip(),
                        "### Current tree:\n" + (tree or "").strip(),
                        "### Failure:\n" + json.dumps(failure or {}, ensure_ascii=False, default=str)])


def render_prompt(request, instruction: str | None = None) -> str:
    """The exact text a model sees for ``request`` (a :class:`GenerationRequest`).

    ``instruction`` replaces :data:`INSTRUCTION` for generate requests (a model trained with another
    instruction, e.g. :data:`COMPACT_INSTRUCTION`, is prompted with the one it learnt).
    """
    if request.kind == "repair":
        return layout_prompt(REPAIR_INSTRUCTION, repair_input(alpaca_input(request.description, request.actions),
                                                              request.tree, request.failure), request.examples)
    text = alpaca_input(request.description, request.actions)
    feedback = getattr(request, "feedback", None)
    if feedback:
        problems = list(feedback.get("errors") or []) or [str(feedback.get("error") or "no valid tree")]
        text += ("\n\n### Rejected answer:\n" + str(feedback.get("tree") or "(no tree found)").strip()
                 + "\n\n" + FEEDBACK_INSTRUCTION + "\n" + "\n".join(f"- {p}" for p in problems))
    return layout_prompt(instruction or INSTRUCTION, text, request.examples)
