"""The inference-time validator: one test per diagnostic, and the Nav2 corpus."""

from __future__ import annotations

import pytest

from toolkit.cli import main
from toolkit.verify.validator import ValidationOptions, validate_file, validate_text

from .conftest import doc, small_palette, tree

PALETTE = small_palette("""
palette: test
nodes:
  MoveTo:
    kind: action
    ports:
      location: {type: location, required: true}
      speed: {type: double, default: 0.5}
  Plan:
    kind: action
    ports:
      goal: {required: true}
      path: {direction: output, type: Path}
      planner: {type: {enum: [AStar, Dijkstra]}, default: AStar}
  Follow:
    kind: action
    ports:
      path: {type: Path, required: true}
  IsDoorOpen:
    kind: condition
  Recovery:
    kind: control
    children: 2
""")


def check(text: str, **options):
    return validate_text(text, PALETTE, source="t.xml", options=ValidationOptions(**options))


def codes(text: str, **options) -> list[str]:
    return check(text, **options).codes()


def error_codes(text: str, **options) -> list[str]:
    return [d.code for d in check(text, **options).errors]


def test_valid_tree_has_no_diagnostics():
    text = tree('<Sequence><Plan goal="dock" path="{p}"/><Follow path="{p}"/><MoveTo location="dock"/></Sequence>')
    report = check(text)
    assert report.valid and report.diagnostics == []


def test_unknown_node_with_suggestion_line_and_path():
    report = check(tree('<Sequence>\n<MoveT location="dock"/>\n</Sequence>'))
    (diag,) = report.errors
    assert diag.code == "V101" and diag.line == 4 and diag.path == "Main/Sequence/MoveT"
    assert "MoveTo" in diag.format()


def test_v3_node_names_are_unknown_in_v4():
    report = check(tree('<SequenceStar><AlwaysSuccess/></SequenceStar>'))
    assert report.codes() == ["V101"] and "SequenceWithMemory" in report.errors[0].message


def test_unknown_port():
    assert error_codes(tree('<MoveTo location="dock" sped="1"/>')) == ["V102"]
    assert error_codes(tree('<Sequence foo="1"><AlwaysSuccess/></Sequence>')) == ["V102"]


def test_missing_required_port():
    assert error_codes(tree('<MoveTo/>')) == ["V103"]
    assert error_codes(tree('<Repeat><AlwaysSuccess/></Repeat>')) == ["V103"]


@pytest.mark.parametrize("node,code", [
    ('<MoveTo location="dock" speed="fast"/>', "V104"),
    ('<Repeat num_cycles="2.5x"><AlwaysSuccess/></Repeat>', "V104"),
    ('<Sleep msec="-5"/>', "V104"),
    ('<RunOnce then_skip="yes"><AlwaysSuccess/></RunOnce>', "V104"),
    ('<Plan goal="x" planner="BFS"/>', "V104"),
    ('<Precondition if="a" else="MAYBE"><AlwaysSuccess/></Precondition>', "V104"),
])
def test_values_not_convertible(node, code):
    assert error_codes(tree(node)) == [code]


def test_pointers_and_equals_are_not_type_checked():
    assert check(tree('<Sequence><Script code="n := 3"/><Repeat num_cycles="{n}"><AlwaysSuccess/></Repeat>'
                      '</Sequence>')).valid


@pytest.mark.parametrize("node", [
    '<Inverter><AlwaysSuccess/><AlwaysSuccess/></Inverter>',
    '<Inverter/>',
    '<Sequence/>',
    '<AlwaysSuccess><AlwaysFailure/></AlwaysSuccess>',
    '<IfThenElse><AlwaysSuccess/></IfThenElse>',
    '<WhileDoElse><AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/></WhileDoElse>',
    '<Switch2 variable="{v}" case_1="a"><AlwaysSuccess/><AlwaysSuccess/></Switch2>',
    '<TryCatch><AlwaysSuccess/></TryCatch>',
    '<Recovery><AlwaysSuccess/></Recovery>',
])
def test_wrong_child_counts(node):
    assert "V105" in error_codes(tree(node))


def test_behavior_tree_needs_one_child():
    assert error_codes(doc('<BehaviorTree ID="Main"><AlwaysSuccess/><AlwaysSuccess/></BehaviorTree>')) == ["V105"]


def test_parallel_thresholds():
    assert error_codes(tree('<Parallel success_count="3"><AlwaysSuccess/><AlwaysSuccess/></Parallel>')) == ["V118"]
    assert error_codes(tree('<Parallel failure_count="-4"><AlwaysSuccess/><AlwaysSuccess/></Parallel>')) == []
    assert error_codes(tree('<ParallelAll max_failures="5"><AlwaysSuccess/></ParallelAll>')) == ["V118"]
    assert check(tree('<Parallel success_count="-1" failure_count="2"><AlwaysSuccess/><AlwaysSuccess/>'
                      '</Parallel>')).valid


def test_tree_ids():
    two = '<BehaviorTree><AlwaysSuccess/></BehaviorTree><BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree>'
    assert "V106" in error_codes(doc(two))
    dup = '<BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree><BehaviorTree ID="A"><AlwaysFailure/></BehaviorTree>'
    assert "V107" in error_codes(doc(dup, 'BTCPP_format="4" main_tree_to_execute="A"'))
    assert error_codes(tree('<AlwaysSuccess/>', tree_id="Sequence")) == ["V114"]
    # One tree without ID is fine, as in BT.CPP.
    assert check(doc('<BehaviorTree><AlwaysSuccess/></BehaviorTree>')).valid
    # ...but not beside a TreeNodesModel: BT.CPP counts every child of <root>.
    assert "V106" in error_codes(doc('<BehaviorTree><AlwaysSuccess/></BehaviorTree><TreeNodesModel/>'))


def test_subtrees_cycles_and_main_tree():
    attrs = 'BTCPP_format="4" main_tree_to_execute="A"'
    cycle = ('<BehaviorTree ID="A"><SubTree ID="B"/></BehaviorTree>'
             '<BehaviorTree ID="B"><Sequence><SubTree ID="A"/></Sequence></BehaviorTree>')
    assert error_codes(doc(cycle, attrs)) == ["V108"]
    assert error_codes(doc('<BehaviorTree ID="A"><SubTree ID="Nope"/></BehaviorTree>', attrs)) == ["V109"]
    two = '<BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree><BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree>'
    assert error_codes(doc(two)) == ["V111"]
    assert error_codes(doc(two, 'BTCPP_format="4" main_tree_to_execute="C"')) == ["V111"]
    assert check(doc(two), main_tree="B").valid
    assert "G206" in codes(doc(two, attrs))
    remap = ('<BehaviorTree ID="A"><SubTree ID="B" target="{t}" _autoremap="true"/></BehaviorTree>'
             '<BehaviorTree ID="B"><MoveTo location="{target}"/></BehaviorTree>')
    assert check(doc(remap, attrs)).valid
    assert error_codes(doc(remap.replace('"true"', '"maybe"'), attrs)) == ["V104"]


def test_format_attribute():
    assert codes(doc('<BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree>', "")) == ["V110"]
    assert codes(doc('<BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree>', 'BTCPP_format="3"')) == ["V113"]
    assert check(doc('<BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree>', "")).valid


def test_reserved_attribute_misuse():
    assert error_codes(tree('<MoveTo ID="x" location="dock"/>')) == ["V112"]
    assert codes(tree('<MoveTo location="dock" _autoremap="true"/>')) == ["V112"]
    assert error_codes(tree('<Action location="dock"/>')) == ["V114"]
    assert error_codes(tree('<MoveTo location="dock" _skipIf=""/>')) == ["V121"]
    assert check(tree('<MoveTo location="dock" _skipIf="done" _onSuccess="done := true" name="go"/>')).valid
    assert codes(tree('<SubTree ID="Main" __shared_blackboard="true"/>')).count("V120") == 1


def test_explicit_form_kind_mismatch_is_a_warning():
    report = check(tree('<Condition ID="MoveTo" location="dock"/>'))
    assert report.valid and report.codes() == ["V117"]


def test_action_list_from_the_prompt():
    text = tree('<Sequence><MoveTo location="dock"/><IsDoorOpen/></Sequence>')
    assert error_codes(text, actions=frozenset({"MoveTo"})) == ["V116"]
    assert check(text, actions=frozenset({"MoveTo", "IsDoorOpen"})).valid


def test_a_known_blackboard_makes_reads_nothing_provides_errors():
    follow = tree('<Follow path="{p}"/>')
    assert error_codes(follow, blackboard_keys=frozenset()) == ["G207"]
    assert codes(follow, blackboard_keys=frozenset({"p"})) == []
    written = tree('<Sequence><Plan goal="a" path="{p}"/><Follow path="{p}"/></Sequence>')
    assert codes(written, blackboard_keys=frozenset()) == []
    late = tree('<Sequence><Follow path="{p}"/><Plan goal="a" path="{p}"/></Sequence>')
    [diagnostic] = check(late, blackboard_keys=frozenset()).errors
    assert diagnostic.code == "G207" and diagnostic.path == "Main/Sequence/Follow" and "{p}" in diagnostic.message


def test_validate_command_takes_the_blackboard_keys(tmp_path, capsys):
    path = tmp_path / "t.xml"
    path.write_text(tree('<FollowPath path="{p}"/>'))
    assert main(["validate", str(path), "--palette", "mobile_base"]) == 0
    assert main(["validate", str(path), "--palette", "mobile_base", "--blackboard", ""]) == 1
    assert "G207" in capsys.readouterr().out
    assert main(["validate", str(path), "--palette", "mobile_base", "--blackboard", "p, goal"]) == 0


def test_graph_checks():
    assert codes(tree('<Follow path="{p}"/>')) == ["G201"]
    assert codes(tree('<Sequence><Plan goal="a" path="{p}"/><Follow path="{p}"/></Sequence>')) == []
    assert error_codes(tree('<Plan goal="a" path="literal"/>')) == ["G202"]
    assert codes(tree('<Fallback><AlwaysSuccess/><MoveTo location="a"/></Fallback>')) == ["G203"]
    assert codes(tree('<Sequence><ForceFailure><AlwaysSuccess/></ForceFailure><MoveTo location="a"/></Sequence>')) \
        == ["G203"]
    deep = "<Inverter>" * 10 + "<AlwaysSuccess/>" + "</Inverter>" * 10
    assert error_codes(tree(deep), max_depth=5) == ["G204"]
    wide = "<Sequence>" + "<AlwaysSuccess/>" * 30 + "</Sequence>"
    assert error_codes(tree(wide), max_nodes=10) == ["G205"]
    assert codes(tree('<Follow path="{p}"/>'), graph_checks=False) == []


def test_extraction_is_reported():
    answer = "Here you go:\n```xml\n" + tree('<MoveTo location="dock"/>') + "```"
    strict = check(answer)
    assert not strict.valid and strict.codes() == ["X008"]
    lenient = check(answer, extract=True)
    assert lenient.valid and lenient.extracted and lenient.codes() == ["X008"]
    assert check("no tree here").codes() == ["X007"]


def test_hostile_text_is_not_rescued_by_extraction():
    text = '<!DOCTYPE r [<!ENTITY x "y">]>' + tree('<MoveTo location="dock"/>')
    assert check(text, extract=True).codes() == ["X002"]


def test_report_json_shape():
    data = check(tree('<MoveTo/>')).to_dict()
    assert data["valid"] is False and data["file"] == "t.xml"
    (err,) = data["errors"]
    assert set(err) >= {"code", "message", "line", "path", "hint", "severity"}


# ---------------------------------------------------------------- Nav2 corpus
def test_nav2_shipped_trees(nav2_palette, nav2_dir):
    results = {p.name: validate_file(p, nav2_palette) for p in sorted(nav2_dir.glob("*.xml"))
               if p.name != "nav2_tree_nodes.xml"}
    assert len(results) == 16
    invalid = {name: r for name, r in results.items() if not r.valid}
    assert list(invalid) == ["application_example.xml"]
    (diag,) = invalid["application_example.xml"].errors
    assert diag.code == "V101" and "'inverter'" in diag.message and "Inverter" in diag.format()


def test_world_binding_rejects_unknown_locations(mobile_base):
    bound = mobile_base.bind({"location": ["dock", "packing"]})
    bad = validate_text(tree('<MoveTo location="kitchen"/>'), bound)
    assert [d.code for d in bad.errors] == ["V104"]
    assert validate_text(tree('<MoveTo location="packing"/>'), bound).valid


def test_regressions_found_by_the_xsd_work():
    # A second TreeNodesModel after an empty first one is reported.
    text = doc('<TreeNodesModel/><BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree><TreeNodesModel/>')
    assert "V119" in error_codes(text)
    # Nodes declared only in the file's own TreeNodesModel are not registered in BT.CPP.
    text = doc('<TreeNodesModel><Action ID="Fly"/></TreeNodesModel><BehaviorTree ID="M"><Fly/></BehaviorTree>')
    assert error_codes(text) == ["V101"]
    # Non-ASCII look-alikes of inf are not numbers.
    from toolkit.porttypes import check_literal
    assert check_literal("\u0131nf", "double") and check_literal("\u0130NF", "double")
    assert check_literal("inf", "double") is None and check_literal("-NaN", "double") is None


def test_reactive_sequence_with_two_async_sequences_is_v105(mobile_base):
    """BT.CPP refuses a ReactiveSequence with more than one AsyncSequence child."""
    report = validate_text(tree('<ReactiveSequence><AsyncSequence><AlwaysSuccess/></AsyncSequence>'
                                '<AsyncSequence><AlwaysSuccess/></AsyncSequence></ReactiveSequence>'), mobile_base)
    assert [d.code for d in report.errors] == ["V105"]


def test_script_syntax_errors_are_v121(mobile_base):
    report = validate_text(tree('<Sequence><Script code="x := 1 +"/><AlwaysSuccess _skipIf="a &lt;&lt;&lt; b"/>'
                                '<Precondition if="(" else="FAILURE"><AlwaysSuccess/></Precondition>'
                                '<ScriptCondition code="{key}"/></Sequence>'), mobile_base)
    assert [d.code for d in report.errors] == ["V121", "V121", "V121"]
    assert "Script.code" in report.errors[0].message


def test_a_number_the_description_does_not_state_is_a_warning():
    """V122: with the task's words, a number on a port with a unit that is none of the stated
    quantities in that unit is reported (a warning: the tree still runs); without them, or when the
    description states no quantity of that kind, nothing is said."""
    from toolkit.palette import find_palette

    palette = find_palette("mobile_base")
    text = tree('<Sequence>\n<IsBatteryLow min_battery="0.5555"/>\n<Timeout msec="5000"><Wait wait_duration="1"/>'
                '</Timeout>\n<BackUp backup_dist="0.3" backup_speed="0.5"/>\n</Sequence>')
    described = "If the battery is below half, wait a second, then back up 30 cm; give up after 30 seconds."
    report = validate_text(text, palette, options=ValidationOptions(description=described))
    assert report.valid
    assert [(d.code, d.line) for d in report.warnings] == [("V122", 4), ("V122", 5)]
    assert "0.5 (fraction)" in report.warnings[0].message and "30000" in report.warnings[1].message
    assert validate_text(text, palette).warnings == []
    assert validate_text(text, palette, options=ValidationOptions(description="Go to the dock.")).warnings == []


def test_no_benchmark_reference_tree_has_a_number_its_task_does_not_state():
    from pathlib import Path

    from toolkit.palette import find_palette
    from toolkit.sim.task import load_task
    from toolkit.sim.world import load_world

    for path in sorted(Path("specs/tasks").glob("*.yaml")):
        task = load_task(path.stem)
        palette = find_palette(task.palette).bind(load_world(task.world).bindings())
        report = validate_text(task.reference_path().read_text(), palette,
                               options=ValidationOptions(actions=set(task.actions), description=task.description))
        assert report.valid and not {"V122", "V123", "V124", "V125", "G209"} & set(report.codes()), \
            (path.stem, [d.format() for d in report.diagnostics])


def test_a_stack_the_description_does_not_state_is_a_warning():
    """V123: "the large red cube at the bottom, the medium green cube on it" and the tree stacks the
    red cube on the green one; the stated pair, a pointer, or no description draw nothing."""
    from toolkit.palette import find_palette

    palette = find_palette("tabletop_manipulator")
    words = "Build a tower: the large red cube at the bottom, the medium green cube on it."
    upside_down = tree('<Pick object="red_large"/>\n<Stack object="red_large" on="green_medium"/>')
    [warning] = validate_text(upside_down, palette, options=ValidationOptions(description=words)).warnings
    assert warning.code == "V123" and "green_medium on red_large" in warning.message
    assert validate_text(upside_down, palette).warnings == []
    for body in ('<Pick object="green_medium"/>\n<Stack object="green_medium" on="red_large"/>',
                 '<Pick object="red_large"/>\n<Stack object="{cube}" on="green_medium"/>'):
        assert validate_text(tree(body), palette, options=ValidationOptions(description=words)).warnings == []
    other = "Put the small red cube in the red bin."   # states no stacking: nothing to compare with
    assert validate_text(upside_down, palette, options=ValidationOptions(description=other)).warnings == []


def test_a_step_without_the_way_round_the_description_gives_is_a_warning():
    """V125: "if it's jammed, go round by the north passage instead" and a tree that checks and
    opens the door with no Fallback going on when it fails (at the OpenDoor); the door's part in a
    Fallback's first child, an OpenDoor the action list does not offer, or a description with no
    way round draw nothing."""
    from toolkit.palette import find_palette

    palette = find_palette("mobile_base")
    words = "Go to the packing station through door A; if it's jammed, go round by the north passage instead."
    door = '<Fallback>\n<IsDoorOpen door="door_a"/>\n<OpenDoor door="door_a"/>\n</Fallback>\n'
    straight = tree('<Sequence>\n<MoveTo location="door_a_west"/>\n' + door + '<MoveTo location="packing"/>\n</Sequence>')
    [warning] = validate_text(straight, palette, options=ValidationOptions(description=words)).warnings
    assert (warning.code, warning.line, warning.path) == ("V125", 7, "Main/Sequence/Fallback/OpenDoor")
    assert "OpenDoor" in warning.message and "Fallback" in warning.hint
    round_ = tree('<Fallback>\n<Sequence>\n<MoveTo location="door_a_west"/>\n' + door
                  + '<MoveTo location="packing"/>\n</Sequence>\n<MoveTo location="packing"/>\n</Fallback>')
    assert validate_text(round_, palette, options=ValidationOptions(description=words)).warnings == []
    unlisted = ValidationOptions(description=words, actions=frozenset({"MoveTo", "IsDoorOpen"}))
    assert "V125" not in validate_text(straight, palette, options=unlisted).codes()
    for description in (None, "Go to the packing station through door A; open it if it is shut."):
        assert validate_text(straight, palette, options=ValidationOptions(description=description)).warnings == []
    # a Fallback round the SubTree that opens the door covers the door's steps
    called = ('<root BTCPP_format="4" main_tree_to_execute="Main">\n<BehaviorTree ID="Main">\n<Fallback>\n'
              '<SubTree ID="Door"/>\n<MoveTo location="packing"/>\n</Fallback>\n</BehaviorTree>\n'
              '<BehaviorTree ID="Door">\n<Sequence>\n' + door + '<MoveTo location="packing"/>\n</Sequence>\n'
              '</BehaviorTree>\n</root>')
    report = validate_text(called, palette, options=ValidationOptions(description=words))
    assert report.valid and report.warnings == [], [d.format() for d in report.diagnostics]
    [warning] = validate_text(called.replace('<Fallback>\n<SubTree ID="Door"/>\n<MoveTo location="packing"/>\n'
                                             '</Fallback>', '<SubTree ID="Door"/>'), palette,
                              options=ValidationOptions(description=words)).warnings
    assert warning.code == "V125" and warning.path.startswith("Door/")


def test_a_retry_the_description_does_not_state_is_a_warning():
    """V124: "try again, up to three times" and a tree that retries nothing (at the main tree) or
    retries five times (at the retry); the stated count, a recovery node, a pointer, or a
    description that states no count draw nothing."""
    from toolkit.palette import find_palette

    palette = find_palette("tabletop_manipulator")
    words = "Put the small red cube in the red bin; when a grasp slips, try again, up to three times."
    plain = tree('<Pick object="red_small"/>\n<Place object="red_small" target="bin_red"/>')
    [warning] = validate_text(plain, palette, options=ValidationOptions(description=words)).warnings
    assert (warning.code, warning.line, warning.path) == ("V124", 2, "Main")
    assert "states 3 attempts" in warning.message and 'num_attempts="3"' in warning.hint
    retry = '<RetryUntilSuccessful num_attempts="{}">\n<Pick object="red_small"/>\n</RetryUntilSuccessful>'
    five = tree(retry.format("5") + '\n<Place object="red_small" target="bin_red"/>')
    [warning] = validate_text(five, palette, options=ValidationOptions(description=words)).warnings
    assert warning.code == "V124" and warning.path.endswith("/RetryUntilSuccessful")
    assert "num_attempts='5'" in warning.message and "states 3 attempts" in warning.message
    for body in (retry.format("3"), retry.format("{tries}")):
        options = ValidationOptions(description=words, blackboard_keys=frozenset({"tries"}))
        report = validate_text(tree(body), palette, options=options)
        assert report.valid and report.warnings == []
    recovery = tree('<RecoveryNode number_of_retries="2">\n<MoveTo location="dock"/>\n<ClearEntireCostmap/>\n'
                    '</RecoveryNode>')
    drive = "Drive to the dock; if the way is blocked, clear the costmap and try again, up to three times."
    report = validate_text(recovery, find_palette("mobile_base"), options=ValidationOptions(description=drive))
    assert report.valid and report.warnings == []
    for description in (None, "Put the small red cube in the red bin."):
        assert validate_text(plain, palette, options=ValidationOptions(description=description)).warnings == []
        assert validate_text(five, palette, options=ValidationOptions(description=description)).warnings == []


def test_a_step_out_of_step_with_its_set_up_is_a_warning():
    """G209, read from the palette's ``after`` (``Place`` and ``Stack`` after a ``Pick`` of their
    object): a second Pick while the first cube is held (manip-medium-04, zero-shot), a Stack right
    after a Place with nothing picked, a Place of another cube than the one just picked. Under a
    Fallback, with a pointer, or for waypoints (``MoveTo`` holds nothing) it draws nothing."""
    from toolkit.palette import find_palette

    palette = find_palette("tabletop_manipulator")

    def g209(body: str) -> list[str]:
        return [d.message for d in validate_text(tree(f"<Sequence>\n{body}\n</Sequence>"), palette).warnings
                if d.code == "G209"]

    [message] = g209('<Pick object="yellow_large"/>\n<Pick object="green_medium"/>\n'
                     '<Stack object="green_medium" on="yellow_large"/>')
    assert message.startswith('<Pick object="green_medium"/> comes right after <Pick object="yellow_large"/>')
    [message] = g209('<Pick object="green_medium"/>\n<Place object="green_medium" target="zone_b"/>\n'
                     '<Stack object="red_small" on="green_medium"/>')
    assert "which left nothing held" in message
    [message] = g209('<Pick object="red_small"/>\n<Place object="green_medium" target="zone_b"/>')
    assert 'does not take object="red_small" from the Pick before it' in message
    report = validate_text(tree('<Sequence>\n<Pick object="red_small"/>\n<Pick object="green_medium"/>\n</Sequence>'),
                           palette)
    assert report.valid and "G209" in report.codes()   # a warning: the tree still runs
    [found] = [d for d in report.warnings if d.code == "G209"]
    assert found.path.endswith("/Sequence/Pick") and found.line == 5   # the second Pick's line
    assert g209('<Pick object="red_small"/>\n<Place object="red_small" target="zone_b"/>\n'
                '<Pick object="green_medium"/>\n<Stack object="green_medium" on="red_small"/>') == []
    assert g209('<Pick object="{cube}"/>\n<Place object="red_small" target="zone_b"/>') == []
    assert g209('<Fallback>\n<Place object="red_small" target="bin_red"/>\n'
                '<Place object="red_small" target="zone_a"/>\n</Fallback>') == []
    waypoints = tree('<Sequence>\n<MoveTo location="shelf_a"/>\n<MoveTo location="shelf_b"/>\n'
                     '<OpenDoor door="door_a"/>\n</Sequence>')
    assert "G209" not in validate_text(waypoints, find_palette("mobile_base")).codes()


def test_g209_reads_what_ran_right_before_through_sequences():
    """G209 sees through sequences: a sequence that succeeded ran its last leaf last (manip-medium-04
    zero-shot, session 25: a Stack after a nested Pick-and-Place), and a sequence's first leaf runs
    right after what ran before it (manip-hard-05: a Pick, then a sequence that picks again). A
    Fallback's or a decorator's last step depends on how it went, so it draws nothing."""
    from toolkit.palette import find_palette

    palette = find_palette("tabletop_manipulator")

    def g209(body: str) -> list[str]:
        return [d.message for d in validate_text(tree(f"<Sequence>\n{body}\n</Sequence>"), palette).warnings
                if d.code == "G209"]

    pick_place = '<Sequence>\n<Pick object="yellow_large"/>\n<Place object="yellow_large" target="zone_b"/>\n</Sequence>'
    [message] = g209(f'{pick_place}\n<Stack object="green_medium" on="yellow_large"/>')
    assert message.startswith('<Stack object="green_medium" on="yellow_large"/> comes right after '
                              '<Place object="yellow_large" target="zone_b"/>')
    deeper = '<Sequence>\n<Sequence>\n<Pick object="red_small"/>\n</Sequence>\n</Sequence>'
    [message] = g209(f'{deeper}\n<Place object="green_medium" target="zone_b"/>')
    assert 'does not take object="red_small"' in message
    assert g209(f'{deeper}\n<Place object="red_small" target="zone_b"/>') == []
    [message] = g209('<Pick object="green_medium"/>\n<ReactiveSequence>\n<Pick object="green_medium"/>\n'
                     '<Place object="green_medium" target="zone_b"/>\n</ReactiveSequence>')
    assert "while what that one took is still held" in message
    assert g209('<Pick object="red_small"/>\n<Sequence>\n<Place object="red_small" target="zone_b"/>\n</Sequence>') == []
    for wrapper in ("Fallback", "RetryUntilSuccessful"):
        attrs = ' num_attempts="2"' if wrapper.startswith("Retry") else ""
        body = f'<{wrapper}{attrs}>\n<Place object="red_small" target="bin_red"/>\n</{wrapper}>'
        assert g209(f'{body}\n<Stack object="green_medium" on="yellow_large"/>') == []
        assert g209(f'<Pick object="red_small"/>\n<{wrapper}{attrs}>\n<Pick object="green_medium"/>\n</{wrapper}>') == []


def test_validate_reads_the_task_words_with_description(tmp_path, capsys):
    path = tmp_path / "wait.xml"
    path.write_text(tree('<Wait wait_duration="5000"/>'))
    assert main(["validate", str(path), "--palette", "mobile_base", "--description", "Wait a second."]) == 0
    out = capsys.readouterr()
    assert "V122" in out.out + out.err and "1 (s)" in out.out + out.err
    assert main(["validate", str(path), "--palette", "mobile_base"]) == 0
    out = capsys.readouterr()
    assert "V122" not in out.out + out.err


def test_a_threshold_left_at_its_default_against_the_description_is_a_warning():
    from toolkit.palette import find_palette

    palette = find_palette("mobile_base")
    options = ValidationOptions(description="If its battery is under 25%, go to the dock and charge instead.")
    [warning] = validate_text(tree("<IsBatteryLow/>"), palette, options=options).warnings
    assert warning.code == "V122" and "default 0.2" in warning.message and "0.25" in warning.message
    options = ValidationOptions(description="Follow the path, giving up after 60 seconds; wait a moment on failure.")
    assert validate_text(tree("<Wait/>"), palette, options=options).warnings == []
