"""Does a description mention every behaviour its tree encodes?

The check reads the tree and the text independently of the describer, so a
template that drops a behaviour is caught. For every node of every tree in the
document:

* a built-in control or decorator that changes what happens (Fallback, retry,
  repeat, timeout, reactive checks, Parallel, loops, IfThenElse, ForceSuccess,
  SubTree...) needs one of its cue words (:data:`CUES`), and a count it carries
  (``num_attempts``, ``num_cycles``, ``number_of_retries``, ``msec`` said in
  seconds, ``hz``...) must appear as digits or words;
* a palette leaf needs its cue words from the lexicon; a leaf of an inferred
  palette needs every word of its name;
* every literal port value must appear: a world value in one of its surface
  forms ("shelf A", "the small red cube"), a number as digits, words or a
  percentage, any other literal as written; an enum's ``any`` is exempt, and
  ``{key}`` pointers are never said;
* every item of a literal loop queue must appear.

:func:`missing_behaviours` lists what is missing (empty when the description is
complete).
"""

from __future__ import annotations

import re

from ..palette import Palette, RESERVED_ATTRIBUTES
from ..porttypes import is_blackboard_pointer
from ..tree.model import Document, Node
from .words import WORLD_BOUND, humanize, lexicon, number_forms, seconds, value_forms

#: cue regular expressions of the built-in (and Nav2) controls and decorators
CUES: dict[str, str] = {
    "Fallback": r"\b(if|unless|when|otherwise|fails?|failing|falling back|backup|else)\b",
    "ReactiveSequence": r"\b(keep checking|while|watching|continuously|all the time|abort\w*|stop\w*)\b",
    "ReactiveFallback": r"\b(until|as soon as|all the time|stopping)\b",
    "Parallel": r"\b(while|meanwhile|same time|in parallel|monitor|watching)\b",
    "ParallelAll": r"\b(same time|in parallel|while)\b",
    "IfThenElse": r"\b(if|depending)\b",
    "RetryUntilSuccessful": r"\b(retry\w*|attempts?|again|tries|trying|times)\b",
    "Repeat": r"\b(times|repeat\w*|over and over|forever)\b",
    "Timeout": r"\b(seconds?|within|giving up|abandon)\b",
    "Delay": r"\b(wait|seconds?)\b",
    "ForceSuccess": r"\b(even if|regardless|does not matter|carry on|continuing)\b",
    "ForceFailure": r"\bfailure\b",
    "KeepRunningUntilFailure": r"\b(until|as long as|keep\w*|watching|monitor|while|eye)\b",
    "RecoveryNode": r"\brecover\w*\b",
    "RoundRobin": r"\b(in turn|turns|one of the following)\b",
    "PipelineSequence": r"\bpipeline\b",
    "RateController": r"\b(per second|hz|rate)\b",
    "DistanceController": r"\btravelled\b",
    "SingleTrigger": r"\bonly once\b",
    "LoopString": r"\b(each|one by one|loop)\b",
    "LoopInt": r"\b(each|one by one|loop)\b",
    "LoopDouble": r"\b(each|one by one|loop)\b",
    "LoopBool": r"\b(each|one by one|loop)\b",
    "SubTree": r"\broutine\b",
    "Sleep": r"\b(pause|seconds?)\b",
}
#: ports whose value is a count or a rate that the description must state
COUNTS = {"RetryUntilSuccessful": "num_attempts", "Repeat": "num_cycles", "RecoveryNode": "number_of_retries",
          "RateController": "hz", "DistanceController": "distance"}
MILLISECONDS = {"Timeout": "msec", "Sleep": "msec", "Delay": "delay_msec"}
_SKIP_PORTS = {"LoopString": {"queue", "if_empty", "value"}, "Parallel": {"success_count", "failure_count"}}


def _number_pattern(form: str) -> str:
    if form.isalpha():
        return r"\b" + re.escape(form) + r"\b"
    return r"(?<![\d.])" + re.escape(form) + r"(?![\d]|\.\d)"


def says_number(text: str, value: str) -> bool:
    return any(re.search(_number_pattern(f), text, re.I) for f in number_forms(value))


def says_value(text: str, value: str) -> bool:
    lowered = text.casefold()
    return any(form.casefold() in lowered for form in value_forms(value))


def says_literal(text: str, value: str) -> bool:
    try:
        float(value)
    except ValueError:
        return " ".join(value.split()).casefold() in " ".join(text.split()).casefold()
    return says_number(text, value)


def missing_behaviours(document: Document, description: str, palette: Palette,
                       lexicon_palette: str | None = None) -> list[str]:
    """What the description fails to mention (empty when it mentions every behaviour)."""
    entries = lexicon()["palettes"].get(lexicon_palette or "", {})
    missing: list[str] = []
    text = description
    for node, path in document.walk():
        missing += _node_missing(node, path, text, palette, entries)
    return missing


def _node_missing(node: Node, path: str, text: str, palette: Palette, entries: dict) -> list[str]:
    out: list[str] = []
    type_id = "SubTree" if node.is_subtree else (node.type_id or "")
    cue = CUES.get(type_id)
    if cue and not re.search(cue, text, re.I):
        out.append(f"{path}: no words for {type_id}")
    if type_id in COUNTS:
        model = palette.get(type_id)
        port = model.ports.get(COUNTS[type_id]) if model is not None else None
        value = node.attributes.get(COUNTS[type_id], port.default if port is not None else None)
        if value is not None and not is_blackboard_pointer(value) and not value.startswith("-") \
                and not says_number(text, value):
            out.append(f"{path}: {COUNTS[type_id]}={value} not stated")
    if type_id in MILLISECONDS:
        value = node.attributes.get(MILLISECONDS[type_id])
        if value is not None and not is_blackboard_pointer(value) and not says_number(text, seconds(value)):
            out.append(f"{path}: {MILLISECONDS[type_id]}={value} not stated in seconds")
    if type_id.startswith("Loop"):
        queue = node.attributes.get("queue", "")
        if not is_blackboard_pointer(queue):
            for item in (i for i in queue.split(";") if i):
                if not (says_value(text, item) or says_literal(text, item)):
                    out.append(f"{path}: loop item {item!r} not mentioned")
    if node.is_subtree:
        for port, value in node.attributes.items():
            if port not in RESERVED_ATTRIBUTES and not is_blackboard_pointer(value) \
                    and not (says_value(text, value) or says_literal(text, value)):
                out.append(f"{path}: {port}={value!r} not mentioned")
        return out
    model = palette.get(type_id)
    if model is None:
        return out
    if not model.builtin and not node.children:
        entry = entries.get(type_id)
        if entry:
            if not re.search(entry["cues"], text, re.I):
                out.append(f"{path}: no words for {type_id}")
        else:
            words = [w for w in humanize(type_id).split(" ") if w]
            absent = [w for w in words if not re.search(r"\b" + re.escape(w) + r"\b", text, re.I)]
            if absent:
                out.append(f"{path}: {type_id} not named (missing {', '.join(absent)})")
    if model.builtin and type_id not in ("SetBlackboard", "Script"):
        return out
    skip = _SKIP_PORTS.get(type_id, set())
    for port_name, value in node.port_attributes().items():
        port = model.ports.get(port_name)
        if port_name in skip or is_blackboard_pointer(value) or (port is not None and port.direction == "output"):
            continue
        if value == "any":
            continue
        if port is not None and port.type in WORLD_BOUND:
            ok = says_value(text, value)
        else:
            ok = says_literal(text, value)
        if not ok:
            out.append(f"{path}: {type_id}.{port_name}={value!r} not mentioned")
    return out
