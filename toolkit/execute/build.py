"""Instantiate a parsed document into an :class:`~.tree.ExecTree`, as BT.CPP's factory does.

The builder refuses exactly what ``createTreeFromText`` refuses at load time
(unknown node types, wrong child counts for a kind, ports the model does not
declare, literals that do not convert, type clashes on a blackboard key,
SubTree cycles, script syntax errors in ``_skipIf`` and friends) and leaves
to the tick what BT.CPP checks during the tick (an impossible Parallel
threshold, IfThenElse with four children). It is deliberately stricter than
BT.CPP in one way, shared with the validator: a number must be the whole
attribute value.

Nodes are created depth-first with each SubTree expanded in place, which is
the order of BT.CPP's UIDs (1, 2, ...), and get BT.CPP's ``fullPath``
(``Sub/Action::7``) besides the label path the validator reports
(``Main/Sequence/MoveTo[name]``).

Who implements a node, in order: a *stub* registered for its ``name``
attribute (``btgen tick``'s scripted leaves replace a node whatever its type),
a BT.CPP built-in, one of Nav2's control nodes, a palette leaf with a
registered skill. Anything else is an unknown node.
"""

from __future__ import annotations

from typing import Callable, Mapping

from ..builtins import BUILTINS, V3_RENAMES
from ..palette import NodeModel, Palette, PortModel
from ..porttypes import blackboard_key
from ..tree.model import Document, Node
from .blackboard import Blackboard, Entry, _type_of
from .clock import SimClock
from .errors import TreeBuildError
from .nodes.actions import ACTIONS
from .nodes.base import POST_CONDITIONS, PRE_CONDITIONS, TreeNode
from .nodes.controls import CONTROLS
from .nodes.decorators import DECORATORS
from .nodes.nav2 import NAV2, NAV2_MODELS
from .skills import SkillNode, SkillRegistry, skill_node_class
from .status import RUNNING
from .tree import ExecTree

BUILTIN_CLASSES: dict[str, type] = {**CONTROLS, **DECORATORS, **ACTIONS}
#: v3 names BT.CPP 4.10 still registers (SubTreePlus is gone)
ALIASES = {old: new for old, new in V3_RENAMES.items() if old != "SubTreePlus"}
MAX_NESTING = 256

StubFactory = Callable[..., TreeNode]


def build_tree(document: Document, palette: Palette | None = None, *, skills: SkillRegistry | None = None,
               stubs: Mapping[str, StubFactory] | None = None, main_tree: str | None = None,
               clock: SimClock | None = None, enums: Mapping[str, int] | None = None,
               blackboard: Mapping[str, object] | None = None) -> ExecTree:
    """Build the main tree of ``document``; raises :class:`TreeBuildError`."""
    return _Builder(document, palette, skills, stubs, clock, enums).build(main_tree, blackboard)


def build_tree_from_text(text: str, palette: Palette | None = None, **options) -> ExecTree:
    from ..tree.parse import parse_document

    return build_tree(parse_document(text), palette, **options)


def graft(tree: ExecTree, old: TreeNode, document: Document, element: Node, palette: Palette | None, *,
          skills: SkillRegistry | None = None, enums: Mapping[str, int] | None = None) -> TreeNode:
    """Build ``element`` (a node of ``document``) and put it where ``old`` is in the running ``tree``.

    The new subtree shares ``old``'s blackboard, clock and parent; its nodes get
    fresh UIDs after the tree's last and label paths under the parent's. ``old``
    (a leaf, or a subtree that leaves the tree whole) must not be RUNNING (the
    runtime validator grafts in place of a node that has just failed). SubTrees
    the element uses are looked up in ``document``.
    Raises :class:`TreeBuildError` when BT.CPP would refuse the subtree.
    """
    if old.status is RUNNING:
        raise TreeBuildError("cannot replace a RUNNING node", old.path, old.line)
    builder = _Builder(document, palette, skills, None, tree.clock, enums)
    builder.tree = tree
    builder.uid = max((node.uid for node in tree.nodes), default=0)
    parent = old.parent
    parent_path = old.path.rsplit("/", 1)[0] if "/" in old.path else ""
    prefix = old.full_path[: len(old.full_path) - len(old.full_path.rsplit("/", 1)[-1])]
    new = builder._node(element, prefix, old.blackboard, None, set(), 0, parent_path, "")
    if parent is None:
        tree.root = new
    else:
        new.parent = parent
        parent.children[parent.children.index(old)] = new
    gone = {id(node) for node in old.subtree()}
    tree.nodes[:] = [node for node in tree.nodes if id(node) not in gone]
    return new


class _Builder:
    def __init__(self, document: Document, palette: Palette | None, skills: SkillRegistry | None,
                 stubs: Mapping[str, StubFactory] | None, clock: SimClock | None,
                 enums: Mapping[str, int] | None):
        self.document = document
        self.palette = palette
        self.skills = skills or SkillRegistry()
        self.stubs = dict(stubs or {})
        self.tree = ExecTree(clock)
        self.tree.blackboard = Blackboard(clock=self.tree.clock, enums=dict(enums or {}))
        self.uid = 0

    # --- entry point ----------------------------------------------------------------
    def build(self, main_tree: str | None, initial: Mapping[str, object] | None) -> ExecTree:
        doc = self.document
        tree_id = main_tree or doc.main_tree_id()
        if tree_id is None:
            raise TreeBuildError(f"the file has {len(doc.trees)} BehaviorTrees and no main_tree_to_execute; "
                                 "name the one to run", line=doc.line)
        board = self.tree.blackboard
        for key, value in (initial or {}).items():
            board.set(key, value)
        self.tree.main_tree_id = tree_id
        self.tree.root = self._subtree(tree_id, "", "", board, None, set(), 0, tree_id)
        return self.tree

    def _tree_root(self, tree_id: str, line: int | None) -> Node:
        definition = self.document.tree(tree_id)
        if definition is None and len(self.document.trees) == 1 and self.document.trees[0].id is None:
            definition = self.document.trees[0]
        if definition is None:
            raise TreeBuildError(f"no BehaviorTree with ID {tree_id!r}", line=line)
        if definition.root is None:
            raise TreeBuildError(f"BehaviorTree {tree_id!r} must have exactly one root node",
                                 line=definition.line)
        return definition.root

    def _subtree(self, tree_id: str, instance: str, prefix: str, board: Blackboard, parent: TreeNode | None,
                 ancestors: set[str], depth: int, label_path: str) -> TreeNode:
        if tree_id in ancestors:
            raise TreeBuildError(f"recursive SubTree: {tree_id!r} includes itself (directly or indirectly)")
        root = self._tree_root(tree_id, None)
        # BT.CPP lists a subtree before building it, so the caller precedes what it contains.
        slot = len(self.tree.subtrees)
        self.tree.subtrees.append((tree_id, instance, None))
        node = self._node(root, prefix, board, parent, ancestors | {tree_id}, depth, label_path, instance)
        self.tree.subtrees[slot] = (tree_id, instance, node)
        return node

    # --- one element ------------------------------------------------------------------
    def _next_uid(self) -> int:
        self.uid += 1
        return self.uid

    def _node(self, element: Node, prefix: str, board: Blackboard, parent: TreeNode | None,
              ancestors: set[str], depth: int, parent_path: str, instance: str) -> TreeNode:
        if depth > MAX_NESTING:
            raise TreeBuildError(f"nesting deeper than {MAX_NESTING} levels", line=element.line)
        label_path = f"{parent_path}/{element.label}"
        if element.is_subtree:
            return self._subtree_node(element, prefix, board, parent, ancestors, depth, label_path, instance)
        type_id = element.type_id
        if not type_id:
            raise TreeBuildError(f"<{element.tag}> needs an ID attribute", label_path, element.line)
        type_id = ALIASES.get(type_id, type_id)
        name = element.attributes.get("name") or type_id
        stub = self.stubs.get(element.attributes.get("name") or "")
        model = self._model(type_id)
        if stub is not None:
            cls, kind, model = stub, "action", None
        else:
            cls, kind = self._implementation(type_id, model, element, label_path)
        uid = self._next_uid()
        full_path = prefix + name + (f"::{uid}" if name == type_id else "")
        ports = {k: v for k, v in element.attributes.items()
                 if k not in ("name", "ID") and not k.startswith("_")}
        if model is not None:
            self._check_ports(type_id, model, ports, board, label_path, element.line)
        kwargs = dict(ports=ports, model=model, blackboard=board, tree=self.tree, path=label_path,
                      full_path=full_path, uid=uid, line=element.line)
        if cls is SkillNode:
            skill = self.skills.create(type_id)
            node = skill_node_class(skill, kind)(name, type_id, skill=skill, kind=kind, **kwargs)
        else:
            node = cls(name, type_id, **kwargs)
        self._conditions(node, element, label_path)
        node.element = element
        self.tree.nodes.append(node)
        if parent is not None:
            node.parent = parent
            parent.children.append(node)
        if stub is not None:
            return node
        self._check_children(type_id, kind, element, label_path)
        for child in element.children:
            self._node(child, prefix, board, node, ancestors, depth + 1, label_path, instance)
        return node

    def _subtree_node(self, element: Node, prefix: str, board: Blackboard, parent: TreeNode | None,
                      ancestors: set[str], depth: int, label_path: str, instance: str) -> TreeNode:
        tree_id = element.attributes.get("ID")
        if not tree_id:
            raise TreeBuildError("<SubTree> needs an ID attribute", label_path, element.line)
        if element.children:
            raise TreeBuildError("<SubTree> must not have children", label_path, element.line)
        autoremap = _as_bool(element.attributes.get("_autoremap", "false"), label_path, element.line)
        child_board = Blackboard(board, autoremap=autoremap)
        remapping = {k: (f"{{{k}}}" if v == "{=}" else v) for k, v in element.attributes.items()
                     if k not in ("name", "ID") and not k.startswith("_")}
        subtree_model = self.document.models.get(tree_id)
        if subtree_model is not None and subtree_model.kind == "subtree" and not autoremap:
            for port_name, port in subtree_model.ports.items():
                if port_name not in remapping:
                    if port.default is None:
                        raise TreeBuildError(f"the model of SubTree {tree_id!r} declares the mandatory port "
                                             f"[{port_name}], which is not remapped", label_path, element.line)
                    remapping[port_name] = port.default
        for port_name, value in remapping.items():
            key = blackboard_key(value)
            if key is not None:
                child_board.add_remapping(port_name, key)
            else:
                literal = _literal_value(value)
                child_board._storage[port_name] = Entry(literal, _type_of(literal), 1, self.tree.clock.now_ms())
        uid = self._next_uid()
        name = element.attributes.get("name")
        node_name = name or tree_id
        full_path = prefix + node_name + (f"::{uid}" if node_name == tree_id else "")
        node = DECORATORS["SubTree"](node_name, "SubTree", ports=remapping, model=None, blackboard=board,
                                     tree=self.tree, path=label_path, full_path=full_path, uid=uid,
                                     line=element.line)
        node.subtree_id = tree_id
        self._conditions(node, element, label_path)
        self.tree.nodes.append(node)
        if parent is not None:
            node.parent = parent
            parent.children.append(node)
        subtree_path = (instance + "/" if instance else "") + (name or f"{tree_id}::{uid}")
        for _, existing, _ in self.tree.subtrees:
            if existing == subtree_path:
                raise TreeBuildError(f"two SubTrees have the same path {subtree_path!r}; give them distinct names",
                                     label_path, element.line)
        self._subtree(tree_id, subtree_path, subtree_path + "/", child_board, node, ancestors, depth + 1,
                      label_path)
        return node

    # --- models and implementations ------------------------------------------------------
    def _model(self, type_id: str) -> NodeModel | None:
        if self.palette is not None:
            model = self.palette.get(type_id)
            if model is not None:
                return model
        model = BUILTINS.get(type_id) or NAV2_MODELS.get(type_id)
        if model is not None:
            return model
        return self.document.models.get(type_id)

    def _implementation(self, type_id: str, model: NodeModel | None, element: Node, path: str) -> tuple[type, str]:
        if type_id in BUILTIN_CLASSES:
            cls = BUILTIN_CLASSES[type_id]
            return cls, getattr(cls, "kind", "action")
        if type_id in NAV2:
            return NAV2[type_id], NAV2[type_id].kind
        known = self.palette is not None and self.palette.get(type_id) is not None
        if type_id in self.skills:
            kind = model.kind if model is not None else "action"
            if kind not in ("action", "condition"):
                raise TreeBuildError(f"{type_id!r} is a {kind} node; skills implement leaves only", path, element.line)
            return SkillNode, kind
        if known:
            raise TreeBuildError(f"node {type_id!r} is in the palette but no skill implements it; "
                                 "register one, or script it with btgen tick --script", path, element.line)
        raise TreeBuildError(f"node not recognized: {type_id!r}", path, element.line)

    def _check_children(self, type_id: str, kind: str, element: Node, path: str) -> None:
        count = len(element.children)
        if kind == "decorator" and count != 1:
            raise TreeBuildError(f"the node {type_id!r} must have exactly 1 child", path, element.line)
        if kind == "control":
            if count == 0:
                raise TreeBuildError(f"the node {type_id!r} must have 1 or more children", path, element.line)
            if type_id == "TryCatch" and count < 2:
                raise TreeBuildError("the node 'TryCatch' must have at least 2 children", path, element.line)
            if type_id == "ReactiveSequence" and sum(c.type_id == "AsyncSequence" for c in element.children) > 1:
                raise TreeBuildError("a ReactiveSequence cannot have more than one async child (AsyncSequence)",
                                     path, element.line)
        if kind in ("action", "condition") and count:
            raise TreeBuildError(f"the node {type_id!r} must not have any child", path, element.line)

    def _check_ports(self, type_id: str, model: NodeModel, ports: dict[str, str], board: Blackboard,
                     path: str, line: int | None) -> None:
        for port_name, value in ports.items():
            port = model.ports.get(port_name)
            if port is None:
                raise TreeBuildError(f"a port named [{port_name}] is in the XML but not in the ports of {type_id!r}",
                                     path, line)
            key = port_name if value == "{=}" else blackboard_key(value)
            if key is None:
                problem = port.check_literal(value)
                if problem and port.type in ("int", "unsigned", "double", "bool", "NodeStatus"):
                    raise TreeBuildError(f"the port {port_name!r} with value {value!r} cannot be converted: {problem}",
                                         path, line)
                continue
            clash = board.declare(key, port.type, port.cpp_type)
            if clash:
                raise TreeBuildError(clash, path, line)

    def _conditions(self, node: TreeNode, element: Node, path: str) -> None:
        from .script import ScriptSyntaxError, parse_script

        def parse(attribute: str):
            source = element.attributes.get(attribute)
            if source is None:
                return None
            try:
                return parse_script(source)
            except ScriptSyntaxError as error:
                raise TreeBuildError(f"invalid script in {attribute}={source!r}: {error}", path,
                                     element.line) from error

        pre = [parse(a) for a in PRE_CONDITIONS]
        post = [parse(a) for a in POST_CONDITIONS]
        node.pre_scripts = pre if any(s is not None for s in pre) else None
        node.post_scripts = post if any(s is not None for s in post) else None


def _as_bool(text: str, path: str, line: int | None) -> bool:
    if text in ("1", "true", "True", "TRUE"):
        return True
    if text in ("0", "false", "False", "FALSE"):
        return False
    raise TreeBuildError(f"_autoremap={text!r} is not a boolean", path, line)


def _literal_value(text: str) -> object:
    """How BT.CPP 4.10 stores a SubTree's literal port: int, then double, else the string.

    ``from_chars`` reads ``inf``/``nan`` as doubles and refuses out-of-range
    reals (``1e400`` stays a string).
    """
    import math

    from ..porttypes import check_literal

    if text and "." not in text and "e" not in text and "E" not in text and check_literal(text, "int", (), "int64_t") is None:
        return int(text)
    if text and check_literal(text, "double") is None:
        number = float(text)
        if math.isfinite(number) or text.lower().lstrip("-") in ("inf", "infinity", "nan"):
            return number
    return text


__all__ = ["build_tree", "build_tree_from_text", "BUILTIN_CLASSES", "PortModel"]
