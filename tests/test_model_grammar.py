"""The decoding grammar: every string it accepts is a tree the validator accepts for the offered actions.

Strings are drawn by random walks through xgrammar's token masks (the real tokenizer of the
embedded model, no model weights needed): each step takes a random allowed token; past a budget
the walk stops opening elements and the closer finishes the document, as the decoder does.
"""

from __future__ import annotations

import random

import pytest
import torch
import xgrammar as xgr
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from tests.conftest import small_palette
from toolkit.generators import ActionSpec, PortSpec, request_for_task
from toolkit.generators.base import action_specs
from toolkit.model.cache import ensure_embedded
from toolkit.model.dataflow import PointerGuard, port_signatures
from toolkit.model.grammar import (FILLER, between_elements, child_rules_for, closing_suffix, compile_ebnf,
                                   open_elements)
from toolkit.model.load import load_tokenizer
from toolkit.palette import find_palette
from toolkit.sim.task import load_task
from toolkit.sim.world import load_world
from toolkit.verify.validator import ValidationOptions, validate_text

TASKS = ("nav-medium-03", "nav-hard-01", "manip-medium-01", "manip-hard-01")

TYPED = small_palette("""
palette: typed
nodes:
  Wait:
    kind: action
    ports:
      seconds: {type: double, required: true}
      strict: {type: bool, default: false}
  Count:
    kind: action
    ports:
      times: {type: int, required: true}
      budget: {type: unsigned}
      result: {direction: output, type: int}
  Say:
    kind: action
    ports:
      text: {type: string, required: true}
      mode: {type: {enum: [loud, quiet]}, default: quiet}
  IsReady:
    kind: condition
    ports:
      status: {type: NodeStatus}
""")


@pytest.fixture(scope="module")
def tokenizer():
    return load_tokenizer(str(ensure_embedded()), True)


@pytest.fixture(scope="module")
def opens(tokenizer) -> list[bool]:
    """Per token id: does its text contain '<' (would it open an element)."""
    return ["<" in tokenizer.decode([i]) for i in range(49152)]


@pytest.fixture(scope="module")
def compiler(tokenizer):
    info = xgr.TokenizerInfo.from_huggingface(tokenizer, vocab_size=49152, stop_token_ids=[tokenizer.eos_token_id])
    return xgr.GrammarCompiler(info)


def task_case(task_id):
    task = load_task(task_id)
    request = request_for_task(task)
    palette = find_palette(task.palette).bind(load_world(task.world).bindings())
    return request.actions, palette


def allowed(bitmask: torch.Tensor, vocab: int) -> torch.Tensor:
    bits = (bitmask[0].unsqueeze(1) >> torch.arange(32, dtype=torch.int32)) & 1
    return torch.nonzero(bits.flatten()[:vocab]).flatten()


def random_walk(compiled, tokenizer, opens, actions, seed: int, budget: int = 120, vocab: int = 49152,
                tree_id: str = "MainTree", rules: dict | None = None, guard: PointerGuard | None = None,
                prefix: str = "") -> str:
    """A random string of the grammar starting with ``prefix``; with ``guard``, narrowed as the
    decoder narrows it, and taking a pointer whenever one is allowed (to test the guard where it has a say)."""
    rng = random.Random(seed)
    ports = port_signatures(actions)
    matcher = xgr.GrammarMatcher(compiled, terminate_without_stop_token=True)
    bitmask = xgr.allocate_token_bitmask(1, vocab)
    tokens: list[int] = tokenizer.encode(prefix, add_special_tokens=False) if prefix else []
    for token in tokens:
        assert matcher.accept_token(token), prefix
    for _ in range(budget + 200):
        if matcher.is_completed():
            break
        text = tokenizer.decode(tokens) if len(tokens) >= budget else ""
        if len(tokens) >= budget and between_elements(text):
            suffix = closing_suffix(text, actions, tree_id, rules)
            assert matcher.accept_string(suffix), (text, suffix)
            assert matcher.is_completed()
            return text + suffix
        matcher.fill_next_token_bitmask(bitmask)
        choices = allowed(bitmask, vocab).tolist()
        if len(tokens) >= budget:  # closing: prefer tokens that open nothing
            quiet = [t for t in choices if not opens[t]]
            choices = quiet or choices
        choices = [t for t in choices if t != tokenizer.eos_token_id] or choices
        if guard is not None:
            rule = guard.rule(tokenizer.decode(tokens), ports)
            if rule is not None:
                mode, ids = rule[0], set(rule[1])
                choices = [t for t in choices if (t in ids) == (mode == "only")] or choices
            choices = [t for t in choices if "{" in guard.token_texts[t]] or choices
        token = rng.choice(choices)
        assert matcher.accept_token(token)
        tokens.append(token)
    assert matcher.is_completed()
    return tokenizer.decode(tokens)


@pytest.mark.parametrize("task_id", TASKS)
def test_random_walks_validate_for_benchmark_tasks(task_id, tokenizer, opens, compiler):
    actions, palette = task_case(task_id)
    rules = child_rules_for(actions, palette)
    compiled = compiler.compile_grammar(compile_ebnf(actions, child_rules=rules))
    options = ValidationOptions(actions=frozenset(a.name for a in actions))
    for seed in range(3):
        text = random_walk(compiled, tokenizer, opens, actions, seed, budget=40 + 40 * seed, rules=rules)
        report = validate_text(text, palette, options=options)
        assert report.valid, (text, [d.format() for d in report.errors])
        assert text.startswith('<root BTCPP_format="4">') and text.endswith("</root>")


@pytest.fixture(scope="module")
def guard(tokenizer) -> PointerGuard:
    return PointerGuard([tokenizer.decode([i]) for i in range(49152)])


@pytest.mark.parametrize("task_id", ("nav-hard-01", "manip-medium-03", "nav-hard-04"))
def test_guarded_walks_read_only_keys_written_before(task_id, tokenizer, opens, compiler, guard):
    actions, palette = task_case(task_id)
    rules = child_rules_for(actions, palette)
    compiled = compiler.compile_grammar(compile_ebnf(actions, child_rules=rules))
    # the suite's check: the blackboard starts empty, so any read before a write is G207
    options = ValidationOptions(actions=frozenset(a.name for a in actions), blackboard_keys=frozenset())
    for seed in range(6):
        text = random_walk(compiled, tokenizer, opens, actions, seed, budget=60 + 20 * seed, rules=rules,
                           guard=guard)
        report = validate_text(text, palette, options=options)
        assert report.valid, (text, [d.format() for d in report.errors])


def test_a_guarded_walk_reads_the_key_written_before(tokenizer, opens, compiler, guard):
    actions, palette = task_case("nav-hard-01")
    compiled = compiler.compile_grammar(compile_ebnf(actions, child_rules=child_rules_for(actions, palette)))
    prefix = ('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Sequence>'
              '<ComputePathToPose goal="dock" path="{plan_a}"/><FollowPath path=')
    for seed in range(4):
        text = random_walk(compiled, tokenizer, opens, actions, seed, budget=60, guard=guard, prefix=prefix)
        assert text.startswith(prefix + '"{plan_a}"'), text   # the walk takes a pointer when one is allowed


def test_pointer_guard_rules(guard):
    ports = {"ComputePathToPose": {"goal": ("input", "location"), "path": ("output", "Path")},
             "FollowPath": {"path": ("input", "Path")}, "MoveTo": {"location": ("input", "location")}}
    head = '<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n    <Sequence>\n      '
    mode, refused = guard.rule(head + '<FollowPath path="', ports)
    assert mode == "refuse" and {guard.token_texts[i] for i in refused} >= {"{"}   # nothing written yet
    planned = head + '<ComputePathToPose goal="dock" path="{plan}"/>\n      '
    rule = guard.rule(planned + '<FollowPath path="', ports)
    assert rule is None or "{" not in {guard.token_texts[i] for i in rule[1]}
    mode, refused = guard.rule(head + '<FollowPath path=', ports)    # a token may bring '"{' at once
    assert mode == "refuse" and '"{' in {guard.token_texts[i] for i in refused}
    mode, only = guard.rule(planned + '<FollowPath path="{pl', ports)
    texts = {guard.token_texts[i] for i in only}
    assert mode == "only" and texts and all("an}".startswith(t) or t.startswith("an}") for t in texts)
    assert guard.rule(planned + '<FollowPath path="{path', ports) == ("only", [])   # {path} was never written
    assert guard.rule(planned + '<MoveTo location="{pl', ports) == ("only", [])      # a Path is no location
    assert guard.rule(head + '<ComputePathToPose goal="dock" path="', ports) is None   # outputs are free
    assert guard.rule(planned + '<FollowPath path="{plan}', ports) is None            # closed pointer
    assert guard.rule(planned + '<FollowPath path="x', ports) is None                 # a literal


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31 - 1), budget=st.integers(8, 160))
@example(seed=136632731, budget=124)   # a regression: free text once took a backspace, which XML refuses
def test_random_walks_validate_for_typed_ports(seed, budget, tokenizer, opens, compiler):
    actions = action_specs(TYPED, ["Wait", "Count", "Say", "IsReady"])
    compiled = compiler.compile_grammar(compile_ebnf(actions))
    text = random_walk(compiled, tokenizer, opens, actions, seed, budget=budget)
    report = validate_text(text, TYPED, options=ValidationOptions(actions=frozenset(a.name for a in actions)))
    assert report.valid, (text, [d.format() for d in report.errors])


def test_repair_form_validates(tokenizer, opens, compiler):
    actions, palette = task_case("nav-medium-03")
    compiled = compiler.compile_grammar(compile_ebnf(actions, repair=True))
    for seed in range(3):
        text = random_walk(compiled, tokenizer, opens, actions, seed, budget=4 + 30 * seed, tree_id="Repair")
        assert '<BehaviorTree ID="Repair">' in text
        report = validate_text(text, palette, options=ValidationOptions(actions=frozenset(a.name for a in actions)))
        assert report.valid, (text, [d.format() for d in report.errors])


def test_grammar_refuses_what_the_validator_refuses(compiler):
    actions = [ActionSpec("MoveTo", "action", [PortSpec("location", "input", "location", True, ["dock", "packing"])]),
               ActionSpec("Detect", "action", [PortSpec("object", "output", "object")])]
    compiled = compiler.compile_grammar(compile_ebnf(actions))

    def accepts(body: str) -> bool:
        matcher = xgr.GrammarMatcher(compiled, terminate_without_stop_token=True)
        text = f'<root BTCPP_format="4"><BehaviorTree ID="MainTree">{body}</BehaviorTree></root>'
        return matcher.accept_string(text) and matcher.is_completed()

    assert accepts('<MoveTo location="dock"/>')
    assert accepts('<Sequence>\n  <MoveTo location="{goal}"/>\n  <Detect object="{thing}"/>\n</Sequence>')
    assert accepts('<RetryUntilSuccessful num_attempts="3"><MoveTo location="packing"/></RetryUntilSuccessful>')
    assert not accepts('<MoveTo location="kitchen"/>')            # not one of the world's locations
    assert not accepts("<MoveTo/>")                                # required port missing
    assert not accepts('<OpenDoor door="door_a"/>')                # not offered
    assert not accepts('<Detect object="cube"/>')                  # output bound to a literal
    assert not accepts('<Sequence></Sequence>')                    # a control needs a child
    assert not accepts('<Fallback><MoveTo location="dock"/></Fallback>')  # a fallback without an alternative
    assert accepts('<Fallback><MoveTo location="dock"/><MoveTo location="packing"/></Fallback>')
    assert not accepts('<Inverter><MoveTo location="dock"/><MoveTo location="dock"/></Inverter>')
    assert not accepts('<RetryUntilSuccessful num_attempts="2.5x"><MoveTo location="dock"/></RetryUntilSuccessful>')
    deep = '<MoveTo location="dock"/>'
    for _ in range(6):
        deep = f"<Sequence>{deep}</Sequence>"
    assert not accepts(deep)                                        # deeper than the limit


def test_without_names_no_node_takes_a_name_attribute(compiler):
    actions = [ActionSpec("MoveTo", "action", [PortSpec("location", "input", "location", True, ["dock", "packing"])])]

    def accepts(body: str, names: bool) -> bool:
        matcher = xgr.GrammarMatcher(compiler.compile_grammar(compile_ebnf(actions, names=names)),
                                     terminate_without_stop_token=True)
        text = f'<root BTCPP_format="4"><BehaviorTree ID="MainTree">{body}</BehaviorTree></root>'
        return matcher.accept_string(text) and matcher.is_completed()

    plain = '<Sequence><MoveTo location="dock"/><AlwaysSuccess/></Sequence>'
    for named in ('<Sequence name="trip"><MoveTo location="dock"/></Sequence>',
                  '<MoveTo location="dock" name="packing"/>', '<Inverter name="x"><AlwaysFailure/></Inverter>',
                  '<Parallel success_count="1" name="both"><AlwaysSuccess/></Parallel>'):
        assert accepts(named, names=True) and not accepts(named, names=False), named
    assert accepts(plain, names=True) and accepts(plain, names=False)
    assert "name_attr" not in compile_ebnf(actions, names=False)


def test_custom_controls_follow_their_palette_child_rules(compiler):
    actions, palette = task_case("nav-hard-01")
    assert "RecoveryNode" in [a.name for a in actions]
    rules = child_rules_for(actions, palette)
    assert rules["RecoveryNode"] == (2, 2) and child_rules_for(actions) == rules  # shipped palettes agree
    compiled = compiler.compile_grammar(compile_ebnf(actions, child_rules=rules))

    def accepts(body: str) -> bool:
        matcher = xgr.GrammarMatcher(compiled, terminate_without_stop_token=True)
        text = f'<root BTCPP_format="4"><BehaviorTree ID="MainTree">{body}</BehaviorTree></root>'
        return matcher.accept_string(text) and matcher.is_completed()

    leaf = "<ClearEntireCostmap/>"
    assert accepts(f"<RecoveryNode>{leaf}{leaf}</RecoveryNode>")
    assert not accepts(f"<RecoveryNode>{leaf}</RecoveryNode>")
    assert not accepts(f"<RecoveryNode>{leaf}{leaf}{leaf}</RecoveryNode>")
    cut = f'<root BTCPP_format="4"><BehaviorTree ID="MainTree"><RecoveryNode>{leaf}'
    assert closing_suffix(cut, actions, child_rules=rules) == f"<{FILLER}/></RecoveryNode></BehaviorTree></root>"


def test_closing_suffix_closes_a_cut_document():
    text = '<root BTCPP_format="4">\n<BehaviorTree ID="MainTree">\n<Sequence>\n<Fallback name="f">\n'
    assert between_elements(text)
    assert [name for name, _ in open_elements(text)] == ["root", "BehaviorTree", "Sequence", "Fallback"]
    suffix = closing_suffix(text, [])
    # an empty fallback gets two fillers: the grammar asks for two children (one is that child alone)
    assert suffix == f"<{FILLER}/><{FILLER}/></Fallback></Sequence></BehaviorTree></root>"
    palette = small_palette("palette: empty\nnodes: {}\n")
    assert validate_text(text + suffix, palette).valid
    assert not between_elements('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><MoveTo location="do')


def test_a_grammar_without_retries_offers_every_other_built_in(compiler):
    """``without`` drops the named built-ins and nothing else (a repair whose retries ran out)."""
    actions = [ActionSpec("Pick", "action", [PortSpec("object", "input", "object", True, ["red_small", "red_large"])])]

    def accepts(body: str, without=frozenset()) -> bool:
        grammar = compiler.compile_grammar(compile_ebnf(actions, repair=True, without=without))
        matcher = xgr.GrammarMatcher(grammar, terminate_without_stop_token=True)
        text = f'<root BTCPP_format="4"><BehaviorTree ID="Repair">{body}</BehaviorTree></root>'
        return matcher.accept_string(text) and matcher.is_completed()

    retry = '<RetryUntilSuccessful num_attempts="3"><Pick object="red_small"/></RetryUntilSuccessful>'
    other = '<Fallback><Pick object="red_small"/><Pick object="red_large"/></Fallback>'
    assert accepts(retry) and accepts(other)
    assert not accepts(retry, frozenset({"RetryUntilSuccessful"}))
    assert accepts(other, frozenset({"RetryUntilSuccessful"}))
    assert accepts('<Repeat num_cycles="2"><Pick object="red_small"/></Repeat>', frozenset({"RetryUntilSuccessful"}))


def test_spent_retries_reads_the_failing_path():
    from toolkit.generators.btgenbot2 import spent_retries

    assert spent_retries({"path": "MainTree/Sequence/RetryUntilSuccessful/Pick"}) == {"RetryUntilSuccessful"}
    assert spent_retries({"path": "MainTree/Sequence/Pick"}) == frozenset()
    assert spent_retries({"path": "MainTree/RetryUntilSuccessful"}) == frozenset()   # the failing node itself
    assert spent_retries(None) == spent_retries({}) == frozenset()


def test_grounded_number_ports_take_only_the_stated_quantities(compiler):
    """"below half" and "back up 30 cm": the grammar of grounded actions writes 0.5 and 0.3 there,
    not 0.5555 or 2, and a pointer stays possible; the same port without grounding takes any number."""
    from toolkit.generators.quantities import grounded_numbers

    actions, _ = task_case("nav-hard-05")
    actions = [a for a in actions if a.name in ("BackUp", "MoveTo")]
    grounded = grounded_numbers("Drive to the kitchen; when it fails, back up 30 cm and try again.", actions)

    def accepts(ebnf: str, element: str) -> bool:
        matcher = xgr.GrammarMatcher(compiler.compile_grammar(ebnf), terminate_without_stop_token=True)
        doc = f'<root BTCPP_format="4"><BehaviorTree ID="MainTree">{element}</BehaviorTree></root>'
        return matcher.accept_string(doc) and matcher.is_completed()

    assert accepts(compile_ebnf(grounded), '<BackUp backup_dist="0.3"/>')
    assert accepts(compile_ebnf(grounded), '<BackUp backup_dist="{dist}"/>')
    assert not accepts(compile_ebnf(grounded), '<BackUp backup_dist="2"/>')
    assert accepts(compile_ebnf(actions), '<BackUp backup_dist="2"/>')
    timeout = '<Timeout msec="{}"><MoveTo location="kitchen"/></Timeout>'
    stated = {"msec": ["30000"]}
    assert accepts(compile_ebnf(actions, stated=stated), timeout.format("30000"))
    assert not accepts(compile_ebnf(actions, stated=stated), timeout.format("5000"))
    assert accepts(compile_ebnf(actions), timeout.format("5000"))
    retry = '<RetryUntilSuccessful num_attempts="{}"><MoveTo location="kitchen"/></RetryUntilSuccessful>'
    attempts = {"num_attempts": ["3"]}   # "up to three times" (toolkit.generators.attempts)
    assert accepts(compile_ebnf(actions, stated=attempts), retry.format("3"))
    assert not accepts(compile_ebnf(actions, stated=attempts), retry.format("4"))
    assert not accepts(compile_ebnf(actions, stated=attempts), retry.format("30"))
    assert accepts(compile_ebnf(actions), retry.format("4"))


def test_ports_given_together_take_only_their_combinations(compiler):
    """``together``: Stack writes a stated (object, on) pair, never the two halves crossed, and a
    request without it takes any pair; the rest of the document is unchanged."""
    cubes = ["red_large", "green_medium", "yellow_small"]
    actions = [ActionSpec("Stack", "action", [PortSpec("object", "input", "object", True, cubes),
                                              PortSpec("on", "input", "object", True, cubes)])]
    together = {"Stack": [{"object": "green_medium", "on": "red_large"},
                          {"object": "yellow_small", "on": "green_medium"}]}

    def accepts(ebnf: str, body: str) -> bool:
        matcher = xgr.GrammarMatcher(compiler.compile_grammar(ebnf), terminate_without_stop_token=True)
        doc = f'<root BTCPP_format="4"><BehaviorTree ID="MainTree">{body}</BehaviorTree></root>'
        return matcher.accept_string(doc) and matcher.is_completed()

    grounded = compile_ebnf(actions, together=together)
    assert accepts(grounded, '<Stack object="green_medium" on="red_large"/>')
    assert accepts(grounded, '<Sequence><Stack object="green_medium" on="red_large"/>'
                             '<Stack object="yellow_small" on="green_medium"/></Sequence>')
    assert not accepts(grounded, '<Stack object="red_large" on="green_medium"/>')     # upside down
    assert not accepts(grounded, '<Stack object="yellow_small" on="red_large"/>')     # halves crossed
    assert not accepts(grounded, '<Stack object="{cube}" on="red_large"/>')
    assert accepts(compile_ebnf(actions), '<Stack object="red_large" on="green_medium"/>')
