"""Data flow along every path (toolkit/verify/flow.py): the validator's G208 and the decoder's pointer guard.

The property test runs random trees in the executor (BT.CPP's semantics) with leaves whose
outcomes are drawn: whenever a leaf starts, every key the analysis calls certain must be on
the blackboard. That is what makes the rule safe to enforce while decoding.
"""

from __future__ import annotations

import itertools
import re

import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.execute.build import build_tree
from toolkit.execute.errors import ExecutionError
from toolkit.execute.skills import Skill, SkillRegistry
from toolkit.execute.status import FAILURE, SUCCESS
from toolkit.model.dataflow import written_keys
from toolkit.palette import palette_from_data
from toolkit.synth.pipeline import tick_to_end
from toolkit.tree.parse import parse_document
from toolkit.verify.graph import guaranteed_keys
from toolkit.verify.validator import ValidationOptions, validate_text
from toolkit.yamlspec import load_yaml_text

PALETTE = palette_from_data(load_yaml_text(yaml.safe_dump({
    "palette": "flowtest",
    "nodes": {
        "Put": {"kind": "action", "ports": {"key": {"direction": "output", "type": "string"}}},
        "Use": {"kind": "action", "ports": {"key": {"type": "string", "required": True}}},
        "Check": {"kind": "condition"},
    },
})))
PORTS = {"Put": {"key": ("output", "string")}, "Use": {"key": ("input", "string")}}
KEYS = ("a", "a", "a", "b")  # mostly one key, so writes and reads meet


def doc(body: str) -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="MainTree">{body}</BehaviorTree></root>'


def codes(body: str) -> list[str]:
    report = validate_text(doc(body), PALETTE, options=ValidationOptions(blackboard_keys=frozenset()))
    return [d.code for d in report.errors]


def test_a_read_after_a_fallback_whose_other_alternative_does_not_write_is_an_error():
    body = ('<Sequence><Fallback><Sequence><Put key="{a}"/><Check/></Sequence><Check/></Fallback>'
            '<Use key="{a}"/></Sequence>')
    assert codes(body) == ["G208"]


def test_a_read_in_a_fallbacks_later_alternative_is_an_error():
    # the benchmark case (nav-medium-05): look on one shelf, else go where the first look pointed
    assert codes('<Fallback><Sequence><Put key="{a}"/><Check/></Sequence><Use key="{a}"/></Fallback>') == ["G208"]


def test_reads_every_path_has_written_are_accepted():
    assert codes('<Sequence><Fallback><Put key="{a}"/><Put key="{a}"/></Fallback><Use key="{a}"/></Sequence>') == []
    assert codes('<IfThenElse><Put key="{a}"/><Use key="{a}"/><Check/></IfThenElse>') == []
    assert codes('<Sequence><RetryUntilSuccessful num_attempts="2"><Put key="{a}"/></RetryUntilSuccessful>'
                 '<Use key="{a}"/></Sequence>') == []


def test_an_inverter_or_an_else_branch_guarantees_nothing():
    assert codes('<Sequence><ForceSuccess><Put key="{a}"/></ForceSuccess><Use key="{a}"/></Sequence>') == ["G208"]
    assert codes('<IfThenElse><Put key="{a}"/><Check/><Use key="{a}"/></IfThenElse>') == ["G208"]


def test_g208_is_a_warning_when_the_blackboard_is_open():
    body = '<Fallback><Sequence><Put key="{a}"/><Check/></Sequence><Use key="{a}"/></Fallback>'
    report = validate_text(doc(body), PALETTE)
    assert report.valid
    assert [d.code for d in report.warnings] == ["G208"]


def test_the_decoder_guard_offers_only_keys_written_on_every_path():
    prefix = doc("").split("</BehaviorTree>")[0]
    inside = prefix + '<Fallback><Sequence><Put key="{a}"/>'
    assert written_keys(inside, PORTS) == {"a"}
    assert written_keys(inside + "<Check/></Sequence>", PORTS) == set()
    both = prefix + '<Sequence><Fallback><Put key="{a}"/><Sequence><Check/><Put key="{a}"/></Sequence></Fallback>'
    assert written_keys(both, PORTS) == {"a"}


# ---------------------------------------------------------------------------- soundness, executed
CONTROLS = ("Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback", "SequenceWithMemory", "Parallel",
            "IfThenElse", "WhileDoElse")
DECORATORS = ("Inverter", "ForceSuccess", "ForceFailure", "RetryUntilSuccessful", "Repeat")


@st.composite
def trees(draw, depth: int = 0):
    if depth >= 3 or draw(st.integers(0, 2)) == 0:
        kind = draw(st.sampled_from(("Put", "Put", "Use", "Use", "Check")))
        if kind == "Check":
            return "<Check/>"
        return f'<{kind} key="{{{draw(st.sampled_from(KEYS))}}}"/>'
    if draw(st.integers(0, 3)) == 0:
        name = draw(st.sampled_from(DECORATORS))
        extra = ' num_attempts="2"' if name == "RetryUntilSuccessful" else ' num_cycles="2"' if name == "Repeat" else ""
        return f"<{name}{extra}>{draw(trees(depth + 1))}</{name}>"
    name = draw(st.sampled_from(CONTROLS))
    count = draw(st.sampled_from((2, 3))) if name in ("IfThenElse", "WhileDoElse") else draw(st.integers(1, 3))
    extra = ' success_count="1" failure_count="1"' if name == "Parallel" else ""
    return f"<{name}{extra}>{''.join(draw(trees(depth + 1)) for _ in range(count))}</{name}>"


def named_leaves(body: str) -> str:
    """Give every leaf a unique instance name, so a running node can be matched to its element."""
    counter = iter(range(10_000))
    return re.sub(r"<(Put|Use|Check)\b", lambda m: f'<{m.group(1)} name="L{next(counter)}"', body)


@settings(max_examples=200, deadline=None)
@given(body=trees(), outcomes=st.lists(st.booleans(), min_size=1, max_size=40))
def test_a_key_called_certain_is_on_the_blackboard_whenever_a_leaf_starts(body, outcomes):
    document = parse_document(doc(named_leaves(body)))
    tree_def = document.trees[0]
    starts = guaranteed_keys(tree_def.children[0], PALETTE, {})
    certain = {node.attributes["name"]: starts[id(node)] for node, _ in tree_def.walk() if "name" in node.attributes}
    draws = itertools.cycle(outcomes)
    violations = []

    class Leaf(Skill):
        def on_start(self, node):
            missing = {key for key in certain[node.name] if node.blackboard.get(key) is None}
            if missing:
                violations.append((node.name, missing))
            ok = next(draws)
            if ok and node.registration_id == "Put":
                node.set_output("key", "1")
            return SUCCESS if ok else FAILURE

    skills = SkillRegistry()
    for name in ("Put", "Use", "Check"):
        skills.register(name, Leaf)
    try:
        tick_to_end(build_tree(document, PALETTE, skills=skills), max_ticks=60)
    except ExecutionError:
        pass  # e.g. a Use whose key is missing: the analysis must not have called that key certain
    assert not violations
