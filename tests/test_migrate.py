"""BT.CPP v3 -> v4 migration: each rule, layout preservation, idempotence, the CLI."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings, strategies as st

from toolkit.cli import main
from toolkit.errors import BtgenError
from toolkit.infer import infer_palette
from toolkit.migrate import migrate_file, migrate_text
from toolkit.tree.parse import parse_document
from toolkit.verify.validator import ValidationOptions, validate_document


def v3(body: str, root_attrs: str = 'main_tree_to_execute="Main"') -> str:
    return f'<root {root_attrs}>\n  <BehaviorTree ID="Main">\n{body}\n  </BehaviorTree>\n</root>\n'


def rules(result) -> list[str]:
    return [c.rule for c in result.changes]


def valid(text: str) -> bool:
    doc = parse_document(text)
    errors = [d for d in validate_document(doc, infer_palette([doc]), ValidationOptions(graph_checks=False))
              if d.is_error]
    return not errors


# --------------------------------------------------------------------------- <root>
def test_btcpp_format_is_added_first_keeping_the_other_attributes_in_order():
    result = migrate_text('<root main_tree_to_execute="Main" foo="1">\n  <BehaviorTree ID="Main">\n'
                          '    <AlwaysSuccess/>\n  </BehaviorTree>\n</root>\n')
    assert result.text.splitlines()[0] == '<root BTCPP_format="4" main_tree_to_execute="Main" foo="1">'
    assert result.changes[0].line == 1 and result.changes[0].rule == "format"
    assert result.changed and result.input_format == "3"


def test_btcpp_format_3_becomes_4():
    result = migrate_text('<root BTCPP_format="3"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>')
    assert result.text == '<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree></root>'


def test_v4_tree_is_returned_byte_for_byte():
    text = ('<?xml version="1.0"?>\n<root BTCPP_format="4" >\n  <BehaviorTree ID="M">\n'
            "    <Sequence >\n      <AlwaysSuccess />\n    </Sequence>\n  </BehaviorTree>\n</root>\n")
    result = migrate_text(text)
    assert result.text == text and not result.changes and not result.changed
    assert result.input_format == "4"


def test_xml_declaration_prolog_comments_and_trailing_text_are_kept():
    text = ('<?xml version="1.0" encoding="UTF-8"?>\n<!-- head comment -->\n\n'
            '<root main_tree_to_execute="M">\n  <BehaviorTree ID="M">\n    <SequenceStar/>\n'
            '  </BehaviorTree>\n</root>\n<!-- tail -->\n')
    result = migrate_text(text)
    assert result.text.startswith('<?xml version="1.0" encoding="UTF-8"?>\n<!-- head comment -->\n\n<root ')
    assert result.text.endswith("</root>\n<!-- tail -->\n")
    # bytes with the declaration work too, and keep it
    from_bytes = migrate_text(text.encode("utf-8"))
    assert from_bytes.text == result.text and from_bytes.encoding.lower() == "utf-8"


def test_comments_attribute_order_and_layout_are_preserved():
    text = v3('    <!-- try twice -->\n'
              '    <RetryUntilSuccesful num_attempts="2" name="retry">\n'
              '      <Sequence   name="s" >  <!-- inner -->\n'
              '        <MoveTo goal="{g}"  speed="1.0" />\n'
              '        <Pick\n           object="cup"\n           arm="left"/>\n'
              '      </Sequence>\n'
              '    </RetryUntilSuccesful>')
    result = migrate_text(text)
    expected = text.replace("RetryUntilSuccesful", "RetryUntilSuccessful").replace(
        "<root main", '<root BTCPP_format="4" main')
    assert result.text == expected


def test_crlf_line_endings_are_kept():
    text = v3('    <SequenceStar>\n      <A/>\n    </SequenceStar>').replace("\n", "\r\n")
    result = migrate_text(text.encode())
    assert "\r\n" in result.text and "\n" not in result.text.replace("\r\n", "")
    assert "<SequenceWithMemory>" in result.text


# --------------------------------------------------------------------------- renames
@pytest.mark.parametrize("old, new", [("SequenceStar", "SequenceWithMemory"),
                                      ("RetryUntilSuccesful", "RetryUntilSuccessful")])
def test_renames_in_compact_explicit_and_model_forms(old, new):
    kind = "Control" if old == "SequenceStar" else "Decorator"
    attrs = ' num_attempts="3"' if kind == "Decorator" else ""
    text = ('<root main_tree_to_execute="M">\n  <BehaviorTree ID="M">\n    <Sequence>\n'
            f'      <{old}{attrs}>\n        <A/>\n      </{old}>\n'
            f'      <{kind} ID="{old}"{attrs}>\n        <A/>\n      </{kind}>\n'
            '    </Sequence>\n  </BehaviorTree>\n'
            f'  <TreeNodesModel>\n    <{kind} ID="{old}"/>\n    <Action ID="A"/>\n  </TreeNodesModel>\n</root>\n')
    result = migrate_text(text)
    assert old not in result.text
    assert f"<{new}{attrs}>" in result.text and f'<{kind} ID="{new}"{attrs}>' in result.text
    assert f'<{kind} ID="{new}"/>' in result.text
    assert [c.line for c in result.changes if c.rule == "rename"] == [4, 7, 13]
    assert valid(result.text)


def test_renaming_a_model_entry_whose_new_name_is_declared_drops_the_old_entry():
    text = ('<root><BehaviorTree ID="M"><SequenceStar><A/></SequenceStar></BehaviorTree>\n'
            '  <TreeNodesModel>\n    <Control ID="SequenceWithMemory"/>\n    <Control ID="SequenceStar"/>\n'
            '  </TreeNodesModel>\n</root>')
    result = migrate_text(text)
    assert result.text.count('ID="SequenceWithMemory"') == 1 and "SequenceStar" not in result.text
    parse_document(result.text)  # no duplicate model entry


def test_renames_apply_to_v4_trees_too():
    result = migrate_text('<root BTCPP_format="4"><BehaviorTree ID="M"><SequenceStar><A/></SequenceStar>'
                          '</BehaviorTree></root>')
    assert "<SequenceWithMemory>" in result.text and rules(result) == ["rename"]


def test_v2_names_are_renamed_unless_the_file_declares_them():
    text = v3('    <FallbackStar>\n      <ParallelNode threshold="1">\n        <A/>\n        <B/>\n'
              '      </ParallelNode>\n      <ForceRunning>\n        <A/>\n      </ForceRunning>\n    </FallbackStar>')
    result = migrate_text(text)
    assert "<Fallback>" in result.text and "<KeepRunningUntilFailure>" in result.text
    assert '<Parallel success_count="1" failure_count="-1">' in result.text
    assert any(u.rule == "v2" for u in result.unmigrated)  # Sequence/Fallback semantics note
    declared = text.replace("</root>", '  <TreeNodesModel><Control ID="FallbackStar"/></TreeNodesModel>\n</root>')
    assert "<FallbackStar>" in migrate_text(declared).text


# --------------------------------------------------------------------------- SubTrees
def test_subtreeplus_becomes_subtree_and_autoremap_is_respelt():
    text = ('<root main_tree_to_execute="M">\n  <BehaviorTree ID="M">\n    <Sequence>\n'
            '      <SubTreePlus ID="Sub" __autoremap="true" goal="{g}" speed="2"/>\n'
            '      <SubTreePlus ID="Sub" __shared_blackboard="false" x="1.5"/>\n'
            '    </Sequence>\n  </BehaviorTree>\n'
            '  <BehaviorTree ID="Sub">\n    <AlwaysSuccess/>\n  </BehaviorTree>\n'
            '  <TreeNodesModel>\n    <SubTreePlus ID="Sub"/>\n  </TreeNodesModel>\n</root>\n')
    result = migrate_text(text)
    assert '<SubTree ID="Sub" _autoremap="true" goal="{g}" speed="2"/>' in result.text  # values stay
    assert '<SubTree ID="Sub" x="1.5"/>' in result.text
    assert '<TreeNodesModel>\n    <SubTree ID="Sub"/>' in result.text
    assert "SubTreePlus" not in result.text and valid(result.text)


def test_plain_v3_subtree_values_become_pointers():
    text = v3('    <Sequence>\n'
              '      <SubTree ID="Sub" target="move_goal" output="{result}" name="call" speed="${s}"/>\n'
              '    </Sequence>\n  </BehaviorTree>\n  <BehaviorTree ID="Sub">\n    <AlwaysSuccess/>')
    result = migrate_text(text)
    assert '<SubTree ID="Sub" target="{move_goal}" output="{result}" name="call" speed="{s}"/>' in result.text
    change = next(c for c in result.changes if c.rule == "subtree")
    assert change.line == 4 and "parent blackboard" in change.why


def test_shared_blackboard_true_becomes_autoremap_and_drops_ignored_remaps():
    text = v3('    <SubTree ID="Sub" __shared_blackboard="true" a="b"/>\n  </BehaviorTree>\n'
              '  <BehaviorTree ID="Sub">\n    <AlwaysSuccess/>')
    result = migrate_text(text)
    assert '<SubTree ID="Sub" _autoremap="true"/>' in result.text
    assert any("closest equivalent, not identical" in c.why for c in result.changes)


def test_shared_blackboard_false_is_dropped():
    text = v3('    <SubTree ID="Sub" __shared_blackboard="false" a="b"/>\n  </BehaviorTree>\n'
              '  <BehaviorTree ID="Sub">\n    <AlwaysSuccess/>')
    assert '<SubTree ID="Sub" a="{b}"/>' in migrate_text(text).text


def test_subtree_values_that_cannot_be_pointers_are_reported_not_changed():
    text = v3('    <SubTree ID="Sub" empty="" odd="a{b" __shared_blackboard="maybe"/>\n  </BehaviorTree>\n'
              '  <BehaviorTree ID="Sub">\n    <AlwaysSuccess/>')
    result = migrate_text(text)
    assert 'empty="" odd="a{b" __shared_blackboard="maybe"' in result.text
    assert [u.rule for u in result.unmigrated] == ["subtree"]
    text = text.replace(' __shared_blackboard="maybe"', "")
    result = migrate_text(text)
    assert 'empty="" odd="a{b"' in result.text and len(result.unmigrated) == 2


def test_subtree_values_of_a_v4_tree_are_not_touched():
    text = ('<root BTCPP_format="4"><BehaviorTree ID="M"><SubTree ID="S" goal="kitchen"/></BehaviorTree>'
            '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree></root>')
    assert migrate_text(text).text == text


def test_v4_constructs_without_btcpp_format_mean_a_v4_tree():
    text = v3('    <Sequence>\n      <Script code="x:=1"/>\n      <SubTree ID="S" goal="kitchen"/>\n'
              '    </Sequence>\n  </BehaviorTree>\n  <BehaviorTree ID="S">\n    <AlwaysSuccess/>')
    result = migrate_text(text)
    assert 'goal="kitchen"' in result.text and 'BTCPP_format="4"' in result.text
    assert result.input_format == "4" and "Script at line 4" in result.changes[0].why


def test_tree_id_used_as_a_tag_becomes_a_subtree_call():
    text = ('<root main_tree_to_execute="Main">\n  <BehaviorTree ID="Main">\n    <Sequence>\n'
            '      <Opened door="front"/>\n      <Go/>\n    </Sequence>\n  </BehaviorTree>\n'
            '  <BehaviorTree ID="Opened">\n    <Opened/>\n  </BehaviorTree>\n</root>\n')
    result = migrate_text(text)
    assert '<SubTree ID="Opened" door="{front}"/>' in result.text
    assert "    <Opened/>" in result.text  # inside its own tree it is a registered node


def test_compact_id_attribute_becomes_the_name():
    result = migrate_text(v3('    <Fallback ID="fb">\n      <A/>\n      <Sequence ID="x" name="y">\n'
                             '        <B/>\n      </Sequence>\n    </Fallback>'))
    assert '<Fallback name="fb">' in result.text and '<Sequence name="y">' in result.text
    assert valid(result.text)


# --------------------------------------------------------------------------- Parallel and v2 pointers
def test_parallel_threshold_ports_are_renamed_in_place():
    text = v3('    <Parallel name="p" success_threshold="2" failure_threshold="1">\n'
              '      <A/>\n      <B/>\n    </Parallel>')
    result = migrate_text(text)
    assert '<Parallel name="p" success_count="2" failure_count="1">' in result.text
    assert rules(result).count("parallel") == 2 and valid(result.text)


@pytest.mark.parametrize("threshold, migrated", [("2", True), ("{t}", True), ("", False), ("3", False),
                                                 ("0", False)])
def test_parallel_single_threshold(threshold, migrated):
    result = migrate_text(v3(f'    <Parallel threshold="{threshold}">\n      <A/>\n      <B/>\n    </Parallel>'))
    if migrated:
        assert f'<Parallel success_count="{threshold}" failure_count="-1">' in result.text
        assert valid(result.text)
    else:
        assert f'<Parallel threshold="{threshold}">' in result.text
        assert [u.rule for u in result.unmigrated] == ["parallel"]


def test_v2_pointers_become_v4_pointers():
    result = migrate_text(v3('    <FollowPath path="${path}" speed="  ${x}"/>'))
    assert '<FollowPath path="{path}" speed="  ${x}"/>' in result.text
    assert "v2-pointer" in rules(result)


# --------------------------------------------------------------------------- not migrated
@pytest.mark.parametrize("name", ["BlackboardCheckInt", "BlackboardCheckDouble", "BlackboardCheckString",
                                  "BlackboardCheckBool", "ManualSelector"])
def test_v3_nodes_removed_in_v4_are_left_and_reported(name):
    text = v3(f'    <{name} value_A="{{a}}" value_B="1" return_on_mismatch="FAILURE">\n      <A/>\n    </{name}>')
    result = migrate_text(text)
    assert f"<{name} " in result.text
    item = next(u for u in result.unmigrated if u.rule == "removed")
    assert item.line == 3 and name in item.what
    diagnostic = item.diagnostic("t.xml")
    assert diagnostic.code == "M001" and not diagnostic.is_error and diagnostic.line == 3


def test_custom_nodes_named_like_new_builtins_and_bad_port_names_are_reported():
    text = v3('    <Sequence>\n      <Action ID="Sleep" seconds="2"/>\n      <Move _in_0="a" pose.x="1"/>\n'
              '    </Sequence>') .replace("</root>", '  <TreeNodesModel>\n    <Action ID="Sleep"/>\n'
                                                    '    <Undefined ID=""/>\n  </TreeNodesModel>\n</root>')
    result = migrate_text(text)
    found = {u.rule: u for u in result.unmigrated}
    assert "Sleep" in found["name-clash"].what and "2 occurrences" in found["name-clash"].what
    assert sorted(u.what for u in result.unmigrated if u.rule == "port-name") == ["port Move._in_0",
                                                                                  "port Move.pose.x"]
    assert "Undefined" not in result.text and "model" in rules(result)


def test_not_a_root_document_and_malformed_xml_raise_with_lines():
    with pytest.raises(BtgenError) as info:
        migrate_text("<feed><entry/></feed>", source="f.xml")
    assert info.value.diagnostics[0].code == "X005"
    with pytest.raises(BtgenError) as info:
        migrate_text("<root>\n  <BehaviorTree>\n</root>", source="bad.xml")
    diagnostic = info.value.diagnostics[0]
    assert diagnostic.code == "X001" and diagnostic.line == 3 and diagnostic.file == "bad.xml"


# --------------------------------------------------------------------------- properties
_LEAVES = ("A", "B", "IsReady")
_V3_LEAF = st.one_of(
    st.sampled_from(_LEAVES).map(lambda name: f"<{name}/>"),
    st.sampled_from(_LEAVES).map(lambda name: f'<{name} goal="{{g}}" speed="${{s}}"/>'),
    st.sampled_from(['<SubTree ID="Sub" a="b"/>', '<SubTreePlus ID="Sub" __autoremap="1" x="2"/>',
                     '<SubTree ID="Sub" __shared_blackboard="true"/>', '<Action ID="Go" where="dock"/>',
                     '<Other/>', '<Fallback ID="f"><A/></Fallback>']))
_CONTROLS = st.sampled_from(["Sequence", "SequenceStar", "Fallback", "FallbackStar", "ReactiveSequence"])
_DECORATORS = st.sampled_from(["Inverter", 'RetryUntilSuccesful num_attempts="2"', 'Repeat num_cycles="3"'])
_COMMENT = st.sampled_from(["", "<!-- a comment -->", "\n      "])


def _v3_node(children):
    kids = st.lists(st.tuples(_COMMENT, children).map("".join), min_size=1, max_size=3).map("".join)
    two_kids = st.lists(children, min_size=2, max_size=3).map("".join)
    return st.one_of(
        st.tuples(_CONTROLS, kids).map(lambda t: f"<{t[0]}>{t[1]}</{t[0]}>"),
        st.tuples(_DECORATORS, _COMMENT, children).map(lambda t: f"<{t[0]}>{t[1]}{t[2]}</{t[0].split()[0]}>"),
        two_kids.map(lambda k: f'<Parallel success_threshold="1" failure_threshold="1">{k}</Parallel>'),
        two_kids.map(lambda k: f'<Parallel threshold="2">{k}</Parallel>'))


_V3_TREE = st.recursive(_V3_LEAF, _v3_node, max_leaves=8)


def _document(node: str) -> str:
    return (f'<root main_tree_to_execute="Main">\n  <BehaviorTree ID="Main">\n    {node}\n  </BehaviorTree>\n'
            '  <BehaviorTree ID="Sub">\n    <AlwaysSuccess/>\n  </BehaviorTree>\n'
            '  <BehaviorTree ID="Other">\n    <AlwaysFailure/>\n  </BehaviorTree>\n</root>\n')


@settings(max_examples=50, deadline=None)
@given(_V3_TREE)
def test_migration_is_idempotent(node):
    first = migrate_text(_document(node))
    second = migrate_text(first.text)
    assert second.text == first.text
    assert not second.changes
    assert 'BTCPP_format="4"' in first.text


@settings(max_examples=50, deadline=None)
@given(_V3_TREE)
def test_migration_output_validates_against_its_inferred_palette(node):
    result = migrate_text(_document(node))
    assert valid(result.text), result.text


# --------------------------------------------------------------------------- CLI
V3_TREE = ('<root main_tree_to_execute="Main">\n  <!-- keep me -->\n  <BehaviorTree ID="Main">\n'
           '    <SequenceStar>\n      <A/>\n    </SequenceStar>\n  </BehaviorTree>\n</root>\n')
V4_TREE = '<root BTCPP_format="4">\n  <BehaviorTree ID="Main">\n    <A/>\n  </BehaviorTree>\n</root>\n'


def test_cli_prints_a_single_file_and_summarizes_on_stderr(tmp_path, capsys):
    path = tmp_path / "old.xml"
    path.write_text(V3_TREE)
    assert main(["migrate", str(path)]) == 0
    out, err = capsys.readouterr()
    assert out == migrate_text(V3_TREE).text and "<!-- keep me -->" in out
    assert f"{path}: migrated (2 changes)" in err
    assert f"{path}:4: <SequenceStar> -> <SequenceWithMemory>" in err
    assert path.read_text() == V3_TREE  # the input is never touched


def test_cli_writes_into_an_output_dir(tmp_path, capsys):
    (tmp_path / "a.xml").write_text(V3_TREE)
    (tmp_path / "b.xml").write_text(V4_TREE)
    out_dir = tmp_path / "out" / "deeper"
    assert main(["migrate", str(tmp_path / "a.xml"), str(tmp_path / "b.xml"), "-o", str(out_dir)]) == 0
    assert (out_dir / "a.xml").read_text() == migrate_text(V3_TREE).text
    assert (out_dir / "b.xml").read_text() == V4_TREE
    out, err = capsys.readouterr()
    assert out == "" and "1 of 2 files migrated, 0 failed" in err


def test_cli_check_writes_nothing_and_exits_1_when_a_file_would_change(tmp_path, capsys):
    (tmp_path / "a.xml").write_text(V3_TREE)
    (tmp_path / "b.xml").write_text(V4_TREE)
    assert main(["migrate", "--check", str(tmp_path / "a.xml"), str(tmp_path / "b.xml")]) == 1
    out, err = capsys.readouterr()
    assert out == "" and "would change" in err and "1 of 2 files would be migrated" in err
    assert main(["migrate", "--check", str(tmp_path / "b.xml")]) == 0
    assert main(["migrate", "--check", str(tmp_path / "a.xml"), "-o", str(tmp_path / "o")]) == 1
    assert not (tmp_path / "o").exists()
    assert (tmp_path / "a.xml").read_text() == V3_TREE


def test_cli_malformed_file_reports_and_exits_2_but_migrates_the_others(tmp_path, capsys):
    (tmp_path / "bad.xml").write_text("<root>\n  <BehaviorTree ID='M'>\n    <A>\n</root>\n")
    (tmp_path / "good.xml").write_text(V3_TREE)
    code = main(["migrate", str(tmp_path / "bad.xml"), str(tmp_path / "missing.xml"), str(tmp_path / "good.xml"),
                 "-o", str(tmp_path / "out")])
    assert code == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'bad.xml'}:4: error X001:" in err
    assert "error X006" in err
    assert (tmp_path / "out" / "good.xml").read_text() == migrate_text(V3_TREE).text
    assert not (tmp_path / "out" / "bad.xml").exists()


def test_cli_json_report(tmp_path, capsys):
    path = tmp_path / "old.xml"
    path.write_text(V3_TREE.replace("<A/>", "<BlackboardCheckInt value_A='1' value_B='1'><A/></BlackboardCheckInt>"))
    assert main(["migrate", str(path), "--format", "json"]) == 0
    report = json.loads(capsys.readouterr().out)
    entry = report["files"][0]
    assert report["changed"] == 1 and entry["changed"] and entry["text"].startswith('<root BTCPP_format="4"')
    assert {c["rule"] for c in entry["changes"]} == {"format", "rename"}
    assert entry["unmigrated"][0]["rule"] == "removed" and entry["unmigrated"][0]["line"] == 5


def test_cli_refuses_several_files_to_stdout_and_same_names_into_one_dir(tmp_path, capsys):
    (tmp_path / "a.xml").write_text(V3_TREE)
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "a.xml").write_text(V4_TREE)
    assert main(["migrate", str(tmp_path / "a.xml"), str(tmp_path / "x" / "a.xml")]) == 2
    assert "U001" in capsys.readouterr().err
    assert main(["migrate", str(tmp_path / "a.xml"), str(tmp_path / "x" / "a.xml"), "-o", str(tmp_path / "o")]) == 2
    assert "U001" in capsys.readouterr().err
    assert (tmp_path / "o" / "a.xml").read_text() == migrate_text(V3_TREE).text


def test_migrate_file_reads_through_the_safe_reader(tmp_path):
    path = tmp_path / "t.xml"
    path.write_text(V3_TREE)
    result = migrate_file(path)
    assert result.source == str(path) and result.changed
    with pytest.raises(BtgenError) as info:
        migrate_file(tmp_path / "nope.xml")
    assert info.value.diagnostics[0].code == "X006"


_V4_COMPATIBLE = st.recursive(
    st.sampled_from(['<A/>', '<B goal="{g}"/>', '<B goal="${g}"/>', '<SubTree ID="Sub" a="b"/>', '<Other/>',
                     '<SubTree ID="Sub" __shared_blackboard="false" a="{b}"/>', '<IsReady/>']),
    lambda children: st.one_of(
        st.tuples(st.sampled_from(["Sequence", "Fallback", "ReactiveFallback"]),
                  st.lists(children, min_size=1, max_size=3).map("".join)).map(lambda t: f"<{t[0]}>{t[1]}</{t[0]}>"),
        children.map(lambda c: f'<Repeat num_cycles="2">{c}</Repeat>'),
        st.lists(children, min_size=2, max_size=3).map("".join).map(
            lambda k: f'<Parallel success_count="1" failure_count="1">{k}</Parallel>')),
    max_leaves=8)


@settings(max_examples=50, deadline=None)
@given(_V4_COMPATIBLE)
def test_migration_never_turns_a_valid_tree_invalid(node):
    text = _document(node)
    before = parse_document(text)
    palette = infer_palette([before])
    options = ValidationOptions()  # graph checks included
    if any(d.is_error for d in validate_document(before, palette, options)):
        return
    after = parse_document(migrate_text(text).text)
    assert not [d for d in validate_document(after, palette, options) if d.is_error]
