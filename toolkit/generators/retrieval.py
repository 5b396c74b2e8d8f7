"""``retrieval``: a non-LLM baseline that answers with the nearest known tree, rebound to the request.

What it does, in order:

Its ``repair`` (for the runtime validator) retries the failing node up to
three times; see :meth:`RetrievalGenerator.repair`.

1. **Corpus.** The shipped ``examples/trees`` (descriptions from each tree's
   comment or :data:`toolkit.generators.corpus.DESCRIPTIONS`), or the file or
   folder given as ``retrieval:PATH`` / ``corpus=PATH`` (Alpaca JSONL/JSON, or
   XML trees); see :mod:`toolkit.generators.corpus`.
2. **Nearest example.** Examples are ranked by TF-IDF cosine between the
   request's description (plus its action names) and each example's
   description (plus the palette nodes its tree uses), plus half the Jaccard
   overlap between the request's actions and the example's nodes. An example
   whose description equals the request's (whitespace and case ignored) is
   excluded, so a corpus that contains the benchmark's own answers gives a
   leave-one-out score. Candidate *i* of *n* is the *i*-th nearest example.
3. **Rebinding** the example's tree to the request (v3 trees are migrated to
   v4 first; comments and ``<TreeNodesModel>`` are dropped; explicit
   ``<Action ID="X">`` becomes compact ``<X>``):

   * built-in nodes and ``<SubTree>`` stay;
   * a node in the request's action list keeps its name;
   * any other leaf is renamed to the most similar offered leaf (action,
     condition), scored ``0.6 * name similarity + 0.4 * port-name overlap``
     (+0.05 when the shipped palettes say it is of the same kind); name
     similarity is the overlap of the camelCase words, or half the character
     similarity for near-spellings (ratio >= 0.75). Below 0.35 the leaf is
     removed instead, and so is a control left without children or a
     decorator without its child; a control left with fewer children than
     its rule needs (``RecoveryNode``, ``IfThenElse``) gets ``AlwaysSuccess``
     in their place;
   * any other decorator is renamed to a similar offered decorator, or
     replaced by its child; any other control to a similar offered control,
     else to ``Fallback`` (names with Fallback, Recovery, RoundRobin,
     Selector) or ``Sequence``, its ports dropped;
   * ports: attributes the new node does not have move to its most similar
     unfilled port (or to the single unfilled required port), else are
     dropped; missing required input ports are filled (an allowed value, the
     default, or ``{port}``);
   * values: a literal on a port with allowed values (world-bound names or an
     enum) that is not allowed becomes the allowed value scored best by
     ``0.5 * word overlap with the old literal + 0.5 * share of its words that
     the request's description mentions``, avoiding values another literal
     already took; one literal is rebound the same way everywhere
     (``red_bin`` -> ``bin_red``, ``east_corridor`` -> a location the task
     names); a valid name of the world that the description never mentions
     is replaced the same way by one it does mention, if any (a tree that
     went to ``shelf_a`` goes to the ``loading`` bay the task asks for);
   * a main tree left empty gets the offered leaves in a ``Sequence``; another
     tree left empty gets ``AlwaysSuccess``.

It never raises for a request: an empty corpus or an unreadable example is a
recorded error. It cannot repair subtrees.
"""

from __future__ import annotations

import difflib
import time
from functools import lru_cache

from lxml import etree

from ..errors import BtgenError
from ..porttypes import SCALARS, SPECIAL
from .base import ActionSpec, Candidate, GenerationRequest, GenerationResult, Generator, failure
from .corpus import TfIdf, load_corpus, rank, similarity, tokens
from ..tree.serialize import serialize_node

THRESHOLD = 0.35
NOT_WORLD_BOUND = frozenset(SCALARS) | frozenset(SPECIAL)
LEAF_KINDS = ("action", "condition", "subtree")


@lru_cache(maxsize=1)
def _known_models() -> dict:
    """Node models of every shipped palette, to know an unknown node's kind and port types."""
    from ..palette import find_palette, shipped_palettes

    models: dict = {}
    for name in shipped_palettes():
        try:
            models.update({k: v for k, v in find_palette(name).nodes.items() if k not in models})
        except BtgenError:
            continue
    return models


def _name_similarity(a: str, b: str) -> float:
    """Word overlap of two identifiers, with a small share of character similarity for near-spellings."""
    chars = difflib.SequenceMatcher(None, a.lower(), b.lower()).ratio()
    return max(similarity(a, b), 0.5 * chars if chars >= 0.75 else 0.0)


def map_value(old: str, values, description: str, taken: dict[str, str] | None = None) -> str:
    """The allowed value closest to ``old`` and to what ``description`` mentions.

    Score: ``0.5 * word overlap with old + 0.5 * share of the value's words the description
    mentions``, minus 0.3 when another literal of the same tree was already mapped to the value
    (``taken``: new -> old), so distinct literals stay distinct where they can; first value on ties.
    """
    words = set(tokens(description))
    taken = taken or {}

    def score(value: str) -> float:
        value_words = tokens(value)
        mention = sum(w in words for w in value_words) / len(value_words) if value_words else 0.0
        clash = 0.3 if value in taken and taken[value] != old else 0.0
        return 0.5 * (_name_similarity(old, value) if old else 0.0) + 0.5 * mention - clash

    best = max(enumerate(values), key=lambda item: (score(item[1]), -item[0]))
    return best[1]


class _Rebinder:
    def __init__(self, request: GenerationRequest):
        from ..builtins import BUILTINS

        self.request = request
        self.builtins = BUILTINS.nodes
        self.actions = {a.name: a for a in request.actions}
        self.known = _known_models()
        #: literal -> value it was rebound to, and back, so one literal maps the same way everywhere
        self.mapped: dict[str, str] = {}
        self.taken: dict[str, str] = {}
        self.description_words = set(tokens(request.description))

    # ------------------------------------------------------------------ node kinds
    def kind_of(self, name: str, element) -> str:
        if name in self.actions:
            return self.actions[name].kind
        model = self.known.get(name) or self.builtins.get(name)
        if model is not None:
            return model.kind
        children = [c for c in element if isinstance(c.tag, str)]
        return "leaf" if not children else "decorator" if len(children) == 1 else "control"

    def best_action(self, name: str, element, kinds) -> tuple[ActionSpec | None, float]:
        model = self.known.get(name)
        attrs = {k for k in element.attrib if k != "name" and not k.startswith("_")}
        best, best_score = None, -1.0
        for action in self.request.actions:
            if action.kind not in kinds:
                continue
            ports = {p.name for p in action.ports}
            port_score = len(attrs & ports) / len(attrs | ports) if attrs & ports else 0.0
            score = 0.6 * _name_similarity(name, action.name) + 0.4 * port_score
            if model is not None and model.kind == action.kind:
                score += 0.05
            if score > best_score:
                best, best_score = action, score
        return best, best_score

    # ------------------------------------------------------------------ ports
    def fix_ports(self, element, action: ActionSpec, old_name: str) -> None:
        from ..palette import RESERVED_ATTRIBUTES

        old_model = self.known.get(old_name)
        ports = {p.name: p for p in action.ports}
        unmatched = [k for k in element.attrib if k not in RESERVED_ATTRIBUTES and k not in ports]
        for attr in unmatched:
            value = element.attrib.pop(attr)
            free = [p for p in action.ports if p.name not in element.attrib]
            old_port = old_model.ports.get(attr) if old_model is not None else None

            def score(port):
                same_type = old_port is not None and old_port.type == port.type
                return similarity(attr, port.name) + (0.5 if same_type else 0.0)

            scored = [(score(p), i, p) for i, p in enumerate(free)]
            scored = [item for item in scored if item[0] > 0]
            target = None
            if scored:
                target = max(scored, key=lambda item: (item[0], -item[1]))[2]
            else:
                required = [p for p in free if p.required and p.is_input]
                if len(required) == 1 and len(unmatched) == 1:
                    target = required[0]
            if target is not None:
                element.set(target.name, value)
        description = self.request.description
        for port in action.ports:
            value = element.get(port.name)
            if value is None:
                if port.required and port.is_input:
                    if port.values:
                        element.set(port.name, map_value("", port.values, description, self.taken))
                    elif port.default is not None:
                        element.set(port.name, port.default)
                    else:
                        element.set(port.name, "{" + port.name + "}")
                continue
            if not port.is_input or not port.values or (value.startswith("{") and value.endswith("}")):
                continue
            if value in port.values and (port.type in NOT_WORLD_BOUND or self.mentioned(value)):
                continue
            new = self.mapped.get(value)
            if new is None or new not in port.values:
                if value in port.values:
                    # a valid name of this world that the task never mentions: prefer one it does
                    better = map_value("", port.values, description, self.taken)
                    new = better if self.mentioned(better) else value
                else:
                    new = map_value(value, port.values, description, self.taken)
                self.mapped[value] = new
                self.taken.setdefault(new, value)
            element.set(port.name, new)

    def mentioned(self, value: str) -> bool:
        words = tokens(value)
        return bool(words) and all(w in self.description_words for w in words)

    # ------------------------------------------------------------------ nodes
    def rename(self, element, new: str) -> None:
        element.tag = new
        element.attrib.pop("ID", None)

    def process(self, element) -> str:
        """Rebind ``element`` in place; returns "keep", "remove" or "unwrap"."""
        from ..builtins import EXPLICIT_TAGS

        if element.tag == "SubTree":
            return "keep"
        name = element.get("ID") if element.tag in EXPLICIT_TAGS else element.tag
        if not name:
            return "remove"
        if element.tag in EXPLICIT_TAGS:
            self.rename(element, name)
        result = "keep"
        if name in self.actions:
            self.fix_ports(element, self.actions[name], name)
        elif name not in self.builtins:
            kind = self.kind_of(name, element)
            if kind in LEAF_KINDS or kind == "leaf":
                action, score = self.best_action(name, element, LEAF_KINDS)
                if action is None or score < THRESHOLD:
                    return "remove"
                self.rename(element, action.name)
                self.fix_ports(element, action, name)
            else:
                action, score = self.best_action(name, element, (kind,))
                if action is not None and score >= THRESHOLD:
                    self.rename(element, action.name)
                    self.fix_ports(element, action, name)
                elif kind == "decorator":
                    result = "unwrap"
                else:
                    fallback = any(w in name.lower() for w in ("fallback", "recovery", "roundrobin", "selector"))
                    for attr in [k for k in element.attrib if k != "name"]:
                        del element.attrib[attr]
                    self.rename(element, "Fallback" if fallback else "Sequence")
        self.process_children(element)
        if result == "keep":
            children = [c for c in element if isinstance(c.tag, str)]
            kind = self.kind_of(element.tag, element) if element.tag not in self.builtins \
                else self.builtins[element.tag].kind
            if kind in ("control", "decorator") and not children:
                return "remove"
        return result

    def process_children(self, parent) -> None:
        for child in [c for c in parent if isinstance(c.tag, str)]:
            outcome = self.process(child)
            if outcome == "remove":
                parent.remove(child)
            elif outcome == "unwrap":
                inner = [c for c in child if isinstance(c.tag, str)]
                position = list(parent).index(child)
                parent.remove(child)
                for offset, node in enumerate(inner):
                    parent.insert(position + offset, node)
        model = self.builtins.get(parent.tag) or self.known.get(parent.tag)
        if model is not None and parent.tag != "BehaviorTree":
            count = len([c for c in parent if isinstance(c.tag, str)])
            if 0 < count < model.min_children:
                # a removed child would break the child-count rule (RecoveryNode, IfThenElse): stand in
                for _ in range(model.min_children - count):
                    etree.SubElement(parent, "AlwaysSuccess")

    def rebind(self, xml: str) -> str:
        from ..tree.xmlsafe import parse_xml

        root = parse_xml(xml)
        if root.get("BTCPP_format") is None:
            from ..migrate import migrate_text

            root = parse_xml(migrate_text(xml).text)
            root.set("BTCPP_format", "4")
        for comment in [c for c in root.iter() if not isinstance(c.tag, str)]:
            parent = comment.getparent()
            if parent is not None:
                parent.remove(comment)
        for model in root.findall("TreeNodesModel"):
            root.remove(model)
        trees = root.findall("BehaviorTree")
        main = root.get("main_tree_to_execute") or (trees[0].get("ID") if trees else None)
        for tree in trees:
            self.process_children(tree)
            if not [c for c in tree if isinstance(c.tag, str)]:
                if tree.get("ID") == main or len(trees) == 1:
                    self.fill_empty(tree)
                else:
                    etree.SubElement(tree, "AlwaysSuccess")
        for element in root.iter():
            element.text = None if not (element.text or "").strip() else element.text
            element.tail = None
        etree.indent(root, space="  ")
        return etree.tostring(root, encoding="unicode") + "\n"

    def fill_empty(self, tree) -> None:
        """A main tree whose every node was removed gets the offered leaves in a Sequence."""
        leaves = [a for a in self.request.actions if a.kind in ("action", "condition")]
        if not leaves:
            etree.SubElement(tree, "AlwaysSuccess")
            return
        sequence = etree.SubElement(tree, "Sequence")
        for action in leaves:
            self.fix_ports(etree.SubElement(sequence, action.name), action, action.name)


def rebind_tree(xml: str, request: GenerationRequest) -> str:
    """``xml`` with node names, ports and world-bound values rebound to ``request`` (see the module)."""
    return _Rebinder(request).rebind(xml)


class RetrievalGenerator(Generator):
    """Nearest-example retrieval with rebinding; ``retrieval`` or ``retrieval:CORPUS``."""

    def __init__(self, corpus: str | None = None, **options):
        self.corpus = options.pop("corpus", None) or corpus
        self.name = "retrieval" + (f":{self.corpus}" if self.corpus else "")
        if options:
            raise TypeError(f"unknown retrieval options: {', '.join(sorted(options))}")
        self._index = None

    def index(self):
        """The corpus and its TF-IDF index, built on first use."""
        if self._index is None:
            examples = load_corpus(self.corpus)
            self._index = (examples, TfIdf([e.text for e in examples]) if examples else None)
        return self._index

    def generate(self, request: GenerationRequest) -> GenerationResult:
        started = time.perf_counter()
        try:
            examples, index = self.index()
        except BtgenError as exc:
            return GenerationResult([], time.perf_counter() - started, failure("R002", str(exc)))
        ranked = rank(request.description, request.action_names, examples, index=index)
        if not ranked:
            return GenerationResult([], time.perf_counter() - started,
                                    failure("R002", "the retrieval corpus has no usable example"))
        candidates = []
        for i in range(max(1, request.n)):
            t0 = time.perf_counter()
            example = examples[ranked[i % len(ranked)][1]]
            try:
                text = rebind_tree(example.output, request)
            except BtgenError as exc:
                candidates.append(Candidate.failed(failure("R002", f"example {example.source}: {exc}"),
                                                   time.perf_counter() - t0))
                continue
            candidates.append(Candidate.from_text(text, time.perf_counter() - t0))
        return GenerationResult(candidates, time.perf_counter() - started)

    def repair(self, request: GenerationRequest) -> GenerationResult:
        """A non-LLM repair baseline for the runtime validator: try the failing node again, up to 3 times.

        The failing node (``request.failure["path"]``) is looked up in the
        current tree and answered as ``RetryUntilSuccessful(num_attempts=3)``
        around a copy of it. Most physical failures are worth a second try
        once the world has been seen (a navigation skill has learned the
        blocked cells and plans around them; a grasp may hold the next time).
        """
        started = time.perf_counter()
        path = (request.failure or {}).get("path")
        try:
            element = _element_at(request.tree or "", path)
        except BtgenError as exc:
            element, problem = None, str(exc)
        else:
            problem = f"no node at {path!r} in the current tree"
        if element is None:
            return GenerationResult([], time.perf_counter() - started, failure("R002", problem))
        text = ('<root BTCPP_format="4">\n  <BehaviorTree ID="Repair">\n    <RetryUntilSuccessful num_attempts="3">\n'
                + "\n".join("      " + line for line in serialize_node(element).splitlines())
                + "\n    </RetryUntilSuccessful>\n  </BehaviorTree>\n</root>\n")
        return GenerationResult([Candidate.from_text(text, time.perf_counter() - started)],
                                time.perf_counter() - started)


def _element_at(tree_xml: str, path: str | None):
    """The element of ``tree_xml`` whose label path (``Main/Sequence/MoveTo[name]``) is ``path``, or None."""
    from ..tree.parse import parse_document

    if not path or not tree_xml:
        return None
    document = parse_document(tree_xml)
    return next((node for node, here in document.walk() if here == path), None)
