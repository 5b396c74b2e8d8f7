"""The safe parser, the candidate extractor and serialization round trips."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from toolkit.errors import BtgenError
from toolkit.tree.extract import extract_candidate
from toolkit.tree.model import Document, Node, TreeDef
from toolkit.tree.parse import parse_document, parse_file
from toolkit.tree.serialize import serialize
from toolkit.tree.xmlsafe import Limits, parse_xml

from .conftest import tree


def refused(text, **kw) -> str:
    with pytest.raises(BtgenError) as caught:
        parse_xml(text, source="hostile.xml", **kw)
    (diag,) = caught.value.diagnostics
    assert diag.file == "hostile.xml"
    return diag.code


def test_billion_laughs_is_refused():
    lol = '<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">' + "".join(
        f'<!ENTITY lol{i} "{("&lol%s;" % (i - 1 if i > 1 else "")) * 10}">' for i in range(1, 10)) + \
        ']><root>&lol9;</root>'
    assert refused(lol) == "X002"


def test_external_entity_is_refused_without_reading_the_file():
    xxe = '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><root>&x;</root>'
    assert refused(xxe) == "X002"


def test_deep_nesting_is_refused():
    deep = "<root>" + "<Sequence>" * 100_000 + "</Sequence>" * 100_000 + "</root>"
    assert refused(deep) == "X004"
    assert refused("<root>" + "<A>" * 200 + "</A>" * 200 + "</root>") == "X004"


def test_huge_input_is_refused_before_parsing():
    big = "<root>" + "<!-- padding -->" * (50 * 1024 * 1024 // 16) + "</root>"
    assert refused(big) == "X003"


def test_huge_file_is_refused_before_reading(tmp_path):
    path = tmp_path / "big.xml"
    with path.open("wb") as handle:
        handle.truncate(50 * 1024 * 1024)
    with pytest.raises(BtgenError) as caught:
        parse_file(path)
    assert caught.value.diagnostics[0].code == "X003"


def test_too_many_elements():
    many = "<root>" + "<A/>" * 200 + "</root>"
    assert refused(many, limits=Limits(max_elements=100)) == "X009"


def test_malformed_xml_reports_line():
    with pytest.raises(BtgenError) as caught:
        parse_document("<root>\n<BehaviorTree>\n<A>\n</BehaviorTree></root>", source="bad.xml")
    diag = caught.value.diagnostics[0]
    assert diag.code == "X001" and diag.line in (3, 4)


def test_wrong_document_element():
    with pytest.raises(BtgenError) as caught:
        parse_document("<tree/>")
    assert caught.value.diagnostics[0].code == "X005"


def test_parser_keeps_forms_lines_comments_and_models():
    text = """<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Main">
  <!-- a comment -->
  <BehaviorTree ID="Main">
    <Sequence>
      <MoveTo location="dock"/>
      <Action ID="MoveTo" location="{goal}" name="explicit"/>
      <SubTree ID="Sub" target="{goal}" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree>
  <TreeNodesModel><Action ID="MoveTo"><input_port name="location"/></Action></TreeNodesModel>
</root>"""
    doc = parse_document(text)
    assert [t.id for t in doc.trees] == ["Main", "Sub"]
    seq = doc.trees[0].root
    compact, explicit, sub = seq.children
    assert compact.type_id == explicit.type_id == "MoveTo"
    assert not compact.is_explicit and explicit.is_explicit and sub.is_subtree
    assert compact.line == 6 and sub.attributes["_autoremap"] == "true"
    assert "MoveTo" in doc.models
    assert doc.main_tree_id() == "Main"


def test_extractor_finds_tree_in_fence_and_prose():
    xml = tree("<AlwaysSuccess/>")
    assert not extract_candidate(xml).extracted
    fenced = extract_candidate(f"Here is the tree:\n```xml\n{xml}```\nHope it helps!")
    assert fenced.extracted and fenced.how == "markdown fence" and fenced.xml.startswith("<root")
    assert fenced.leading == "Here is the tree:" and fenced.trailing == "Hope it helps!"
    prose = extract_candidate(f"Sure. {xml} Done.")
    assert prose.extracted and prose.how == "surrounding prose"
    assert not extract_candidate("I cannot do that.").found


# ---------------------------------------------------------------- round trip
_ids = st.from_regex(r"[A-Z][A-Za-z0-9_]{0,8}", fullmatch=True)
_attr_names = st.from_regex(r"[a-z][a-z0-9_]{0,6}", fullmatch=True)
_values = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=12) | \
    st.sampled_from(["{key}", "a\nb", "tab\there", '"quoted"', "<&>"])


def _nodes(depth: int = 3):
    leaf = st.builds(lambda tag, attrs: Node(tag, attrs, []), _ids,
                     st.dictionaries(_attr_names, _values, max_size=3))
    if depth == 0:
        return leaf
    return st.one_of(leaf, st.builds(lambda tag, attrs, kids: Node(tag, attrs, kids), _ids,
                                     st.dictionaries(_attr_names, _values, max_size=2),
                                     st.lists(_nodes(depth - 1), max_size=3)))


_documents = st.builds(
    lambda trees: Document({"BTCPP_format": "4"}, [TreeDef(tid, [root], {"ID": tid}) for tid, root in trees]),
    st.lists(st.tuples(_ids, _nodes()), min_size=1, max_size=3, unique_by=lambda t: t[0]))


@settings(max_examples=150, deadline=None)
@given(_documents)
def test_parse_serialize_round_trip(document):
    assert parse_document(serialize(document)) == document


def test_round_trip_of_every_nav2_tree(nav2_dir):
    for path in sorted(nav2_dir.glob("*.xml")):
        document = parse_file(path)
        assert parse_document(serialize(document)) == document, path.name
