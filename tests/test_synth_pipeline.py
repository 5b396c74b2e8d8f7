"""The dataset build end to end on a small scale: determinism, grouped split, leakage, paraphrase.

Small builds read only the first records of each corpus (``--max-seeds``) so
that the tests stay quick; the code path is the one the full build takes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from toolkit.errors import BtgenError
from toolkit.generators.prompt import alpaca_input
from toolkit.sim.task import load_task, tasks_dir
from toolkit.synth import pipeline
from toolkit.synth.leakage import BenchmarkIndex, canonical_tree
from toolkit.synth.pipeline import FIELDS, Config, build, check_records, split

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO.parent / "shared" / "corpus"
SMALL = ["--count", "160", "--max-seeds", "25", "--corpus", str(CORPUS), "--quiet"]


def _synth(folder: Path, seed: int, hash_seed: str) -> subprocess.CompletedProcess:
    """``btgen synth --out data`` run inside ``folder`` (so the command in the card is the same)."""
    folder.mkdir()
    env = {**os.environ, "PYTHONHASHSEED": hash_seed, "PYTHONPATH": str(REPO)}
    return subprocess.run([sys.executable, "-m", "toolkit", "synth", "--out", "data", "--seed", str(seed), *SMALL],
                          cwd=folder, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def small_builds(tmp_path_factory):
    if not CORPUS.is_dir():
        pytest.fail(f"corpus missing: {CORPUS}")
    root = tmp_path_factory.mktemp("synth")
    runs = {}
    for name, seed, hash_seed in (("a", 3, "1"), ("b", 3, "987"), ("c", 4, "1")):
        result = _synth(root / name, seed, hash_seed)
        assert result.returncode == 0, result.stderr
        runs[name] = root / name / "data"
    return runs


def _records(folder: Path) -> tuple[list[dict], list[dict]]:
    read = lambda p: [json.loads(line) for line in p.read_text(encoding="utf-8").splitlines()]
    return read(folder / "train.jsonl"), read(folder / "test.jsonl")


def test_same_seed_gives_identical_bytes_whatever_the_hash_seed(small_builds):
    for name in ("train.jsonl", "test.jsonl", "README.md"):
        assert (small_builds["a"] / name).read_bytes() == (small_builds["b"] / name).read_bytes(), name
    assert (small_builds["a"] / "train.jsonl").read_bytes() != (small_builds["c"] / "train.jsonl").read_bytes()


def test_small_build_records_are_complete_valid_and_split_by_family(small_builds):
    train, test = _records(small_builds["a"])
    records = train + test
    assert len(records) == 160
    assert all(list(r) == list(FIELDS) for r in records)
    assert check_records(records) == []
    assert {r["family"] for r in train}.isdisjoint({r["family"] for r in test})
    assert test and len(test) < 0.15 * len(records)
    assert {r["source"] for r in records} == {"btgenbot-v1", "tse", "grammar-inferred", "grammar"}
    assert any(r["distractors"] for r in records)
    card = (small_builds["a"] / "README.md").read_text(encoding="utf-8")
    assert "btgen synth --out" in card and "--seed 3" in card and "160 records" in card


def test_grouped_split_never_puts_a_family_on_both_sides():
    import random

    rng = random.Random(0)
    records = [{"family": f"f{f}", "id": f"{f}-{k}"} for f in range(300) for k in range(rng.randint(1, 6))]
    train, test = split(records, seed=5)
    assert {r["family"] for r in train}.isdisjoint({r["family"] for r in test})
    assert 0.045 * len(records) <= len(test) <= 0.06 * len(records)
    assert split(records, seed=5) == (train, test)


@pytest.fixture(scope="module")
def index():
    return BenchmarkIndex.from_tasks()


def test_leakage_check_catches_a_planted_description_and_tree(index):
    task = load_task(tasks_dir() / "nav-medium-03.yaml")
    reference = task.reference_path().read_text(encoding="utf-8")
    # the same tree, renamed and reformatted, is still the benchmark's tree
    renamed = reference.replace("ParcelWithFallbackRoom", "Delivery").replace("\n", " ")
    records = [
        {"id": "clean", "input": alpaca_input("Drive to shelf A and then wait there for two seconds.", []),
         "output": '<root BTCPP_format="4"><BehaviorTree ID="MainTree"><MoveTo location="shelf_a"/></BehaviorTree></root>'},
        {"id": "described", "input": alpaca_input("Please: " + task.description, []), "output": "<root/>"},
        {"id": "tree", "input": alpaca_input("Some other words entirely.", []), "output": renamed},
    ]
    findings = index.check_records(records)
    assert {(f.record, f.kind, f.task) for f in findings} == {("described", "description", "nav-medium-03"),
                                                               ("tree", "tree", "nav-medium-03")}
    assert canonical_tree(renamed) == canonical_tree(reference)


def test_a_leak_fails_the_build(monkeypatch):
    task = load_task(tasks_dir() / "manip-hard-01.yaml")
    reference = task.reference_path().read_text(encoding="utf-8")
    original = pipeline.Builder.grammar

    def leaky(self, count):
        original(self, count)
        self.records.append({**self.records[-1], "id": "planted", "input": alpaca_input(task.description, []),
                             "output": reference})

    monkeypatch.setattr(pipeline.Builder, "grammar", leaky)
    with pytest.raises(BtgenError) as caught:
        build(Config(seed=0, count=20, corpus=CORPUS, max_seeds=3))
    assert caught.value.diagnostics[0].code == "D002"
    assert "manip-hard-01" in caught.value.diagnostics[0].message


def test_missing_corpus_is_a_d001_error(tmp_path):
    env = {**os.environ}
    result = subprocess.run([sys.executable, "-m", "toolkit", "synth", "--out", str(tmp_path / "o"),
                             "--corpus", str(tmp_path / "nowhere"), "--count", "5", "--quiet"],
                            cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert "D001" in result.stderr and "Traceback" not in result.stderr


REWRITER = r'''
import json, sys
request = json.load(sys.stdin)
text = request["prompt"].split("Task: ", 1)[1].split("\n\nRewritten task:")[0]
print(json.dumps({"candidates": [{"text": "In short: " + text}]}))
'''


def test_paraphrase_pass_through_a_command_generator(tmp_path):
    script = tmp_path / "rewrite.py"
    script.write_text(REWRITER, encoding="utf-8")
    result = build(Config(seed=1, count=40, corpus=CORPUS, max_seeds=2, paraphrase=f"command:{sys.executable} {script}",
                          paraphrase_share=1.0))
    paraphrased = [r for r in result.records if r["paraphrased"]]
    assert paraphrased and all(r["input"].startswith("In short: ") for r in paraphrased)
    assert not any(r["paraphrased"] for r in result.records if r["source"] == "btgenbot-v1")


def test_canonical_tree_ignores_names_ids_and_layout():
    """A renamed, re-indented, annotated copy of any drawn tree is still caught as the same tree."""
    import random

    from hypothesis import given, settings, strategies as st

    from toolkit.sim.world import load_world
    from toolkit.synth.grammar import NavSampler
    from toolkit.tree.serialize import serialize

    values = load_world("office").bindings()

    @settings(max_examples=40, deadline=None)
    @given(st.integers(0, 10 ** 6), st.sampled_from(["Deliver", "Main", "X1"]))
    def check(seed, new_id):
        doc = NavSampler(random.Random(seed), values).document()
        xml = serialize(doc)
        disguised = xml.replace('ID="MainTree"', f'ID="{new_id}"').replace(
            'main_tree_to_execute="MainTree"', f'main_tree_to_execute="{new_id}"')
        disguised = disguised.replace("<Sequence>", '<Sequence name="step">').replace("\n", "\n  ")
        assert canonical_tree(disguised) == canonical_tree(xml)

    check()
