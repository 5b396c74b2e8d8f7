"""The committed dataset (datasets/btgen-synth): complete, valid, split by family, free of the benchmark.

Every record is re-validated against its own action list with a palette
rebuilt from the record alone (the shipped palette bound to its world, or the
palette inferred from its tree), every template description is re-checked for
the behaviours of its tree, and the files load with Hugging Face ``datasets``.
``BTGEN_SYNTH_REBUILD=1`` also rebuilds the dataset from its seed (about a
minute) and compares the bytes.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from toolkit.generators.corpus import load_corpus
from toolkit.generators.prompt import INSTRUCTION, parse_alpaca_input
from toolkit.synth.leakage import BenchmarkIndex
from toolkit.synth.mentions import missing_behaviours
from toolkit.synth.pipeline import FIELDS, check_records, record_palette, read_records
from toolkit.tree.parse import parse_document

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "datasets" / "btgen-synth"
FILES = ("train.jsonl", "test.jsonl", "README.md")


@pytest.fixture(scope="module")
def split():
    return read_records(DATA / "train.jsonl"), read_records(DATA / "test.jsonl")


def test_files_are_there_and_small_enough():
    sizes = {name: (DATA / name).stat().st_size for name in FILES}
    assert all(size < 25 * 2 ** 20 for size in sizes.values()), sizes
    assert sum(sizes.values()) < 24 * 2 ** 20, sizes


def test_records_have_the_same_keys_and_our_instruction(split):
    train, test = split
    records = train + test
    assert len(records) >= 5000
    for record in records:
        assert list(record) == list(FIELDS)
        assert record["instruction"] == INSTRUCTION
        assert isinstance(record["nodes"], int) and isinstance(record["depth"], int)
        assert record["input"].split("\n\n", 1)[1].startswith("Actions: [")
    assert len({r["id"] for r in records}) == len(records)


def test_every_record_is_valid_against_its_own_action_list(split):
    """Valid, every number on a port with a unit is one the record's description states (V122),
    and every Stack one of the stackings it states (V123)."""
    train, test = split
    assert check_records(train + test) == []


def test_a_record_whose_tree_invents_a_number_is_a_problem(split):
    train, _ = split
    record = next(r for r in train
                  if 'min_battery="' in r["output"] and "%" in r["input"] and r["palette"] == "mobile_base")
    wrong = dict(record, output=re.sub(r'min_battery="[^"]*"', 'min_battery="0.987"', record["output"]))
    [problem] = check_records([wrong])
    assert problem.startswith(record["id"]) and "V122" in problem


def test_a_record_whose_tree_stacks_upside_down_is_a_problem(split):
    train, _ = split
    record = next(r for r in train if re.search(r'<Stack object="[a-z]+_[a-z]+" on="[a-z]+_[a-z]+"', r["output"]))
    wrong = dict(record, output=re.sub(r'<Stack object="([a-z_]+)" on="([a-z_]+)"', r'<Stack object="\2" on="\1"',
                                       record["output"]))
    [problem] = check_records([wrong])
    assert problem.startswith(record["id"]) and "V123" in problem


def test_template_descriptions_mention_every_behaviour(split):
    train, test = split
    for record in train + test:
        if record["source"] in ("btgenbot-v1", "motif"):
            continue  # a kept summary and a motif's whole-task phrasing leave implied steps implied
        description, _ = parse_alpaca_input(record["input"])
        lexicon_palette = None if record["palette"] == "inferred" else record["palette"]
        missing = missing_behaviours(parse_document(record["output"]), description, record_palette(record),
                                     lexicon_palette)
        assert missing == [], (record["id"], missing)


def test_split_is_95_5_and_grouped_by_family(split):
    train, test = split
    assert {r["family"] for r in train}.isdisjoint({r["family"] for r in test})
    share = len(test) / (len(train) + len(test))
    assert 0.045 <= share <= 0.055, share


def test_no_benchmark_task_leaks_in(split):
    train, test = split
    assert BenchmarkIndex.from_tasks().check_records(train + test) == []


def test_card_states_the_count_and_the_command(split):
    train, test = split
    card = (DATA / "README.md").read_text(encoding="utf-8")
    assert f"{len(train) + len(test)} records" in card
    command = re.search(r"```sh\n(btgen synth .*)\n```", card).group(1)
    assert "--seed" in command and "--out datasets/btgen-synth" in command


def test_the_retrieval_corpus_reader_loads_it():
    examples = load_corpus(DATA / "test.jsonl")
    assert len(examples) == len(read_records(DATA / "test.jsonl"))
    assert all(e.description and e.output.startswith("<root") for e in examples)


def test_hugging_face_datasets_loads_it(tmp_path, monkeypatch):
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")
    monkeypatch.setenv("HF_HOME", str(tmp_path / "hf"))
    import datasets   # pinned in the test extras: a missing package is a failure, not a skip
    loaded = datasets.load_dataset("json", data_files={"train": str(DATA / "train.jsonl"),
                                                       "test": str(DATA / "test.jsonl")},
                                   cache_dir=str(tmp_path / "cache"))
    assert loaded["train"].num_rows == len(read_records(DATA / "train.jsonl"))
    assert loaded["test"].column_names == list(FIELDS)


@pytest.mark.skipif(os.environ.get("BTGEN_SYNTH_REBUILD") == "0", reason="BTGEN_SYNTH_REBUILD=0 skips the rebuild")
def test_rebuild_gives_the_same_bytes(tmp_path):
    """The committed dataset is exactly what the card's command rebuilds (about 20 s)."""
    card = (DATA / "README.md").read_text(encoding="utf-8")
    command = re.search(r"```sh\n(btgen synth .*)\n```", card).group(1).split()
    out = tmp_path / "datasets" / "btgen-synth"
    out.parent.mkdir(parents=True)
    args = [a if a != "datasets/btgen-synth" else str(out) for a in command[2:]]
    subprocess.run([sys.executable, "-m", "toolkit", "synth", *args, "--quiet"], cwd=REPO, check=True, timeout=600)
    for name in ("train.jsonl", "test.jsonl"):
        assert (out / name).read_bytes() == (DATA / name).read_bytes(), name
