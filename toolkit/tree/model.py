"""The tree model: a BT.CPP v4 XML document as plain, comparable data.

A :class:`Node` keeps the element exactly as written (tag and attributes in
order), so compact ``<MoveTo location="dock"/>`` and explicit
``<Action ID="MoveTo" location="dock"/>`` stay distinguishable and serialize
back unchanged; :attr:`Node.type_id` gives the node type either way. Line
numbers are carried for diagnostics but ignored by equality, so that
``parse(serialize(doc)) == doc``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator

from ..builtins import EXPLICIT_TAGS
from ..palette import NodeModel, RESERVED_ATTRIBUTES


@dataclass
class Node:
    tag: str
    attributes: dict[str, str] = field(default_factory=dict)
    children: list["Node"] = field(default_factory=list)
    line: int | None = field(default=None, compare=False)

    @property
    def is_explicit(self) -> bool:
        return self.tag in EXPLICIT_TAGS and self.tag != "SubTree"

    @property
    def is_subtree(self) -> bool:
        return self.tag == "SubTree"

    @property
    def type_id(self) -> str | None:
        """The node type (or, for ``<SubTree>``, the referenced tree ID)."""
        if self.tag in EXPLICIT_TAGS:
            return self.attributes.get("ID")
        return self.tag

    @property
    def name(self) -> str | None:
        return self.attributes.get("name")

    @property
    def label(self) -> str:
        """How the node is named in a path: ``Type`` or ``Type[name]``."""
        base = self.type_id or self.tag
        if self.is_subtree:
            base = f"SubTree:{base}"
        return f"{base}[{self.name}]" if self.name else base

    def port_attributes(self) -> dict[str, str]:
        """Attributes that are port assignments (not name, ID, or reserved ones)."""
        return {k: v for k, v in self.attributes.items() if k not in RESERVED_ATTRIBUTES}

    def walk(self, path: str = "") -> Iterator[tuple["Node", str]]:
        """Depth-first (pre-order) nodes with their paths, e.g. ``Main/Sequence/MoveTo``."""
        here = f"{path}/{self.label}" if path else self.label
        yield self, here
        for child in self.children:
            yield from child.walk(here)


@dataclass
class TreeDef:
    """One ``<BehaviorTree>`` element; ``children`` should hold exactly one root node."""

    id: str | None
    children: list[Node] = field(default_factory=list)
    attributes: dict[str, str] = field(default_factory=dict)
    line: int | None = field(default=None, compare=False)

    @property
    def root(self) -> Node | None:
        return self.children[0] if len(self.children) == 1 else None

    def walk(self) -> Iterator[tuple[Node, str]]:
        prefix = self.id or "BehaviorTree"
        for child in self.children:
            yield from child.walk(prefix)


@dataclass
class Element:
    """A child of ``<root>`` that is neither a tree nor the model: kept, reported."""

    tag: str
    attributes: dict[str, str] = field(default_factory=dict)
    line: int | None = field(default=None, compare=False)


@dataclass
class Document:
    """A whole ``<root>`` document."""

    attributes: dict[str, str] = field(default_factory=dict)
    trees: list[TreeDef] = field(default_factory=list)
    models: dict[str, NodeModel] = field(default_factory=dict)
    includes: list[Element] = field(default_factory=list)
    others: list[Element] = field(default_factory=list)
    source: str | None = field(default=None, compare=False)
    line: int | None = field(default=None, compare=False)
    #: element children of <root> as written (BT.CPP's rule for tree IDs counts them all)
    root_children: int = field(default=0, compare=False)

    @property
    def format(self) -> str | None:
        return self.attributes.get("BTCPP_format")

    @property
    def main_tree_to_execute(self) -> str | None:
        return self.attributes.get("main_tree_to_execute")

    def tree(self, tree_id: str) -> TreeDef | None:
        for tree in self.trees:
            if tree.id == tree_id:
                return tree
        return None

    def main_tree_id(self) -> str | None:
        """The tree BT.CPP would execute: main_tree_to_execute, or the only tree."""
        if self.main_tree_to_execute:
            return self.main_tree_to_execute
        if len(self.trees) == 1:
            return self.trees[0].id or "BehaviorTree"
        return None

    def walk(self) -> Iterator[tuple[Node, str]]:
        for tree in self.trees:
            yield from tree.walk()
