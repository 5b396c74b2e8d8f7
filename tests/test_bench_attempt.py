"""One attempt of the suite, in process: what counts as valid, and the error-recovery loop."""

from __future__ import annotations

from toolkit.bench.attempt import run_attempt
from toolkit.generators import Candidate, GenerationResult, Generator
from toolkit.sim.task import load_task, tasks_dir

GOOD = ('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Sequence><Pick object="red_small"/>'
        '<Place object="red_small" target="bin_red"/></Sequence></BehaviorTree></root>')
# reads {cube}, which no node writes and a scenario's blackboard does not hold
UNWRITTEN = GOOD.replace('<Pick object="red_small"/>', '<Pick object="{cube}"/>')


class Scripted(Generator):
    """Answers UNWRITTEN first and GOOD once the validator's feedback names the unwritten key."""

    name = "scripted"

    def __init__(self):
        self.feedback = []

    def generate(self, request):
        self.feedback.append(request.feedback)
        fixed = request.feedback is not None and any(e.startswith("G207") for e in request.feedback["errors"])
        return GenerationResult([Candidate.from_text(GOOD if fixed else UNWRITTEN, 0.0)], 0.0)


def test_a_read_nothing_provides_is_invalid_and_error_recovery_regenerates():
    task = load_task(tasks_dir() / "manip-easy-01.yaml")
    plain = run_attempt(Scripted(), task, error_recovery=False)
    assert plain.outcome == "invalid" and not plain.valid and plain.xml_valid and plain.coherent
    assert [d["code"] for d in plain.diagnostics] == ["G207"]
    generator = Scripted()
    recovered = run_attempt(generator, task, error_recovery=True)
    assert recovered.success and recovered.recovery_attempts == 1
    assert generator.feedback[0] is None and "{cube}" in generator.feedback[1]["errors"][0]


class Named(Generator):
    """Answers GOOD and says which model wrote it (as btgenbot2 does)."""

    name = "named"

    def generate(self, request):
        return GenerationResult([Candidate.from_text(GOOD, 0.0)], 0.0, model={"adapter": "adapters/one-shot"})


def test_the_attempt_keeps_what_the_generator_says_answered():
    task = load_task(tasks_dir() / "manip-easy-01.yaml")
    record = run_attempt(Named(), task, error_recovery=False)
    assert record.success and record.model == {"adapter": "adapters/one-shot"}
    assert record.to_json()["model"] == {"adapter": "adapters/one-shot"}
    assert run_attempt(Scripted(), task, error_recovery=False).model is None


class Fixed(Generator):
    """Answers one given tree."""

    name = "fixed"

    def __init__(self, xml: str):
        self.xml = xml

    def generate(self, request):
        return GenerationResult([Candidate.from_text(self.xml, 0.0)], 0.0)


def test_the_attempt_records_a_number_the_task_does_not_state_as_a_warning():
    """nav-medium-02 says "below half": a guard at 0.5555 is valid but recorded (V122), and the
    reference tree's 0.5 is not."""
    task = load_task(tasks_dir() / "nav-medium-02.yaml")
    reference = task.reference_path().read_text()
    assert 'min_battery="0.5"' in reference
    record = run_attempt(Fixed(reference.replace('min_battery="0.5"', 'min_battery="0.5555"')), task,
                         error_recovery=False)
    assert record.valid and [w["code"] for w in record.warnings] == ["V122"]
    assert "0.5 (fraction)" in record.warnings[0]["message"] and record.to_json()["warnings"]
    assert run_attempt(Fixed(reference), task, error_recovery=False).warnings == []
