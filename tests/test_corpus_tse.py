"""Migration and palette inference on the real TSE corpus of mined BT.CPP trees.

The corpus (../shared/corpus/tse-btcpp, read, never copied) holds 595 XML files
mined from 142 GitHub repositories: 16 are not well-formed XML, one is an Atom
feed rather than a tree, and the other 578 are v3-style trees. Every tree must
migrate, migrating again must change nothing, and the migrated trees must
validate against the palette inferred from the same file; the failures that
remain are the trees' own mistakes and the v3 constructs v4 cannot express,
summarized by code (``pytest -s`` prints the summary).
"""

from __future__ import annotations

from collections import Counter, defaultdict
from pathlib import Path

import pytest

from toolkit.errors import BtgenError
from toolkit.infer import infer_palette
from toolkit.migrate import migrate_file, migrate_text
from toolkit.tree.parse import parse_document
from toolkit.tree.xmlsafe import parse_xml
from toolkit.verify.validator import ValidationOptions, validate_document

TSE = Path(__file__).resolve().parents[2] / "shared" / "corpus" / "tse-btcpp"

#: The files libxml2 refuses, with the line of the first error (all X001).
MALFORMED = {
    "Adlink-ROS_BT_ros2_bt_xml_bt_openvino_teleop.xml": 6,
    "CARVE-ROBMOSYS_BTCompiler_groot_carve_use_case_1.xml": 2,
    "CARVE-ROBMOSYS_BTCompiler_groot_carve_use_case_2.xml": 2,
    "CARVE-ROBMOSYS_BTCompiler_groot_carve_use_case_3.xml": 2,
    "CARVE-ROBMOSYS_BTCompiler_use_cases_final_uc1_bt_groot_FAIL.xml": 2,
    "CARVE-ROBMOSYS_BTCompiler_use_cases_final_uc2.1_groot_bt_groot_2.1.xml": 2,
    "CARVE-ROBMOSYS_BTCompiler_use_cases_final_uc2.1_groot_bt_groot_2.1a.xml": 2,
    "CARVE-ROBMOSYS_BTCompiler_use_cases_final_uc2_bt_groot.xml": 2,
    "CARVE-ROBMOSYS_BTCompiler_use_cases_final_uc3_bt_groot.xml": 2,
    "JustinHartantoHung_bt_ros2_spinattempt_fail_bt_xml_bt_openvino_teleop.xml": 6,
    "alexandrethm_mecatro-P17_old_examples_tree_big_robot.xml": 23,
    "alexandrethm_mecatro-P17_old_examples_tree_small_robot.xml": 73,
    "alexandrethm_mecatro-P17_src_strategy_tree_small_robot.xml": 73,
    "fkanehiro_etc_bt_example2.1.xml": 2,
    "iocroblab_kautham_demos_OMPL_geo_demos_Tiago_warehouse_taskplan_tampconfig_warehouse_can.xml": 72,
    "rshorton_elsabot_bt_bt_xml_bt_robot_seek_test3.xml": 6,
}
#: Well-formed, but its document element is <feed>: X005, nothing to migrate.
NOT_A_TREE = "TheRoboticsClub_colab-gsoc2020-Shreyas_Gokhale_docs__site_feed.xml"

#: Measured: 526 of the 578 migrated trees validate against their own inferred palette.
VALID_FLOOR = 526

OPTIONS = ValidationOptions(graph_checks=False)


@pytest.fixture(scope="module")
def corpus():
    if not TSE.is_dir():
        pytest.fail(f"corpus missing: {TSE} (tests read ../shared/corpus beside the repository)")
    files = sorted(TSE.glob("*.xml"))
    results, errors = {}, {}
    for path in files:
        try:
            results[path.name] = migrate_file(path)
        except BtgenError as exc:
            errors[path.name] = exc.diagnostics
    return files, results, errors


def test_corpus_size_and_malformed_files_are_exact(corpus):
    files, results, errors = corpus
    assert len(files) == 595
    malformed = {name: diags for name, diags in errors.items() if diags[0].code == "X001"}
    assert sorted(malformed) == sorted(MALFORMED)
    for name, diagnostics in malformed.items():
        first = diagnostics[0]
        assert first.line == MALFORMED[name], name
        assert first.file == str(TSE / name)
        assert first.format().startswith(f"{TSE / name}:{first.line}: error X001: ")
    assert {name: diags[0].code for name, diags in errors.items() if name not in MALFORMED} == {NOT_A_TREE: "X005"}


def test_every_well_formed_tree_migrates_to_v4(corpus):
    files, results, errors = corpus
    assert len(results) == len(files) - len(MALFORMED) - 1 == 578
    for name, result in results.items():
        assert result.changed, name  # every tree in the corpus is v3 style
        assert result.input_format == "3", name
        assert parse_xml(result.text, source=name).get("BTCPP_format") == "4", name


def test_migration_is_idempotent_on_every_tree(corpus):
    _, results, _ = corpus
    for name, result in results.items():
        again = migrate_text(result.text.encode(result.encoding), source=name)
        assert again.text == result.text and not again.changes, name


def test_migration_never_turns_a_valid_tree_invalid(corpus):
    _, results, _ = corpus
    checked = 0
    for name, result in results.items():
        try:
            before = parse_document(result.original)
        except BtgenError:
            continue
        palette = infer_palette([before])
        if any(d.is_error for d in validate_document(before, palette, OPTIONS)):
            continue
        checked += 1
        after = parse_document(result.text)
        assert not [d.format() for d in validate_document(after, palette, OPTIONS) if d.is_error], name
    assert checked >= 300


def _validation_summary(results) -> dict:
    valid, parse_failures = 0, 0
    by_code: Counter = Counter()
    examples: dict[str, str] = {}
    files_by_code: dict[str, list[str]] = defaultdict(list)
    for name, result in results.items():
        try:
            doc = parse_document(result.text, source=name)
        except BtgenError as exc:
            parse_failures += 1
            errors = exc.diagnostics
        else:
            errors = [d for d in validate_document(doc, infer_palette([doc]), OPTIONS) if d.is_error]
            if not errors:
                valid += 1
                continue
        for code in sorted({d.code for d in errors}):
            by_code[code] += 1
            files_by_code[code].append(name)
            examples.setdefault(code, next(d.format().splitlines()[0] for d in errors if d.code == code))
    return {"migrated": len(results), "valid": valid, "invalid": len(results) - valid,
            "parse_failures": parse_failures, "files_by_code": dict(sorted(by_code.items())),
            "examples": dict(sorted(examples.items()))}


def test_migrated_trees_validate_against_their_inferred_palette(corpus):
    _, results, _ = corpus
    summary = _validation_summary(results)
    print(f"\nTSE corpus: {summary['valid']} of {summary['migrated']} migrated trees validate against the "
          f"palette inferred from the same file; {summary['invalid']} do not "
          f"({summary['parse_failures']} of them fail to parse)")
    for code, count in summary["files_by_code"].items():
        print(f"  {code}: {count} file(s), e.g. {summary['examples'][code]}")
    assert summary["valid"] >= VALID_FLOOR
    # No failure is a v3 name that migration renames (the validator's "is a BT.CPP v3 node").
    assert not any("v3 node" in example for example in summary["examples"].values())
