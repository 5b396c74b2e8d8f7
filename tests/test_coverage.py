"""Named values of a description and their use in a tree (the ``rerank`` option's score)."""

from __future__ import annotations

from hypothesis import given, strategies as st

from toolkit.generators import request_for_task
from toolkit.generators.base import ActionSpec, PortSpec
from toolkit.generators.coverage import best_by_coverage, coverage, grounded_actions, named_values, offered_values, \
    says, used_values
from toolkit.sim.task import load_task
from toolkit.sim.world import load_world

WAREHOUSE = load_world("warehouse").bindings()["location"]
MOVE = ActionSpec("MoveTo", ports=[PortSpec("location", type="location", required=True, values=WAREHOUSE)])
DOCK = ActionSpec("GoToDock")


def test_surface_forms_and_close_words_count_as_named():
    assert says("Drive on to the packing station.", "packing")
    assert says("Put it in the red bin", "bin_red")            # the words of bin_red, in the other order
    assert says("stop at shelf A first", "shelf_a")
    assert says("Park it in room 101.", "room_101")
    assert not says("Put it in the bin, red side up", "shelf_a")
    assert not says("a shelf somewhere", "shelf_a")            # the letter is a word of its own
    assert not says("Go to the hallway", "hall_west")


def test_named_values_are_the_offered_ones_the_text_says():
    text = "Drive to shelf A, on to the packing station, then back to the dock."
    assert named_values(text, [MOVE, DOCK]) == ["dock", "shelf_a", "packing"]
    assert offered_values([DOCK]) == [] and named_values(text, [DOCK]) == []


def test_a_tree_uses_values_through_ports_loop_queues_and_node_names():
    tree = ('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Sequence>'
            '<LoopString queue="shelf_a;shelf_b" value="{stop}"><MoveTo location="{stop}"/></LoopString>'
            '<GoToDock/></Sequence></BehaviorTree></root>')
    assert used_values(tree, ["shelf_a", "shelf_b", "packing", "dock"]) == {"shelf_a", "shelf_b", "dock"}


def test_the_fullest_tree_wins_and_the_first_wins_ties():
    named = ["shelf_a", "packing"]
    short = '<MoveTo location="shelf_a"/>'
    full = '<Sequence><MoveTo location="shelf_a"/><MoveTo location="packing"/></Sequence>'
    assert best_by_coverage([short, full], named) == 1
    assert best_by_coverage([full, full], named) == 0 and best_by_coverage([short, short], named) == 0
    assert best_by_coverage([], named) == 0


@given(st.lists(st.sampled_from(WAREHOUSE), max_size=6), st.lists(st.sampled_from(WAREHOUSE), max_size=6))
def test_coverage_counts_each_named_value_once(used, named):
    tree = "<Sequence>" + "".join(f'<MoveTo location="{v}"/>' for v in used) + "</Sequence>"
    assert coverage(tree, named) == len(set(used) & set(named)) <= len(set(named))


def test_the_reference_trees_use_the_values_their_descriptions_name():
    """Over the benchmark's reference trees: a correct tree rarely leaves a named value out, which is
    what makes coverage worth ranking by (3 exceptions: a sorting loop's cubes, a tower's spot, a
    room the robot leaves through its door)."""
    from pathlib import Path

    tasks = sorted(p.stem for p in Path("specs/tasks").glob("*.yaml"))
    short = []
    for task_id in tasks:
        task = load_task(task_id)
        request = request_for_task(task)
        named = named_values(request.description, request.actions)
        used = used_values(task.reference_path().read_text(), named)
        if len(used) < len(named):
            short.append((task_id, sorted(set(named) - used)))
    assert len(tasks) == 52 and len(short) <= 3, short


def test_grounded_ports_offer_only_the_named_values():
    door = load_world("warehouse").bindings()["door"]
    opener = ActionSpec("OpenDoor", ports=[PortSpec("door", type="door", required=True, values=door)])
    actions = [MOVE, DOCK, opener]
    grounded = grounded_actions("Stop at shelf A, then at shelf B, and park back on the dock.", actions)
    assert grounded[0].port("location").values == ["dock", "shelf_a", "shelf_b"]
    assert grounded[2].port("door").values == door  # no door named: every door stays
    assert MOVE.port("location").values == WAREHOUSE  # the request's own actions are untouched


def test_grounding_keeps_every_value_a_reference_tree_needs_on_most_tasks():
    """Over the benchmark: the reference tree's values are all named, and so survive grounding, on
    46 of the 52 tasks (the rest need a door's waypoint or a place said only as 'its west end')."""
    from pathlib import Path

    tasks = sorted(p.stem for p in Path("specs/tasks").glob("*.yaml"))
    lost = []
    for task_id in tasks:
        task = load_task(task_id)
        request = request_for_task(task)
        kept = set()
        for action in grounded_actions(request.description, request.actions):
            for port in action.ports:
                kept.update(port.values)
        needed = used_values(task.reference_path().read_text(), offered_values(request.actions))
        if needed - kept:
            lost.append(task_id)
    assert len(lost) <= 6, lost


def test_a_start_position_is_not_named():
    assert not says("From the staging area, drive to the loading bay", "staging")
    assert not says("Take the robot off the dock and over to the packing station", "dock")
    assert says("Take the robot off the dock and over to the packing station", "packing")
    assert says("Drive from shelf A to the dock, then back to shelf A", "shelf_a")   # also a destination
    # "from" reaches to the end of its clause only (nav-easy-09 lost shelf C to it)
    assert says("Starting from packing, inspect shelf C and then shelf D", "shelf_c")
    assert not says("Starting from packing, inspect shelf C and then shelf D", "packing")


def test_rerank_skips_sampling_when_the_greedy_tree_is_complete_and_drops_cut_off_samples():
    """The generator's choice, with the decoder replaced by canned samples (the model-backed
    run is in tests/test_model_generate.py)."""
    from toolkit.generators.btgenbot2 import BtgenBot2Generator
    from toolkit.model.decode import DecodeStats, Sample

    request = request_for_task(load_task("nav-medium-02"))   # names the dock and the packing station
    short = Sample('<MoveTo location="shelf_a"/>', tokens=5, seconds=1.0)
    full = Sample('<GoToDock/><MoveTo location="packing"/>', tokens=9, seconds=2.0)
    cut = Sample('<GoToDock/><MoveTo location="packing"/><MoveTo', tokens=12, seconds=2.0, finished=False)
    drawn = []

    def decode(count, temperature):
        drawn.append((count, temperature))
        return DecodeStats(seconds=3.0, samples=[cut, full, short][:count])

    generator = BtgenBot2Generator(rerank=4)
    stats, info = generator._rerank(DecodeStats(seconds=1.0, samples=[short]), decode, request)
    assert drawn == [(3, 0.7)] and info["scores"] == [0, 2, 0] and info["chosen"] == 1
    assert stats.samples[0].text == full.text and stats.seconds == stats.samples[0].seconds == 4.0
    drawn.clear()
    stats, info = generator._rerank(DecodeStats(seconds=1.0, samples=[full]), decode, request)
    assert drawn == [] and info == {"named": ["dock", "packing"], "scores": [2], "chosen": 0}
    stats, info = generator._rerank(DecodeStats(seconds=1.0, samples=[short]),
                                    lambda c, t: DecodeStats(seconds=1.0, samples=[short, short]), request)
    assert info["chosen"] == 0 and stats.samples[0].text == short.text   # ties go to the greedy tree
