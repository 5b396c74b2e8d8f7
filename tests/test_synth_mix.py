"""`btgen mix`: one-shot and repair records whose prompts are exactly what inference sends."""

from __future__ import annotations

import json
import random

import pytest

from toolkit.cli import main
from toolkit.errors import BtgenError
from toolkit.generators.base import GenerationRequest, action_specs
from toolkit.generators.prompt import COMPACT_INSTRUCTION, REPAIR_INSTRUCTION, alpaca_input, render_prompt
from toolkit.synth.mix import PERSISTENT_REASONS, PRECONDITIONS, build_mix, one_shot_record, precondition_record, \
    recovery_record, repair_record
from toolkit.synth.pipeline import shipped_palette
from toolkit.train.data import prompt_text
from toolkit.tree.parse import parse_document
from toolkit.tree.serialize import serialize
from toolkit.verify.runtime import replacement_of
from toolkit.verify.validator import ValidationOptions, validate_text

PALETTE = shipped_palette("mobile_base", "warehouse")[0]


def doc(body: str) -> str:
    return f'<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n    {body}\n  </BehaviorTree>\n</root>\n'


def record(description: str, body: str, names=("MoveTo", "IsBatteryLow", "GoToDock"), ident="r0") -> dict:
    specs = action_specs(PALETTE, names)
    return {"instruction": "Write the tree.", "input": alpaca_input(description, specs), "output": doc(body),
            "id": ident, "source": "grammar", "family": "f-" + ident, "palette": "mobile_base",
            "world": "warehouse"}


def request_for(rec: dict, **changes) -> GenerationRequest:
    names = ("MoveTo", "IsBatteryLow", "GoToDock")
    description = rec["input"].split("\n\nActions:")[0]
    return GenerationRequest(description=description, actions=action_specs(PALETTE, names), **changes)


def valid_repair(answer: str):
    """The subtree of a repair answer, which must validate as a repair document."""
    report = validate_text(answer, PALETTE, options=ValidationOptions(actions={"MoveTo"}))
    assert report.valid, report.errors
    return replacement_of(answer)[1]


SEQUENCE = '<Sequence>\n      <MoveTo location="dock"/>\n      <MoveTo location="packing"/>\n    </Sequence>'


def test_repair_record_is_the_runtime_validators_request_and_retries_the_leaf():
    rec = record("Drive to the dock, then to packing.", SEQUENCE)
    new = repair_record(rec, PALETTE, random.Random(0))
    assert new is not None and new["kind"] == "repair" and new["derived_from"] == "r0"
    failure = json.loads(new["input"].split("### Failure:\n")[1])
    assert failure["node"] == "MoveTo" and failure["path"].startswith("MainTree/Sequence/MoveTo")
    assert failure["ancestors"] == ["MainTree/Sequence"] and failure["reason"]  # the simulator's words
    # the prompt a model is trained on is the one the runtime validator renders for that failure
    request = request_for(rec, kind="repair", tree=rec["output"], failure=failure)
    assert prompt_text(new) == render_prompt(request)
    assert prompt_text(new, COMPACT_INSTRUCTION).startswith("### Instruction:\n" + REPAIR_INSTRUCTION)
    # the answer is a valid repair document retrying the failing leaf
    subtree = valid_repair(new["output"])
    assert subtree.type_id == "RetryUntilSuccessful" and subtree.attributes["num_attempts"] == "3"
    assert subtree.children[0].attributes["location"] == failure["ports"]["location"]


def test_a_leaf_whose_failure_is_absorbed_is_never_chosen():
    guarded = ('<Fallback>\n      <IsBatteryLow/>\n      <RetryUntilSuccessful num_attempts="2">\n'
               '        <GoToDock/>\n      </RetryUntilSuccessful>\n    </Fallback>')
    rec = record("Unless the battery is low, go to the dock, trying twice.", guarded)
    assert all(repair_record(rec, PALETTE, random.Random(seed)) is None for seed in range(5))


def test_every_leaf_can_be_the_failing_one_even_beside_a_namesake():
    # regression: leaves were found again by label path, so of two MoveTo siblings only the first ever failed
    rec = record("Drive to the dock, then to packing.", SEQUENCE)
    failed = {json.loads(repair_record(rec, PALETTE, random.Random(seed))["input"].split("### Failure:\n")[1])
              ["ports"]["location"] for seed in range(12)}
    assert failed == {"dock", "packing"}


GUARDED_TRIP = ('<Sequence>\n      <MoveTo location="shelf_b"/>\n      <Fallback>\n'
                '        <MoveTo location="door_a_west"/>\n        <MoveTo location="aisle_east"/>\n'
                '      </Fallback>\n      <GoToDock/>\n    </Sequence>')


def test_recovery_record_takes_a_fallback_away_and_answers_with_it():
    rec = record("Drive to shelf B, then to the west door or else the east aisle, then dock.", GUARDED_TRIP)
    new = recovery_record(rec, PALETTE, random.Random(0))
    assert new["kind"] == "repair" and new["repair"] == "recovery" and new["derived_from"] == "r0"
    current = new["input"].split("### Current tree:\n")[1].split("\n\n### Failure:")[0]
    bare = GUARDED_TRIP.replace('<Fallback>\n        <MoveTo location="door_a_west"/>\n'
                                '        <MoveTo location="aisle_east"/>\n      </Fallback>',
                                '<MoveTo location="door_a_west"/>')
    assert parse_document(current) == parse_document(doc(bare))
    failure = json.loads(new["input"].split("### Failure:\n")[1])
    assert failure["node"] == "MoveTo" and failure["ports"] == {"location": "door_a_west"}
    # a failure no retry gets past, said as the simulator says it
    assert failure["reason"] in [r.format(location="door_a_west") for r in PERSISTENT_REASONS["MoveTo"]]
    # the answer is the author's fallback: spliced in at the failing leaf, it gives back the original tree
    assert valid_repair(new["output"]) == parse_document(rec["output"]).trees[0].children[0].children[1]
    assert prompt_text(new) == render_prompt(request_for(rec, kind="repair", tree=current, failure=failure))


def test_no_recovery_record_when_the_bare_leaf_would_still_be_absorbed():
    nested = ('<Fallback>\n      <Fallback>\n        <MoveTo location="dock"/>\n'
              '        <MoveTo location="packing"/>\n      </Fallback>\n      <GoToDock/>\n    </Fallback>')
    rec = record("Go to the dock, else packing, else dock the robot.", nested)
    assert all(recovery_record(rec, PALETTE, random.Random(seed)) is None for seed in range(5))
    assert recovery_record(record("Drive on.", SEQUENCE), PALETTE, random.Random(0)) is None


def test_one_shot_record_takes_the_nearest_other_tree(tmp_path):
    near = record("Drive to the dock, then to packing.", SEQUENCE, ident="a")
    same_tree = record("Go to the dock and after that to packing.", SEQUENCE, ident="b")
    other = record("Drive to shelf A.", '<MoveTo location="shelf_a"/>', ident="c")
    train = tmp_path / "train.jsonl"
    train.write_text("".join(json.dumps(r) + "\n" for r in (near, same_tree, other)))
    new = one_shot_record(near, train)
    assert new["kind"] == "one-shot" and new["examples"][0]["output"].strip() == other["output"].strip()
    expected = render_prompt(request_for(near, examples=new["examples"]), instruction="Write the tree.")
    assert prompt_text(new) == expected


def trips() -> list[dict]:
    """Two-stop trips between five places: 20 records."""
    places = ["dock", "packing", "shelf_a", "shelf_b", "staging"]
    return [record(f"Drive to {a}, then to {b}.",
                   f'<Sequence>\n      <MoveTo location="{a}"/>\n      <MoveTo location="{b}"/>\n    </Sequence>',
                   ident=f"{a}-{b}")
            for a in places for b in places if a != b]


def test_build_mix_is_deterministic_and_appends(tmp_path):
    records = trips()
    records.append(record("Drive to shelf B, then to the west door or else the east aisle, then dock.",
                          GUARDED_TRIP, ident="guarded"))
    train = tmp_path / "train.jsonl"
    train.write_text("".join(json.dumps(r) + "\n" for r in records))
    first = build_mix(train, repairs=5, one_shot=4, recoveries=3, seed=3)
    again = build_mix(train, repairs=5, one_shot=4, recoveries=3, seed=3)
    assert first == again and first[:len(records)] == records
    kinds = [(r.get("kind"), r.get("repair")) for r in first[len(records):]]
    # one tree holds a fallback, so one recovery record of the three asked for
    assert kinds == [("one-shot", None)] * 4 + [("repair", "retry")] * 5 + [("repair", "recovery")]
    assert build_mix(train, repairs=5, one_shot=4, recoveries=3, seed=4) != first


def test_focus_keeps_one_source_and_replays_a_seeded_share_of_the_others(tmp_path):
    records = trips()
    for r in records[:6]:
        r["source"] = "motif"
    train = tmp_path / "train.jsonl"
    train.write_text("".join(json.dumps(r) + "\n" for r in records))
    mixed = build_mix(train, repairs=0, one_shot=0, focus="motif", replay=4, seed=1)
    assert mixed[:6] == records[:6]
    replayed = mixed[6:]
    assert len(replayed) == 4 and all(r["source"] == "grammar" and r in records for r in replayed)
    assert build_mix(train, repairs=0, one_shot=0, focus="motif", replay=4, seed=1) == mixed
    with pytest.raises(BtgenError) as caught:
        build_mix(train, repairs=0, one_shot=0, focus="nothing")
    assert caught.value.diagnostics[0].code == "U001" and "grammar, motif" in caught.value.diagnostics[0].hint


def test_mix_command_writes_the_file_and_reports_user_errors(tmp_path, capsys):
    train = tmp_path / "train.jsonl"
    train.write_text(json.dumps(record("Drive to the dock, then to packing.", SEQUENCE)) + "\n")
    out = tmp_path / "mix" / "mix.jsonl"
    assert main(["mix", str(train), "--out", str(out), "--one-shot", "0", "--repairs", "1"]) == 0
    lines = out.read_text().splitlines()
    assert len(lines) == 2 and json.loads(lines[1])["kind"] == "repair"
    assert "repair: 1 records" in capsys.readouterr().err
    assert main(["mix", str(tmp_path / "missing.jsonl"), "--out", str(out)]) == 2
    assert "L004" in capsys.readouterr().err
    with pytest.raises(BtgenError) as caught:
        build_mix(train, repairs=-1, one_shot=0)
    assert caught.value.diagnostics[0].code == "U001"


CHARGE_TRIP = ('<Sequence>\n      <MoveTo location="shelf_b"/>\n      <GoToDock/>\n      <Charge/>\n'
               '      <MoveTo location="packing"/>\n    </Sequence>')


def test_precondition_record_takes_the_set_up_step_away_and_answers_with_the_pair():
    rec = record("Drive to shelf B, dock and charge, then go on to packing.", CHARGE_TRIP,
                 names=("MoveTo", "GoToDock", "Charge"))
    new = precondition_record(rec, PALETTE, random.Random(0))
    assert new["kind"] == "repair" and new["repair"] == "precondition" and new["derived_from"] == "r0"
    current = new["input"].split("### Current tree:\n")[1].split("\n\n### Failure:")[0]
    assert parse_document(current) == parse_document(doc(CHARGE_TRIP.replace("      <GoToDock/>\n", "")))
    failure = json.loads(new["input"].split("### Failure:\n")[1])
    assert failure["node"] == "Charge" and failure["reason"].startswith("not at the dock (")
    # the answer is the pair: spliced in at the failing step, it gives back the original tree
    report = validate_text(new["output"], PALETTE, options=ValidationOptions(actions={"GoToDock", "Charge"}))
    assert report.valid, report.errors
    subtree = replacement_of(new["output"])[1]
    assert subtree.type_id == "Sequence" and [c.type_id for c in subtree.children] == ["GoToDock", "Charge"]
    request = GenerationRequest(description=rec["input"].split("\n\nActions:")[0],
                                actions=action_specs(PALETTE, ("MoveTo", "GoToDock", "Charge")),
                                kind="repair", tree=current, failure=failure)
    assert prompt_text(new) == render_prompt(request)


def test_a_place_needs_the_pick_of_its_own_cube():
    palette = shipped_palette("tabletop_manipulator", "tabletop")[0]
    names = ("Pick", "Place")
    picked = ('<Sequence>\n      <Pick object="red_small"/>\n      <Place object="red_small" target="bin_red"/>\n'
              '    </Sequence>')
    rec = {**record("Put the small red cube in the red bin.", picked), "palette": "tabletop_manipulator",
           "world": "tabletop", "input": alpaca_input("Put the small red cube in the red bin.",
                                                      action_specs(palette, names))}
    new = precondition_record(rec, palette, random.Random(0))
    failure = json.loads(new["input"].split("### Failure:\n")[1])
    assert failure["node"] == "Place" and failure["reason"] == "the gripper does not hold red_small"
    other = {**rec, "output": doc(picked.replace('<Pick object="red_small"/>', '<Pick object="blue_large"/>'))}
    assert precondition_record(other, palette, random.Random(0)) is None      # not the cube it places


def test_a_pair_without_the_ports_its_reason_names_is_skipped(tmp_path):
    """Regression: a corpus tree of another robot's ``<Pick/><Place/>`` (no ports; palette inferred
    from the tree) stopped ``btgen mix --preconditions`` with a KeyError."""
    from toolkit.synth.pipeline import record_palette

    bare = {"instruction": "Write the tree.", "id": "00686", "source": "corpus", "palette": "inferred",
            "input": "First, pick. Then place.\n\nActions: [Pick, Place]",
            "output": doc("<Sequence>\n      <Pick/>\n      <Place/>\n    </Sequence>")}
    assert precondition_record(bare, record_palette(bare), random.Random(0)) is None
    train = tmp_path / "train.jsonl"
    train.write_text(json.dumps(bare) + "\n")
    assert build_mix(train, repairs=0, one_shot=0, preconditions=1, derived_only=True) == []


def test_derived_only_leaves_the_split_out(tmp_path):
    train = tmp_path / "train.jsonl"
    records = [record("Drive to shelf B, dock and charge, then go on to packing.", CHARGE_TRIP,
                      names=("MoveTo", "GoToDock", "Charge"))]
    train.write_text("".join(json.dumps(r) + "\n" for r in records))
    mixed = build_mix(train, repairs=1, one_shot=0, preconditions=2, derived_only=True)
    assert [(r["kind"], r["repair"]) for r in mixed] == [("repair", "retry"), ("repair", "precondition")]


def test_persistent_reasons_are_the_simulators_words():
    """The recovery records' failure reasons must read like what the runtime validator sends from
    the simulator, or the model learns phrases it never sees at run time: every fixed part of each
    reason is in the simulator's source."""
    import re
    from pathlib import Path

    import toolkit.sim

    source = " ".join(p.read_text() for p in Path(toolkit.sim.__file__).parent.rglob("*.py"))
    preconditions = list(PRECONDITIONS.values())
    for reasons in list(PERSISTENT_REASONS.values()) + [preconditions]:
        for reason in reasons:
            for part in re.split(r"\{\w+\}|\d+(?:\.\d+)?|\bdock\b", reason):  # ports, numbers, the dock
                for piece in (p.strip(" :") for p in part.split(": ")):
                    assert len(piece) < 4 or piece in source, (reason, piece)
