""":class:`~toolkit.tree.model.Document` back to BT.CPP XML text.

The output is what BT.CPP and Groot2 write: two-space indentation, attributes in
their original order, the TreeNodesModel last. ``parse_document(serialize(d))``
equals ``d`` for every document the parser can produce (a Hypothesis property in
the tests).
"""

from __future__ import annotations

from lxml import etree

from ..palette import Palette, palette_to_treenodesmodel
from .model import Document, Node


def _append(parent: etree._Element, node: Node) -> None:
    stack = [(parent, node)]
    while stack:
        xml_parent, current = stack.pop(0)
        element = etree.SubElement(xml_parent, current.tag)
        for key, value in current.attributes.items():
            element.set(key, value)
        stack[0:0] = [(element, child) for child in current.children]


def to_element(doc: Document) -> etree._Element:
    root = etree.Element("root")
    for key, value in doc.attributes.items():
        root.set(key, value)
    for include in doc.includes:
        element = etree.SubElement(root, "include")
        for key, value in include.attributes.items():
            element.set(key, value)
    for tree in doc.trees:
        element = etree.SubElement(root, "BehaviorTree")
        for key, value in tree.attributes.items():
            element.set(key, value)
        for child in tree.children:
            _append(element, child)
    for other in doc.others:
        element = etree.SubElement(root, other.tag)
        for key, value in other.attributes.items():
            element.set(key, value)
    if doc.models:
        model_root = etree.fromstring(palette_to_treenodesmodel(Palette("models", dict(doc.models))).encode())
        root.append(model_root.find("TreeNodesModel"))
    return root


def serialize(doc: Document) -> str:
    root = to_element(doc)
    etree.indent(root, space="  ")
    return etree.tostring(root, encoding="unicode") + "\n"


def serialize_node(node: Node) -> str:
    """One node and its subtree as an XML fragment (for logs: a repair's before and after)."""
    holder = etree.Element("holder")
    _append(holder, node)
    element = holder[0]
    etree.indent(element, space="  ")
    return etree.tostring(element, encoding="unicode")
