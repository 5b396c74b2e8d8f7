"""The quantities a description states, and the number ports they ground."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from toolkit.generators import ActionSpec, PortSpec, request_for_task
from toolkit.generators.quantities import (builtin_stated, described_quantities, grounded_numbers, literal,
                                           stated_values)
from toolkit.sim.task import load_task


def said(text: str) -> dict[str, list[float]]:
    return {kind: [round(v, 4) for v in values] for kind, values in described_quantities(text).items()}


@pytest.mark.parametrize("text, expected", [
    ("if it's below half, charge up at the dock first", {"fraction": [0.5]}),
    ("If its battery is under 25%, though, don't attempt the trip", {"fraction": [0.25]}),
    ("the moment it drops under 60 per cent", {"fraction": [0.6]}),
    ("spin a quarter turn, back up 30 cm, wait a second", {"rad": [1.5708], "m": [0.3], "s": [1.0]}),
    ("turn 90 degrees, then half a turn", {"rad": [1.5708, 3.1416]}),
    ("back up 0.5m at 5 cm/s", {"m": [0.5], "m/s": [0.05]}),
    ("drive at 0.2 metres per second", {"m/s": [0.2]}),
    ("give up after 500 ms", {"s": [0.5]}),
    ("wait two seconds, then half a second more", {"s": [2.0, 0.5]}),
    ("a 30-second timeout", {"s": [30.0]}),
    ("replan at 2 Hz", {"Hz": [2.0]}),
    ("replan three times a second", {"Hz": [3.0], "s": [1.0]}),
    ("replan every 2 seconds", {"Hz": [0.5], "s": [2.0]}),
    ("keep replanning the path about once a second while you drive", {"Hz": [1.0], "s": [1.0]}),
])
def test_quantities_are_read_with_their_units(text, expected):
    assert said(text) == expected


@pytest.mark.parametrize("text", [
    "I am at the dock, as is the cart.",                       # "am", "as": no metres, no seconds
    "Try again, up to three times; at most twice per cube.",   # counts are not measured quantities
    "The robot is at shelf C with half a battery.",            # a state, not a threshold
    "Go to room 101, then shelf 2 and spot 5.",                # names that hold digits
    "Take a turn round the hall, then patrol the aisles in turn.",   # a walk, not an angle
])
def test_counts_names_and_plain_words_are_not_quantities(text):
    assert described_quantities(text) == {}


@given(st.integers(min_value=1, max_value=999), st.sampled_from([("cm", 0.01, "m"), ("mm", 0.001, "m"),
                                                                  ("m", 1.0, "m"), ("s", 1.0, "s"),
                                                                  ("seconds", 1.0, "s"), ("ms", 0.001, "s"),
                                                                  ("%", 0.01, "fraction"), ("Hz", 1.0, "Hz"),
                                                                  ("degrees", math.pi / 180, "rad")]),
       st.sampled_from(["", " "]))
def test_a_number_with_a_unit_is_read_in_the_base_unit(number, unit, gap):
    word, factor, kind = unit
    gap = " " if word.isalpha() and len(word) > 2 else gap
    found = described_quantities(f"Then do it for {number}{gap}{word}, and stop.")
    assert list(found) == [kind] and math.isclose(found[kind][0], number * factor)


@given(st.floats(min_value=0.0001, max_value=10_000, allow_nan=False))
def test_literals_are_numbers_btcpp_reads_and_close_to_the_value(value):
    text = literal(value)
    assert re.fullmatch(r"(0|[1-9][0-9]*)(\.[0-9]{1,4})?", text), text
    assert math.isclose(float(text), value, rel_tol=0.05, abs_tol=0.00005)
    assert literal(value, "int") == str(int(round(value)))


WAIT = ActionSpec("Wait", ports=[PortSpec("wait_duration", type="double", unit="s")])
TIMEOUT = ActionSpec("GiveUpAfter", ports=[PortSpec("msec", type="unsigned", unit="ms")])
BATTERY = ActionSpec("IsBatteryLow", "condition", [PortSpec("min_battery", type="double", unit="fraction")])
COUNT = ActionSpec("Retry", "decorator", [PortSpec("number_of_retries", type="int")])


def test_a_port_takes_the_stated_quantities_in_its_own_unit():
    text = "Wait half a second, give up after 2 seconds; below 30% go and charge; at most three retries."
    grounded = grounded_numbers(text, [WAIT, TIMEOUT, BATTERY, COUNT])
    assert grounded[0].port("wait_duration").values == ["0.5", "2"]
    assert grounded[1].port("msec").values == ["500", "2000"]
    assert grounded[2].port("min_battery").values == ["0.3"]
    assert grounded[3].port("number_of_retries").values == []      # a count: every number stays
    assert WAIT.port("wait_duration").values == []                  # the request's own actions are untouched
    # a kind of quantity the description never states leaves the port free
    assert grounded_numbers("Go to the dock.", [WAIT])[0].port("wait_duration").values == []
    assert stated_values("Wait a second.", PortSpec("wait_duration", type="double")) == []   # no unit


def test_timeouts_take_the_stated_durations_in_milliseconds():
    assert builtin_stated("Drive to the dock, but give up after 30 seconds.") == {"msec": ["30000"],
                                                                                  "delay_msec": ["30000"]}
    assert builtin_stated("Wait half a second.")["msec"] == ["500"]
    assert builtin_stated("Try again up to three times.") == {}     # counts leave num_attempts free


def test_units_travel_with_the_request():
    again = PortSpec.from_json(WAIT.port("wait_duration").to_json())
    assert again.unit == "s" and again == WAIT.port("wait_duration")


def test_grounding_keeps_every_number_a_reference_tree_uses():
    """Over the benchmark: each number a reference tree gives a port with a unit is one its
    description states (in the port's unit), or the port is left free."""
    tasks = sorted(p.stem for p in Path("specs/tasks").glob("*.yaml"))
    checked = 0
    for task_id in tasks:
        task = load_task(task_id)
        request = request_for_task(task)
        grounded = {a.name: a for a in grounded_numbers(request.description, request.actions)}
        for tag, attributes in re.findall(r"<(\w+)((?:\s+\w+=\"[^\"]*\")*)\s*/?>", task.reference_path().read_text()):
            action = grounded.get(tag)
            for name, value in re.findall(r'(\w+)="([^"]*)"', attributes):
                port = action.port(name) if action else None
                if port is None or not port.unit or not port.values:
                    continue
                checked += 1
                assert any(math.isclose(float(value), float(v), abs_tol=0.006) for v in port.values), \
                    (task_id, tag, name, value, port.values)
    assert checked == 11   # battery thresholds, replanning rates, the recovery round's spin, back-up and waits



def test_a_threshold_left_out_differs_from_the_stated_one_and_a_wait_does_not():
    """"Under 25%": IsBatteryLow's default 0.2 is not what was said (the validator warns); a wait
    left out next to "give up after 60 seconds" keeps its default, which may well be meant."""
    from toolkit.generators.quantities import default_differs

    threshold = PortSpec("min_battery", type="double", unit="fraction", default="0.2")
    wait = PortSpec("wait_duration", type="double", unit="s", default="1.0")
    assert default_differs(threshold, stated_values("If its battery is under 25%, charge first.", threshold))
    assert not default_differs(threshold, stated_values("If its battery is under 20%, charge first.", threshold))
    assert not default_differs(wait, stated_values("Give up after 60 seconds; wait a moment on failure.", wait))
    # grounding offers the stated values but leaves the port optional
    [grounded] = grounded_numbers("If its battery is under 25%, charge first.",
                                  [ActionSpec("IsBatteryLow", "condition", [threshold])])
    assert grounded.port("min_battery").values == ["0.25"] and grounded.port("min_battery").default == "0.2"
