"""BehaviorTree.CPP v3 (and the v2 leftovers found in v3 files) to v4 migration.

Migration works on the lxml element tree that :func:`toolkit.tree.xmlsafe.parse_xml`
returns, so comments, attribute order and the layout inside ``<root>`` are kept.
lxml normalizes quoting and spacing inside tags (``<A />`` -> ``<A/>``, tags
split over lines are joined); every line the migration did not change is then
taken back from the input, and that merge is kept only when it parses to
exactly the tree lxml wrote. Text before and after ``<root>`` (the XML
declaration, leading comments) is kept byte for byte, CRLF files stay CRLF, and
a file that needs no change is returned exactly as it was.

Every rule was checked against BT.CPP's own sources (tags 2.5.2, 3.0.0 to
3.8.8 and 4.10.0): the factory registrations, the SubTree code of
``xml_parsing.cpp`` and ``ParallelNode``. A tree without ``BTCPP_format`` (or
with ``BTCPP_format="3"``) is read as v3, unless it already uses v4-only
constructs (``Script``, ``_skipIf``...) and no v3 one; a tree read as v4 only
gets the unambiguous renames, so migrating a migrated file changes nothing.

Rules (each change is reported with its line, what changed and why):

* ``<root>`` gets ``BTCPP_format="4"`` (first, as BT.CPP and Groot2 write it);
* renames: ``SequenceStar`` -> ``SequenceWithMemory``, ``RetryUntilSuccesful`` ->
  ``RetryUntilSuccessful``, ``SubTreePlus`` -> ``SubTree``, in the compact form,
  the explicit ``<Control ID=...>`` form and ``<TreeNodesModel>`` entries;
* ``SubTreePlus``: ``__autoremap`` -> ``_autoremap``; its values are already
  v4-style; ``__shared_blackboard`` (which SubTreePlus never read) is dropped;
* plain v3 ``<SubTree>``: each attribute value names a key of the parent
  blackboard, so ``a="b"`` becomes ``a="{b}"`` (``{...}`` values stay);
  ``__shared_blackboard="true"`` becomes ``_autoremap="true"``, the closest v4
  equivalent but not an identical one: v3 gave the subtree the parent's
  blackboard itself, v4 gives it a child blackboard whose keys are remapped to
  the parent's by name; the remapping attributes v3 ignored on such a SubTree
  are dropped; ``__shared_blackboard="false"`` (the default) is dropped;
* ``<TreeID/>``, a tree of the same file used as a tag (BT.CPP 3.0-3.5 called the
  tree), becomes ``<SubTree ID="TreeID"/>``, unless a node of that name may exist;
* ``ID`` on a compact node (v3 ignored it, v4 refuses it) becomes ``name``, or is
  dropped when the node has a name;
* ``Parallel``: ``success_threshold`` -> ``success_count``, ``failure_threshold``
  -> ``failure_count``; the single ``threshold`` of BT.CPP 3.0-3.5 (and v2's
  ``ParallelNode``) becomes ``success_count`` plus ``failure_count="-1"``, which
  fails at the moment v3 did (as soon as the threshold can no longer be met);
* v2 names still found in v3-era files: ``FallbackStar`` -> ``Fallback`` (v2's
  FallbackStar is v3/v4's Fallback), ``ParallelNode`` -> ``Parallel``,
  ``ForceRunning`` -> ``KeepRunningUntilFailure`` (the same class, renamed in
  May 2020), and v2 pointers ``${key}`` -> ``{key}``; a name the file's own
  ``<TreeNodesModel>`` declares is a custom node and is left alone;
* Groot 1 artifacts in ``<TreeNodesModel>``: the empty ``<Undefined ID=""/>``
  placeholder and the ``__shared_blackboard`` port of SubTree models are removed.

Not migrated, left in place and reported (:attr:`MigrationResult.unmigrated`,
each also a M001 warning through :meth:`Unmigrated.diagnostic`): the v3
built-ins v4 removed (``BlackboardCheckInt``, ``BlackboardCheckDouble``,
``BlackboardCheckString``, ``BlackboardCheckBool``, ``ManualSelector``), custom
nodes whose name is now a v4 built-in (``Sleep``...), names v4 refuses (port
names such as ``_in_0`` or ``pose.x``, node and tree IDs with spaces, ``Root``),
SubTree attributes without a v4 equivalent, thresholds that cannot be converted
exactly, stray entries in ``<TreeNodesModel>``, and one note per file with v2
constructs (v2's Sequence and Fallback were reactive).
"""

from __future__ import annotations

import codecs
import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path

from lxml import etree

from .builtins import BUILTINS, EXPLICIT_TAGS, V3_RENAMES
from .errors import BtgenError, Diagnostic, error, warning
from .palette import KIND_TAGS, PORT_TAGS, RESERVED_ATTRIBUTES, name_problem, port_name_problem
from .porttypes import is_blackboard_pointer
from .tree.xmlsafe import parse_xml, read_file

#: Renames applied to every tree, v3 or already marked v4 (BT.CPP v3 built-in names).
#: (SubTreePlus is not a plain rename: its attributes change too, see the SubTree rules.)
RENAMES = {old: new for old, new in V3_RENAMES.items() if old != "SubTreePlus"}

#: v2 (and pre-release v3) names seen in v3-era files; applied to v3 trees only,
#: and never to a name the file's own TreeNodesModel declares as a custom node.
LEGACY_RENAMES = {
    "FallbackStar": ("Fallback", "BT.CPP v2's FallbackStar resumed from the running child, which is what "
                                 "v3's and v4's Fallback do"),
    "ParallelNode": ("Parallel", "ParallelNode is BT.CPP v2's name of Parallel"),
    "ForceRunning": ("KeepRunningUntilFailure", "ForceRunning was the first name of KeepRunningUntilFailure "
                                                "(the same class, renamed in May 2020)"),
}

#: v3 built-ins that BT.CPP v4 no longer registers, with what to use instead.
V3_REMOVED = {
    "BlackboardCheckInt": "use <Precondition if=\"A == B\" else=\"STATUS\"> (A, B: value_A, value_B without braces)",
    "BlackboardCheckDouble": "use <Precondition if=\"A == B\" else=\"STATUS\"> (A, B: value_A, value_B without braces)",
    "BlackboardCheckString": "use <Precondition if=\"A == 'text'\" else=\"STATUS\">",
    "BlackboardCheckBool": "use <Precondition if=\"A == true\" else=\"STATUS\">",
    "ManualSelector": "v4 does not register ManualSelector (it needs a terminal); pick the child in the tree "
                      "or register ManualSelectorNode yourself",
}

#: Every node BT.CPP 3.0-3.8 registered (the union over the releases).
V3_BUILTINS = frozenset({
    "Fallback", "Sequence", "SequenceStar", "Parallel", "ReactiveSequence", "ReactiveFallback", "IfThenElse",
    "WhileDoElse", "Inverter", "RetryUntilSuccesful", "RetryUntilSuccessful", "KeepRunningUntilFailure",
    "Repeat", "Timeout", "Delay", "ForceSuccess", "ForceFailure", "AlwaysSuccess", "AlwaysFailure",
    "SetBlackboard", "SubTree", "SubTreePlus", "BlackboardCheckInt", "BlackboardCheckDouble",
    "BlackboardCheckString", "BlackboardCheckBool", "Switch2", "Switch3", "Switch4", "Switch5", "Switch6",
    "ManualSelector",
})

#: v4 built-ins that v3 did not have: a v3 tree using one of these names used a custom node.
V4_ONLY_BUILTINS = frozenset(name for name in BUILTINS.nodes if name not in V3_BUILTINS)

#: v4-only names specific enough that a tree using them (undeclared) is a v4 tree.
_V4_SIGNAL_NODES = V4_ONLY_BUILTINS - {"Sleep"}
_V4_SIGNAL_ATTRIBUTES = frozenset(RESERVED_ATTRIBUTES) - {"name", "ID"}
_V3_SIGNAL_NODES = frozenset({"SequenceStar", "RetryUntilSuccesful", "SubTreePlus"}) | frozenset(V3_REMOVED)
_V3_SIGNAL_ATTRIBUTES = frozenset({"__shared_blackboard", "__autoremap", "success_threshold", "failure_threshold"})

_NODE_TAGS = tuple(tag for tag in EXPLICIT_TAGS if tag != "SubTree")
#: Attributes v3 reserved on every node (IsReservedPortname) besides v4's own.
_V3_RESERVED = ("ID", "name", "_description")
_V2_POINTER_RE = re.compile(r"\$\{([^{}]+)\}")
_NUMBER_RE = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")
_V3_TRUE = ("true", "True", "TRUE", "1")
_V3_FALSE = ("false", "False", "FALSE", "0")


@dataclass(frozen=True)
class Change:
    """One edit the migration made."""

    line: int | None
    what: str
    why: str
    rule: str

    def to_dict(self) -> dict:
        return {"line": self.line, "rule": self.rule, "what": self.what, "why": self.why}


@dataclass(frozen=True)
class Unmigrated(Change):
    """Something v4 handles differently that was left in place for a person to rewrite."""

    def diagnostic(self, file: str | None = None) -> Diagnostic:
        return warning("M001", f"not migrated: {self.what}", file=file, line=self.line, hint=self.why)


@dataclass
class MigrationResult:
    """The migrated text, what changed, and what could not be migrated."""

    text: str
    original: str
    changes: list[Change] = field(default_factory=list)
    unmigrated: list[Unmigrated] = field(default_factory=list)
    source: str | None = None
    encoding: str = "utf-8"
    #: "3" when the input was read as a v3 tree, "4" when it was already v4.
    input_format: str = "3"

    @property
    def changed(self) -> bool:
        return self.text != self.original

    def diagnostics(self) -> list[Diagnostic]:
        return [item.diagnostic(self.source) for item in self.unmigrated]

    def to_dict(self, include_text: bool = False) -> dict:
        data = {"file": self.source, "changed": self.changed, "input_format": self.input_format,
                "changes": [c.to_dict() for c in self.changes],
                "unmigrated": [u.to_dict() for u in self.unmigrated]}
        if include_text:
            data["text"] = self.text
        return data


# --------------------------------------------------------------------------- helpers
def _elements(parent: etree._Element):
    return [child for child in parent if isinstance(child.tag, str)]


def _replace_attribute(element: etree._Element, old: str, new: list[tuple[str, str]]) -> None:
    """Replace attribute ``old`` by ``new`` (zero or more pairs) at the same position."""
    items = list(element.attrib.items())
    element.attrib.clear()
    for key, value in items:
        if key == old:
            for new_key, new_value in new:
                element.set(new_key, new_value)
        else:
            element.set(key, value)


def _remove_keeping_layout(element: etree._Element) -> None:
    parent = element.getparent()
    previous = element.getprevious()
    if element.getnext() is None:
        # The removed element's tail is the indentation of the parent's closing tag.
        if previous is not None:
            previous.tail = element.tail
        else:
            parent.text = element.tail
    parent.remove(element)


def _quote(value: str) -> str:
    return '"' + value.replace('"', "&quot;") + '"'


def _v2_key(value: str) -> str | None:
    match = _V2_POINTER_RE.fullmatch(value)
    return match.group(1) if match else None


def _prolog_end(text: str) -> int:
    """Index where the document element starts: after the declaration, PIs and comments."""
    pos = 0
    while True:
        while pos < len(text) and (text[pos].isspace() or text[pos] == "\ufeff"):
            pos += 1
        if text.startswith("<?", pos):
            end = text.find("?>", pos)
            pos = end + 2
        elif text.startswith("<!--", pos):
            end = text.find("-->", pos + 4)
            pos = end + 3
        else:
            return pos


def _epilog_start(text: str) -> int:
    """Index just after the document element's end tag: before trailing comments and PIs."""
    end = len(text)
    while True:
        while end > 0 and text[end - 1].isspace():
            end -= 1
        if text.endswith("-->", 0, end):
            end = text.rfind("<!--", 0, end)
        elif text.endswith("?>", 0, end):
            end = text.rfind("<?", 0, end)
        else:
            return end


# --------------------------------------------------------------------------- the migrator
class _Migrator:
    def __init__(self, root: etree._Element, source: str | None):
        self.root = root
        self.source = source
        self.changes: list[Change] = []
        self.unmigrated: list[Unmigrated] = []
        self.declared: set[str] = set()
        self.tree_ids = {tree.get("ID") for tree in root.findall("BehaviorTree") if tree.get("ID")}
        self.explicit_calls = {e.get("ID") for tag in ("SubTree", "SubTreePlus") for e in root.iter(tag)
                               if e.getparent() is not None and e.getparent().tag != "TreeNodesModel"}
        for models in root.findall("TreeNodesModel"):
            for entry in _elements(models):
                if entry.get("ID"):
                    self.declared.add(entry.get("ID"))
        self.v3 = True
        self.v2_signals: list[str] = []
        self._clashes: dict[str, list[int | None]] = {}
        self._bad_ports: set[tuple[str, str]] = set()
        self._bad_names: set[str] = set()

    # -- reporting ------------------------------------------------------------
    def change(self, element, what: str, why: str, rule: str) -> None:
        self.changes.append(Change(getattr(element, "sourceline", None), what, why, rule))

    def skip(self, element, what: str, why: str, rule: str) -> None:
        self.unmigrated.append(Unmigrated(getattr(element, "sourceline", None), what, why, rule))

    # -- document -------------------------------------------------------------
    def run(self) -> None:
        root = self.root
        fmt = root.get("BTCPP_format")
        if fmt == "4":
            self.v3 = False
        elif fmt not in (None, "3"):
            self.v3 = False
            self.skip(root, f'BTCPP_format="{fmt}"', "only v3 trees (no BTCPP_format, or \"3\") are migrated; "
                      "the unambiguous v3 renames were still applied", "format")
        else:
            signal = self.v4_signal()
            if signal:
                self.v3 = False
                why = (f"the tree has no BTCPP_format but already uses v4 constructs ({signal}), so it is "
                       "read as v4 and the v3 SubTree rules are not applied")
            else:
                why = "a v3 tree has no BTCPP_format; v4 needs BTCPP_format=\"4\" (BT.CPP warns without it)"
            if fmt == "3":
                root.set("BTCPP_format", "4")
                self.change(root, 'BTCPP_format="3" -> "4"', why, "format")
            else:
                items = list(root.attrib.items())
                root.attrib.clear()
                root.set("BTCPP_format", "4")
                for key, value in items:
                    root.set(key, value)
                self.change(root, 'added BTCPP_format="4" to <root>', why, "format")
        for child in _elements(root):
            if child.tag == "BehaviorTree":
                self.tree(child)
            elif child.tag == "TreeNodesModel":
                self.models(child)
        for name, lines in self._clashes.items():
            first = next((line for line in lines if line is not None), None)
            self.unmigrated.append(Unmigrated(
                first, f"custom node {name!r} ({len(lines)} occurrence{'s' if len(lines) != 1 else ''})",
                f"v4 has a built-in {name} ({BUILTINS.nodes[name].description.rstrip('.')}); registering a "
                "custom node of that name fails in v4: rename the node", "name-clash"))
        if self.v2_signals:
            self.unmigrated.append(Unmigrated(
                root.sourceline, "BT.CPP v2 constructs (" + ", ".join(sorted(set(self.v2_signals))) + ")",
                "in v2, Sequence and Fallback restarted from their first child at every tick (v3 and v4 call "
                "that ReactiveSequence and ReactiveFallback); they were left as Sequence and Fallback: check "
                "which behaviour the tree needs", "v2"))
        self.unmigrated.sort(key=lambda u: (u.line or 0))
        self.changes.sort(key=lambda c: (c.line or 0))

    def v4_signal(self) -> str | None:
        """A v4-only construct in a tree without BTCPP_format, unless v3 constructs appear too."""
        v4 = None
        for tree in self.root.findall("BehaviorTree"):
            for element in tree.iter():
                if not isinstance(element.tag, str):
                    continue
                type_id = element.get("ID") if element.tag in _NODE_TAGS else element.tag
                if type_id in _V3_SIGNAL_NODES or _V3_SIGNAL_ATTRIBUTES & set(element.attrib):
                    return None
                if v4 is None:
                    if type_id in _V4_SIGNAL_NODES and type_id not in self.declared:
                        v4 = f"{type_id} at line {element.sourceline}"
                    else:
                        attrs = sorted(_V4_SIGNAL_ATTRIBUTES & set(element.attrib))
                        if attrs:
                            v4 = f"{attrs[0]} at line {element.sourceline}"
        return v4

    # -- trees ----------------------------------------------------------------
    def tree(self, tree: etree._Element) -> None:
        tree_id = tree.get("ID")
        if self.v3 and tree_id and name_problem(tree_id) and tree_id not in self._bad_names:
            self._bad_names.add(tree_id)
            self.skip(tree, f"tree ID {tree_id!r}", f"v4 refuses it: {name_problem(tree_id)}", "name")
        for element in list(tree.iter()):
            if element is tree or not isinstance(element.tag, str):
                continue
            self.node(element)

    def node(self, element: etree._Element) -> None:
        tag = element.tag
        if tag == "SubTreePlus":
            self.subtree_plus(element)
            return
        if tag == "SubTree":
            if self.v3:
                self.v3_subtree(element)
            return
        explicit = tag in _NODE_TAGS
        type_id = element.get("ID") if explicit else tag
        if not type_id:
            return
        if self.v3 and not explicit:
            self.compact_id(element)
            if self.is_compact_subtree_call(element):
                self.compact_subtree(element)
                return
        original = type_id
        type_id = self.rename(element, type_id, explicit)
        if type_id in V3_REMOVED:
            self.skip(element, f"{type_id} (a v3 built-in that v4 removed)", V3_REMOVED[type_id], "removed")
        if not self.v3:
            return
        if original in V4_ONLY_BUILTINS:
            self._clashes.setdefault(original, []).append(element.sourceline)
        if name_problem(type_id) and type_id not in self._bad_names:
            self._bad_names.add(type_id)
            self.skip(element, f"node type {type_id!r}", f"v4 refuses the name: {name_problem(type_id)}", "name")
        self.v2_pointers(element)
        if type_id == "Parallel":
            self.parallel(element)
        self.port_names(element, type_id)

    def compact_id(self, element: etree._Element) -> None:
        if "ID" not in element.attrib:
            return
        value = element.get("ID")
        if "name" in element.attrib:
            _replace_attribute(element, "ID", [])
            self.change(element, f"<{element.tag}>: removed ID={_quote(value)}",
                        "v4 refuses ID on the compact form <Type .../>; v3 ignored it", "compact-id")
        else:
            _replace_attribute(element, "ID", [("name", value)])
            self.change(element, f"<{element.tag}>: ID={_quote(value)} -> name={_quote(value)}",
                        "v4 refuses ID on the compact form <Type .../>; v3 ignored it, and the value is kept as "
                        "the node's instance name", "compact-id")

    def is_compact_subtree_call(self, element: etree._Element) -> bool:
        """``<TreeID/>`` in BT.CPP 3.0-3.5 called the tree, unless a registered node had that name.

        Read as a node (left alone) when the file declares a node of that name,
        calls the tree with ``<SubTree ID=...>`` elsewhere, passes it a ``{key}``
        pointer (a SubTree's remapping values were plain key names in v3), or
        uses it inside the tree of the same name (a call there would recurse forever).
        """
        tag = element.tag
        if tag not in self.tree_ids or tag in V3_BUILTINS or tag in BUILTINS.nodes or tag in self.declared:
            return False
        if tag in self.explicit_calls or any(is_blackboard_pointer(v) for v in element.attrib.values()):
            return False
        tree = next((a for a in element.iterancestors() if a.tag == "BehaviorTree"), None)
        return tree is None or tree.get("ID") != tag

    def compact_subtree(self, element: etree._Element) -> None:
        tag = element.tag
        if _elements(element):
            self.skip(element, f"<{tag}> with children",
                      f"{tag} is a tree of this file, so v3 called it as a SubTree and ignored the children; "
                      f"write <SubTree ID=\"{tag}\"/> and move the children", "subtree")
            return
        items = list(element.attrib.items())
        element.attrib.clear()
        element.set("ID", tag)
        for key, value in items:
            element.set(key, value)
        element.tag = "SubTree"
        self.change(element, f'<{tag}/> -> <SubTree ID="{tag}"/>',
                    f"BT.CPP 3.0-3.5 called the tree {tag} when its ID was used as a tag; v4 needs <SubTree>",
                    "subtree")
        self.v3_subtree(element)

    def rename(self, element: etree._Element, type_id: str, explicit: bool) -> str:
        new, why, rule = None, "", "rename"
        if type_id in RENAMES:
            new = RENAMES[type_id]
            why = (f"{type_id} is the v3 name; v4 registers only {new}" if type_id == "SequenceStar"
                   else "v3's misspelt name; v4 registers only RetryUntilSuccessful")
        elif self.v3 and type_id in LEGACY_RENAMES and type_id not in self.declared:
            new, why = LEGACY_RENAMES[type_id]
            rule = "rename-legacy"
            if type_id != "ForceRunning":
                self.v2_signals.append(type_id)
        if new is None:
            return type_id
        if explicit:
            element.set("ID", new)
            self.change(element, f'<{element.tag} ID="{type_id}"> -> ID="{new}"', why, rule)
        else:
            element.tag = new
            self.change(element, f"<{type_id}> -> <{new}>", why, rule)
        return new

    def v2_pointers(self, element: etree._Element) -> None:
        for key, value in list(element.attrib.items()):
            inner = _v2_key(value)
            if inner is not None:
                element.set(key, "{" + inner + "}")
                self.change(element, f'{key}={_quote(value)} -> {_quote("{" + inner + "}")}',
                            "${key} is BT.CPP v2's blackboard pointer; v3 and v4 write {key} (v3 and v4 read "
                            "\"${key}\" as a literal string)", "v2-pointer")
                self.v2_signals.append("${key} pointers")

    def port_names(self, element: etree._Element, type_id: str) -> None:
        for key in element.attrib:
            if key in _V3_RESERVED or key in RESERVED_ATTRIBUTES or key.startswith("__"):
                continue
            problem = port_name_problem(key)
            if problem and (type_id, key) not in self._bad_ports:
                self._bad_ports.add((type_id, key))
                self.skip(element, f"port {type_id}.{key}",
                          f"v4 does not read it as a port ({problem}); rename the port in the node's C++ "
                          "providedPorts() and here", "port-name")

    def parallel(self, element: etree._Element) -> None:
        for old, new in (("success_threshold", "success_count"), ("failure_threshold", "failure_count")):
            if old not in element.attrib:
                continue
            if new in element.attrib:
                self.skip(element, f"Parallel {old}", f"both {old} and {new} are set; remove one", "parallel")
                continue
            _replace_attribute(element, old, [(new, element.get(old))])
            self.change(element, f"Parallel {old} -> {new}", f"v4 renamed the port {old} to {new} "
                        "(same meaning, negative values still count from the number of children)", "parallel")
        if "threshold" not in element.attrib:
            return
        raw = element.get("threshold")
        count = len(_elements(element))
        value = raw.strip()
        ok = is_blackboard_pointer(value) or (value.isdigit() and 1 <= int(value) <= count)
        if "success_count" in element.attrib or "failure_count" in element.attrib:
            self.skip(element, f"Parallel threshold={_quote(raw)}",
                      "threshold and success_count/failure_count are both set; remove one", "parallel")
        elif not ok:
            self.skip(element, f"Parallel threshold={_quote(raw)}",
                      f"v3 needed a threshold between 1 and the number of children ({count}); set success_count "
                      "and failure_count by hand", "parallel")
        else:
            _replace_attribute(element, "threshold", [("success_count", value), ("failure_count", "-1")])
            self.change(element, f'Parallel threshold={_quote(raw)} -> success_count={_quote(value)} '
                        'failure_count="-1"',
                        "BT.CPP 3.0-3.5's threshold is v4's success_count; v3 failed as soon as the threshold "
                        "could no longer be reached, which v4 does too, and failure_count=\"-1\" (all children) "
                        "keeps v4's default of failing at the first failure from changing that", "parallel")

    # -- SubTrees -------------------------------------------------------------
    def subtree_plus(self, element: etree._Element) -> None:
        element.tag = "SubTree"
        self.change(element, f'<SubTreePlus ID="{element.get("ID")}"> -> <SubTree>',
                    "v4's SubTree is v3's SubTreePlus; its attribute values are already v4-style", "subtree-plus")
        if "__autoremap" in element.attrib:
            if "_autoremap" in element.attrib:
                self.skip(element, "__autoremap", "both __autoremap and _autoremap are set; remove one",
                          "subtree-plus")
            else:
                _replace_attribute(element, "__autoremap", [("_autoremap", element.get("__autoremap"))])
                self.change(element, "__autoremap -> _autoremap", "v4 spells the attribute _autoremap",
                            "subtree-plus")
        if "__shared_blackboard" in element.attrib:
            value = element.get("__shared_blackboard")
            _replace_attribute(element, "__shared_blackboard", [])
            self.change(element, f"removed __shared_blackboard={_quote(value)}",
                        "v3's SubTreePlus never read __shared_blackboard (it only stored it as a constant in the "
                        "subtree's blackboard) and v4 ignores it; use _autoremap=\"true\" to share keys by name",
                        "subtree-plus")

    def v3_subtree(self, element: etree._Element) -> None:
        sub_id = element.get("ID")
        label = f'SubTree "{sub_id}"'
        shared = False
        if "__shared_blackboard" in element.attrib:
            value = element.get("__shared_blackboard")
            if value in _V3_TRUE:
                if "_autoremap" in element.attrib:
                    self.skip(element, f"{label} __shared_blackboard={_quote(value)}",
                              "_autoremap is set too; keep one of the two", "subtree")
                    return
                shared = True
                _replace_attribute(element, "__shared_blackboard", [("_autoremap", "true")])
                self.change(element, f'{label}: __shared_blackboard={_quote(value)} -> _autoremap="true"',
                            "v4 has no shared blackboard; _autoremap=\"true\" is the closest equivalent, not "
                            "identical: the subtree gets its own blackboard whose keys are remapped by name to the "
                            "parent's (v3 handed it the parent's blackboard itself)", "subtree")
            elif value in _V3_FALSE:
                _replace_attribute(element, "__shared_blackboard", [])
                self.change(element, f"{label}: removed __shared_blackboard={_quote(value)}",
                            "an isolated blackboard is v3's default and v4's only behaviour; v4 ignores the "
                            "attribute", "subtree")
            else:
                self.skip(element, f"{label} __shared_blackboard={_quote(value)}",
                          "v3 accepted only true/false (or 1/0) here; fix the value and migrate again", "subtree")
                return
        remapped, dropped = [], []
        for key, value in list(element.attrib.items()):
            if key in _V3_RESERVED or key in RESERVED_ATTRIBUTES:
                continue
            if port_name_problem(key):
                self.skip(element, f"{label} attribute {key}={_quote(value)}",
                          f"v3 remapped it, but v4 ignores it ({port_name_problem(key)}); rename the port",
                          "subtree")
                continue
            if shared:
                dropped.append(f"{key}={_quote(value)}")
                _replace_attribute(element, key, [])
                continue
            if is_blackboard_pointer(value):
                continue
            inner = _v2_key(value)
            if inner is None and (not value or "{" in value or "}" in value):
                self.skip(element, f"{label} attribute {key}={_quote(value)}",
                          "v3 read the value as the name of a parent key, which cannot be written as a v4 "
                          "{pointer}; write the remapping by hand", "subtree")
                continue
            new = "{" + (inner if inner is not None else value) + "}"
            element.set(key, new)
            note = " (it looks like a number, but v3 used it as a key name too)" if _NUMBER_RE.fullmatch(value) else ""
            remapped.append(f"{key}={_quote(value)} -> {_quote(new)}{note}")
        if remapped:
            self.change(element, f"{label}: " + ", ".join(remapped),
                        "a plain v3 SubTree's attribute values name keys of the parent blackboard; v4 reads a "
                        "plain value as a literal, so they become {key} pointers", "subtree")
        if dropped:
            self.change(element, f"{label}: removed " + ", ".join(dropped),
                        "v3 ignored port remapping on a SubTree sharing the parent's blackboard; kept, v4 would "
                        "remap these ports (and a literal value turns _autoremap off)", "subtree")

    # -- TreeNodesModel -------------------------------------------------------
    def models(self, models: etree._Element) -> None:
        ids = [e.get("ID") for e in _elements(models)]
        for entry in _elements(models):
            tag = entry.tag
            entry_id = entry.get("ID")
            if tag == "SubTreePlus":
                entry.tag = "SubTree"
                tag = "SubTree"
                self.change(entry, f'<TreeNodesModel> <SubTreePlus ID="{entry_id}"> -> <SubTree>',
                            "v4's SubTree is v3's SubTreePlus", "subtree-plus")
            if tag == "SubTree":
                for port in _elements(entry):
                    if port.tag in PORT_TAGS and port.get("name") in ("__shared_blackboard", "__autoremap"):
                        _remove_keeping_layout(port)
                        self.change(port, f'<TreeNodesModel> SubTree "{entry_id}": removed the port '
                                    f'{port.get("name")}',
                                    "Groot 1 listed the v3 attribute as a port; v4 does not accept the name as a "
                                    "port, and a model port with a default is passed to every call as a literal",
                                    "model")
                continue
            if tag == "Undefined" and not entry_id:
                _remove_keeping_layout(entry)
                self.change(entry, '<TreeNodesModel>: removed <Undefined ID=""/>',
                            "Groot 1's placeholder for an empty palette; it declares nothing", "model")
                continue
            if tag not in KIND_TAGS.values():
                what = f"<{tag}> in <TreeNodesModel>"
                if tag in PORT_TAGS:
                    what = f"<{tag} name={_quote(entry.get('name') or '')}> outside any node in <TreeNodesModel>"
                self.skip(entry, what, "not a node model entry; move it into its node's entry or remove it",
                          "model")
                continue
            if entry_id in RENAMES:
                new = RENAMES[entry_id]
                if new in ids:
                    _remove_keeping_layout(entry)
                    self.change(entry, f'<TreeNodesModel>: removed <{tag} ID="{entry_id}">',
                                f"the model declares {new} too, and v4 has only {new}", "rename")
                else:
                    entry.set("ID", new)
                    self.change(entry, f'<TreeNodesModel> <{tag} ID="{entry_id}"> -> ID="{new}"',
                                f"v4 registers only {new}", "rename")
                continue
            if not self.v3 or not entry_id:
                continue
            if entry_id in V4_ONLY_BUILTINS:
                self._clashes.setdefault(entry_id, []).append(entry.sourceline)
            for port in _elements(entry):
                port_name = port.get("name")
                if port.tag in PORT_TAGS and port_name and port_name_problem(port_name) \
                        and (entry_id, port_name) not in self._bad_ports:
                    self._bad_ports.add((entry_id, port_name))
                    self.skip(port, f"port {entry_id}.{port_name}",
                              f"v4 does not accept the port name ({port_name_problem(port_name)}); rename it in "
                              "the node's C++ providedPorts() and in the tree", "port-name")


# --------------------------------------------------------------------------- entry points
def _decode(data: bytes, encoding: str | None) -> tuple[str, str]:
    name = encoding or "utf-8"
    try:
        codecs.lookup(name)
    except LookupError:
        name = "utf-8"
    try:
        return data.decode(name), name
    except UnicodeDecodeError:
        return data.decode("utf-8", errors="replace"), "utf-8"


def migrate_text(text: str | bytes, source: str | None = None) -> MigrationResult:
    """Migrate one BT.CPP document; malformed XML raises :class:`BtgenError` (X001...)."""
    root = parse_xml(text, source=source)
    if isinstance(text, bytes):
        original, encoding = _decode(text, root.getroottree().docinfo.encoding)
    else:
        original, encoding = text, "utf-8"
    if root.tag != "root":
        raise BtgenError(error("X005", f"the document element is <{root.tag}>, not <root>; nothing to migrate",
                               file=source, line=root.sourceline))
    migrator = _Migrator(root, source)
    migrator.run()
    result = MigrationResult(original, original, migrator.changes, migrator.unmigrated, source, encoding,
                             "3" if migrator.v3 else "4")
    if migrator.changes:
        body = etree.tostring(root, encoding="unicode", with_tail=False)
        if "\r\n" in original:
            body = body.replace("\r\n", "\n").replace("\n", "\r\n")
        start, end = _prolog_end(original), _epilog_start(original)
        if start >= end:  # pragma: no cover - parse_xml guarantees a document element
            start, end = len(original), len(original)
        output = original[:start] + body + original[end:]
        result.text = _keep_unchanged_lines(original, output, source)
    return result


def _loose(line: str) -> str:
    return _LOOSE_RE.sub("", line)


_LOOSE_RE = re.compile(r"[\s'\"]")


def _marks(line: str) -> tuple[int, int]:
    return line.count("<"), line.count(">")


def _merge_block(old: list[str], new: list[str]) -> list[str]:
    """Pair each serialized line with the input lines it came from (a tag may span lines)."""
    out: list[str] = []
    i = 0
    for line in new:
        target = _marks(line)
        start, seen = i, (0, 0)
        while i < len(old) and seen != target and seen[0] <= target[0] and seen[1] <= target[1]:
            marks = _marks(old[i])
            seen = (seen[0] + marks[0], seen[1] + marks[1])
            i += 1
        if target == (0, 0) and i == start and i < len(old) and _marks(old[i]) == (0, 0):
            i += 1
        if seen != target:
            return new
        group = old[start:i]
        out.extend(group if _loose("".join(group)) == _loose(line) else [line])
    return out if i == len(old) else new


def _keep_unchanged_lines(original: str, output: str, source: str | None) -> str:
    """Undo lxml's normalization (``<A />`` -> ``<A/>``, quotes, spaces, tags split over lines).

    The original and the serialized lines are aligned (difflib); a differing
    block whose text is the same but for spacing and quote characters is taken
    from the input. The result is kept only if it parses to exactly the tree lxml
    wrote (compared canonically), else lxml's text is returned as it is.
    """
    before, after = original.split("\n"), output.split("\n")
    matcher = difflib.SequenceMatcher(None, before, after, autojunk=False)
    merged_lines: list[str] = []
    for op, i1, i2, j1, j2 in matcher.get_opcodes():
        old, new = before[i1:i2], after[j1:j2]
        if op == "equal" or (op == "replace" and _loose("".join(old)) == _loose("".join(new))):
            merged_lines.extend(old)
        elif op == "replace":
            merged_lines.extend(_merge_block(old, new))
        else:
            merged_lines.extend(new)
    merged = "\n".join(merged_lines)
    if merged == output:
        return output
    try:
        same = (etree.tostring(parse_xml(merged, source=source), method="c14n")
                == etree.tostring(parse_xml(output, source=source), method="c14n"))
    except BtgenError:
        same = False
    return merged if same else output


def migrate_file(path: str | Path) -> MigrationResult:
    """Migrate a file (read with the safe reader's size limit); nothing is written."""
    return migrate_text(read_file(path), source=str(path))
