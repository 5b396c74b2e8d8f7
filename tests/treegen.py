"""Hypothesis strategies for random trees over BT.CPP's built-in nodes with scripted leaves.

Shared by the executor's differential test against BT.CPP and by its
benchmarks. Leaves are named ``n0``, ``n1``...; each gets an outcome script.
Thresholds and counts range over invalid values too (BT.CPP throws on them,
and so must we, at the same tick).
"""

from __future__ import annotations

from hypothesis import strategies as st

LETTERS = "SFRK"
CONTROLS = ("Sequence", "Fallback", "ReactiveSequence", "ReactiveFallback", "SequenceWithMemory",
            "AsyncSequence", "AsyncFallback", "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse",
            "Switch2", "Switch3")
DECORATORS = ("Inverter", "ForceSuccess", "ForceFailure", "KeepRunningUntilFailure", "Repeat",
              "RetryUntilSuccessful", "RunOnce", "Precondition")
SCRIPT_LEAVES = (
    '<Script code="cnt += 1"/>',
    '<ScriptCondition code="cnt &lt; 3"/>',
    '<ScriptCondition code="flag"/>',
    '<Script code="flag := !flag"/>',
    '<SetBlackboard value="1" output_key="word"/>',
    '<ScriptCondition code="word == 1"/>',
    '<ScriptCondition code="missing_key &gt; 1"/>',
    '<Script code="msg := \'ab\' .. cnt"/>',
)
CONDITION_SCRIPTS = ("true", "false", "flag", "cnt &gt; 1", "cnt == 2 || !flag")


class TreeGen:
    def __init__(self, draw, scripts: bool, max_depth: int):
        self.draw = draw
        self.scripts = scripts
        self.max_depth = max_depth
        self.outcomes: dict[str, str] = {}

    def leaf(self) -> str:
        draw = self.draw
        if self.scripts and draw(st.integers(0, 9)) == 0:
            return draw(st.sampled_from(SCRIPT_LEAVES))
        if draw(st.integers(0, 11)) == 0:
            return draw(st.sampled_from(("<AlwaysSuccess/>", "<AlwaysFailure/>")))
        name = f"n{len(self.outcomes)}"
        self.outcomes[name] = draw(st.text(LETTERS, min_size=1, max_size=4))
        extra = ""
        if self.scripts and draw(st.integers(0, 7)) == 0:
            attribute = draw(st.sampled_from(("_skipIf", "_successIf", "_failureIf", "_while")))
            extra += f' {attribute}="{draw(st.sampled_from(CONDITION_SCRIPTS))}"'
        if self.scripts and draw(st.integers(0, 7)) == 0:
            attribute = draw(st.sampled_from(("_onSuccess", "_onFailure", "_post", "_onHalted")))
            extra += f' {attribute}="cnt += 1"'
        return f'<Stub name="{name}"{extra}/>'

    def node(self, depth: int) -> str:
        draw = self.draw
        if depth >= self.max_depth or draw(st.integers(0, 2)) == 0:
            return self.leaf()
        if draw(st.booleans()):
            return self.decorator(depth)
        return self.control(depth)

    def children(self, depth: int, low: int, high: int) -> str:
        count = self.draw(st.integers(low, high))
        return "".join(self.node(depth + 1) for _ in range(count))

    def control(self, depth: int) -> str:
        draw = self.draw
        kind = draw(st.sampled_from(CONTROLS))
        attributes = ""
        low, high = 1, 4
        if kind == "Parallel":
            attributes = (f' success_count="{draw(st.integers(-3, 3))}"'
                          f' failure_count="{draw(st.integers(-3, 3))}"')
        elif kind == "ParallelAll":
            attributes = f' max_failures="{draw(st.integers(-2, 3))}"'
        elif kind in ("IfThenElse", "WhileDoElse"):
            low, high = 2, 3 if draw(st.integers(0, 9)) else 4
        elif kind.startswith("Switch"):
            cases = int(kind[-1])
            values = ["1", "2", "x", "1.0"]
            attributes = f' variable="{draw(st.sampled_from(values))}"' + "".join(
                f' case_{i + 1}="{draw(st.sampled_from(values))}"' for i in range(cases))
            low = high = cases + 1
        return f"<{kind}{attributes}>{self.children(depth, low, high)}</{kind}>"

    def decorator(self, depth: int) -> str:
        draw = self.draw
        kind = draw(st.sampled_from(DECORATORS))
        attributes = ""
        if kind == "Repeat":
            attributes = f' num_cycles="{draw(st.integers(-1, 3))}"'
        elif kind == "RetryUntilSuccessful":
            attributes = f' num_attempts="{draw(st.integers(-1, 3))}"'
        elif kind == "RunOnce":
            attributes = f' then_skip="{draw(st.sampled_from(("true", "false")))}"'
        elif kind == "Precondition":
            if not self.scripts:
                kind = "Inverter"
            else:
                attributes = (f' if="{draw(st.sampled_from(CONDITION_SCRIPTS))}"'
                              f' else="{draw(st.sampled_from(("SUCCESS", "FAILURE", "SKIPPED", "RUNNING")))}"')
        return f"<{kind}{attributes}>{self.node(depth + 1)}</{kind}>"


@st.composite
def scripted_trees(draw, scripts: bool = True, max_depth: int = 4):
    """(xml, outcomes) for a random tree; with ``scripts`` the blackboard and script nodes join in."""
    gen = TreeGen(draw, scripts, max_depth)
    body = gen.node(0)
    if scripts:
        body = f'<Sequence><Script code="cnt := 0; flag := true"/>{body}</Sequence>'
    xml = f'<root BTCPP_format="4"><BehaviorTree ID="Main">{body}</BehaviorTree></root>'
    return xml, gen.outcomes
