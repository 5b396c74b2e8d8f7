"""Named values of a description and their use in a tree (the ``rerank`` option's score)."""

from __future__ import annotations

from hypothesis import given, strategies as st

from toolkit.generators import request_for_task
from toolkit.generators.base import ActionSpec, PortSpec
from toolkit.generators.coverage import coverage, grounded_actions, named_in_order, named_values, offered_values, \
    order_agreement, says, used_in_order, used_values
from toolkit.sim.task import load_task
from toolkit.sim.world import load_world

WAREHOUSE = load_world("warehouse").bindings()["location"]
MOVE = ActionSpec("MoveTo", ports=[PortSpec("location", type="location", required=True, values=WAREHOUSE)])
DOCK = ActionSpec("GoToDock")
OFFICE_MOVE = ActionSpec("MoveTo", ports=[PortSpec("location", type="location", required=True,
                                                   values=load_world("office").bindings()["location"])])


def test_surface_forms_and_close_words_count_as_named():
    assert says("Drive on to the packing station.", "packing")
    assert says("Put it in the red bin", "bin_red")            # the words of bin_red, in the other order
    assert says("stop at shelf A first", "shelf_a")
    assert says("Park it in room 101.", "room_101")
    assert not says("Put it in the bin, red side up", "shelf_a")
    assert not says("a shelf somewhere", "shelf_a")            # the letter is a word of its own
    assert not says("Go to the hallway", "hall_west")
    # the head of "the west end of the hall", once the hallway is named
    patrol = "Patrol the hallway once: go out to its west end, walk to the east end, and come back to the west end."
    assert says(patrol, "hall_west") and says(patrol, "hall_east_end") and not says(patrol, "hall_middle")
    assert not says("Go out to its west end.", "hall_west")
    assert not says("If the east end of the hallway is blocked, go round.", "hall_east_end")


def test_named_values_are_the_offered_ones_the_text_says():
    text = "Drive to shelf A, on to the packing station, then back to the dock."
    assert named_values(text, [MOVE, DOCK]) == ["dock", "shelf_a", "packing"]
    assert offered_values([DOCK]) == [] and named_values(text, [DOCK]) == []


def test_a_tree_uses_values_through_ports_loop_queues_and_node_names():
    tree = ('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Sequence>'
            '<LoopString queue="shelf_a;shelf_b" value="{stop}"><MoveTo location="{stop}"/></LoopString>'
            '<GoToDock/></Sequence></BehaviorTree></root>')
    assert used_values(tree, ["shelf_a", "shelf_b", "packing", "dock"]) == {"shelf_a", "shelf_b", "dock"}


def test_order_agreement_counts_the_named_values_used_in_the_order_named():
    text = "Morning round from the dock: say hello at reception, then look in on the open-plan area, " \
           "and go back to the dock."
    named = named_values(text, [OFFICE_MOVE, DOCK])
    assert named_in_order(text, named) == ["reception", "open_plan", "dock"]   # the start is not a mention
    docks_last = '<Sequence><MoveTo location="reception"/><MoveTo location="open_plan"/><GoToDock/></Sequence>'
    docks_first = '<Sequence><GoToDock/><MoveTo location="reception"/><MoveTo location="open_plan"/></Sequence>'
    assert used_in_order(docks_first, named) == ["dock", "reception", "open_plan"]
    assert order_agreement(docks_last, text, named) == 3
    assert order_agreement(docks_first, text, named) == 2
    assert order_agreement("<Sequence/>", text, named) == 0


@given(st.permutations(WAREHOUSE[:5]), st.lists(st.sampled_from(WAREHOUSE[:5]), max_size=8))
def test_order_agreement_is_bounded_by_what_is_said_and_used(order, used):
    text = "Go to " + ", then ".join(f"the {v.replace('_', ' ')}" for v in order) + "."
    tree = "<Sequence>" + "".join(f'<MoveTo location="{v}"/>' for v in used) + "</Sequence>"
    named = list(order)
    score = order_agreement(tree, text, named)
    assert score <= min(len(named_in_order(text, named)), len(set(used)))
    in_order = "<Sequence>" + "".join(f'<MoveTo location="{v}"/>' for v in named_in_order(text, named)) + "</Sequence>"
    assert order_agreement(in_order, text, named) == len(named_in_order(text, named))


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
    51 of the 52 tasks: the places beside a named door are kept with it, and ``manip-hard-05``'s
    "park cubes on any free spot" names no spot."""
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
    assert lost == ["manip-hard-05"], lost


def test_a_named_door_keeps_the_places_beside_it():
    door = load_world("warehouse").bindings()["door"]
    opener = ActionSpec("OpenDoor", ports=[PortSpec("door", type="door", required=True, values=door)])
    grounded = grounded_actions("Drive to the packing station through door A.", [MOVE, opener])
    assert grounded[0].port("location").values == ["door_a_west", "door_a_east", "packing"]   # in the world's order
    assert grounded[1].port("door").values == ["door_a"]
    # without a door port nothing says which names are doors: no waypoint is added
    assert grounded_actions("Drive to the packing station through door A.", [MOVE])[0].port("location").values \
        == ["packing"]


def test_a_start_position_is_not_named():
    assert not says("From the staging area, drive to the loading bay", "staging")
    assert not says("Take the robot off the dock and over to the packing station", "dock")
    assert says("Take the robot off the dock and over to the packing station", "packing")
    assert says("Drive from shelf A to the dock, then back to shelf A", "shelf_a")   # also a destination
    # "from" reaches to the end of its clause only (nav-easy-09 lost shelf C to it)
    assert says("Starting from packing, inspect shelf C and then shelf D", "shelf_c")
    assert not says("Starting from packing, inspect shelf C and then shelf D", "packing")


def test_rerank_ranks_by_named_values_then_order_then_likelihood_and_drops_cut_off_samples():
    """The generator's choice, with canned samples and likelihoods in place of the model (the
    model-backed run is in tests/test_model_generate.py)."""
    from toolkit.generators.btgenbot2 import BtgenBot2Generator
    from toolkit.model.decode import DecodeStats, Sample

    request = request_for_task(load_task("nav-medium-02"))   # names the packing station, then the dock
    short = Sample('<MoveTo location="shelf_a"/>', tokens=1, seconds=1.0, token_ids=[1])
    full = Sample('<GoToDock/><MoveTo location="packing"/>', tokens=2, seconds=2.0, token_ids=[2, 2])
    as_said = Sample('<MoveTo location="packing"/><GoToDock/>', tokens=3, seconds=2.0, token_ids=[3, 3, 3])
    cut = Sample('<GoToDock/><MoveTo location="packing"/><MoveTo', tokens=4, seconds=2.0, finished=False,
                 token_ids=[4, 4, 4, 4])

    class Scorer:
        """Stands in for the decoder: the likelihood of a continuation is minus its length."""
        def __init__(self):
            self.scored = []

        def log_likelihood(self, prompt_ids, continuations):
            self.scored.append([len(c) for c in continuations])
            return [-float(len(c)) for c in continuations]

    drawn = []

    def decode(count, temperature):
        drawn.append((count, temperature))
        return DecodeStats(seconds=3.0, samples=[cut, as_said, full, short][:count])

    generator = BtgenBot2Generator(rerank=5)
    scorer = Scorer()
    stats, info = generator._rerank(DecodeStats(seconds=1.0, samples=[short]), decode, request, scorer, [0])
    assert drawn == [(4, 0.7)] and scorer.scored == [[1, 3, 2, 1]]           # the cut-off sample is not scored
    assert [(c["named"], c["order"]) for c in info["candidates"]] == [(0, 0), (2, 2), (2, 1), (0, 0)]
    assert info["chosen"] == 1 and stats.samples[0].text == as_said.text   # both named, in the order named
    assert stats.seconds == stats.samples[0].seconds and stats.seconds >= 4.0
    # the likelihood decides between trees that agree as well, and the greedy tree wins exact ties
    stats, info = generator._rerank(DecodeStats(seconds=1.0, samples=[full]),
                                    lambda c, t: DecodeStats(seconds=1.0, samples=[full, short]), request, scorer, [0])
    assert info["chosen"] == 0
    longer = Sample(full.text, tokens=5, seconds=1.0, token_ids=[5] * 5)
    stats, info = generator._rerank(DecodeStats(seconds=1.0, samples=[longer]),
                                    lambda c, t: DecodeStats(seconds=1.0, samples=[full]), request, scorer, [0])
    assert info["chosen"] == 1 and info["candidates"][1]["likelihood"] > info["candidates"][0]["likelihood"]
