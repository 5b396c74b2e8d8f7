"""Palettes: the YAML format, its error messages, and TreeNodesModel import/export."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from toolkit.errors import BtgenError
from toolkit.palette import (Palette, NodeModel, PortModel, palette_from_treenodesmodel, palette_from_data,
                             palette_to_treenodesmodel, palette_to_yaml, shipped_palettes, find_palette)
from toolkit.yamlspec import load_yaml_text
from toolkit.builtins import BUILTINS

from .conftest import small_palette


def codes_of(text: str) -> list[tuple[str, int | None]]:
    with pytest.raises(BtgenError) as caught:
        small_palette(text)
    return [(d.code, d.line) for d in caught.value.diagnostics]


def test_shipped_palettes_load_and_cover_the_benchmark_domains():
    assert {"mobile_base", "tabletop_manipulator"} <= set(shipped_palettes())
    base = find_palette("mobile_base")
    for name in ("MoveTo", "ComputePathToPose", "FollowPath", "Spin", "BackUp", "IsBatteryLow", "Charge",
                 "RecoveryNode", "PipelineSequence"):
        assert name in base.nodes
    arm = find_palette("tabletop_manipulator")
    for name in ("Pick", "Place", "Stack", "OpenGripper", "CloseGripper", "MoveArmTo", "IsHolding", "DetectObject"):
        assert name in arm.nodes
    assert base.nodes["ComputePathToPose"].ports["planner_id"].values == ("AStar", "Dijkstra")
    assert base.nodes["RecoveryNode"].children_rule() == "exactly 2 children"


def test_builtin_catalog_matches_btcpp_4_10_registrations():
    expected = {"Sequence", "AsyncSequence", "SequenceWithMemory", "Fallback", "AsyncFallback", "ReactiveSequence",
                "ReactiveFallback", "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse", "TryCatch",
                "Switch2", "Switch3", "Switch4", "Switch5", "Switch6", "Inverter", "ForceSuccess", "ForceFailure",
                "KeepRunningUntilFailure", "Repeat", "RetryUntilSuccessful", "Timeout", "Delay", "RunOnce",
                "Precondition", "LoopInt", "LoopDouble", "LoopString", "LoopBool", "SkipUnlessUpdated",
                "WaitValueUpdate", "AlwaysSuccess", "AlwaysFailure", "Script", "ScriptCondition", "SetBlackboard",
                "UnsetBlackboard", "Sleep", "WasEntryUpdated"}
    assert set(BUILTINS.nodes) == expected
    assert BUILTINS.nodes["Parallel"].ports["success_count"].default == "-1"
    assert BUILTINS.nodes["Switch4"].min_children == BUILTINS.nodes["Switch4"].max_children == 5
    assert BUILTINS.nodes["TryCatch"].min_children == 2
    assert BUILTINS.nodes["Precondition"].ports["else"].values[3] == "FAILURE"


def test_yaml_syntax_error_has_line():
    assert codes_of("palette: p\nnodes:\n  A: {kind: action\n") [0][0] == "P001"


def test_unknown_keys_are_errors_with_lines_and_suggestions():
    text = "palette: p\nnodes:\n  A:\n    kind: action\n    prots: {}\n"
    with pytest.raises(BtgenError) as caught:
        small_palette(text)
    (diag,) = caught.value.diagnostics
    assert (diag.code, diag.line, diag.file) == ("P002", 5, "test.yaml")
    assert "ports" in diag.format()


def test_duplicate_node_is_an_error_with_both_lines():
    text = "palette: p\nnodes:\n  A: {kind: action}\n  A: {kind: condition}\n"
    ((code, line),) = codes_of(text)
    assert (code, line) == ("P003", 4)


def test_port_required_and_defaulted_is_rejected():
    text = "palette: p\nnodes:\n  A:\n    kind: action\n    ports:\n      x: {type: int, required: true, default: 3}\n"
    assert codes_of(text) == [("P004", 6)]


@pytest.mark.parametrize("name", ["Move To", "nav.move", "a/b", "Root", "x:y"])
def test_names_btcpp_forbids_are_rejected(name):
    text = f"palette: p\nnodes:\n  '{name}': {{kind: action}}\n"
    assert codes_of(text)[0][0] == "P005"


@pytest.mark.parametrize("port", ["1st", "name", "_skipIf", "ID", "bad port"])
def test_port_names_btcpp_forbids_are_rejected(port):
    text = f"palette: p\nnodes:\n  A:\n    kind: action\n    ports:\n      '{port}': {{}}\n"
    assert codes_of(text)[0][0] == "P005"


def test_builtin_names_cannot_be_redefined():
    assert codes_of("palette: p\nnodes:\n  Sequence: {kind: control}\n") == [("P008", 3)]
    assert codes_of("palette: p\nnodes:\n  SubTree: {kind: action}\n") == [("P008", 3)]


def test_bad_kind_direction_and_default_type():
    text = ("palette: p\nnodes:\n  A:\n    kind: behaviour\n  B:\n    kind: action\n    ports:\n"
            "      x: {direction: sideways}\n      n: {type: {enum: [a, b]}, default: c}\n")
    assert [c for c, _ in codes_of(text)] == ["P006", "P006", "P006"]


def test_set_up_steps_are_declared_with_after_and_checked():
    """``after: {Pick: [object]}``: a Place comes after a Pick of the same object. The named node
    must be in the palette and both must have the shared ports; errors name the line."""
    good = small_palette("palette: p\nnodes:\n  Pick:\n    kind: action\n    ports: {object: {type: object}}\n"
                         "  Place:\n    kind: action\n    after: {Pick: [object]}\n"
                         "    ports: {object: {type: object}}\n  Dock: {kind: action}\n"
                         "  Charge: {kind: action, after: {Dock: []}}\n")
    assert good.get("Place").after == {"Pick": ("object",)} and good.get("Charge").after == {"Dock": ()}
    assert good.get("Pick").after == {}
    assert codes_of("palette: p\nnodes:\n  Charge: {kind: action, after: {Dock: []}}\n") == [("P006", 3)]
    assert codes_of("palette: p\nnodes:\n  Pick: {kind: action}\n  Place:\n    kind: action\n"
                    "    after: {Pick: [object]}\n") == [("P006", 6), ("P006", 5)]
    assert codes_of("palette: p\nnodes:\n  Place: {kind: action, after: Pick}\n") == [("P006", 3)]
    mobile, arm = find_palette("mobile_base"), find_palette("tabletop_manipulator")
    assert mobile.get("Charge").after == {"GoToDock": ()} and arm.get("Stack").after == {"Pick": ("object",)}


def test_missing_required_fields():
    assert [c for c, _ in codes_of("nodes: {}\n")] == ["P007"]
    assert [c for c, _ in codes_of("palette: p\nnodes:\n  A: {description: x}\n")] == ["P007"]


def test_yaml_keys_are_names_not_booleans():
    """Regression: YAML 1.1 read the port `on` of Stack as the boolean True."""
    palette = small_palette("palette: p\nnodes:\n  Stack:\n    kind: action\n    ports:\n      on: {}\n      off: {}\n")
    assert list(palette.nodes["Stack"].ports) == ["on", "off"]


def test_nav2_import_reads_every_node(nav2_palette):
    assert len(nav2_palette.nodes) == 81
    back_up = nav2_palette.nodes["BackUp"]
    assert back_up.kind == "action"
    assert back_up.ports["backup_dist"].default == "0.15"
    assert back_up.ports["backup_dist"].type == "double"
    assert back_up.ports["error_code_id"].direction == "output"
    assert back_up.ports["server_timeout"].type == "chrono::milliseconds"
    assert nav2_palette.nodes["RecoveryNode"].kind == "control"
    assert nav2_palette.nodes["RateController"].kind == "decorator"


def _essentials(palette: Palette):
    return {name: (node.kind, node.description,
                   [(p.name, p.direction, p.default, p.description, p.export_type()) for p in node.ports.values()])
            for name, node in palette.nodes.items()}


def test_treenodesmodel_round_trip_is_lossless(nav2_palette):
    exported = palette_to_treenodesmodel(nav2_palette)
    again = palette_from_treenodesmodel(exported, source="exported.xml")
    assert _essentials(again) == _essentials(nav2_palette)


def test_yaml_round_trip_of_imported_and_shipped_palettes(nav2_palette, mobile_base, manipulator):
    for palette in (nav2_palette, mobile_base, manipulator):
        again = palette_from_data(load_yaml_text(palette_to_yaml(palette), "again.yaml"), "again.yaml")
        assert again.nodes == palette.nodes


def test_export_of_yaml_palette_keeps_descriptions_and_defaults(mobile_base):
    again = palette_from_treenodesmodel(palette_to_treenodesmodel(mobile_base))
    assert again.nodes["MoveTo"].description == mobile_base.nodes["MoveTo"].description
    assert again.nodes["Spin"].ports["spin_dist"].default == "1.57"
    assert again.nodes["ComputePathToPose"].ports["path"].direction == "output"


def test_bind_restricts_world_bound_types(mobile_base):
    bound = mobile_base.bind({"location": ["dock", "packing"]})
    port = bound.nodes["MoveTo"].ports["location"]
    assert port.check_literal("dock") is None
    assert "kitchen" in port.check_literal("kitchen")
    assert mobile_base.nodes["MoveTo"].ports["location"].check_literal("kitchen") is None


_names = st.from_regex(r"[A-Z][A-Za-z0-9_]{0,10}", fullmatch=True).filter(lambda n: n not in BUILTINS.nodes
                                                                        and n not in ("Root", "SubTree"))
_port_names = st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True).filter(lambda n: n != "name")
_text = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=20).map(str.strip)


@st.composite
def palettes(draw):
    nodes = {}
    for name in draw(st.lists(_names, min_size=1, max_size=4, unique=True)):
        kind = draw(st.sampled_from(["action", "condition", "control", "decorator"]))
        ports = {}
        for pname in draw(st.lists(_port_names, max_size=3, unique=True)):
            direction = draw(st.sampled_from(["input", "output", "inout"]))
            kind_of_type = draw(st.sampled_from(["string", "int", "double", "bool", "Path"]))
            default = draw(st.one_of(st.none(), st.sampled_from(["1", "0", "{key}"])))
            ports[pname] = PortModel(pname, direction, kind_of_type, (), False, default, draw(_text))
        low, high = {"control": (1, None), "decorator": (1, 1)}.get(kind, (0, 0))
        nodes[name] = NodeModel(name, kind, ports, draw(_text), low, high)
    return Palette("generated", nodes)


@settings(max_examples=40, deadline=None)
@given(palettes())
def test_round_trips_are_lossless_property(palette):
    via_xml = palette_from_treenodesmodel(palette_to_treenodesmodel(palette))
    assert _essentials(via_xml) == _essentials(palette)
    via_yaml = palette_from_data(load_yaml_text(palette_to_yaml(palette)), None)
    assert _essentials(via_yaml) == _essentials(palette)


def test_readme_documents_every_diagnostic_code():
    from toolkit.errors import CODES
    from .conftest import REPO

    readme = (REPO / "README.md").read_text()
    missing = [code for code in CODES if f"`{code}`" not in readme]
    assert not missing, f"README.md does not document {missing}"


@pytest.mark.parametrize("tag", ["Action", "Condition", "Control", "Decorator"])
def test_explicit_tags_cannot_be_node_names(tag):
    assert codes_of(f"palette: p\nnodes:\n  {tag}: {{kind: action}}\n") == [("P008", 3)]


def test_a_number_port_declares_what_it_measures_with_unit():
    """``unit`` (``toolkit.porttypes.UNITS``) is for number ports; it survives a YAML round trip."""
    text = ("palette: p\nnodes:\n  Wait:\n    kind: action\n    ports:\n"
            "      wait_duration: {type: double, unit: s}\n")
    palette = small_palette(text)
    assert palette.get("Wait").ports["wait_duration"].unit == "s"
    again = palette_from_data(load_yaml_text(palette_to_yaml(palette), "again.yaml"), "again.yaml")
    assert again.get("Wait").ports["wait_duration"].unit == "s"
    assert codes_of(text.replace("unit: s", "unit: parsecs")) == [("P006", 6)]
    assert codes_of(text.replace("type: double", "type: string")) == [("P006", 6)]
