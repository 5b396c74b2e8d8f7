"""The inference-time validator: would BT.CPP 4.10 load this tree, and is it sane?

:func:`validate_document` mirrors, check for check, what BehaviorTree.CPP 4.10
does in ``XMLParser::loadFromText`` (``VerifyXML``) and ``instantiateTree``
(``createNodeFromXML``) when the palette's nodes are registered: unknown nodes,
unknown ports, literals that do not convert, child counts, tree IDs, SubTree
references and cycles, main-tree selection. Where it is stricter, it is so for
trees that BT.CPP loads but that fail or misbehave at their first tick, and each
such rule is listed in the README ("Where btgen is stricter than BT.CPP").

The prompt's action list (``actions``) narrows the palette: a node the prompt
did not offer is an error (V116), which is how action coherency is judged.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

from ..builtins import EXPLICIT_TAGS, V3_RENAMES
from ..errors import BtgenError, Diagnostic, error, warning
from ..palette import (KIND_TAGS, POSTCONDITIONS, PRECONDITIONS, NodeModel, Palette, name_problem,
                       port_name_problem)
from ..porttypes import check_literal, is_blackboard_pointer
from ..tree.extract import extract_candidate
from ..tree.model import Document, Node, TreeDef
from ..tree.parse import parse_document
from ..tree.xmlsafe import DEFAULT_LIMITS, Limits, read_file
from ..yamlspec import did_you_mean
from . import graph

_SCRIPT_ATTRIBUTES = PRECONDITIONS + POSTCONDITIONS
_V3_ATTRIBUTES = {"__shared_blackboard": "use _autoremap=\"true\" (v4)", "__autoremap": "use _autoremap (v4)"}


@dataclass
class ValidationOptions:
    """What to check beyond BT.CPP's own rules."""

    actions: frozenset[str] | None = None
    main_tree: str | None = None
    graph_checks: bool = True
    max_depth: int = 64
    max_nodes: int = 2000
    extract: bool = False
    #: the keys the blackboard holds before the first tick; None: unknown, so a key read before any
    #: node writes it may come from outside (G201, a warning); a set: any other such read fails at
    #: run time (G207, an error). A benchmark scenario starts from an empty one.
    blackboard_keys: frozenset[str] | None = None
    limits: Limits = DEFAULT_LIMITS
    #: the task in words; with it, a number on a port with a ``unit`` that the description states no
    #: such quantity for (V122, a warning: "below half" and ``min_battery="0.55"``)
    description: str | None = None


@dataclass
class Report:
    """The outcome for one input: diagnostics, and whether the tree is valid."""

    file: str | None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    extracted: bool = False
    document: Document | None = field(default=None, repr=False)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if not d.is_error]

    @property
    def valid(self) -> bool:
        return not self.errors

    def codes(self) -> list[str]:
        return [d.code for d in self.diagnostics]

    def to_dict(self) -> dict:
        return {"file": self.file, "valid": self.valid, "extracted": self.extracted,
                "errors": [d.to_dict() for d in self.errors],
                "warnings": [d.to_dict() for d in self.warnings]}


class _Checker:
    def __init__(self, doc: Document, palette: Palette, options: ValidationOptions):
        self.doc = doc
        self.palette = palette
        self.options = options
        self.source = doc.source
        self.out: list[Diagnostic] = []
        self.tree_ids = {t.id for t in doc.trees if t.id}
        self.models = {**doc.models}
        self._stated = None   # the description's quantities, read on first need (V122)
        self._stacks = None   # the description's stacking, read on first need (V123)
        self._attempts = None  # the description's attempt counts, read on first need (V124)

    # -- helpers --------------------------------------------------------------
    def err(self, code: str, message: str, line: int | None, path: str | None = None, hint: str | None = None):
        self.out.append(error(code, message, file=self.source, line=line, path=path, hint=hint))

    def warn(self, code: str, message: str, line: int | None, path: str | None = None, hint: str | None = None):
        self.out.append(warning(code, message, file=self.source, line=line, path=path, hint=hint))

    def model_for(self, type_id: str) -> NodeModel | None:
        # A document's own <TreeNodesModel> is metadata for Groot2: BT.CPP still
        # needs the node registered, so only the palette (and built-ins) count.
        return self.palette.get(type_id)

    # -- document level -------------------------------------------------------
    def run(self) -> list[Diagnostic]:
        doc = self.doc
        fmt = doc.format
        if fmt is None:
            self.warn("V110", "<root> has no BTCPP_format attribute; BT.CPP assumes v4 and prints a warning", doc.line)
        elif fmt != "4":
            self.warn("V113", f"BTCPP_format is {fmt!r}; these checks are for BT.CPP v4", doc.line)
        for other in doc.others:
            if other.tag == "TreeNodesModel":
                self.err("V119", "only a single <TreeNodesModel> is supported", other.line)
            else:
                self.warn("V119", f"<{other.tag}> under <root> is ignored by BT.CPP", other.line)
        for include in doc.includes:
            self.warn("V119", "<include> is not followed by the validator; validate the included file too",
                      include.line)
        if not doc.trees:
            self.err("V115", "the document defines no <BehaviorTree>", doc.line)
        root_children = doc.root_children or len(doc.trees)
        seen: dict[str, int | None] = {}
        for tree in doc.trees:
            self.check_tree_header(tree, root_children, seen)
        for tree in doc.trees:
            for child in tree.children:
                self.check_subtree_nodes(child, tree.id or "BehaviorTree")
        self.check_main_tree()
        self.check_subtree_graph()
        if self.options.description:
            self.check_retry_stated()
            self.check_detour_stated()
        if self.options.graph_checks and not any(d.is_error for d in self.out):
            self.out.extend(graph.check_document(doc, self.palette, self.models, self.options,
                                                 self.main_tree_id()))
        return self.out

    def check_tree_header(self, tree: TreeDef, root_children: int, seen: dict) -> None:
        if not tree.id:
            if root_children > 1:
                self.err("V106", "with several elements under <root>, each <BehaviorTree> needs an ID", tree.line)
        else:
            problem = name_problem(tree.id)
            if problem:
                self.err("V114", f"invalid tree ID: {problem}", tree.line)
            if self.palette.get(tree.id) is not None:
                self.err("V114", f"tree ID {tree.id!r} is the name of a registered node", tree.line)
            if tree.id in seen:
                self.err("V107", f"tree ID {tree.id!r} is defined twice (first at line {seen[tree.id]}); "
                                 "BT.CPP would silently keep the last one", tree.line)
            seen[tree.id] = tree.line
        if len(tree.children) != 1:
            self.err("V105", f"<BehaviorTree ID={tree.id!r}> must have exactly 1 child, has {len(tree.children)}",
                     tree.line)

    def main_tree_id(self) -> str | None:
        return self.options.main_tree or self.doc.main_tree_id()

    def check_main_tree(self) -> None:
        main = self.main_tree_id()
        if not self.doc.trees:
            return
        if main is None:
            self.err("V111", "several trees and no main_tree_to_execute: BT.CPP cannot choose the tree to run",
                     self.doc.line)
        elif main not in self.tree_ids and not (main == "BehaviorTree" and len(self.doc.trees) == 1):
            self.err("V111", f"main tree {main!r} is not defined in this file", self.doc.line,
                     hint=did_you_mean(main, self.tree_ids))

    def check_subtree_graph(self) -> None:
        import networkx as nx

        calls = nx.DiGraph()
        for tree in self.doc.trees:
            calls.add_node(tree.id or "BehaviorTree")
            for node, _ in tree.walk():
                if node.is_subtree and node.type_id in self.tree_ids:
                    calls.add_edge(tree.id or "BehaviorTree", node.type_id, line=node.line)
        for cycle in nx.simple_cycles(calls):
            first = cycle[0]
            target = cycle[1] if len(cycle) > 1 else cycle[0]
            line = calls.edges[first, target].get("line")
            loop = " -> ".join(cycle + [cycle[0]])
            self.err("V108", f"SubTree cycle: {loop}", line)
        main = self.main_tree_id()
        if main in calls:
            reachable = nx.descendants(calls, main) | {main}
            for tree in self.doc.trees:
                tid = tree.id or "BehaviorTree"
                if tid not in reachable and self.options.graph_checks:
                    self.warn("G206", f"tree {tid!r} is never reached from the main tree {main!r}", tree.line)

    # -- node level -----------------------------------------------------------
    def check_subtree_nodes(self, top: Node, tree_id: str) -> None:
        for node, path in top.walk(tree_id):
            self.check_node(node, path)

    def check_node(self, node: Node, path: str) -> None:
        tag = node.tag
        if tag in EXPLICIT_TAGS and not node.attributes.get("ID"):
            self.err("V114", f"<{tag}> needs the attribute ID", node.line, path)
            return
        if node.is_subtree:
            self.check_subtree_call(node, path)
            return
        type_id = node.type_id
        if tag in V3_RENAMES:
            self.err("V101", f"{tag!r} is a BT.CPP v3 node; v4 calls it {V3_RENAMES[tag]!r}", node.line, path,
                     hint="run `btgen migrate` to upgrade v3 trees")
            return
        if not node.is_explicit:
            problem = name_problem(tag)
            if problem:
                self.err("V114", problem, node.line, path)
                return
            if "ID" in node.attributes:
                self.err("V112", f"attribute ID is not allowed in the compact form <{tag}>", node.line, path)
        model = self.model_for(type_id)
        if model is None:
            known = self.palette.known_names()
            self.err("V101", f"node {type_id!r} is not in the palette or the BT.CPP built-ins", node.line, path,
                     hint=did_you_mean(type_id, known) or CODES_HINT["V101"])
            return
        if self.options.actions is not None and not model.builtin and type_id not in self.options.actions:
            self.err("V116", f"{type_id!r} is not in the prompt's action list", node.line, path,
                     hint="allowed: " + ", ".join(sorted(self.options.actions)))
        if node.is_explicit and KIND_TAGS.get(model.kind) != tag:
            self.warn("V117", f"<{tag} ID={type_id!r}>: {type_id} is a {model.kind}", node.line, path)
        count = len(node.children)
        if not model.accepts_children(count):
            self.err("V105", f"{type_id} must have {model.children_rule()}, has {count}", node.line, path)
        if type_id == "ReactiveSequence" and sum(c.type_id == "AsyncSequence" for c in node.children) > 1:
            self.err("V105", "a ReactiveSequence may have at most one AsyncSequence child; BT.CPP refuses the tree",
                     node.line, path)
        self.check_attributes(node, model, path)
        if type_id in ("Parallel", "ParallelAll"):
            self.check_parallel_thresholds(node, model, path)

    def check_attributes(self, node: Node, model: NodeModel, path: str) -> None:
        type_id = model.name
        for key, value in node.attributes.items():
            if key in ("ID",):
                continue
            if key == "name":
                if any(ord(c) < 32 and c not in "\t\n\r" or ord(c) == 127 for c in value):
                    self.err("V112", "the name attribute contains a control character", node.line, path)
                continue
            if key in _SCRIPT_ATTRIBUTES:
                self.check_script(key, value, node, path)
                continue
            if key == "_autoremap":
                self.warn("V112", "_autoremap only has an effect on <SubTree>", node.line, path)
                continue
            if key in _V3_ATTRIBUTES:
                self.warn("V120", f"{key} is a v3 attribute: {_V3_ATTRIBUTES[key]}", node.line, path)
                continue
            if port_name_problem(key):
                # BT.CPP keeps such attributes as "other attributes" and never reads them.
                self.warn("V112", f"attribute {key!r} is not a valid port name; BT.CPP ignores it", node.line, path)
                continue
            port = model.ports.get(key)
            if port is None:
                self.err("V102", f"{type_id} has no port {key!r}", node.line, path,
                         hint=did_you_mean(key, model.ports) or
                         (f"ports of {type_id}: {', '.join(model.ports)}" if model.ports else f"{type_id} has no ports"))
                continue
            if port.is_input and not is_blackboard_pointer(value) and value != "=":
                reason = port.check_literal(value)
                if reason:
                    self.err("V104", f"{type_id}.{key}: {reason}", node.line, path)
                elif model.builtin and (type_id, key) in _SCRIPT_PORTS:
                    self.check_script(f"{type_id}.{key}", value, node, path)
                elif self.options.description:
                    self.check_stated_number(type_id, port, model.builtin, value, node, path)
        if self.options.description:
            self.check_stated_stack(model, node, path)
            self.check_stated_attempts(model, node, path)
        for port in model.ports.values():
            if port.required and port.is_input and port.default is None and port.name not in node.attributes:
                self.err("V103", f"{type_id} needs the port {port.name!r}", node.line, path,
                         hint=port.description or None)
            elif self.options.description and port.unit and port.name not in node.attributes:
                self.check_stated_default(type_id, port, node, path)

    def stated_quantities(self) -> dict:
        """The quantities the description states (:func:`~toolkit.generators.quantities.described_quantities`),
        read once per document."""
        if self._stated is None:
            from ..generators.quantities import described_quantities

            self._stated = described_quantities(self.options.description or "")
        return self._stated

    def check_stated_number(self, type_id: str, port, builtin: bool, value: str, node: Node, path: str) -> None:
        """A number on a port with a unit that is none of the quantities the description states in
        that unit, when it states any (V122, a warning)."""
        from ..generators.quantities import is_stated, port_unit, stated_literals

        stated = stated_literals(self.stated_quantities(), port, builtin)
        try:
            number = float(value)
        except ValueError:
            return
        if stated and not is_stated(number, stated):
            self.warn("V122", f"{type_id}.{port.name}={value!r}, but the description states "
                      f"{' or '.join(stated)} ({port_unit(port, builtin)[0]})", node.line, path,
                      hint=CODES_HINT["V122"])

    def check_stated_stack(self, model: NodeModel, node: Node, path: str) -> None:
        """A Stack of two named cubes that is none of the stackings the description states, when
        it states any (V123, a warning: "the large red cube at the bottom, the medium green cube on
        it" and ``<Stack object="red_large" on="green_medium"/>``)."""
        from ..generators.stacks import LOWER, STACK, UPPER, read_stacks

        if model.name != STACK:
            return
        upper, lower = node.attributes.get(UPPER, ""), node.attributes.get(LOWER, "")
        if not upper or not lower or is_blackboard_pointer(upper) or is_blackboard_pointer(lower):
            return
        if self._stacks is None:
            # the cubes the palette's ports offer (a palette bound to a world), else those the document names
            cubes = set()
            for name in (UPPER, LOWER):
                port = model.ports.get(name)
                cubes |= set(getattr(port, "values", None) or ())
            for stack, _ in self.doc.walk() if not cubes else ():
                if stack.type_id == STACK:
                    cubes |= {stack.attributes.get(UPPER, ""), stack.attributes.get(LOWER, "")} - {""}
            self._stacks = read_stacks(self.options.description or "", sorted(cubes)).goals
        if self._stacks and (upper, lower) not in self._stacks:
            stated = ", ".join(f"{u} on {l}" for u, l in self._stacks)
            self.warn("V123", f"{STACK} puts {upper} on {lower}, but the description states {stated}",
                      node.line, path, hint=CODES_HINT["V123"])

    def stated_attempts(self) -> tuple[int, ...]:
        """The attempt counts the description states (:func:`~toolkit.generators.attempts.stated_attempts`),
        read once per document."""
        if self._attempts is None:
            from ..generators.attempts import stated_attempts

            self._attempts = stated_attempts(self.options.description or "")
        return self._attempts

    def check_stated_attempts(self, model: NodeModel, node: Node, path: str) -> None:
        """A retry whose count is none of the attempt counts the description states, when it states
        any (V124, a warning: "up to three times" and ``num_attempts="5"``)."""
        from ..generators.attempts import ATTEMPTS_PORT, RETRY

        value = node.attributes.get(ATTEMPTS_PORT, "")
        counts = self.stated_attempts() if model.name == RETRY and value.isdigit() else ()
        if counts and int(value) not in counts:
            stated = " or ".join(map(str, counts))
            self.warn("V124", f"{RETRY}.{ATTEMPTS_PORT}={value!r}, but the description states {stated} attempts",
                      node.line, path, hint=CODES_HINT["V124"])

    def check_retry_stated(self) -> None:
        """A document that retries nothing although the description states an attempt count (V124,
        a warning at the main tree: "look up to three times" and no ``RetryUntilSuccessful`` in any
        of its trees)."""
        from ..generators.attempts import RETRY, RETRYING

        counts = self.stated_attempts()
        if not counts or not self.doc.trees or any(node.type_id in RETRYING for node, _ in self.doc.walk()):
            return
        main = next((t for t in self.doc.trees if t.id == self.main_tree_id()), self.doc.trees[0])
        stated = " or ".join(map(str, counts))
        self.warn("V124", f"the description states {stated} attempts, but the tree retries nothing",
                  main.line, main.id or "BehaviorTree",
                  hint=f"wrap the step the task lets try again in <{RETRY} num_attempts=\"{counts[0]}\">")

    def check_detour_stated(self) -> None:
        """A step that the description says may fail and have a way round ("if it's jammed, go round
        by the north passage instead"), in none of whose elements it has one (V125, a warning at
        its first element: nothing goes on when it fails). The steps are the palette's actions,
        those of the action list when there is one (:func:`~toolkit.generators.detours.detour_targets`);
        the main tree is read, and the trees its SubTrees call."""
        from ..alternatives import without_way_round
        from ..generators.detours import detour_targets

        offered = [model for name, model in self.palette.nodes.items()
                   if self.options.actions is None or name in self.options.actions]
        targets = detour_targets(self.options.description or "", offered)
        trees = {tree.id: tree.root for tree in self.doc.trees if tree.id and tree.root is not None}
        main = trees.get(self.main_tree_id()) or (self.doc.trees[0].root if self.doc.trees else None)
        if not targets or main is None or any(d.code == "V108" for d in self.out):
            return   # nothing to check, or SubTrees that call each other round

        def children_of(node: Node) -> list[Node]:
            # a SubTree leads on to the tree it calls: a Fallback round the call covers its steps
            return [trees[node.type_id]] if node.is_subtree and node.type_id in trees else node.children

        lacking = without_way_round([main], lambda node: node.type_id, children_of, targets)
        paths = {id(node): path for node, path in self.doc.walk()}
        for node in lacking:
            self.warn("V125", f"the description gives {node.type_id} a way round, but the tree does not go "
                              f"on when it fails", node.line, paths.get(id(node)), hint=CODES_HINT["V125"])

    def check_stated_default(self, type_id: str, port, node: Node, path: str) -> None:
        """A port with a unit left out, whose default is none of the quantities the description
        states in that unit (V122, a warning: ``<IsBatteryLow/>`` for "under 25%" checks for 20%)."""
        from ..generators.quantities import default_differs, stated_literals

        stated = stated_literals(self.stated_quantities(), port)
        if default_differs(port, stated):
            self.warn("V122", f"{type_id}.{port.name} is left at its default {port.default}, but the description "
                      f"states {' or '.join(stated)} ({port.unit})", node.line, path, hint=CODES_HINT["V122"])

    def check_script(self, where: str, code: str, node: Node, path: str) -> None:
        """A script that BT.CPP would refuse to parse when it builds the tree (V121)."""
        if not code.strip():
            self.err("V121", f"{where} has an empty script", node.line, path)
            return
        from ..execute.script import check_script

        problem = check_script(code)
        if problem is not None:
            self.err("V121", f"{where}={code!r}: {problem.message}", node.line, path)

    def check_parallel_thresholds(self, node: Node, model: NodeModel, path: str) -> None:
        count = len(node.children)
        names = ("success_count", "failure_count") if model.name == "Parallel" else ("max_failures",)
        for key in names:
            raw = node.attributes.get(key, model.ports[key].default)
            if raw is None or is_blackboard_pointer(raw) or check_literal(raw, "int"):
                continue
            value = int(raw)
            threshold = max(count + value + 1, 0) if value < 0 else value
            if threshold > count:
                self.err("V118", f"{model.name} {key}={raw} needs {threshold} children, has {count}: it can never "
                                 f"{'succeed' if key == 'success_count' else 'fail'}", node.line, path)

    def check_subtree_call(self, node: Node, path: str) -> None:
        sub_id = node.type_id
        if node.children:
            self.err("V105", f"<SubTree ID={sub_id!r}> must not have children", node.line, path)
        problem = name_problem(sub_id)
        if problem:
            self.err("V114", f"invalid SubTree ID: {problem}", node.line, path)
            return
        if self.palette.get(sub_id) is not None:
            self.err("V114", f"SubTree ID {sub_id!r} is the name of a registered node", node.line, path)
        if sub_id not in self.tree_ids:
            self.err("V109", f"SubTree {sub_id!r} is not defined", node.line, path,
                     hint=did_you_mean(sub_id, self.tree_ids) or CODES_HINT["V109"])
        auto = node.attributes.get("_autoremap")
        if auto is not None and check_literal(auto, "bool"):
            self.err("V104", f"_autoremap must be true or false, not {auto!r}", node.line, path)
        for key in node.attributes:
            if key in _V3_ATTRIBUTES:
                self.warn("V120", f"{key} is a v3 attribute: {_V3_ATTRIBUTES[key]}", node.line, path)
            elif key in _SCRIPT_ATTRIBUTES:
                self.check_script(key, node.attributes[key], node, path)
        model = self.models.get(sub_id)
        if model is not None and model.kind == "subtree" and auto not in ("true", "True", "TRUE", "1"):
            for port in model.ports.values():
                if port.name not in node.attributes and port.default is None:
                    self.err("V103", f"SubTree {sub_id} declares the port {port.name!r} without a default, "
                                     "but it is not remapped", node.line, path)


#: built-in ports whose literal value is a script, parsed when BT.CPP builds the tree
_SCRIPT_PORTS = frozenset({("Script", "code"), ("ScriptCondition", "code"), ("Precondition", "if")})

from ..errors import CODES as _CODES  # noqa: E402

CODES_HINT = {code: hint for code, (_, hint) in _CODES.items()}


def validate_document(doc: Document, palette: Palette, options: ValidationOptions | None = None) -> list[Diagnostic]:
    """All diagnostics for a parsed document (errors and warnings)."""
    return _Checker(doc, palette, options or ValidationOptions()).run()


def validate_text(text: str | bytes, palette: Palette, source: str | None = None,
                  options: ValidationOptions | None = None) -> Report:
    """Validate raw text (a file, or a model's answer); never raises for bad input."""
    options = options or ValidationOptions()
    report = Report(source)
    if isinstance(text, bytes):
        try:
            decoded = text.decode("utf-8")
        except UnicodeDecodeError:
            decoded = None
    else:
        decoded = text
    payload: str | bytes = text
    # Text that starts like XML is parsed verbatim (so a DOCTYPE or trailing junk is
    # refused, never cut away); only other text goes through the extractor.
    if decoded is not None and not decoded.lstrip().startswith("<"):
        found = extract_candidate(decoded)
        if not found.found:
            report.diagnostics.append(error("X007", "no <root> ... </root> element in the text", file=source))
            if "<" not in decoded:
                return report
        elif found.extracted:
            report.extracted = True
            around = []
            if found.leading:
                around.append(f"{len(found.leading)} characters before")
            if found.trailing:
                around.append(f"{len(found.trailing)} characters after")
            message = f"tree taken from a {found.how}" + (f" ({', '.join(around)})" if around else "")
            report.diagnostics.append((warning if options.extract else error)("X008", message, file=source))
            payload = found.xml
        if not found.found:
            payload = decoded
    try:
        doc = parse_document(payload, source=source, limits=options.limits)
    except BtgenError as exc:
        report.diagnostics = [d for d in report.diagnostics if d.code != "X007"]
        report.diagnostics.extend(d.with_file(source) for d in exc.diagnostics)
        return report
    report.document = doc
    report.diagnostics.extend(validate_document(doc, palette, options))
    return report


def validate_file(path: str | Path, palette: Palette, options: ValidationOptions | None = None) -> Report:
    options = options or ValidationOptions()
    try:
        data = read_file(path, options.limits)
    except BtgenError as exc:
        return Report(str(path), list(exc.diagnostics))
    return validate_text(data, palette, source=str(path), options=options)


def validate_files(paths: Iterable[str | Path], palette: Palette,
                   options: ValidationOptions | None = None) -> list[Report]:
    return [validate_file(p, palette, options) for p in paths]
