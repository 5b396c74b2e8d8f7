"""Example corpora of (description, tree) pairs and a small TF-IDF index over them.

A corpus is read from one of:

* a folder of XML trees (the default is the repository's ``examples/trees``):
  each file's description is its first XML comment, else an entry of
  :data:`DESCRIPTIONS` (our own descriptions of the shipped examples), else a
  text made from the tree's IDs, ``name`` attributes and node names;
* a JSONL file of Alpaca records (``{"instruction", "input", "output"}``), or a
  JSON file holding a list of them; the description is the ``input`` up to its
  ``Actions: [...]`` line.

The index is plain TF-IDF with cosine similarity (standard library only):
lower-cased words, camelCase and snake_case split, a short stop-word list, a
trailing plural ``s`` dropped, smoothed idf ``log((1 + N) / (1 + df)) + 1``.
"""

from __future__ import annotations

import json
import math
import re
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Iterable, Sequence

from ..errors import BtgenError, error

REPO = Path(__file__).resolve().parents[2]
DEFAULT_CORPUS = REPO / "examples" / "trees"
#: where one-shot prompts take their worked example: the training split of the synthetic dataset
#: (the nearest record over the same palette; never the benchmark's own trees), else the examples
TRAINING_SPLIT = REPO / "datasets" / "btgen-synth" / "train.jsonl"


def shot_corpus() -> Path:
    """The corpus one-shot examples come from: the training split when it is present."""
    return TRAINING_SPLIT if TRAINING_SPLIT.is_file() else DEFAULT_CORPUS

#: Descriptions of the shipped example trees that carry no comment (file stem -> text).
DESCRIPTIONS = {
    "nav_plan_and_recover": (
        "Check the battery first and, if it is low, drive to the dock and charge. Then plan a path to shelf A "
        "and follow it, replanning once a second; when navigation fails, recover by clearing the costmap, "
        "spinning, waiting or backing up in turn, at most three times."),
    "sort_cubes": (
        "Start from the home pose and put every red cube on the table into the red bin, one after the other; "
        "if a pick fails, try it again up to three times."),
    "stack_tower": (
        "Open the gripper, pick up the blue cube and stack it on the red cube. If it is not on the red cube "
        "afterwards, pick it up and stack it once more. Finish with the arm at the home pose."),
}

STOP_WORDS = frozenset("""a an and are as at be by do does for from has have if in into is it its of on once
or so than that the then there this to up when where which while will with all any it's after before every
each one two three""".split())


@dataclass
class Example:
    """One corpus entry; ``actions`` are the palette (non-built-in) nodes its tree uses."""

    description: str
    output: str
    source: str
    input: str | None = None
    actions: list[str] = field(default_factory=list)

    @property
    def text(self) -> str:
        """What the index reads: the description and the names of the nodes used."""
        return self.description + " " + " ".join(self.actions)


# --------------------------------------------------------------------------- words
def _split_identifier(word: str) -> list[str]:
    return re.findall(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+|\d+", word)


def tokens(text: str) -> list[str]:
    """Index words of ``text``: identifiers split, lower case, stop words and plural s removed."""
    out = []
    for raw in re.findall(r"[A-Za-z0-9]+", text):
        for part in _split_identifier(raw) or [raw]:
            word = part.lower()
            if word in STOP_WORDS:
                continue
            if len(word) > 3 and word.endswith("s") and not word.endswith("ss"):
                word = word[:-1]
            out.append(word)
    return out


class TfIdf:
    """A TF-IDF index over ``documents``; :meth:`scores` gives the cosine similarity to each."""

    def __init__(self, documents: Sequence[str]):
        self.count = len(documents)
        counts = [Counter(tokens(d)) for d in documents]
        df: Counter = Counter()
        for c in counts:
            df.update(c.keys())
        self.idf = {w: math.log((1 + self.count) / (1 + n)) + 1.0 for w, n in df.items()}
        self.vectors = [self._vector(c) for c in counts]

    def _vector(self, counts: Counter) -> dict[str, float]:
        vector = {w: (1.0 + math.log(n)) * self.idf.get(w, math.log(1 + self.count) + 1.0)
                  for w, n in counts.items()}
        norm = math.sqrt(sum(v * v for v in vector.values())) or 1.0
        return {w: v / norm for w, v in vector.items()}

    def scores(self, query: str) -> list[float]:
        q = self._vector(Counter(tokens(query)))
        return [sum(weight * doc.get(w, 0.0) for w, weight in q.items()) for doc in self.vectors]


def similarity(a: str, b: str) -> float:
    """Jaccard overlap of the index words of two names or phrases (0..1)."""
    left, right = set(tokens(a)), set(tokens(b))
    if not left or not right:
        return 0.0
    return len(left & right) / len(left | right)


# --------------------------------------------------------------------------- trees
def custom_nodes(xml: str) -> list[str]:
    """Names of the non-built-in nodes a tree uses, in order of first appearance."""
    from ..builtins import BUILTINS, EXPLICIT_TAGS
    from ..tree.xmlsafe import parse_xml

    try:
        root = parse_xml(xml)
    except BtgenError:
        return []
    names: list[str] = []
    for tree in root:
        if not isinstance(tree.tag, str) or tree.tag != "BehaviorTree":
            continue
        for element in tree.iter():
            if element is tree or not isinstance(element.tag, str) or element.tag == "SubTree":
                continue
            name = element.get("ID") if element.tag in EXPLICIT_TAGS else element.tag
            if name and name not in BUILTINS.nodes and name not in names:
                names.append(name)
    return names


def _described(xml: str) -> str:
    """A description made from a tree with none: its IDs, node names and ``name`` attributes."""
    words = re.findall(r'(?:ID|name)="([^"]+)"', xml) + re.findall(r"<([A-Za-z_]\w*)", xml)
    return " ".join(" ".join(_split_identifier(w)).lower() or w for w in words
                    if w not in ("root", "BehaviorTree"))


def _tree_description(path: Path, xml: str) -> str:
    comment = re.search(r"<!--(.*?)-->", xml, re.S)
    if comment and comment.group(1).strip():
        return " ".join(comment.group(1).split())
    return DESCRIPTIONS.get(path.stem) or _described(xml)


def _strip_comments(xml: str) -> str:
    """The tree without its XML declaration and leading comment (they describe another task)."""
    text = re.sub(r"^\s*<\?xml[^>]*\?>\s*", "", xml)
    text = re.sub(r"^(\s*<!--.*?-->\s*)+", "", text, flags=re.S)
    return text.strip() + "\n"


def _record(data, source: str) -> Example | None:
    if not isinstance(data, dict) or not isinstance(data.get("output"), str):
        return None
    from .prompt import parse_alpaca_input

    raw_input = str(data.get("input") or "")
    description, names = parse_alpaca_input(raw_input)
    output = data["output"]
    return Example(description, output, source, raw_input or None, names or custom_nodes(output))


def load_corpus(path: str | Path | None = None) -> list[Example]:
    """Examples from a folder of trees, a JSONL or a JSON file of Alpaca records (default ``examples/trees``).

    A corpus is read once per process and path."""
    path = Path(path) if path is not None else DEFAULT_CORPUS
    return list(_load_corpus(str(path.resolve())))


@lru_cache(maxsize=8)
def _load_corpus(path_text: str) -> tuple[Example, ...]:
    path = Path(path_text)
    examples: list[Example] = []
    if path.is_dir():
        for file in sorted(path.glob("*.xml")):
            xml = file.read_text(encoding="utf-8")
            examples.append(Example(_tree_description(file, xml), _strip_comments(xml), str(file),
                                    actions=custom_nodes(xml)))
        return tuple(examples)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise BtgenError(error("X006", f"cannot read corpus {path}: {exc.strerror or exc}", file=str(path),
                               hint="corpus= takes a folder of XML trees, a JSONL or a JSON file of Alpaca records"))
    records: Iterable
    stripped = text.lstrip()
    try:
        if stripped.startswith("["):
            records = json.loads(text)
        else:
            records = [json.loads(line) for line in text.splitlines() if line.strip()]
    except json.JSONDecodeError as exc:
        raise BtgenError(error("P006", f"corpus is not JSON lines of Alpaca records: {exc.msg}", file=str(path),
                               line=exc.lineno)) from None
    for i, data in enumerate(records):
        example = _record(data, f"{path}:{i + 1}")
        if example is not None:
            examples.append(example)
    return tuple(examples)


def normal(text: str) -> str:
    return " ".join(text.split()).casefold()


def rank(description: str, action_names: Sequence[str], examples: Sequence[Example],
         exclude_description: bool = True, index: TfIdf | None = None) -> list[tuple[float, int]]:
    """``(score, index)`` best first: TF-IDF cosine of the descriptions plus half the Jaccard
    overlap of the node names; an example whose description equals ``description`` is left out.
    ``index`` is a :class:`TfIdf` already built over ``examples`` (built here when None)."""
    if not examples:
        return []
    index = index or TfIdf([e.text for e in examples])
    scores = index.scores(description + " " + " ".join(action_names))
    wanted = set(action_names)
    ranked = []
    for i, (example, score) in enumerate(zip(examples, scores)):
        if exclude_description and normal(example.description) == normal(description):
            continue
        used = set(example.actions)
        overlap = len(used & wanted) / len(used | wanted) if used | wanted else 0.0
        ranked.append((score + 0.5 * overlap, i))
    ranked.sort(key=lambda item: (-item[0], item[1]))
    return ranked


def example_input(example: Example, palette=None) -> str:
    """The Alpaca ``input`` of an example: its own, or one built from the palette its nodes belong to
    (``palette``, a :class:`~toolkit.palette.Palette` or a name, is tried first, then the shipped ones)."""
    if example.input:
        return example.input
    from ..palette import find_palette, shipped_palettes
    from .base import ActionSpec, PortSpec, action_specs
    from .prompt import alpaca_input

    tried = [palette] if palette is not None else []
    for candidate in tried + list(shipped_palettes()):
        try:
            model = find_palette(candidate) if isinstance(candidate, str) else candidate
        except BtgenError:
            continue
        if all(model.get(a) is not None for a in example.actions):
            return alpaca_input(example.description, action_specs(model, example.actions), values=False)
    specs = []
    for name in example.actions:
        ports = sorted(set(re.findall(rf'<{re.escape(name)}\b[^>]*?\s(\w+)="', example.output)))
        specs.append(ActionSpec(name, ports=[PortSpec(p) for p in ports if p != "name"]))
    return alpaca_input(example.description, specs, values=False)


def nearest_examples(description: str, actions: Sequence, palette=None, k: int = 1,
                     corpus: str | Path | None = None) -> list[dict]:
    """The ``k`` nearest corpus examples as ``{"input", "output"}``, preferring examples whose nodes
    all belong to ``palette`` (a :class:`~toolkit.palette.Palette` or a name: the same robot).
    ``corpus`` defaults to :func:`shot_corpus`, the training split."""
    names = [a.name if hasattr(a, "name") else str(a) for a in actions]
    if isinstance(palette, str):
        from ..palette import find_palette

        try:
            palette = find_palette(palette)
        except BtgenError:
            palette = None
    examples, index = _candidates(corpus if corpus is not None else shot_corpus(), palette)
    chosen = [examples[i] for _, i in rank(description, names, examples, index=index)[:k]]
    return [{"input": example_input(e, palette), "output": e.output} for e in chosen]


_CANDIDATES: dict[tuple, tuple[list[Example], TfIdf]] = {}


def _candidates(corpus: str | Path, palette) -> tuple[list[Example], TfIdf]:
    """The examples one-shot prompts choose from for ``palette`` and their TF-IDF index, built once
    per corpus and palette (over the 4,940-record training split an index takes about a second)."""
    path = str(Path(corpus).resolve())
    key = (path, None if palette is None else (palette.name, tuple(sorted(palette.nodes))))
    if key not in _CANDIDATES:
        examples = load_corpus(path)
        if palette is not None:
            same = [e for e in examples if e.actions and all(palette.get(a) is not None for a in e.actions)]
            examples = same or examples
        _CANDIDATES[key] = (examples, TfIdf([e.text for e in examples]))
    return _CANDIDATES[key]
