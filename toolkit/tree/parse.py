"""XML text to :class:`~toolkit.tree.model.Document`, through the one safe parser."""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from ..errors import BtgenError, error
from ..palette import nodes_from_treenodesmodel
from .model import Document, Element, Node, TreeDef
from .xmlsafe import DEFAULT_LIMITS, Limits, parse_xml, read_file


def _attributes(element: etree._Element) -> dict[str, str]:
    return {str(k): str(v) for k, v in element.attrib.items()}


def _elements(parent: etree._Element):
    return (child for child in parent if isinstance(child.tag, str))


def _node(element: etree._Element) -> Node:
    # Iterative to keep deep (but within limits) trees off the Python stack.
    root = Node(element.tag, _attributes(element), [], element.sourceline)
    stack = [(element, root)]
    while stack:
        xml, node = stack.pop()
        for child in _elements(xml):
            child_node = Node(child.tag, _attributes(child), [], child.sourceline)
            node.children.append(child_node)
            stack.append((child, child_node))
    return root


def document_from_element(root: etree._Element, source: str | None = None) -> Document:
    if root.tag != "root":
        raise BtgenError(error("X005", f"the document element is <{root.tag}>, not <root>",
                               file=source, line=root.sourceline))
    doc = Document(_attributes(root), source=source, line=root.sourceline)
    models_seen = False
    for child in _elements(root):
        doc.root_children += 1
        if child.tag == "BehaviorTree":
            doc.trees.append(TreeDef(child.get("ID"), [_node(c) for c in _elements(child)],
                                     _attributes(child), child.sourceline))
        elif child.tag == "TreeNodesModel" and models_seen:
            # BT.CPP accepts one model per file; keep the extra one for the validator to report.
            doc.others.append(Element(child.tag, _attributes(child), child.sourceline))
        elif child.tag == "TreeNodesModel":
            models_seen = True
            models, problems = nodes_from_treenodesmodel(child, source)
            if problems:
                raise BtgenError(*problems)
            doc.models.update(models)
        elif child.tag == "include":
            doc.includes.append(Element("include", _attributes(child), child.sourceline))
        else:
            doc.others.append(Element(child.tag, _attributes(child), child.sourceline))
    return doc


def parse_document(text: str | bytes, source: str | None = None, limits: Limits = DEFAULT_LIMITS) -> Document:
    """Parse a BT.CPP XML document; user mistakes raise :class:`BtgenError`."""
    return document_from_element(parse_xml(text, source=source, limits=limits), source)


def parse_file(path: str | Path, limits: Limits = DEFAULT_LIMITS) -> Document:
    return parse_document(read_file(path, limits), source=str(path), limits=limits)
