"""The dataset build: sources, checks, split, files.

:func:`build` draws candidates from four sources, in this order, and then a fifth when asked:

1. ``btgenbot-v1``: the mined trees of the BTGenBot-v1 records whose summary
   names their nodes, with that summary as the description;
2. ``tse``: mined trees (TSE corpus and BTGenBot-v1 outputs) of at most
   :data:`MAX_DESCRIBED` nodes, described by our templates;
3. ``grammar-inferred``: trees drawn by the grammar over each mined tree's
   inferred palette, with the attribute sets that tree used;
4. ``grammar``: trees drawn over ``mobile_base`` (warehouse and office worlds)
   and ``tabletop_manipulator`` (tabletop world), until ``count`` is reached;
5. ``motif`` (``Config.motifs``): task-shaped trees with plain-spoken descriptions
   (:mod:`toolkit.synth.motifs`), up to :data:`MOTIF_PER_SKELETON` per skeleton and
   without the mention check; split on their own, so the first four sources' records
   and split do not depend on them.

Every candidate must pass, or it is dropped: validation against its own
action list (:func:`toolkit.verify.validator.validate_text`, graph checks
on), execution (the executor builds it and ticks it to the end with leaves that
succeed; for our palettes every leaf must have a real skill), the mention check
(template descriptions only), the leakage filter, a cap on samples per
skeleton (:data:`PER_SKELETON`), and no duplicate (description, tree) pair.
Distractor actions are added to :data:`DISTRACTOR_SHARE` of the prompts.

The split is 95/5 by family (:func:`split`), and the leakage check runs once
more on what is written; a finding is a build failure (D002).

Randomness: sample ``i`` of source ``s`` uses ``random.Random(f"{seed}:{s}:{i}")``,
and no set or dict order depends on string hashing, so a seed gives the same
bytes on every run and machine.
"""

from __future__ import annotations

import hashlib
import json
import random
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Callable, Iterable

from ..errors import BtgenError, error
from ..generators.base import action_specs
from ..generators.prompt import INSTRUCTION, alpaca_input
from ..infer import infer_palette
from ..palette import Palette, find_palette
from ..tree.model import Document
from ..tree.parse import parse_document
from ..tree.serialize import serialize
from ..verify.validator import ValidationOptions, validate_text
from .describe import Undescribable, describe
from .grammar import InferredSampler, NavSampler, TabletopSampler, document_depth, document_size
from .leakage import BenchmarkIndex, Finding
from .mentions import missing_behaviours
from .seeds import Seed, btgenbot_seeds, tse_seeds

MAX_DESCRIBED = 16
PER_SKELETON = 12
#: a motif's skeleton is one everyday pattern; its records differ in values and phrasing
MOTIF_PER_SKELETON = 40
DISTRACTOR_SHARE = 0.3
TEST_SHARE = 0.05
#: trees drawn per mined palette by the inferred grammar
PER_INFERRED_PALETTE = 6
WORLDS = (("mobile_base", "warehouse", NavSampler), ("mobile_base", "office", NavSampler),
          ("tabletop_manipulator", "tabletop", TabletopSampler))
#: the share of grammar samples drawn over each (palette, world)
WORLD_SHARES = (0.3, 0.25, 0.45)
FIELDS = ("instruction", "input", "output", "id", "source", "family", "palette", "world", "nodes", "depth",
          "distractors", "paraphrased")


@dataclass
class Config:
    seed: int = 0
    count: int = 5200
    corpus: Path = Path("../shared/corpus")
    paraphrase: str | None = None
    paraphrase_share: float = 0.2
    #: read only the first N records of each corpus (quick trial builds and tests)
    max_seeds: int | None = None
    #: task-shaped trees with plain-spoken descriptions (toolkit/synth/motifs.py), added after the rest
    motifs: int = 0


@dataclass
class Build:
    train: list[dict] = field(default_factory=list)
    test: list[dict] = field(default_factory=list)
    rejected: dict[str, int] = field(default_factory=dict)
    corpus: dict[str, int] = field(default_factory=dict)
    findings: list[Finding] = field(default_factory=list)

    @property
    def records(self) -> list[dict]:
        return self.train + self.test


# ------------------------------------------------------------------------ palettes and skills
@lru_cache(maxsize=16)
def shipped_palette(name: str, world: str) -> tuple[Palette, dict]:
    """A shipped palette bound to a world, and the world's values (cached: treat both as read-only)."""
    from ..sim.world import load_world

    values = load_world(world).bindings()
    return find_palette(name).bind(values), values


def real_skills(palette_name: str) -> set[str]:
    """Leaf names the simulator implements for a shipped palette."""
    if palette_name == "mobile_base":
        from ..sim.nav.skills import SKILLS

        return set(SKILLS)
    from ..sim.manip.skills import build_registry

    return set(build_registry(None).names())


def leaf_skills(palette: Palette, skill) -> "SkillRegistry":
    """A registry giving every action and condition of ``palette`` the skill class ``skill``."""
    from ..execute.skills import SkillRegistry

    skills = SkillRegistry()
    for name, model in sorted(palette.nodes.items()):
        if not model.builtin and model.kind in ("action", "condition"):
            skills.register(name, skill)
    return skills


def executes(doc: Document, palette: Palette, max_ticks: int = 400) -> bool:
    """The executor builds the tree and ticks it to the end with leaves that succeed."""
    from ..execute.build import build_tree
    from ..execute.errors import ExecutionError
    from ..execute.skills import Skill
    from ..execute.status import SUCCESS

    class Succeed(Skill):
        def on_start(self, node):
            return SUCCESS

    skills = leaf_skills(palette, Succeed)
    try:
        return tick_to_end(build_tree(doc, palette, skills=skills), max_ticks)
    except ExecutionError:
        return False


def tick_to_end(tree, max_ticks: int = 400, step_ms: int = 100) -> bool:
    """Tick ``tree`` until its root stops RUNNING (True) or ``max_ticks`` run out (False), the
    clock advancing ``step_ms`` between ticks; the executor's errors propagate."""
    from ..execute.status import RUNNING

    for _ in range(max_ticks):
        if tree.tick_once() is not RUNNING:
            return True
        tree.advance(step_ms)
    return False


def custom_used(doc: Document, palette: Palette) -> list[str]:
    names = set()
    for node, _ in doc.walk():
        if node.is_subtree:
            continue
        model = palette.get(node.type_id or "")
        if model is not None and not model.builtin:
            names.add(node.type_id)
    return sorted(names)


def skeleton(doc: Document, values: dict) -> str:
    """The tree with world values and numbers abstracted: samples that differ only there share it."""
    known = {v: t for t, vs in sorted(values.items()) for v in vs}
    text = serialize(doc)

    def abstract(match: re.Match) -> str:
        value = match.group(2)
        if value in known:
            return f'{match.group(1)}="<{known[value]}>"'
        if re.fullmatch(r"-?\d+(\.\d+)?", value):
            return f'{match.group(1)}="#"'
        if ";" in value:
            return f'{match.group(1)}="<queue>"'
        return match.group(0)

    return re.sub(r'(\w+)="([^"]*)"', abstract, text)


def family_id(text: str) -> str:
    return "g-" + hashlib.sha1(text.encode()).hexdigest()[:12]


# ------------------------------------------------------------------------ the builder
class Builder:
    def __init__(self, config: Config, progress: Callable[[str], None] | None = None):
        self.config = config
        self.progress = progress or (lambda message: None)
        self.index = BenchmarkIndex.from_tasks()
        self.records: list[dict] = []
        self.seen: set[str] = set()
        self.skeletons: dict[str, int] = {}
        self.rejected: dict[str, int] = {}
        self.generator = None
        self.skills = {name: real_skills(name) for name in ("mobile_base", "tabletop_manipulator")}

    def reject(self, why: str) -> None:
        self.rejected[why] = self.rejected.get(why, 0) + 1

    # -- one candidate -----------------------------------------------------------------
    def add(self, rng: random.Random, source: str, doc: Document, palette: Palette, description: str | None,
            family: str, palette_name: str, world: str | None, values: dict, lexicon_palette: str | None,
            extra: list[str] = (), check_mentions: bool = True, extra_palette: Palette | None = None,
            per_skeleton: int = PER_SKELETON) -> bool:
        xml = serialize(doc)
        used = custom_used(doc, palette)
        if lexicon_palette is not None and not all(
                palette.get(n).kind not in ("action", "condition") or n in self.skills[lexicon_palette]
                for n in used):
            self.reject("no skill")
            return False
        if description is None:
            try:
                description = describe(doc, palette, rng, lexicon_palette, values)
            except Undescribable:
                self.reject("undescribable")
                return False
        if check_mentions and missing_behaviours(doc, description, palette, lexicon_palette):
            self.reject("mention check")
            return False
        paraphrased = False
        if self.generator is not None and check_mentions and rng.random() < self.config.paraphrase_share:
            from .paraphrase import paraphrase

            text = paraphrase(self.generator, description, rng.randrange(2 ** 31))
            if text and not missing_behaviours(doc, text, palette, lexicon_palette):
                description, paraphrased = text, True
        listed = list(used)
        distractors = 0
        pool = sorted(set(extra) - set(used))
        if pool and rng.random() < DISTRACTOR_SHARE:
            chosen = rng.sample(pool, min(len(pool), rng.choice((1, 1, 2, 3))))
            listed += chosen
            distractors = len(chosen)
        rng.shuffle(listed)
        report = validate_text(xml, palette, options=ValidationOptions(actions=frozenset(listed)))
        if not report.valid:
            self.reject("invalid")
            return False
        if not executes(doc, palette):
            self.reject("does not execute")
            return False
        if self.index.check("candidate", description, xml):
            self.reject("benchmark overlap")
            return False
        key = skeleton(doc, values)
        if self.skeletons.get(key, 0) >= per_skeleton:
            self.reject("skeleton cap")
            return False
        identity = description + "\n" + xml
        if identity in self.seen:
            self.reject("duplicate")
            return False
        self.seen.add(identity)
        self.skeletons[key] = self.skeletons.get(key, 0) + 1
        record = {
            "instruction": INSTRUCTION,
            "input": alpaca_input(description, [spec for name in listed for spec in action_specs(
                palette if name in used or extra_palette is None else extra_palette, [name])]),
            "output": xml,
            "id": f"{len(self.records):05d}",
            "source": source,
            "family": family or family_id(key),
            "palette": palette_name,
            "world": world,
            "nodes": document_size(doc),
            "depth": document_depth(doc),
            "distractors": distractors,
            "paraphrased": paraphrased,
        }
        self.records.append(record)
        if len(self.records) % 500 == 0:
            self.progress(f"{len(self.records)} samples")
        return True

    # -- sources -----------------------------------------------------------------------
    def corpus_sources(self) -> dict[str, int]:
        corpus = Path(self.config.corpus)
        summarised, btgenbot_read = btgenbot_seeds(corpus, self.config.max_seeds)
        mined, tse_read = tse_seeds(corpus, self.config.max_seeds)
        self.progress(f"corpus: {len(summarised)} of {btgenbot_read} BTGenBot-v1 records kept, "
                      f"{len(mined)} of {tse_read} TSE trees valid")
        seed = self.config.seed
        for i, s in enumerate(summarised):
            rng = random.Random(f"{seed}:btgenbot:{i}")
            palette = self.output_palette(s)
            self.add(rng, "btgenbot-v1", s.document, palette, s.summary, s.family, "inferred", None, {}, None,
                     extra=self.distractors(s, palette), check_mentions=False, extra_palette=s.palette)
        described = 0
        seeds = mined + summarised
        for i, s in enumerate(seeds):
            if document_size(s.document) > MAX_DESCRIBED:
                continue
            rng = random.Random(f"{seed}:tse:{i}")
            palette = self.output_palette(s)
            described += self.add(rng, "tse", s.document, palette, None, s.family, "inferred", None, {}, None,
                                  extra=self.distractors(s, palette), extra_palette=s.palette)
        vocabularies: dict[str, Seed] = {}
        for s in seeds:
            vocabularies.setdefault(s.family, s)
        for v, (family, s) in enumerate(sorted(vocabularies.items())):
            actions = {n: u for n, u in s.usages.items() if s.palette.nodes[n].kind == "action"}
            conditions = {n: u for n, u in s.usages.items() if s.palette.nodes[n].kind == "condition"}
            if len(actions) < 2:
                continue
            for k in range(PER_INFERRED_PALETTE):
                rng = random.Random(f"{seed}:inferred:{v}:{k}")
                doc = InferredSampler(rng, actions, conditions, max_nodes=16, max_depth=6).document()
                palette = self.output_palette(s, doc)
                self.add(rng, "grammar-inferred", doc, palette, None, family, "inferred", None, {}, None,
                         extra=self.distractors(s, palette), extra_palette=s.palette)
        return {"btgenbot_read": btgenbot_read, "btgenbot_kept": len(summarised), "tse_read": tse_read,
                "tse_valid": len(mined), "described": described, "vocabularies": len(vocabularies)}

    @staticmethod
    def output_palette(s: Seed, doc: Document | None = None) -> Palette:
        """The palette inferred from the output tree alone (what a reader of the file can rebuild)."""
        return infer_palette([parse_document(serialize(doc or s.document))], name="inferred")

    @staticmethod
    def distractors(s: Seed, palette: Palette) -> list[str]:
        """Unused leaves of the mined tree's palette, offered as distractors."""
        return [n for n in s.custom() if n not in palette.nodes and s.palette.nodes[n].kind in ("action", "condition")]

    def grammar(self, count: int) -> None:
        seed = self.config.seed
        worlds = []
        for (palette_name, world, sampler), share in zip(WORLDS, WORLD_SHARES):
            palette, values = shipped_palette(palette_name, world)
            custom = sorted(n for n, m in palette.nodes.items() if not m.builtin)
            worlds.append((palette_name, world, sampler, palette, values, custom, share))

        def attempt(i: int) -> None:
            x = random.Random(f"{seed}:world:{i}").random()
            for palette_name, world, sampler, palette, values, custom, share in worlds:
                x -= share
                if x < 0:
                    break
            rng = random.Random(f"{seed}:grammar:{i}")
            doc = sampler(rng, values).document()
            self.add(rng, "grammar", doc, palette, None, "", palette_name, world, values, palette_name,
                     extra=custom)

        self._draw(count, "grammar", attempt)

    def motifs(self, count: int) -> None:
        """Task-shaped trees (``toolkit/synth/motifs.py``), each skeleton allowed more phrasings than the grammar's."""
        from .motifs import draw

        def attempt(i: int) -> None:
            rng = random.Random(f"{self.config.seed}:motif:{i}")
            name, palette_name, world, xml, description = draw(rng)
            palette, values = shipped_palette(palette_name, world)
            custom = sorted(n for n, m in palette.nodes.items() if not m.builtin)
            self.add(rng, "motif", parse_document(xml), palette, description, "", palette_name, world,
                     values, palette_name, extra=custom, check_mentions=False, per_skeleton=MOTIF_PER_SKELETON)

        self._draw(count, "motif", attempt)

    def _draw(self, count: int, what: str, attempt: Callable[[int], None]) -> None:
        """Call ``attempt(0), attempt(1), ...`` until ``count`` records were added (D003 after 20 tries each)."""
        start = len(self.records)
        i = 0
        while len(self.records) - start < count:
            if i > count * 20:
                raise BtgenError(error("D003", f"only {len(self.records) - start} of {count} {what} samples "
                                               "passed the checks"))
            attempt(i)
            i += 1


def split(records: list[dict], seed: int, share: float = TEST_SHARE) -> tuple[list[dict], list[dict]]:
    """Train and test by family: whole families go to test, in a seeded order, until ``share`` is reached."""
    families: dict[str, int] = {}
    for record in records:
        families[record["family"]] = families.get(record["family"], 0) + 1
    order = sorted(families)
    random.Random(f"{seed}:split").shuffle(order)
    target = round(len(records) * share)
    largest = max(1, target // 10)
    test_families: set[str] = set()
    taken = 0
    for family in order:
        if taken >= target:
            break
        if families[family] > largest:
            continue
        test_families.add(family)
        taken += families[family]
    train = [r for r in records if r["family"] not in test_families]
    test = [r for r in records if r["family"] in test_families]
    return train, test


def build(config: Config, progress: Callable[[str], None] | None = None) -> Build:
    """Draw, check and split the dataset (see the module notes)."""
    builder = Builder(config, progress)
    if config.paraphrase:
        from ..generators.registry import get_generator

        builder.generator = get_generator(config.paraphrase)
    try:
        corpus = builder.corpus_sources()
        remaining = config.count - len(builder.records)
        if remaining < 0:
            builder.records = builder.records[:config.count]
            remaining = 0
        builder.progress(f"{len(builder.records)} samples from the corpora; drawing {remaining} from the grammar")
        builder.grammar(remaining)
        if config.motifs:
            builder.progress(f"drawing {config.motifs} motif samples")
            builder.motifs(config.motifs)
    finally:
        if builder.generator is not None:
            builder.generator.close()
    records = builder.records
    findings = builder.index.check_records(records)
    if findings:
        first = findings[0]
        raise BtgenError(error("D002", f"{len(findings)} leakage finding(s); first: record {first.record} "
                                       f"{first.kind} overlap with {first.task} ({first.detail})"))
    # motifs are split on their own, so adding them leaves the other records' split as it was
    train, test = split([r for r in records if r["source"] != "motif"], config.seed)
    motif_train, motif_test = split([r for r in records if r["source"] == "motif"], config.seed)
    train, test = train + motif_train, test + motif_test
    return Build(train, test, dict(sorted(builder.rejected.items())), corpus, findings)


def dumps(record: dict) -> str:
    return json.dumps({k: record[k] for k in FIELDS}, ensure_ascii=False)


def write(result: Build, out: Path, command: str) -> dict[str, Path]:
    """train.jsonl, test.jsonl and the dataset card README.md under ``out``."""
    from .card import card

    out.mkdir(parents=True, exist_ok=True)
    paths = {"train": out / "train.jsonl", "test": out / "test.jsonl", "card": out / "README.md"}
    for name in ("train", "test"):
        records = getattr(result, name)
        paths[name].write_text("".join(dumps(r) + "\n" for r in records), encoding="utf-8", newline="\n")
    paths["card"].write_text(card(result, command), encoding="utf-8", newline="\n")
    return paths


def read_records(path: Path) -> list[dict]:
    return [json.loads(line) for line in Path(path).read_text(encoding="utf-8").splitlines() if line.strip()]


def record_palette(record: dict) -> Palette:
    """The palette a record's tree is validated against (rebuilt from the record alone)."""
    if record["palette"] == "inferred":
        return infer_palette([parse_document(record["output"])], name="inferred")
    return shipped_palette(record["palette"], record["world"])[0]


def check_records(records: Iterable[dict]) -> list[str]:
    """Problems of written records (empty: none): each must validate against its own action list,
    no number on a port with a unit may differ from what its description states (V122): a model
    trained on "below 30%" next to ``min_battery="0.2"`` would learn to invent numbers, no
    Stack may differ from the stacking it states (V123), and no step may be out of step with its
    set-up (G209: a second Pick while the first cube is held). A missing retry (V124) is not a
    problem here: one record of the training split says "repeat the process up to 10 times" and
    repeats it, as it should."""
    from ..generators.prompt import parse_alpaca_input

    problems = []
    for record in records:
        description, names = parse_alpaca_input(record["input"])
        report = validate_text(record["output"], record_palette(record),
                               options=ValidationOptions(actions=frozenset(names), description=description))
        wrong = report.errors + [d for d in report.warnings if d.code in ("V122", "V123", "G209")]
        if wrong:
            problems.append(f"{record['id']}: " + "; ".join(f"{d.code} {d.message}" for d in wrong))
    return problems
