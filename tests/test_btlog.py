"""The .btlog reader/writer and the embedded tree XML, checked against BT.CPP's FileLogger2.

The oracle tests run BT.CPP 4.8.2 (``behaviortreepy``) and need byte equality. The
other tests hold what those runs showed, so they still mean something without
the bindings.
"""

from __future__ import annotations

import struct
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from toolkit.execute.btlog import (
    MAGIC, STATUS_CODES, BtlogWriter, LogNode, LogTree, NodeModel, PortModel, builtin_models,
    read_btlog, tree_xml, unordered_order,
)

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

USER_MODELS = {"A": NodeModel("A", "Action"), "B": NodeModel("B", "Action")}


def instantiate(xml_text: str, main: str = "Main", version: str = "4.8.2") -> LogTree:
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
    return LogTree(subtrees, dict(USER_MODELS), btcpp_version=version)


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
    assert xml[:xml.index("    <TreeNodesModel>")] == TREE_PORTS_BTCPP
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


def test_models_user_ports_defaults_and_versions():
    move = NodeModel("MoveTo", "Action", [
        PortModel("goal", "input", "std::string", None, "where to <go>"),
        PortModel("speed", "input", "double", "0.5"),
        PortModel("path", "output", "Path", "{path}"),
        PortModel("hint", "inout", None, "{hint}")], metadata=[("category", "motion")])
    node = LogNode(2, "MoveTo", "go", "go", {"goal": "kitchen", "_skipIf": "done", "_description": "x"})
    tree = LogTree([("Main", LogNode(1, "Sequence", "Sequence", "Sequence::1", {}, [node]))], {"MoveTo": move})
    xml = tree_xml(tree)
    line = next(ln for ln in xml.splitlines() if "<MoveTo" in ln).strip()
    attrs = ET.fromstring(line).attrib
    assert list(attrs)[:2] == ["name", "_uid"] and list(attrs)[-1] == "_skipIf"
    assert attrs == {"name": "go", "_uid": "2", "goal": "kitchen", "speed": "0.5", "hint": "{hint}",
                     "path": "{path}", "_skipIf": "done"}
    model = ET.fromstring(xml).find("TreeNodesModel/Action[@ID='MoveTo']")
    assert [p.get("name") for p in model if p.tag.endswith("_port")] == unordered_order(
        ["goal", "speed", "path", "hint"])
    assert model.find("input_port[@name='goal']").text == "where to <go>"
    assert model.find("inout_port[@name='hint']").get("type") is None
    assert model.find("MetadataFields/Metadata").attrib == {"category": "motion"}

    new, old = builtin_models("4.10"), builtin_models("4.8.2")
    assert set(new) - set(old) == {"TryCatch"}
    assert next(p for p in new["LoopInt"].ports if p.name == "queue").type == "BT::AnyTypeAllowed"
    assert "TryCatch" in tree_xml(tree) and "TryCatch" not in tree_xml(LogTree(tree.subtrees, tree.models, "4.8.2"))
    with pytest.raises(ValueError, match="unknown BT.CPP version"):
        builtin_models("3.8")
    guessed = tree_xml(LogTree(tree.subtrees))     # no model for MoveTo: a guessed Action
    assert '<Action ID="MoveTo">' in guessed and '<input_port name="goal"/>' in guessed


# ------------------------------------------------------------------ against BT.CPP itself

def run_btcpp(tmp_path: Path, xml_text: str, name: str) -> bytes:
    """Tick ``xml_text`` once to completion under BT.CPP's FileLogger2; the file's bytes."""
    bt = pytest.importorskip("behaviortreepy")
    factory = bt.BehaviorTreeFactory()           # must outlive the tree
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
    ours = instantiate(xml_text)
    assert tree_xml(ours) == log.xml                               # the embedded XML, byte for byte
    for tree in (ours, log.xml):                                   # and the whole file
        out = tmp_path / f"{name}-ours.btlog"
        with BtlogWriter(out, tree, log.first_timestamp_us) as writer:
            for ts, uid, prev, new in log.transitions:
                writer.transition(ts, uid, prev, new)
        assert out.read_bytes() == data
