"""The .btlog reader/writer and the embedded tree XML, checked against BT.CPP's FileLogger2.

The oracle tests run BT.CPP 4.8.2 (``behaviortreepy``). The file layout and the
``<BehaviorTree>`` sections of the XML must be BT.CPP's byte for byte; the
``<TreeNodesModel>`` holds our catalog's models and is compared by structure
(IDs, kinds, port names and directions). The other tests hold what those runs
showed, so they still mean something without the bindings.
"""

from __future__ import annotations

import struct
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from toolkit.builtins import BUILTINS
from toolkit.execute.btlog import (
    MAGIC, STATUS_CODES, BtlogWriter, LogNode, LogTree, log_tree, read_btlog, tree_xml, unordered_order,
)
from toolkit.execute.build import build_tree_from_text
from toolkit.execute.oracle import STUB_TYPE, stub_document
from toolkit.execute.scripted import ScriptBook
from toolkit.palette import KIND_TAGS, NodeModel, Palette, PortModel
from toolkit.tree.parse import parse_document
from toolkit.tree.serialize import serialize

# ------------------------------------------------------------------ trees used throughout

TREE_SIMPLE = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence><A/><Fallback name="fb"><B/><A name="a2"/></Fallback><SubTree ID="Sub"/></Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub"><Sequence><A/></Sequence></BehaviorTree>
</root>"""

# several <BehaviorTree>s: nesting, one tree instantiated three times, name == ID,
# the explicit <Action ID=...> form and a tree that is never instantiated
TREE_MULTI = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Unused"><A/></BehaviorTree>
  <BehaviorTree ID="Main">
    <Sequence name="seq">
      <SubTree ID="Sub" name="Sub"/>
      <SubTree ID="Sub" name="second"/>
      <SubTree ID="Outer"/>
      <Action ID="A"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub"><Fallback><B/><A name="named"/></Fallback></BehaviorTree>
  <BehaviorTree ID="Outer"><Sequence><SubTree ID="Sub"/><Inverter><B/></Inverter></Sequence></BehaviorTree>
</root>"""

# built-in nodes with ports (defaults filled in, hash order), scripts, escaping, remapping
TREE_PORTS = """<root BTCPP_format="4" main_tree_to_execute="Main">
<BehaviorTree ID="Main">
 <Sequence name="seq">
  <SetBlackboard value="1" output_key="x" _skipIf="false" _onSuccess="y:=2" _while="true" _post="z:=1" _failureIf="false"/>
  <Script code=" a:='q&quot;s&gt;' ; b:= 3 &lt; 4 "/>
  <Parallel success_count="1"><A/><A/></Parallel>
  <Switch3 variable="{x}" case_1="1" case_3="3"><A/><A/><A/><A/></Switch3>
  <RunOnce><A name="x &lt;y&gt; &apos;q&apos; &amp;"/></RunOnce>
  <Precondition if="true"><A/></Precondition>
  <SubTree ID="Sub" x="{x}" foo="bar" k3="{=}" _autoremap="false"/>
 </Sequence>
</BehaviorTree>
<BehaviorTree ID="Sub"><Sequence><AlwaysSuccess/></Sequence></BehaviorTree>
</root>"""

# What BT.CPP 4.8.2 embeds for TREE_PORTS before <TreeNodesModel>, copied from a real run.
TREE_PORTS_BTCPP = """<root BTCPP_format="4">
    <BehaviorTree ID="Main" _fullpath="">
        <Sequence name="seq" _uid="1">
            <SetBlackboard name="SetBlackboard" _uid="2" value="1" output_key="x" _failureIf="false" _skipIf="false" _while="true" _onSuccess="y:=2" _post="z:=1"/>
            <Script name="Script" _uid="3" code=" a:=&apos;q&quot;s&gt;&apos; ; b:= 3 &lt; 4 "/>
            <Parallel name="Parallel" _uid="4" failure_count="1" success_count="1">
                <A name="A" _uid="5"/>
                <A name="A" _uid="6"/>
            </Parallel>
            <Switch3 name="Switch3" _uid="7" variable="{x}" case_1="1" case_3="3">
                <A name="A" _uid="8"/>
                <A name="A" _uid="9"/>
                <A name="A" _uid="10"/>
                <A name="A" _uid="11"/>
            </Switch3>
            <RunOnce name="RunOnce" _uid="12" then_skip="true">
                <A name="x &lt;y&gt; &apos;q&apos; &amp;" _uid="13"/>
            </RunOnce>
            <Precondition name="Precondition" _uid="14" else="FAILURE" if="true">
                <A name="A" _uid="15"/>
            </Precondition>
            <SubTree ID="Sub" _fullpath="Sub::16" _uid="16" k3="{=}" foo="bar" x="{x}"/>
        </Sequence>
    </BehaviorTree>
    <BehaviorTree ID="Sub" _fullpath="Sub::16">
        <Sequence name="Sequence" _uid="17">
            <AlwaysSuccess name="AlwaysSuccess" _uid="18"/>
        </Sequence>
    </BehaviorTree>
"""

# (uid, previous, new) that BT.CPP 4.8.2 logs for one tick_while_running() of TREE_SIMPLE
I, R, S, F = "IDLE", "RUNNING", "SUCCESS", "FAILURE"
TREE_SIMPLE_TRANSITIONS = [
    (1, I, R), (2, I, R), (2, R, S), (3, I, R), (4, I, R), (4, R, F), (5, I, R), (5, R, S),
    (4, F, I), (5, S, I), (3, R, S), (6, I, R), (7, I, R), (8, I, R), (8, R, S), (8, S, I),
    (7, R, S), (7, S, I), (6, R, S), (2, S, I), (3, S, I), (6, S, I), (1, R, S), (1, S, I),
]

# a SubTree with remapping (pointer and literal) instantiated twice, a nested
# SubTree, _skipIf on leaves and on a SubTree, _onSuccess; go, detect and grasp
# are scripted stubs
TREE_EXEC = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <Script code="target:='dock'; skip:=false"/>
      <MoveTo name="go" goal="{target}" _skipIf="skip"/>
      <SubTree ID="Fetch" item="{target}" _autoremap="false"/>
      <SubTree ID="Fetch" name="again" item="cup" _skipIf="skip == true"/>
      <Fallback name="fb">
        <Detect name="detect"/>
        <AlwaysSuccess/>
      </Fallback>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Fetch">
    <Sequence>
      <Grasp name="grasp" _skipIf="item == 'none'" _onSuccess="done := true"/>
      <SubTree ID="Leaf"/>
      <SetBlackboard value="{item}" output_key="got"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Leaf"><Inverter><AlwaysFailure/></Inverter></BehaviorTree>
</root>"""
EXEC_OUTCOMES = {"go": "S", "detect": "F", "grasp": "S"}
EXEC_PALETTE = Palette("exec", {
    "MoveTo": NodeModel("MoveTo", "action", {"goal": PortModel("goal", required=True)}),
    "Detect": NodeModel("Detect", "condition"),
    "Grasp": NodeModel("Grasp", "action"),
    "Wave": NodeModel("Wave", "action", {"times": PortModel("times", type="int", default="2")}),
})
# (uid, full path) of every node of TREE_EXEC, as BT.CPP 4.8.2 numbered them
TREE_EXEC_NODES = [
    (1, "Sequence::1"), (2, "Script::2"), (3, "go"), (4, "Fetch::4"), (5, "Fetch::4/Sequence::5"),
    (6, "Fetch::4/grasp"), (7, "Fetch::4/Leaf::7"), (8, "Fetch::4/Leaf::7/Inverter::8"),
    (9, "Fetch::4/Leaf::7/AlwaysFailure::9"), (10, "Fetch::4/SetBlackboard::10"), (11, "again"),
    (12, "again/Sequence::12"), (13, "again/grasp"), (14, "again/Leaf::14"),
    (15, "again/Leaf::14/Inverter::15"), (16, "again/Leaf::14/AlwaysFailure::16"),
    (17, "again/SetBlackboard::17"), (18, "fb"), (19, "detect"), (20, "AlwaysSuccess::20"),
]
TREE_EXEC_INSTANCES = [("Main", ""), ("Fetch", "Fetch::4"), ("Leaf", "Fetch::4/Leaf::7"),
                       ("Fetch", "again"), ("Leaf", "again/Leaf::14")]

USER_MODELS = {"A": NodeModel("A", "action"), "B": NodeModel("B", "action")}

# Where our catalog (BehaviorTree.CPP 4.10) and BT.CPP 4.8.2 list different node
# types. Nothing else may differ in IDs, kinds, port names or port directions.
#   TryCatch: registered by BT.CPP from 4.10 on, so 4.8.2 does not list it.
#   SubTree: BT.CPP lists it (port _autoremap); our catalog reserves the name
#   but does not model it (toolkit/builtins.py).
# Port types are not compared; e.g. the LoopX queue is a
# std::shared_ptr<std::deque<...>> in 4.8.2 and untyped in our catalog (and 4.10).
ONLY_OURS = {"TryCatch": ("Control", {"catch_on_halt": "input_port"})}
ONLY_BTCPP = {"SubTree": ("SubTree", {"_autoremap": "input_port"})}


def instantiate(xml_text: str, main: str = "Main") -> LogTree:
    """A LogTree for ``xml_text``, numbered and named by the rules in btlog's docstring."""
    trees = {bt.get("ID"): bt for bt in ET.fromstring(xml_text).iter("BehaviorTree")}
    counter = [0]
    subtrees: list = []

    def make(elem: ET.Element, prefix: str) -> LogNode:
        explicit = elem.tag in ("Action", "Condition", "Control", "Decorator")
        rid = elem.get("ID") if explicit else elem.tag
        type_id = elem.get("ID") if elem.tag == "SubTree" else rid
        name = elem.get("name", type_id)
        counter[0] += 1
        uid = counter[0]
        path = prefix + name + (f"::{uid}" if name == type_id else "")
        ports = {k: v for k, v in elem.attrib.items() if k not in ("ID", "name")}
        node = LogNode(uid, rid, name, path, ports)
        if elem.tag == "SubTree":
            node.subtree_id = type_id
            parent = prefix[:-1]
            instance(type_id, (parent + "/" if parent else "") + elem.get("name", f"{type_id}::{uid}"))
        else:
            node.children = [make(child, prefix) for child in elem]
        return node

    def instance(tree_id: str, path: str) -> None:
        slot = len(subtrees)
        subtrees.append(None)            # BT.CPP lists the instance before creating its nodes
        subtrees[slot] = (tree_id, make(trees[tree_id][0], path + "/" if path else ""))

    instance(main, "")
    return LogTree(subtrees, dict(USER_MODELS))


def sections(xml: str) -> str:
    """The XML before ``<TreeNodesModel>``: the part that must be BT.CPP's byte for byte."""
    return xml[:xml.index("    <TreeNodesModel>")]


def model_signatures(xml: str) -> dict[str, tuple[str, dict[str, str]]]:
    """ID -> (kind tag, {port name: direction tag}) of the embedded TreeNodesModel."""
    models = ET.fromstring(xml).find("TreeNodesModel")
    return {m.get("ID"): (m.tag, {p.get("name"): p.tag for p in m if p.tag.endswith("_port")})
            for m in models}


def assert_models_match_btcpp(ours_xml: str, btcpp_xml: str) -> None:
    ours, theirs = model_signatures(ours_xml), model_signatures(btcpp_xml)
    for rid, signature in ONLY_OURS.items():
        assert ours.pop(rid) == signature
    for rid, signature in ONLY_BTCPP.items():
        assert theirs.pop(rid) == signature
    assert ours == theirs


def stubbed_text(xml_text: str, names) -> str:
    """``xml_text`` with the named nodes turned into port-less stubs, as the oracle does."""
    return serialize(stub_document(parse_document(xml_text), names))


def header_size(data: bytes) -> int:
    return len(MAGIC) + 5 + struct.unpack_from("<i", data, len(MAGIC) + 1)[0] + 8


# ------------------------------------------------------------------ format, without BT.CPP

def test_status_codes_are_btcpp_node_status():
    assert STATUS_CODES == {"IDLE": 0, "RUNNING": 1, "SUCCESS": 2, "FAILURE": 3, "SKIPPED": 4}


def test_writer_byte_layout(tmp_path):
    path = tmp_path / "t.btlog"
    with BtlogWriter(path, "<root/>\n", 1_700_000_000_000_000) as log:
        log.transition(1_700_000_000_000_000, 1, "IDLE", "RUNNING")
        log.transition(1_700_000_000_000_000 + 0x0102030405, 513, "RUNNING", "SKIPPED")
    expected = (b"BTCPP4-FileLogger2" + b"\x01" + struct.pack("<i", 8) + b"<root/>\n"
                + struct.pack("<q", 1_700_000_000_000_000)
                + bytes([0, 0, 0, 0, 0, 0, 1, 0, 1])
                + bytes([5, 4, 3, 2, 1, 0, 1, 2, 4]))
    assert path.read_bytes() == expected


def test_round_trip_rebuilds_previous_status(tmp_path):
    path = tmp_path / "t.btlog"
    first = 1_797_000_000_123_456
    transitions = [(first + 10, 1, I, R), (first + 11, 2, I, R), (first + 12, 2, R, F),
                   (first + 12, 1, R, F), (first + 40, 2, F, I), (first + 41, 1, F, I),
                   (first + (1 << 48) - 1, 3, I, "SKIPPED")]
    with BtlogWriter(path, "<root>é</root>", first) as log:
        for ts, uid, prev, new in transitions:
            log.transition(ts, uid, prev, new)
    got = read_btlog(path)
    assert (got.xml, got.first_timestamp_us, got.transitions) == ("<root>é</root>", first, transitions)


def _good_file() -> bytes:
    return (MAGIC + b"\x01" + struct.pack("<i", 3) + b"<a>" + struct.pack("<q", 5)
            + bytes([1, 0, 0, 0, 0, 0, 7, 0, 2]))


@pytest.mark.parametrize("data, message", [
    (b"", "too short"),
    (b"BTCPP3-FileLogger2\x01" + bytes(20), "not a btlog"),
    (MAGIC + b"\x02" + bytes(20), "protocol 2"),
    (_good_file()[:25], "announces 3 bytes"),
    (MAGIC + b"\x01" + struct.pack("<i", -1) + bytes(8), "announces -1"),
    (_good_file()[:-1], "truncated"),
    (_good_file()[:-1] + b"\x05", "status byte 5"),
    (MAGIC + b"\x01" + struct.pack("<i", 1) + b"\xff" + bytes(8), "not UTF-8"),
])
def test_reader_rejects_malformed_files(tmp_path, data, message):
    path = tmp_path / "bad.btlog"
    path.write_bytes(data)
    with pytest.raises(ValueError, match=message):
        read_btlog(path)
    path.write_bytes(_good_file())
    assert read_btlog(path).transitions == [(6, 7, I, S)]


def test_writer_rejects_what_the_format_cannot_hold(tmp_path):
    log = BtlogWriter(tmp_path / "w.btlog", "<root/>", 1000)
    for args, message in [((999, 1, I, R), "from the first"), ((1000 + (1 << 48), 1, I, R), "from the first"),
                          ((1000, 65536, I, R), "16 bits"), ((1000, 1, I, "DONE"), "new status"),
                          ((1000, 1, "idle", R), "previous status")]:
        with pytest.raises(ValueError, match=message):
            log.transition(*args)
    log.close()
    with pytest.raises(ValueError, match="closed"):
        log.transition(1000, 1, I, R)


def test_unordered_order_matches_libstdcxx():
    # orders BT.CPP 4.8.2 printed (its PortsList is a std::unordered_map) and g++ 12 produced
    assert unordered_order(["variable"] + [f"case_{i}" for i in range(1, 7)]) == [
        "case_5", "case_4", "case_6", "case_3", "case_2", "case_1", "variable"]
    assert unordered_order(["queue", "if_empty", "value"]) == ["value", "if_empty", "queue"]
    assert unordered_order(["success_count", "failure_count"]) == ["failure_count", "success_count"]
    assert unordered_order(["x", "foo", "k3"]) == ["k3", "foo", "x"]
    keys = [f"port_{i}" for i in range(40)]            # crosses the 13 -> 29 -> 59 rehashes
    assert sorted(unordered_order(keys)) == sorted(keys)
    assert unordered_order(["a", "b", "a"]) == ["b", "a"]


def test_tree_xml_nodes_match_btcpp_without_the_bindings():
    xml = tree_xml(instantiate(TREE_PORTS))
    assert sections(xml) == TREE_PORTS_BTCPP
    assert xml.endswith('        <Control ID="WhileDoElse"/>\n    </TreeNodesModel>\n</root>\n')


def test_subtree_instance_paths():
    tree = instantiate(TREE_MULTI)
    paths = [ET.fromstring(tree_xml(tree)).findall("BehaviorTree")[i].get("_fullpath") for i in range(5)]
    assert paths == ["", "Sub", "second", "Outer::10", "Outer::10/Sub::12"]
    first_sub = tree.subtrees[0][1].children[0]
    assert (first_sub.full_path, tree.subtrees[1][1].full_path) == ("Sub::2", "Sub/Fallback::3")
    assert [root.uid for _, root in tree.subtrees] == [1, 3, 7, 11, 13]
    with pytest.raises(ValueError, match="SubTree nodes"):
        tree_xml(LogTree(tree.subtrees[:2]))


def test_builtin_models_come_from_the_catalog():
    xml = tree_xml(instantiate(TREE_SIMPLE))
    models = ET.fromstring(xml).find("TreeNodesModel")
    ids = [m.get("ID") for m in models]
    assert ids == sorted(ids) and set(ids) == set(BUILTINS.nodes) | {"A", "B"}
    assert "SubTree" not in ids and "TryCatch" in ids
    for element in models:
        model = BUILTINS.nodes.get(element.get("ID")) or USER_MODELS[element.get("ID")]
        assert element.tag == KIND_TAGS[model.kind]
        ports = [p for p in element if p.tag.endswith("_port")]
        assert [p.get("name") for p in ports] == unordered_order(model.ports)
        for p in ports:
            port = model.ports[p.get("name")]
            assert p.tag == f"{port.direction}_port"
            assert (p.get("type"), p.get("default")) == (port.export_type(), port.default)
            assert (p.text or "") == port.description              # our sentences, not BT.CPP's
    assert models.find("Decorator[@ID='LoopInt']/inout_port[@name='queue']").get("type") is None
    assert models.find("Decorator[@ID='Timeout']/input_port[@name='msec']").get("type") == "unsigned int"
    assert models.find("Decorator[@ID='Precondition']/input_port[@name='else']").attrib == {
        "name": "else", "type": "BT::NodeStatus", "default": "FAILURE"}


def test_models_user_ports_defaults():
    move = NodeModel("MoveTo", "action", {
        "goal": PortModel("goal", "input", "string", description="where to <go>"),
        "speed": PortModel("speed", "input", "double", default="0.5", cpp_type="float"),
        "path": PortModel("path", "output", "Path", default="{path}"),
        "hint": PortModel("hint", "inout", "any", default="{hint}")})
    node = LogNode(2, "MoveTo", "go", "go", {"goal": "kitchen", "_skipIf": "done", "_description": "x"})
    tree = LogTree([("Main", LogNode(1, "Sequence", "Sequence", "Sequence::1", {}, [node]))], {"MoveTo": move})
    xml = tree_xml(tree)
    line = next(ln for ln in xml.splitlines() if "<MoveTo" in ln).strip()
    attrs = ET.fromstring(line).attrib
    assert list(attrs)[:2] == ["name", "_uid"] and list(attrs)[-1] == "_skipIf"
    assert attrs == {"name": "go", "_uid": "2", "goal": "kitchen", "speed": "0.5", "hint": "{hint}",
                     "path": "{path}", "_skipIf": "done"}
    model = ET.fromstring(xml).find("TreeNodesModel/Action[@ID='MoveTo']")
    assert [p.get("name") for p in model] == unordered_order(["goal", "speed", "path", "hint"])
    assert model.find("input_port[@name='goal']").text == "where to <go>"
    assert model.find("input_port[@name='goal']").get("type") == "std::string"
    assert model.find("input_port[@name='speed']").get("type") == "float"       # cpp_type wins
    assert model.find("output_port[@name='path']").attrib == {"name": "path", "type": "Path", "default": "{path}"}
    assert model.find("inout_port[@name='hint']").get("type") is None            # untyped
    assert "<Sequence" in xml and '<Control ID="Sequence"/>' in xml

    # a model with a built-in's name replaces the catalog's
    tree.models["Sequence"] = NodeModel("Sequence", "control", {"x": PortModel("x", default="1")})
    assert '<Sequence name="Sequence" _uid="1" x="1">' in tree_xml(tree)
    guessed = tree_xml(LogTree(tree.subtrees))     # no model for MoveTo: a guessed Action
    assert '<Action ID="MoveTo">' in guessed and '<input_port name="goal"/>' in guessed


def test_log_tree_of_an_executor_tree():
    book = ScriptBook(EXEC_OUTCOMES)
    tree = build_tree_from_text(TREE_EXEC, EXEC_PALETTE, stubs=book.stubs())
    log = log_tree(tree, EXEC_PALETTE)
    assert [(tid, root.uid) for tid, root in log.subtrees] == [(tid, root.uid) for tid, _, root in tree.subtrees]
    xml = tree_xml(log)
    sections_ = ET.fromstring(xml).findall("BehaviorTree")
    assert [(b.get("ID"), b.get("_fullpath")) for b in sections_] \
        == TREE_EXEC_INSTANCES == [(tid, instance) for tid, instance, _ in tree.subtrees]
    nodes = {int(e.get("_uid")): e for b in sections_ for e in b.iter() if e.get("_uid")}
    by_uid = {node.uid: node for node in tree.nodes}
    assert [(uid, by_uid[uid].full_path) for uid in sorted(nodes)] == TREE_EXEC_NODES
    for uid, element in nodes.items():
        if element.tag == "SubTree":
            assert element.get("_fullpath") == by_uid[uid].full_path
        else:
            assert (element.tag, element.get("name")) == (by_uid[uid].registration_id, by_uid[uid].name)

    def walk(node):
        yield node
        for child in node.children:
            yield from walk(child)

    subtree_nodes = [n for _, root in log.subtrees for n in walk(root) if n.registration_id == "SubTree"]
    assert sorted(n.uid for n in subtree_nodes) == [4, 7, 11, 14] and all(n.children == [] for n in subtree_nodes)
    assert nodes[3].attrib == {"name": "go", "_uid": "3", "goal": "{target}", "_skipIf": "skip"}
    assert nodes[4].attrib == {"ID": "Fetch", "_fullpath": "Fetch::4", "_uid": "4", "item": "{target}"}
    assert nodes[11].attrib == {"ID": "Fetch", "_fullpath": "again", "_uid": "11", "item": "cup",
                                "_skipIf": "skip == true"}
    assert nodes[6].attrib == {"name": "grasp", "_uid": "6", "_skipIf": "item == 'none'", "_onSuccess": "done := true"}
    signatures = model_signatures(xml)
    assert {rid: signatures[rid] for rid in EXEC_PALETTE.nodes} == {
        "MoveTo": ("Action", {"goal": "input_port"}), "Detect": ("Condition", {}), "Grasp": ("Action", {}),
        "Wave": ("Action", {"times": "input_port"})}           # Wave: registered, never used
    without_palette = model_signatures(tree_xml(log_tree(tree)))
    assert "Wave" not in without_palette and without_palette["MoveTo"] == ("Action", {"goal": "input_port"})


# ------------------------------------------------------------------ against BT.CPP itself

def run_btcpp(tmp_path: Path, xml_text: str, name: str, *, stub: bool = False) -> bytes:
    """Tick ``xml_text`` once to completion under BT.CPP's FileLogger2; the file's bytes.

    The factory registers the actions ``A`` (SUCCESS) and ``B`` (FAILURE), or with
    ``stub`` only the oracle's stub type (SUCCESS).
    """
    bt = pytest.importorskip("behaviortreepy")
    factory = bt.BehaviorTreeFactory()           # must outlive the tree
    if stub:                                     # the oracle's stub type, and nothing else
        factory.register_simple_action(STUB_TYPE, lambda node: bt.NodeStatus.SUCCESS)
    else:
        factory.register_simple_action("A", lambda node: bt.NodeStatus.SUCCESS)
        factory.register_simple_action("B", lambda node: bt.NodeStatus.FAILURE)
    tree = factory.create_tree_from_text(xml_text)
    path = tmp_path / f"{name}.btlog"
    logger = bt.FileLogger(tree, str(path))
    tree.tick_while_running()
    # 4.8.2's logger drops whatever its writer thread has not written when it is
    # destroyed, so wait for the last record (the root going back to IDLE) first.
    deadline = time.monotonic() + 3.0
    while time.monotonic() < deadline:
        data = path.read_bytes()
        if len(data) > 31 and (len(data) - header_size(data)) % 9 == 0 and data[-3:] == b"\x01\x00\x00":
            break
        time.sleep(0.002)
    del logger
    del tree
    return path.read_bytes()


def test_btcpp_file_decodes(tmp_path):
    data = run_btcpp(tmp_path, TREE_SIMPLE, "simple")
    log = read_btlog(tmp_path / "simple.btlog")
    assert data.startswith(b"BTCPP4-FileLogger2\x01")
    assert [(uid, prev, new) for _, uid, prev, new in log.transitions] == TREE_SIMPLE_TRANSITIONS
    stamps = [ts for ts, *_ in log.transitions]
    assert stamps == sorted(stamps) and log.first_timestamp_us <= stamps[0] < log.first_timestamp_us + 10**7
    assert abs(log.first_timestamp_us / 1e6 - time.time()) < 60
    root = ET.fromstring(log.xml)
    assert [(e.tag, e.get("name"), e.get("_uid")) for e in root.find("BehaviorTree").iter()][1:] == [
        ("Sequence", "Sequence", "1"), ("A", "A", "2"), ("Fallback", "fb", "3"), ("B", "B", "4"),
        ("A", "a2", "5"), ("SubTree", None, "6")]
    assert root.find(".//SubTree").get("_fullpath") == "Sub::6"
    assert [(b.get("ID"), b.get("_fullpath")) for b in root.findall("BehaviorTree")] == [
        ("Main", ""), ("Sub", "Sub::6")]


@pytest.mark.parametrize("name, xml_text", [("simple", TREE_SIMPLE), ("multi", TREE_MULTI), ("ports", TREE_PORTS)])
def test_btcpp_bytes_reproduced(tmp_path, name, xml_text):
    data = run_btcpp(tmp_path, xml_text, name)
    log = read_btlog(tmp_path / f"{name}.btlog")
    ours = tree_xml(instantiate(xml_text))
    assert sections(ours) == sections(log.xml)                     # the trees, byte for byte
    assert_models_match_btcpp(ours, log.xml)                        # the models, by structure
    xml_end = len(MAGIC) + 5 + len(log.xml.encode())
    for tree, expected in ((log.xml, data),                         # BT.CPP's file, byte for byte
                           (instantiate(xml_text), data[:len(MAGIC) + 1] + struct.pack("<i", len(ours.encode()))
                            + ours.encode() + data[xml_end:])):     # the same with our XML
        out = tmp_path / f"{name}-ours.btlog"
        with BtlogWriter(out, tree, log.first_timestamp_us) as writer:
            for ts, uid, prev, new in log.transitions:
                writer.transition(ts, uid, prev, new)
        assert out.read_bytes() == expected


def test_log_tree_matches_btcpp(tmp_path):
    """log_tree of our executor's tree numbers, names and orders what BT.CPP does.

    BT.CPP runs the oracle's version of the tree (the scripted nodes as port-less
    stubs); so does our executor, and the two embedded trees must be identical.
    The tree with the real leaves must number and name its nodes the same way.
    """
    text = stubbed_text(TREE_EXEC, EXEC_OUTCOMES)
    data = run_btcpp(tmp_path, text, "exec", stub=True)
    btcpp = read_btlog(tmp_path / "exec.btlog")
    ours = tree_xml(log_tree(build_tree_from_text(text, stubs=ScriptBook(EXEC_OUTCOMES).stubs())))
    assert sections(ours) == sections(btcpp.xml)
    assert_models_match_btcpp(ours, btcpp.xml)
    assert data.startswith(MAGIC)

    def numbering(xml: str) -> list:
        return [(e.get("_uid"), e.get("name"), e.get("ID"), e.get("_fullpath"))
                for bt in ET.fromstring(xml).findall("BehaviorTree") for e in [bt, *bt.iter()]]

    real = build_tree_from_text(TREE_EXEC, EXEC_PALETTE, stubs=ScriptBook(EXEC_OUTCOMES).stubs())
    assert numbering(tree_xml(log_tree(real, EXEC_PALETTE))) == numbering(btcpp.xml)
    assert [(n.uid, n.full_path) for n in real.nodes] == TREE_EXEC_NODES
