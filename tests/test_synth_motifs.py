"""The synthetic dataset's task-shaped motifs (toolkit/synth/motifs.py)."""

from __future__ import annotations

import random
import re

import pytest

from toolkit.synth import motifs
from toolkit.synth.leakage import BenchmarkIndex
from toolkit.synth.pipeline import Builder, Config, executes, shipped_palette
from toolkit.synth.words import value_forms
from toolkit.tree.parse import parse_document
from toolkit.verify.validator import ValidationOptions, validate_text

ALL = {**motifs.NAV_MOTIFS, **motifs.MANIP_MOTIFS, **{n: f for n, (_, f) in motifs.PLAIN_MOTIFS.items()}}
MANIP = set(motifs.MANIP_MOTIFS) | {n for n, (domain, _) in motifs.PLAIN_MOTIFS.items() if domain == "manip"}


def samples(name: str, count: int = 25):
    for i in range(count):
        rng = random.Random(f"test:{name}:{i}")
        if name in MANIP:
            tree, text = ALL[name](rng, None)
            yield "tabletop_manipulator", "tabletop", motifs.to_xml(tree), text
        else:
            world = ("warehouse", "office")[i % 2]
            tree, text = ALL[name](rng, motifs.NAV[world])
            yield "mobile_base", world, motifs.to_xml(tree), text


@pytest.mark.parametrize("name", sorted(ALL))
def test_every_motif_tree_validates_executes_and_its_description_names_its_values(name):
    for palette_name, world, xml, text in samples(name):
        palette, values = shipped_palette(palette_name, world)
        document = parse_document(xml)
        used = {node.tag for node, _ in document.walk() if not palette.get(node.tag).builtin}
        report = validate_text(xml, palette, options=ValidationOptions(actions=frozenset(used),
                                                                        blackboard_keys=frozenset()))
        assert report.valid, (name, xml, [d.message for d in report.errors])
        assert executes(document, palette), (name, xml)
        bound = {v for vs in values.values() for v in vs}
        for value in sorted({v for v in re.findall(r'="([^"{}]+)"', xml) if v in bound}):
            assert any(form.lower() in text.lower() for form in value_forms(value)), (name, value, text)


def test_each_motif_is_drawn():
    drawn = {motifs.draw(random.Random(i))[0] for i in range(400)}
    assert drawn == set(ALL)


def test_the_builder_adds_motif_records_that_stay_clear_of_the_benchmark():
    builder = Builder(Config(seed=3))
    builder.motifs(120)
    records = builder.records
    assert len(records) == 120 and {r["source"] for r in records} == {"motif"}
    assert BenchmarkIndex.from_tasks().check_records(records) == []
    assert len({r["input"] for r in records}) == 120  # no two records share a prompt
    assert all(r["palette"] in ("mobile_base", "tabletop_manipulator") for r in records)
