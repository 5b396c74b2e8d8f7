"""Palette inference: kinds, ports, directions, TreeNodesModel preference, determinism."""

from __future__ import annotations

import pytest

from toolkit.infer import infer_palette, looks_like_condition
from toolkit.palette import palette_from_data, palette_to_data
from toolkit.tree.parse import parse_document
from toolkit.verify.validator import ValidationOptions, validate_document


def docs(*bodies: str):
    return [parse_document(f'<root BTCPP_format="4">\n<BehaviorTree ID="T{i}">\n{body}\n</BehaviorTree>\n</root>',
                           source=f"t{i}.xml")
            for i, body in enumerate(bodies)]


def test_builtins_and_subtrees_are_not_inferred():
    palette = infer_palette(docs('<Sequence><MoveTo goal="a"/><SubTree ID="T0"/><Sleep msec="1"/>'
                                 '<Action ID="Pick" object="cup"/></Sequence>'))
    assert list(palette.nodes) == ["MoveTo", "Pick"]
    assert palette.name == "inferred"
    assert infer_palette([], name="robot").name == "robot" and not infer_palette([]).nodes


def test_kind_from_explicit_tags():
    palette = infer_palette(docs('<Sequence><Condition ID="Ready"/><Action ID="Go"/>'
                                 '<Decorator ID="Twice"><Go2/></Decorator><Control ID="Both"><A/><B/></Control>'
                                 '</Sequence>'))
    kinds = {name: node.kind for name, node in palette.nodes.items()}
    assert kinds == {"A": "action", "B": "action", "Both": "control", "Go": "action", "Go2": "action",
                     "Ready": "condition", "Twice": "decorator"}
    assert (palette.nodes["Twice"].min_children, palette.nodes["Twice"].max_children) == (1, 1)
    assert (palette.nodes["Both"].min_children, palette.nodes["Both"].max_children) == (1, None)
    assert (palette.nodes["Go"].min_children, palette.nodes["Go"].max_children) == (0, 0)


def test_kind_from_child_count_and_a_control_seen_with_one_child():
    palette = infer_palette(docs('<Sequence><Guard><A/></Guard><Both><A/><B/></Both><Mixed><A/></Mixed></Sequence>',
                                 '<Mixed><A/><B/><C/></Mixed>'))
    assert palette.nodes["Guard"].kind == "decorator"
    assert palette.nodes["Both"].kind == "control"
    assert palette.nodes["Mixed"].kind == "control"


def test_explicit_tag_wins_over_child_count_and_majority_decides():
    palette = infer_palette(docs('<Sequence><Action ID="X"/><Action ID="X"/><Condition ID="X"/>'
                                 '<Condition ID="Y"/><Action ID="Y"/></Sequence>'))
    assert palette.nodes["X"].kind == "action"
    assert palette.nodes["Y"].kind == "action"  # a tie goes to the first of action, condition, ...


@pytest.mark.parametrize("name, expected", [
    ("IsBatteryLow", True), ("HasObject", True), ("CanGrasp", True), ("AreDoorsOpen", True),
    ("CheckBattery", True), ("Check_battery", True), ("is_ready", True), ("GoalReached", True),
    ("PathAvailable", True), ("PoseValid", True), ("BatteryCondition", True),
    ("Isolate", False), ("Checkout", False), ("Hash", False), ("Condition", False), ("Reached", False),
    ("MoveTo", False), ("Cancel", False), ("Island", False)])
def test_condition_naming_rule(name, expected):
    assert looks_like_condition(name) is expected


def test_leaf_kind_uses_the_naming_rule():
    palette = infer_palette(docs("<Sequence><IsReady/><GoalReached/><Move/><Isolate/></Sequence>"))
    assert {n: m.kind for n, m in palette.nodes.items()} == {
        "GoalReached": "condition", "IsReady": "condition", "Isolate": "action", "Move": "action"}


def test_ports_are_the_union_of_attributes_with_directions():
    palette = infer_palette(docs('<Sequence><MoveTo goal="{g}" speed="1.0" name="m"/>'
                                 '<MoveTo goal="{h}" speed="{s}" frame="map" _skipIf="x" _in="q" pose.x="1"/>'
                                 '<Action ID="MoveTo" ID2="z"/></Sequence>'))
    ports = palette.nodes["MoveTo"].ports
    assert list(ports) == ["ID2", "frame", "goal", "speed"]  # sorted; reserved and invalid names left out
    assert ports["goal"].direction == "inout"   # always a pointer
    assert ports["speed"].direction == "input"  # a literal at least once
    assert ports["frame"].direction == "input"
    assert all(p.type == "any" and not p.required and p.default is None for p in ports.values())


def test_tree_nodes_model_is_preferred_to_inference():
    doc = parse_document(
        '<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence><MoveTo goal="{g}" extra="1"/>'
        '<Guard><A/></Guard></Sequence></BehaviorTree>'
        '<TreeNodesModel><Action ID="MoveTo"><input_port name="goal" type="std::string"/>'
        '<output_port name="path" type="Path"/></Action>'
        '<Condition ID="Guard"/><Action ID="Unused"/><SubTree ID="M"/><Action ID="Sleep"/></TreeNodesModel>'
        '</root>')
    palette = infer_palette([doc])
    assert sorted(palette.nodes) == ["A", "Guard", "MoveTo", "Unused"]
    move = palette.nodes["MoveTo"]
    assert list(move.ports) == ["goal", "path"] and move.ports["goal"].type == "string"
    assert move.ports["path"].direction == "output"
    assert palette.nodes["Guard"].kind == "condition"  # the model's kind, not the child count
    # the usage not in the model is then reported by the validator
    codes = [d.code for d in validate_document(doc, palette, ValidationOptions(graph_checks=False))]
    assert "V102" in codes and "V105" in codes


def test_first_model_wins_and_usages_elsewhere_do_not_override_it():
    first = parse_document('<root BTCPP_format="4"><BehaviorTree ID="M"><Go/></BehaviorTree>'
                           '<TreeNodesModel><Condition ID="Go"/></TreeNodesModel></root>')
    second = parse_document('<root BTCPP_format="4"><BehaviorTree ID="M"><Go a="1"><X/></Go></BehaviorTree>'
                            '<TreeNodesModel><Decorator ID="Go"/></TreeNodesModel></root>')
    assert infer_palette([first, second]).nodes["Go"].kind == "condition"
    assert infer_palette([second, first]).nodes["Go"].kind == "decorator"


def test_v3_names_removed_builtins_and_bad_names_are_not_inferred():
    palette = infer_palette(docs('<Sequence><SequenceStar><A/></SequenceStar><BlackboardCheckInt value_A="1">'
                                 '<A/></BlackboardCheckInt><Action ID="bad name"/><Action ID="Root"/>'
                                 '<Action ID="Condition"/><Action/></Sequence>'))
    assert list(palette.nodes) == ["A"]


def test_inference_is_deterministic_and_round_trips_through_yaml():
    bodies = ('<Sequence><Zeta b="{x}" a="1"/><Alpha/><Mid><Zeta/></Mid></Sequence>',
              '<Fallback><Alpha c="q"/><IsOk/></Fallback>')
    one, two = infer_palette(docs(*bodies)), infer_palette(docs(*bodies))
    assert one == two and list(one.nodes) == ["Alpha", "IsOk", "Mid", "Zeta"]
    assert list(one.nodes["Zeta"].ports) == ["a", "b"]
    assert palette_from_data(palette_to_data(one)).nodes == one.nodes


def test_a_tree_validates_against_the_palette_it_implies():
    [doc] = docs('<Sequence><Guard><MoveTo goal="{g}"/></Guard><Both><IsOk/><Act x="1"/></Both>'
                 '<Action ID="Pick" object="cup"/></Sequence>')
    diagnostics = validate_document(doc, infer_palette([doc]), ValidationOptions(graph_checks=False))
    assert not [d for d in diagnostics if d.is_error]
