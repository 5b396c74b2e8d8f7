"""`btgen eval-text`: ROUGE, BLEU, node-type F1 and tree edit distance on inputs with known answers."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from toolkit.cli import main
from toolkit.errors import BtgenError
from toolkit.synth.textmetrics import LabelledNode, evaluate, labelled_tree, tree_edit_distance
from toolkit.tree.parse import parse_document

REPO = Path(__file__).resolve().parents[1]


def tree(body: str, extra: str = "") -> str:
    return f'<root BTCPP_format="4"><BehaviorTree ID="MainTree">{body}</BehaviorTree>{extra}</root>'


A = tree('<Sequence><MoveTo location="dock"/><MoveTo location="shelf_a"/><Charge/></Sequence>')
B = tree('<Sequence><Pick object="red_small"/><Place object="red_small" target="bin_red"/></Sequence>')


def test_identical_predictions_score_100():
    scores = evaluate([A, B], [A, B])
    for key in ("rouge1", "rouge2", "rougeL", "rougeLsum", "bleu", "node_type_f1"):
        assert scores[key] == pytest.approx(100.0), key
    assert scores["tree_edit_distance"] == 0 and scores["unparsable"] == 0


def test_disjoint_predictions_score_low():
    scores = evaluate([B], [A])
    assert scores["node_type_f1"] == pytest.approx(100 * 2 * (1 / 3) * (1 / 4) / (1 / 3 + 1 / 4))  # Sequence matches
    # the two trees share only the XML boilerplate: the text metrics still give it credit, the tree metrics not
    assert all(scores[k] < 70 for k in ("rouge1", "rouge2", "rougeL", "rougeLsum", "bleu"))
    assert scores["tree_edit_distance"] == 3  # relabel two leaves, insert a third: only Sequence is shared
    assert scores["tree_edit_distance_normalized"] == pytest.approx(0.75)
    prose = evaluate(["completely unrelated words here"], [A])
    assert prose["rouge1"] == 0 and prose["node_type_f1"] == 0 and prose["unparsable"] == 1
    assert prose["tree_edit_distance"] == 4  # every node of the reference must be inserted


def leaf(label):
    return LabelledNode(label, [])


@pytest.mark.parametrize("a,b,distance", [
    (LabelledNode("S", [leaf("A"), leaf("B")]), LabelledNode("S", [leaf("A"), leaf("B")]), 0),
    (LabelledNode("S", [leaf("A"), leaf("B")]), LabelledNode("S", [leaf("A"), leaf("C")]), 1),
    (LabelledNode("S", [leaf("A"), leaf("B")]), LabelledNode("F", [leaf("A")]), 2),
    (LabelledNode("S", [LabelledNode("R", [leaf("A")])]), LabelledNode("S", [leaf("A")]), 1),
    # Zhang and Shasha's own example: f(d(a, c(b)), e) against f(c(d(a, b)), e) is 2
    (LabelledNode("f", [LabelledNode("d", [leaf("a"), LabelledNode("c", [leaf("b")])]), leaf("e")]),
     LabelledNode("f", [LabelledNode("c", [LabelledNode("d", [leaf("a"), leaf("b")])]), leaf("e")]), 2),
])
def test_tree_edit_distance_known_values(a, b, distance):
    assert tree_edit_distance(a, b) == distance
    assert tree_edit_distance(b, a) == distance


def test_subtrees_are_expanded_and_ports_are_part_of_the_label():
    flat = tree('<Sequence><MoveTo location="dock"/></Sequence>')
    nested = ('<root BTCPP_format="4" main_tree_to_execute="MainTree"><BehaviorTree ID="MainTree"><Sequence>'
              '<SubTree ID="Go"/></Sequence></BehaviorTree><BehaviorTree ID="Go"><MoveTo location="dock"/>'
              '</BehaviorTree></root>')
    other_port = tree('<Sequence><MoveTo location="shelf_a"/></Sequence>')
    assert tree_edit_distance(labelled_tree(parse_document(flat)), labelled_tree(parse_document(nested))) == 1
    assert tree_edit_distance(labelled_tree(parse_document(flat)), labelled_tree(parse_document(other_port))) == 1


def _jsonl(path: Path, outputs, ids=None) -> Path:
    lines = [json.dumps({"output": o, **({"id": ids[i]} if ids else {})}) for i, o in enumerate(outputs)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_cli_json_output_and_id_matching(tmp_path, capsys):
    refs = _jsonl(tmp_path / "refs.jsonl", [A, B], ["x", "y"])
    preds = _jsonl(tmp_path / "preds.jsonl", [B, A], ["y", "x"])
    assert main(["eval-text", str(preds), "--references", str(refs), "--format", "json"]) == 0
    scores = json.loads(capsys.readouterr().out)
    assert scores["count"] == 2 and scores["node_type_f1"] == pytest.approx(100.0)
    assert main(["eval-text", str(preds), "--references", str(refs)]) == 0
    assert "ROUGE-Lsum" in capsys.readouterr().out


def test_cli_errors_are_coded(tmp_path):
    refs = _jsonl(tmp_path / "refs.jsonl", [A, B])
    preds = _jsonl(tmp_path / "preds.jsonl", [A])
    result = subprocess.run([sys.executable, "-m", "toolkit", "eval-text", str(preds), "--references", str(refs)],
                            cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "D005" in result.stderr
    (tmp_path / "bad.jsonl").write_text("{not json\n", encoding="utf-8")
    with pytest.raises(BtgenError) as caught:
        from toolkit.synth.textmetrics import load_pairs

        load_pairs(tmp_path / "bad.jsonl", refs)
    assert caught.value.diagnostics[0].code == "D004"
