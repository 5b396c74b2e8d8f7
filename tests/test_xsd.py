"""The XSD compiler: the schema is valid, agrees with the validator where XSD can speak.

Every schema here is checked twice, by ``xmlschema`` (pure Python) and by
``xmllint --schema`` (libxml2, run for real: CI installs libxml2-utils, and a
missing xmllint is a failure, not a skip). xmllint is run once per batch of
files to keep the suite fast.
"""

from __future__ import annotations

import argparse
import functools
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import xmlschema
from hypothesis import HealthCheck, event, example, given, settings, strategies as st
from lxml import etree

from toolkit.builtins import BUILTINS
from toolkit.errors import BtgenError
from toolkit.palette import KIND_TAGS, NodeModel, Palette, PortModel, load_palette, palette_from_data
from toolkit.porttypes import check_literal
from toolkit.verify.validator import ValidationOptions, validate_text
from toolkit.verify.xsd import DOUBLE_PATTERN, compile_xsd, int_bounds, integer_pattern
from toolkit.yamlspec import load_yaml_text

NAV2 = Path(__file__).resolve().parents[2] / "shared" / "corpus" / "nav2"
#: Examples of the agreement property; BTGEN_XSD_EXAMPLES=3000 for a longer hunt.
EXAMPLES = int(os.environ.get("BTGEN_XSD_EXAMPLES", "60"))

TEST_PALETTE_YAML = """
palette: xsd_test
description: A tiny palette covering every port type the schema compiles.
nodes:
  MoveTo:
    kind: action
    ports:
      location: {type: location, required: true}
      speed: {type: double, default: 0.5}
      retries: {type: int, default: 3}
      mode: {type: {enum: [fast, safe]}, default: safe}
      path: {direction: output, type: Path}
  IsHolding:
    kind: condition
    ports:
      object: {required: true}
      strict: {type: bool, default: false}
  Counter:
    kind: action
    ports:
      small: {type: int, cpp_type: int8_t}
      status: {type: NodeStatus}
      total: {direction: inout, type: unsigned}
  RetryN:
    kind: decorator
    ports:
      count: {type: unsigned, required: true}
  Pair:
    kind: control
    children: 2
"""


# --------------------------------------------------------------------------- helpers
def xmllint() -> str:
    path = shutil.which("xmllint")
    if path is None:
        pytest.fail("xmllint is not installed (apt-get install libxml2-utils); the XSD tests need it")
    return path


def xmllint_verdicts(schema: Path, files: list[Path]) -> dict[str, tuple[bool, str]]:
    """{file: (validates, messages)} from one ``xmllint --noout --schema`` run."""
    result = subprocess.run([xmllint(), "--noout", "--schema", str(schema), *map(str, files)],
                            capture_output=True, text=True, timeout=120)
    output = result.stdout + result.stderr
    assert "failed to compile" not in output, output
    verdicts = {}
    for file in files:
        name = str(file)
        messages = "\n".join(line for line in output.splitlines() if line.startswith(name + ":"))
        if f"{name} validates" in output.splitlines():
            verdicts[name] = (True, messages)
        elif f"{name} fails to validate" in output.splitlines():
            verdicts[name] = (False, messages)
        else:
            pytest.fail(f"no xmllint verdict for {name}:\n{output}")
    return verdicts


@functools.lru_cache(maxsize=None)
def small_palette() -> Palette:
    base = palette_from_data(load_yaml_text(TEST_PALETTE_YAML, "xsd_test.yaml"), "xsd_test.yaml")
    return base.bind({"location": ["dock", "kitchen"]})


@functools.lru_cache(maxsize=None)
def small_schema() -> xmlschema.XMLSchema:
    return xmlschema.XMLSchema(compile_xsd(small_palette()))


def doc(body: str, root_attrs: str = 'BTCPP_format="4"') -> str:
    return f'<?xml version="1.0"?>\n<root {root_attrs}>\n{body}\n</root>\n'


def tree(node_xml: str, tree_id: str = "Main") -> str:
    return doc(f'<BehaviorTree ID="{tree_id}">\n{node_xml}\n</BehaviorTree>')


@pytest.fixture(scope="module")
def nav2_dir() -> Path:
    if not (NAV2 / "nav2_tree_nodes.xml").exists():
        pytest.fail(f"corpus missing: {NAV2} (the tests read ../shared/corpus beside the repository)")
    return NAV2


@pytest.fixture(scope="module")
def nav2_palette(nav2_dir) -> Palette:
    return load_palette(nav2_dir / "nav2_tree_nodes.xml")


@pytest.fixture(scope="module")
def nav2_xsd(nav2_palette, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("xsd") / "nav2.xsd"
    path.write_text(compile_xsd(nav2_palette), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def nav2_schema(nav2_xsd) -> xmlschema.XMLSchema:
    return xmlschema.XMLSchema(str(nav2_xsd))


@pytest.fixture(scope="module")
def test_xsd_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("xsd") / "xsd_test.xsd"
    path.write_text(compile_xsd(small_palette()), encoding="utf-8")
    return path


# --------------------------------------------------------------------------- the schema itself
def test_schema_is_a_valid_xsd_for_xmlschema_and_xmllint(nav2_xsd, nav2_schema, test_xsd_file, tmp_path):
    # xmlschema checks the text against the XSD meta-schema while building it.
    xmlschema.XMLSchema.meta_schema.validate(str(nav2_xsd))
    xmlschema.XMLSchema.meta_schema.validate(str(test_xsd_file))
    builtins_only = tmp_path / "builtins.xsd"
    builtins_only.write_text(compile_xsd(Palette("builtins")), encoding="utf-8")
    xmlschema.XMLSchema(str(builtins_only))
    sample = tmp_path / "sample.xml"
    sample.write_text(tree("<AlwaysSuccess/>"), encoding="utf-8")
    for schema in (nav2_xsd, test_xsd_file, builtins_only):
        result = subprocess.run([xmllint(), "--noout", "--schema", str(schema), str(sample)],
                                capture_output=True, text=True, timeout=60)
        assert result.returncode == 0, result.stderr
        assert "validates" in result.stderr


def test_schema_text_is_deterministic_readable_and_labelled(nav2_palette):
    first, second = compile_xsd(nav2_palette), compile_xsd(nav2_palette)
    assert first == second
    head = first[:600]
    assert "btgen" in head and "nav2_tree_nodes" in head and "122 node types" in head
    assert "\n  <xs:simpleType" in first  # indented
    root = etree.fromstring(first.encode())
    xs = "{http://www.w3.org/2001/XMLSchema}"
    assert [e.get("name") for e in root.iter(xs + "element") if e.getparent() is root] == ["root"]
    types = [e.get("name") for e in root if e.tag in (xs + "complexType", xs + "simpleType")]
    assert len(types) == len(set(types))
    choice = root.find(f"{xs}group[@name='anyNode']/{xs}choice")
    names = [e.get("name") for e in choice]
    assert len(names) == len(set(names)) == 122 + 5
    assert names[:len(BUILTINS.nodes)] == list(BUILTINS.nodes)
    assert {"SubTree", "Action", "Condition", "Control", "Decorator"} <= set(names)


def test_unwritable_names_are_left_out_with_a_comment():
    weird = Palette("weird", {
        "Action": NodeModel("Action", "action"),
        "include": NodeModel("include", "action"),
        "1Scan": NodeModel("1Scan", "action"),
        "Good": NodeModel("Good", "action", {
            "name": PortModel("name"), "_hidden": PortModel("_hidden"), "ok": PortModel("ok", type="int")}),
    })
    text = compile_xsd(weird)
    schema = xmlschema.XMLSchema(text)
    assert "left out: Action" in text and "left out: 1Scan" in text and "left out: include" in text
    assert schema.is_valid(tree('<Good ok="3" name="n"/>'))
    assert not schema.is_valid(tree('<Good _hidden="x"/>'))
    assert not schema.is_valid(tree('<Good ok="x"/>'))


def test_regular_expressions_match_porttypes_exactly():
    samples = ["0", "-0", "007", "-007", "+1", " 1", "1 ", "", "-", "12a", "2147483647", "2147483648",
               "-2147483648", "-2147483649", "4294967295", "4294967296", "127", "128", "-128", "-129",
               "255", "256", "65535", "65536", "9223372036854775807", "9223372036854775808", "1" * 30]
    samples += [str(n) for n in range(-1000, 1000, 7)]
    for cpp in ("int", "int8_t", "int16_t", "int64_t", "unsigned int", "uint8_t", "uint16_t", "uint64_t"):
        base = "unsigned" if cpp.startswith("u") else "int"
        low, high = int_bounds(PortModel("p", type=base, cpp_type=cpp))
        pattern = re.compile(integer_pattern(low, high))
        for value in samples:
            assert (pattern.fullmatch(value) is not None) == (check_literal(value, base, (), cpp) is None), \
                (cpp, value)
    double = re.compile(DOUBLE_PATTERN)
    for value in ["0", "1.", ".5", "-.5", "1e3", "1E-3", "1e+3", "1e", "e3", ".", "-", "inf", "-INF", "Infinity",
                  "nan", "NaN", "-nan", "infinit", "1.2.3", " 1", "1 ", "+1", "0x10", "1_0", "5.e2"]:
        assert (double.fullmatch(value) is not None) == (check_literal(value, "double") is None), value


# --------------------------------------------------------------------------- the Nav2 corpus
def test_nav2_trees_validate_except_application_example(nav2_dir, nav2_xsd, nav2_schema):
    files = sorted(p for p in nav2_dir.glob("*.xml") if p.name != "nav2_tree_nodes.xml")
    assert len(files) >= 15
    verdicts = xmllint_verdicts(nav2_xsd, files)
    for file in files:
        ok_lint, messages = verdicts[str(file)]
        errors = list(nav2_schema.iter_errors(str(file)))
        if file.name == "application_example.xml":
            assert not ok_lint and errors
            assert "inverter" in messages
        else:
            assert ok_lint, messages
            assert not errors, f"{file.name}: {errors[0]}"


def test_application_example_is_rejected_for_its_lowercase_inverter(nav2_dir, nav2_xsd, nav2_schema, tmp_path):
    text = (nav2_dir / "application_example.xml").read_text(encoding="utf-8")
    fixed_format = text.replace('<root main_tree_to_execute="MainTree">',
                                '<root BTCPP_format="4" main_tree_to_execute="MainTree">')
    assert fixed_format != text
    copy = tmp_path / "application_example.xml"
    copy.write_text(fixed_format, encoding="utf-8")
    errors = list(nav2_schema.iter_errors(str(copy)))
    assert len(errors) == 1 and "inverter" in str(errors[0])
    ok, messages = xmllint_verdicts(nav2_xsd, [copy])[str(copy)]
    assert not ok and "inverter" in messages
    assert nav2_schema.is_valid(fixed_format.replace("<inverter>", "<Inverter>").replace("</inverter>", "</Inverter>"))


# --------------------------------------------------------------------------- structural cases
L = "<AlwaysSuccess/>"
MAIN = 'BTCPP_format="4" main_tree_to_execute="Main"'
REJECTED = {
    "unknown_node": tree(f"<Sequence><Fly/>{L}</Sequence>"),
    "unknown_attribute": tree('<AlwaysSuccess colour="red"/>'),
    "unknown_port_on_palette_node": tree('<MoveTo location="dock" locaton="dock"/>'),
    "missing_required_port": tree(f"<Repeat>{L}</Repeat>"),
    "missing_required_palette_port": tree('<MoveTo speed="1.0"/>'),
    "bad_int": tree(f'<Repeat num_cycles="abc">{L}</Repeat>'),
    "int_with_plus_sign": tree(f'<Repeat num_cycles="+3">{L}</Repeat>'),
    "int_with_blank": tree(f'<Repeat num_cycles=" 3">{L}</Repeat>'),
    "int_out_of_range": tree(f'<Repeat num_cycles="2147483648">{L}</Repeat>'),
    "int8_out_of_range": tree('<Counter small="128"/>'),
    "negative_unsigned": tree('<Sleep msec="-5"/>'),
    "two_braces_are_not_a_pointer": tree(f'<Repeat num_cycles="{{}}">{L}</Repeat>'),
    "bad_double": tree('<MoveTo location="dock" speed="fast"/>'),
    "bool_yes": tree(f'<RunOnce then_skip="yes">{L}</RunOnce>'),
    "bad_node_status": tree(f'<Precondition if="x" else="success">{L}</Precondition>'),
    "bad_enum": tree('<MoveTo location="dock" mode="turbo"/>'),
    "world_bound_value": tree('<MoveTo location="garden"/>'),
    "output_port_literal": tree('<MoveTo location="dock" path="somewhere"/>'),
    "empty_script": tree('<AlwaysSuccess _skipIf=" "/>'),
    "decorator_two_children": tree(f"<Inverter>{L}{L}</Inverter>"),
    "decorator_no_child": tree("<Inverter/>"),
    "action_with_child": tree(f"<AlwaysSuccess>{L}</AlwaysSuccess>"),
    "control_no_children": tree("<Sequence/>"),
    "switch2_two_children": tree(f'<Switch2 variable="{{v}}" case_1="a" case_2="b">{L}{L}</Switch2>'),
    "palette_control_three_children": tree(f"<Pair>{L}{L}{L}</Pair>"),
    "tree_two_children": tree(L + L),
    "tree_no_child": doc('<BehaviorTree ID="Main"/>'),
    "second_tree_nodes_model": doc('<TreeNodesModel><Action ID="X"/></TreeNodesModel>'
                                   f'<BehaviorTree ID="Main">{L}</BehaviorTree><TreeNodesModel/>'),
    "second_tree_nodes_model_after_an_empty_one": doc(
        f'<TreeNodesModel/><BehaviorTree ID="Main">{L}</BehaviorTree><TreeNodesModel/>'),
    "id_on_compact_node": tree('<AlwaysSuccess ID="x"/>'),
    "subtree_with_child": doc(f'<BehaviorTree ID="Main"><SubTree ID="Sub">{L}</SubTree></BehaviorTree>'
                              f'<BehaviorTree ID="Sub">{L}</BehaviorTree>', MAIN),
    "subtree_bad_autoremap": doc('<BehaviorTree ID="Main"><SubTree ID="Sub" _autoremap="yes"/></BehaviorTree>'
                                 f'<BehaviorTree ID="Sub">{L}</BehaviorTree>', MAIN),
    "explicit_without_id": tree('<Action location="dock"/>'),
    "explicit_decorator_two_children": tree(f'<Decorator ID="Inverter">{L}{L}</Decorator>'),
    "invalid_tree_id": tree(L, tree_id="Main.tree"),
    "duplicate_model_id": doc('<TreeNodesModel><Action ID="X"/><Action ID="X"/></TreeNodesModel>'
                              f'<BehaviorTree ID="Main">{L}</BehaviorTree>'),
    # Stricter than the validator, which only warns (V110, V113, V119):
    "missing_format": doc(f'<BehaviorTree ID="Main">{L}</BehaviorTree>', ""),
    "format_3": doc(f'<BehaviorTree ID="Main">{L}</BehaviorTree>', 'BTCPP_format="3"'),
    "unknown_root_child": doc(f'<BehaviorTree ID="Main">{L}</BehaviorTree><Extra/>'),
    "text_in_a_leaf": tree("<AlwaysSuccess>hello</AlwaysSuccess>"),
    "not_a_root_document": f"<Sequence>{L}</Sequence>",
}
XSD_STRICTER = {"missing_format", "format_3", "unknown_root_child", "text_in_a_leaf"}

ACCEPTED = {
    "pointers_on_typed_ports": tree(
        '<Sequence><Sleep msec="{t}"/><Counter small="{s}" status="{st}" total="="/>'
        '<MoveTo location="{where}" speed="{v}" retries="{ {n} }" mode="{m}" path="{p}"/>'
        f'<Repeat num_cycles="{{n}}"><RunOnce then_skip="{{b}}">{L}</RunOnce></Repeat></Sequence>'),
    "literals": tree(
        '<Sequence><Sleep msec="0010"/><Counter small="-128" status="SKIPPED" total="4294967295"/>'
        '<MoveTo location="kitchen" speed="-.5e3" retries="-0" mode="fast"/>'
        '<MoveTo location="dock" speed="-Infinity"/><MoveTo location="dock" speed="NaN"/>'
        f'<Precondition if="a &gt; 1" else="RUNNING"><RetryN count="3">{L}</RetryN></Precondition>'
        '<IsHolding object="" strict="True"/></Sequence>'),
    "compact_and_explicit_forms": tree(
        '<Control ID="Sequence" name="s"><Action ID="MoveTo" location="dock" anything="goes"/>'
        f'<Condition ID="IsHolding" object="cup"/><Decorator ID="Inverter">{L}</Decorator>'
        f'<Pair><IsHolding object="cup"/>{L}</Pair></Control>'),
    "subtree_remapping_and_autoremap": doc(
        '<BehaviorTree ID="Main"><Sequence><SubTree ID="Sub" goal="{goal}" target="dock"/>'
        '<SubTree ID="Sub" _autoremap="true" name="again" _skipIf="done"/></Sequence></BehaviorTree>'
        f'<BehaviorTree ID="Sub">{L}</BehaviorTree>', MAIN),
    "models_before_the_trees": doc(
        '<TreeNodesModel><Action ID="MoveTo"><input_port name="location" type="std::string">Where.</input_port>'
        '<output_port name="path"/><MetadataFields><Metadata subcategory="nav"/></MetadataFields>'
        '</Action><SubTree ID="Sub" editable="true"><inout_port name="goal"/></SubTree></TreeNodesModel>'
        f'<BehaviorTree ID="Main">{L}</BehaviorTree>'),
    "models_after_the_trees": doc(
        f'<BehaviorTree ID="Main">{L}</BehaviorTree>'
        '<TreeNodesModel><Condition ID="IsHolding"><description>Holding?</description>'
        '<bidirectional_port name="x"/></Condition></TreeNodesModel>'),
    "models_between_trees_and_includes": doc(
        '<include path="other.xml"/><BehaviorTree ID="Main"><SubTree ID="Sub"/></BehaviorTree>'
        f'<TreeNodesModel/><BehaviorTree ID="Sub">{L}</BehaviorTree><include path="more.xml" ros_pkg="pkg"/>',
        MAIN),
    "comments_and_blanks": doc(
        '<!-- a comment --><BehaviorTree ID="Main"><!-- c --><Sequence><!-- c -->'
        '<AlwaysSuccess><!-- inside a leaf --></AlwaysSuccess><AlwaysFailure>\n  </AlwaysFailure>'
        '</Sequence><!-- c --></BehaviorTree><!-- c -->'),
    "pre_and_post_conditions": tree(
        '<AlwaysSuccess name="x" _skipIf="a" _successIf="b" _failureIf="c" _while="d" _onSuccess="e:=1" '
        '_onFailure="f:=1" _onHalted="g:=1" _post="h:=1"/>'),
    "child_count_ranges": tree(
        f'<Sequence><IfThenElse>{L}{L}</IfThenElse><WhileDoElse>{L}{L}{L}</WhileDoElse>'
        f'<Switch2 variable="{{v}}" case_1="a" case_2="b">{L}{L}{L}</Switch2><TryCatch>{L}{L}{L}</TryCatch>'
        f'<LoopInt queue="1;2;3" value="{{i}}">{L}</LoopInt><SetBlackboard value="1" output_key="k"/></Sequence>'),
    "tree_without_id": doc(f"<BehaviorTree>{L}</BehaviorTree>", 'BTCPP_format="4"'),
}


@pytest.fixture(scope="module")
def structural_verdicts(test_xsd_file, tmp_path_factory) -> dict[str, tuple[bool, str]]:
    folder = tmp_path_factory.mktemp("cases")
    files = {}
    for name, text in {**REJECTED, **ACCEPTED}.items():
        files[name] = folder / f"{name}.xml"
        files[name].write_text(text, encoding="utf-8")
    verdicts = xmllint_verdicts(test_xsd_file, list(files.values()))
    return {name: verdicts[str(path)] for name, path in files.items()}


@pytest.mark.parametrize("case", sorted(REJECTED))
def test_structural_errors_are_rejected(case, structural_verdicts):
    text = REJECTED[case]
    assert not small_schema().is_valid(text), f"xmlschema accepted {case}"
    ok, _ = structural_verdicts[case]
    assert not ok, f"xmllint accepted {case}"
    report = validate_text(text, small_palette())
    if case in XSD_STRICTER:
        assert report.valid, f"{case} was expected to be a warning (or nothing) for the validator"
    else:
        assert not report.valid, f"the validator accepted {case}: the schema must not be stricter"


@pytest.mark.parametrize("case", sorted(ACCEPTED))
def test_valid_constructs_are_accepted(case, structural_verdicts):
    text = ACCEPTED[case]
    errors = list(small_schema().iter_errors(text))
    assert not errors, f"xmlschema rejected {case}: {errors[0]}"
    ok, messages = structural_verdicts[case]
    assert ok, f"xmllint rejected {case}: {messages}"


# --------------------------------------------------------------------------- agreement with the validator
#: What the schema expresses of the validator's codes (with graph checks off).
XSD_CODES = {"V101", "V102", "V103", "V104", "V105", "V121"}
_EXCLUDED = {"Parallel", "ParallelAll"}  # V118 (thresholds vs children) is not XSD-expressible


def _models() -> dict[str, list[NodeModel]]:
    nodes = {**{k: v for k, v in BUILTINS.nodes.items() if k not in _EXCLUDED}, **small_palette().nodes}
    groups: dict[str, list[NodeModel]] = {"leaf": [], "decorator": [], "control": []}
    for node in nodes.values():
        groups["leaf" if node.max_children == 0 else node.kind].append(node)
    return groups


GROUPS = _models()
GOOD_VALUES = {
    "int": ["0", "-1", "42", "007", "-0", "2147483647", "-2147483648"],
    "int8": ["127", "-128", "5"],
    "unsigned": ["0", "10", "4294967295", "-0"],
    "double": ["0.5", "-1", "1e3", ".5", "5.", "inf", "-NaN", "Infinity"],
    "bool": ["0", "1", "true", "TRUE", "True", "false", "FALSE", "False"],
    "NodeStatus": ["SUCCESS", "FAILURE", "IDLE"],
    "string": ["", "hello", "a & b", "x > 1"],
}
POINTERS = ["{k}", "=", "{ }", "{a{b}", "{@k}"]
BAD_VALUES = ["abc", "+3", " 5", "5 ", "2.5", "1e", "yes", "success", "4294967296", "-2147483649", "128", "-129",
              "{}", "{", "}", "turbo", "0x10", "1_000", "nan(1)", "TRUE ", "-", ""]


def _good_values(port: PortModel) -> list[str]:
    if not port.is_input:
        return POINTERS
    if port.type in ("int", "unsigned"):
        pool = GOOD_VALUES["int8"] if port.cpp_type == "int8_t" else GOOD_VALUES[port.type]
    elif port.type in GOOD_VALUES:
        pool = GOOD_VALUES[port.type]
    elif port.values:
        pool = list(port.values)
    else:
        pool = GOOD_VALUES["string"]
    return pool + POINTERS


@st.composite
def node_xml(draw, depth: int = 0):
    """(xml, output_literal): a random node; output_literal marks a literal on an output port."""
    group = draw(st.sampled_from(["leaf", "leaf", "decorator", "control"] if depth < 2 else ["leaf"]))
    model = draw(st.sampled_from(GROUPS[group]))
    # Mostly valid nodes, so that many trees carry a single error (or none); a clean node may
    # also use the explicit form, whose attributes the schema does not check.
    clean = draw(st.integers(0, 9)) < 7
    attributes: dict[str, str] = {}
    output_literal = False
    for port in model.ports.values():
        needed = port.required and port.default is None and port.is_input
        if not (clean and needed) and draw(st.integers(0, 9)) >= (8 if needed else 4):
            continue
        pool = _good_values(port) if clean else _good_values(port) + BAD_VALUES
        value = draw(st.sampled_from(pool))
        attributes[port.name] = value
        if not port.is_input and value not in POINTERS:
            output_literal = True
    unknown = None
    if not clean:
        extra = draw(st.sampled_from([None, None, "colour", "name", "_skipIf", "_onSuccess"]))
        if extra == "colour":
            attributes["colour"] = "red"
        elif extra == "name":
            attributes["name"] = "n1"
        elif extra:
            attributes[extra] = draw(st.sampled_from(["x > 1", "", "  ", "a:=1"]))
        if draw(st.integers(0, 9)) == 0:
            unknown = "Fly"
    low, high = model.min_children, model.max_children
    if clean:
        count = draw(st.integers(low, low + 2 if high is None else high))
    else:
        count = draw(st.integers(max(low - 1, 0), (low + 2 if high is None else high + 1)))
    if depth >= 2:
        count = min(count, 0 if clean or draw(st.booleans()) else 1)
        clean = clean and count >= low
    children = [draw(node_xml(depth + 1)) if depth < 2 else ("<AlwaysFailure/>", False) for _ in range(count)]
    tag = unknown or model.name
    if clean and unknown is None and draw(st.integers(0, 3)) == 0:
        tag = KIND_TAGS[model.kind]
        attributes = {"ID": model.name, **attributes}
    element = etree.Element(tag, attributes)
    for child_xml, child_literal in children:
        element.append(etree.fromstring(child_xml))
        output_literal = output_literal or child_literal
    return etree.tostring(element, encoding="unicode"), output_literal


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(node_xml())
@example(('<ReactiveSequence><AsyncSequence><AlwaysSuccess/></AsyncSequence>'
          '<AsyncSequence><AlwaysSuccess/></AsyncSequence></ReactiveSequence>', False))
def test_schema_and_validator_agree_where_xsd_can_express_the_rule(generated):
    node, output_literal = generated
    text = tree(node)
    schema_ok = small_schema().is_valid(text)
    report = validate_text(text, small_palette(), options=ValidationOptions(graph_checks=False))
    # The schema can say "a script attribute is not empty", not "a script parses" (V121 on script syntax),
    # and counts a control's children, not their kinds (V105 on two AsyncSequences in a ReactiveSequence).
    codes = {d.code for d in report.errors
             if not (d.code == "V121" and ("has an empty script" not in d.message or "." in d.message.split()[0]))
             and not (d.code == "V105" and "at most one AsyncSequence" in d.message)}
    codes |= {"V121?" for d in report.errors if d.code == "V121" and d.code not in codes}
    event(f"schema {'accepts' if schema_ok else 'rejects'}; validator: {','.join(sorted(codes)) or 'valid'}")
    if not schema_ok:
        # A literal on an output port is the graph check G202, off here.
        assert codes or output_literal, f"the schema rejects a tree the validator accepts:\n{text}"
    if codes and codes <= XSD_CODES:
        assert not schema_ok, f"the validator reports {sorted(codes)} but the schema accepts:\n{text}"
    if not codes and not output_literal:
        assert schema_ok, f"the validator accepts but the schema rejects:\n{text}"
    if output_literal:
        assert not schema_ok, text
        assert "G202" in validate_text(text, small_palette()).codes() or codes


# --------------------------------------------------------------------------- the command
def _cli(argv: list[str]) -> int:
    from toolkit.cli import xsd as command

    parser = argparse.ArgumentParser(prog="btgen")
    command.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_writes_the_schema_and_a_summary(nav2_dir, tmp_path, capsys):
    output = tmp_path / "schema.xsd"
    assert _cli(["xsd", "--palette", str(nav2_dir / "nav2_tree_nodes.xml"), "-o", str(output)]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.strip() == f"wrote {output}: 122 node types"
    xmlschema.XMLSchema(str(output))
    assert _cli(["xsd"]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("<?xml") and "btcpp-builtins" in printed
    xmlschema.XMLSchema(printed)


def test_cli_help_has_runnable_examples_and_reports_a_missing_palette(tmp_path, capsys):
    from toolkit.cli import xsd as command

    parser = argparse.ArgumentParser(prog="btgen")
    command.register(parser.add_subparsers(dest="command"))
    with pytest.raises(SystemExit):
        parser.parse_args(["xsd", "--help"])
    help_text = capsys.readouterr().out
    assert "examples:" in help_text and "btgen xsd --palette" in help_text and "xmllint" in help_text
    with pytest.raises(BtgenError) as caught:
        _cli(["xsd", "--palette", str(tmp_path / "missing.yaml")])
    assert caught.value.diagnostics[0].code == "P009"
