"""Compile a palette into an XSD 1.0 schema for BT.CPP v4 trees.

Why a schema at all, when :mod:`toolkit.verify.validator` exists? Because XML
tooling speaks XSD: editors complete element and attribute names from it,
``xmllint --schema`` and CI pipelines check files with it, and constrained
decoders can be driven by it, all without running Python. The schema is a
*projection* of the validator onto what XSD 1.0 can say, and this docstring is
the honest list of where the two differ.

What the schema checks (the same way the validator does):

* structure: ``<root BTCPP_format="4">`` holding ``<BehaviorTree>`` and
  ``<include path=...>`` elements in any order and at most one
  ``<TreeNodesModel>`` anywhere among them; each ``<BehaviorTree>`` holds
  exactly one node;
* vocabulary: one element per node type (the 41 BT.CPP 4.10 built-ins from
  :data:`toolkit.builtins.BUILTINS` plus the palette's nodes), so an unknown
  node (V101) or an unknown attribute on a compact node (V102) is rejected;
* required ports (V103): required input ports without a default are
  ``use="required"``;
* literal types (V104): each typed port is the union of its literal type and
  BT.CPP's blackboard pointer (any value of three or more characters starting
  with ``{`` and ending with ``}``, the test ``isBlackboardPointer`` makes) and
  ``=``. Integers get their C++ bounds as a regular expression (``xs:integer``
  would also take ``+5`` and surrounding blanks, which the validator refuses),
  doubles the pattern :mod:`toolkit.porttypes` accepts (``inf``, ``nan``
  included), booleans and ``NodeStatus`` and enums their enumerations. Output
  ports take only a pointer or ``=`` (the validator's G202);
* child counts (V105): leaves are empty, decorators hold one node, controls
  ``min..max`` nodes per :attr:`NodeModel.min_children` / ``max_children``;
* empty scripts in ``_skipIf``/``_onSuccess``/... (V121), malformed tree and
  SubTree IDs (V114), duplicate IDs or ports inside ``<TreeNodesModel>``
  (P003).

What XSD 1.0 cannot express, so only the validator checks it:

* that a ``<SubTree ID>`` names a tree of the file (V109), SubTree cycles
  (V108), duplicate tree IDs (V107, the IDs could be ``xs:unique`` but BT.CPP's
  rule also involves ``main_tree_to_execute``), the main tree (V111), trees
  without an ID among several (V106), a file with no tree at all (V115);
* the explicit forms ``<Action ID="X" .../>``, ``<Condition>``, ``<Control>``,
  ``<Decorator>``: XSD 1.0 cannot make an element's attributes or children
  depend on the value of its ``ID`` (that needs XSD 1.1 assertions or
  conditional types), so there ``ID`` is required, every other attribute is
  skipped (``xs:anyAttribute processContents="skip"``) and the child count is
  the kind's default (leaves none, controls one or more, decorators one). The
  same holds for the port remappings of ``<SubTree>``;
* nodes declared only in the document's own ``<TreeNodesModel>`` (the
  validator accepts them; the schema knows only the palette);
* a ReactiveSequence with more than one AsyncSequence child (V105, a rule
  between siblings that BT.CPP enforces when it builds the tree; the schema
  counts a control's children, not their kinds);
* Parallel thresholds against the number of children (V118), blackboard data
  flow and the other graph checks (G201-G207), the prompt's action list
  (V116), explicit tags that disagree with the node's kind (V117, a warning).

Where the schema is stricter than the validator (which only warns there):
``BTCPP_format`` must be present and ``"4"`` (V110, V113), unknown elements
under ``<root>`` are refused (V119), attributes that are not valid port names
or are v3 leftovers (V112, V120) are unknown attributes, ``_autoremap`` is
accepted on ``<SubTree>`` only, and text inside a node (BT.CPP ignores it) is
refused, except blanks and comments.

Palette nodes whose name is not a valid XML element name, or is one of the
document's own tags (``Action``, ``SubTree``, ``root``...), cannot be written
in compact form at all; they are left out with a comment in the schema. Ports
named like a reserved attribute (``name``, ``ID``, ``_skipIf``...) or not
valid as a port name are never ports for BT.CPP and are left out likewise.

The output is deterministic: built-ins in catalog order, then the palette's
nodes in palette order.
"""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from ..builtins import BUILTINS, EXPLICIT_TAGS, RESERVED_NAMES
from ..palette import (KIND_TAGS, POSTCONDITIONS, PRECONDITIONS, NodeModel, Palette, PortModel,
                       port_name_problem)
from .. import porttypes

XS_NS = "http://www.w3.org/2001/XMLSchema"
_XS = "{%s}" % XS_NS

SCRIPT_ATTRIBUTES = PRECONDITIONS + POSTCONDITIONS
_RESERVED_ELEMENT_NAMES = frozenset(EXPLICIT_TAGS) | RESERVED_NAMES | {"root", "Root"}
_RESERVED_PORT_NAMES = frozenset(("name", "ID", "_autoremap") + SCRIPT_ATTRIBUTES)

#: BT.CPP's isBlackboardPointer: three or more characters, '{' first, '}' last.
POINTER_PATTERN = r"\{[\s\S]+\}"
#: Literal patterns, mirroring toolkit.porttypes (which is authoritative).
DOUBLE_PATTERN = (r"-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+\-]?[0-9]+)?"
                  r"|-?([iI][nN][fF]|[iI][nN][fF][iI][nN][iI][tT][yY]|[nN][aA][nN])")
BOOL_VALUES = ("0", "1", "true", "TRUE", "True", "false", "FALSE", "False")

# Characters Python's str.strip() removes that XML 1.0 can carry: a script made
# only of these is "empty" to the validator (V121).
_STRIP_CHARS = "".join(chr(c) for c in range(0x110000)
                       if chr(c).isspace() and (c in (0x9, 0xA, 0xD) or 0x20 <= c <= 0xD7FF or c >= 0xE000))
_SCRIPT_PATTERN = r"[\s\S]*[^" + "".join(
    {"\t": r"\t", "\n": r"\n", "\r": r"\r"}.get(ch, ch) for ch in _STRIP_CHARS) + r"][\s\S]*"
# name_problem(): no blanks, no <>&"'/\:*?|. and no control characters (the
# ones XML 1.0 can carry are tab, newline, carriage return and DEL).
_ID_CHARS_PATTERN = r"[^\s<>&" + '"' + r"'/\\:\*\?\|\." + "\x7f" + "]+"
_NOT_ROOT_PATTERN = r".{1,3}|.{5,}|[^rR].{3}|[rR][^o].{2}|[rR]o[^o].|[rR]oo[^t]"

_INT_TYPE_NAMES = {
    (-(2**31), 2**31 - 1): "bt.int32", (-(2**63), 2**63 - 1): "bt.int64",
    (-(2**15), 2**15 - 1): "bt.int16", (-128, 127): "bt.int8",
    (0, 2**32 - 1): "bt.uint32", (0, 2**63 - 1): "bt.uint63",
    (0, 2**16 - 1): "bt.uint16", (0, 255): "bt.uint8",
}


# --------------------------------------------------------------------------- regular expressions
def _digits_upto(limit: int) -> str:
    """An XSD regex for the integers 0..limit written without leading zeros."""
    text = str(limit)
    width = len(text)
    parts = []
    if width == 1:
        return f"[0-{text}]"
    parts.append("[0-9]")
    if width == 3:
        parts.append("[1-9][0-9]")
    elif width > 3:
        parts.append(f"[1-9][0-9]{{1,{width - 2}}}")
    for i, digit in enumerate(text):
        low = 1 if i == 0 else 0
        high = int(digit) - 1
        if high < low:
            continue
        rest = width - i - 1
        klass = str(low) if low == high else f"[{low}-{high}]"
        parts.append(text[:i] + klass + (f"[0-9]{{{rest}}}" if rest > 1 else "[0-9]" if rest == 1 else ""))
    parts.append(text)
    return "|".join(parts)


def integer_pattern(low: int, high: int) -> str:
    """An XSD regex accepting exactly what ``-?[0-9]+`` within [low, high] accepts.

    Leading zeros and ``-0`` are allowed, as :func:`toolkit.porttypes.check_literal`
    allows them. Both bounds must straddle zero (every C++ integer type does).
    """
    if not low <= 0 <= high:
        raise ValueError("integer bounds must include 0")
    positive = f"0*({_digits_upto(high)})"
    negative = f"-0*({_digits_upto(-low)})" if low < 0 else "-0+"
    return f"{positive}|{negative}"


def int_bounds(port: PortModel) -> tuple[int, int]:
    """The bounds :func:`toolkit.porttypes.check_literal` applies to an int/unsigned port."""
    base = "int" if port.type == "int" else "unsigned"
    table = porttypes._INT_BOUNDS  # the one table of C++ integer bounds
    return table.get(port.cpp_type or base, table[base])


# --------------------------------------------------------------------------- schema building
def _xml_name_ok(name: str) -> bool:
    if ":" in name:
        return False
    try:
        etree.Element(name)
    except ValueError:
        return False
    return True


class _Builder:
    def __init__(self, palette: Palette):
        self.palette = palette
        self.schema = etree.Element(_XS + "schema", nsmap={"xs": XS_NS})
        self.types: dict[str, etree._Element] = {}
        self.enum_types: dict[tuple[str, ...], str] = {}
        self.skipped: list[str] = []
        self.nodes: list[NodeModel] = []

    # -- helpers --------------------------------------------------------------
    @staticmethod
    def sub(parent, tag: str, **attributes) -> etree._Element:
        return etree.SubElement(parent, _XS + tag, {k: str(v) for k, v in attributes.items() if v is not None})

    def document(self, parent, text: str) -> None:
        text = " ".join((text or "").split())
        if text:
            annotation = self.sub(parent, "annotation")
            self.sub(annotation, "documentation").text = text

    def simple_type(self, name: str, *, base: str = "xs:string", patterns=(), enumeration=(),
                    union=(), doc: str = "") -> str:
        if name in self.types:
            return name
        element = self.sub(self.schema, "simpleType", name=name)
        self.document(element, doc)
        if union:
            self.sub(element, "union", memberTypes=" ".join(union))
        else:
            restriction = self.sub(element, "restriction", base=base)
            for value in enumeration:
                self.sub(restriction, "enumeration", value=value)
            for pattern in patterns:
                self.sub(restriction, "pattern", value=pattern)
        self.types[name] = element
        return name

    # -- shared types ---------------------------------------------------------
    def base_types(self) -> None:
        self.schema.append(etree.Comment(" shared simple types "))
        self.simple_type("bt.pointer", patterns=(POINTER_PATTERN, "="),
                         doc="A blackboard pointer {key} (BT.CPP: three or more characters, '{' first and '}' "
                             "last) or '=' (the entry named like the port). The only values of an output port.")
        self.simple_type("bt.id0", patterns=(_ID_CHARS_PATTERN,),
                         doc="Characters BT.CPP allows in a node type or tree ID.")
        self.simple_type("bt.id", base="bt.id0", patterns=(_NOT_ROOT_PATTERN,),
                         doc="A tree or node ID: no blanks, no <>&\"'/\\:*?|. and not Root/root.")
        self.simple_type("bt.script", patterns=(_SCRIPT_PATTERN,),
                         doc="A BT.CPP script; it may not be empty or blank.")
        self.simple_type("bt.blank", patterns=(r"\s*",), doc="No text: BT.CPP ignores text inside nodes.")
        self.simple_type("bt.bool.literal", enumeration=BOOL_VALUES)
        self.simple_type("bt.bool", union=("bt.bool.literal", "bt.pointer"),
                         doc="A boolean literal or a blackboard pointer.")
        self.simple_type("bt.double.literal", patterns=(DOUBLE_PATTERN,))
        self.simple_type("bt.double", union=("bt.double.literal", "bt.pointer"),
                         doc="A floating-point literal (inf and nan included) or a blackboard pointer.")
        self.simple_type("bt.NodeStatus.literal", enumeration=porttypes.NODE_STATUS_VALUES)
        self.simple_type("bt.NodeStatus", union=("bt.NodeStatus.literal", "bt.pointer"),
                         doc="A NodeStatus or a blackboard pointer.")
        self.simple_type("bt.format", enumeration=("4",))

    def int_type(self, port: PortModel) -> str:
        low, high = int_bounds(port)
        name = _INT_TYPE_NAMES.get((low, high), f"bt.int_{low}_{high}".replace("-", "m"))
        if name not in self.types:
            self.simple_type(name + ".literal", patterns=(integer_pattern(low, high),))
            self.simple_type(name, union=(name + ".literal", "bt.pointer"),
                             doc=f"An integer in [{low}, {high}] or a blackboard pointer.")
        return name

    def port_type(self, node: NodeModel, port: PortModel) -> str:
        """The simpleType of a port's attribute, mirroring validator.check_attributes."""
        if not port.is_input:
            return "bt.pointer"
        kind = port.type
        if kind in ("int", "unsigned"):
            return self.int_type(port)
        if kind == "double":
            return "bt.double"
        if kind == "bool":
            return "bt.bool"
        if kind == "NodeStatus":
            return "bt.NodeStatus"
        if port.values:
            name = self.enum_types.get(port.values)
            if name is None:
                name = f"enum.{node.name}.{port.name}"
                self.enum_types[port.values] = name
                self.simple_type(name + ".literal", enumeration=port.values)
                self.simple_type(name, union=(name + ".literal", "bt.pointer"),
                                 doc="One of: " + ", ".join(port.values) + "; or a blackboard pointer.")
            return name
        return "xs:string"

    def common_attributes(self) -> None:
        group = self.sub(self.schema, "attributeGroup", name="bt.common")
        self.document(group, "Attributes every node accepts: name and the pre/post-condition scripts.")
        self.sub(group, "attribute", name="name", type="xs:string")
        for attribute in SCRIPT_ATTRIBUTES:
            self.sub(group, "attribute", name=attribute, type="bt.script")

    # -- nodes ----------------------------------------------------------------
    def collect_nodes(self) -> None:
        nodes = dict(BUILTINS.nodes)
        nodes.update(self.palette.nodes)  # the palette's own model wins, as in Palette.get
        for name, node in nodes.items():
            if name in _RESERVED_ELEMENT_NAMES:
                self.skipped.append(f"{name} (a tag of the document itself)")
            elif not _xml_name_ok(name):
                self.skipped.append(f"{name} (not a valid XML element name)")
            else:
                self.nodes.append(node)

    def children(self, parent, low: int, high: int | None) -> None:
        if high == 0:
            return
        self.sub(parent, "group", ref="anyNode", minOccurs=low if low != 1 else None,
                 maxOccurs="unbounded" if high is None else (high if high != 1 else None))

    def leaf_content(self, complex_type) -> etree._Element:
        """No child nodes; blanks and comments only (the attributes go on the extension)."""
        content = self.sub(complex_type, "simpleContent")
        return self.sub(content, "extension", base="bt.blank")

    def node_type(self, node: NodeModel) -> None:
        complex_type = self.sub(self.schema, "complexType", name=f"node.{node.name}")
        rule = node.children_rule()
        origin = "BT.CPP built-in" if node.builtin else "palette"
        self.document(complex_type, f"{node.kind} ({origin}, {rule}). {node.description}")
        if node.max_children == 0:
            holder = self.leaf_content(complex_type)
        else:
            self.children(complex_type, node.min_children, node.max_children)
            holder = complex_type
        for port in node.ports.values():
            if port.name in _RESERVED_PORT_NAMES or port_name_problem(port.name) or not _xml_name_ok(port.name):
                holder.append(etree.Comment(f" port {port.name!r} left out: BT.CPP never reads it as a port "))
                continue
            required = port.required and port.is_input and port.default is None
            attribute = self.sub(holder, "attribute", name=port.name, type=self.port_type(node, port),
                                 use="required" if required else None)
            text = f"{port.direction} port, type {port.cpp_type or port.type}"
            if port.default is not None:
                text += f", default {port.default!r}"
            self.document(attribute, f"{text}. {port.description}")
        self.sub(holder, "attributeGroup", ref="bt.common")

    def explicit_types(self) -> None:
        self.schema.append(etree.Comment(
            " explicit forms: XSD 1.0 cannot tie attributes to the ID, so they are skipped "))
        for tag, kind in (("Action", "action"), ("Condition", "condition"),
                          ("Control", "control"), ("Decorator", "decorator")):
            complex_type = self.sub(self.schema, "complexType", name=f"explicit.{tag}")
            self.document(complex_type, f"<{tag} ID=\"Type\" .../>: any {kind} in explicit form; its ports "
                                        "are not checked by the schema.")
            if kind in ("action", "condition"):
                holder = self.leaf_content(complex_type)
            else:
                self.children(complex_type, 1, None if kind == "control" else 1)
                holder = complex_type
            self.sub(holder, "attribute", name="ID", type="bt.id", use="required")
            self.sub(holder, "attributeGroup", ref="bt.common")
            self.sub(holder, "anyAttribute", processContents="skip")
        complex_type = self.sub(self.schema, "complexType", name="subtree.call")
        self.document(complex_type, "<SubTree ID=\"Tree\"/>: runs another tree of the file; other attributes "
                                    "remap its ports.")
        holder = self.leaf_content(complex_type)
        self.sub(holder, "attribute", name="ID", type="bt.id", use="required")
        self.sub(holder, "attribute", name="_autoremap", type="bt.bool.literal")
        self.sub(holder, "attributeGroup", ref="bt.common")
        self.sub(holder, "anyAttribute", processContents="skip")

    def any_node_group(self) -> None:
        group = self.sub(self.schema, "group", name="anyNode")
        self.document(group, "Any node: the compact form of every node type, SubTree and the explicit forms.")
        choice = self.sub(group, "choice")
        for node in self.nodes:
            self.sub(choice, "element", name=node.name, type=f"node.{node.name}")
        self.sub(choice, "element", name="SubTree", type="subtree.call")
        for tag in ("Action", "Condition", "Control", "Decorator"):
            self.sub(choice, "element", name=tag, type=f"explicit.{tag}")

    # -- document -------------------------------------------------------------
    def models_type(self) -> None:
        port = self.sub(self.schema, "complexType", name="model.port")
        self.document(port, "A port of a modelled node; the text is its description.")
        extension = self.sub(self.sub(port, "simpleContent"), "extension", base="xs:string")
        self.sub(extension, "attribute", name="name", type="xs:string", use="required")
        self.sub(extension, "attribute", name="type", type="xs:string")
        self.sub(extension, "attribute", name="default", type="xs:string")

        metadata = self.sub(self.schema, "complexType", name="model.metadata")
        sequence = self.sub(metadata, "sequence")
        item = self.sub(sequence, "element", name="Metadata", minOccurs=0, maxOccurs="unbounded")
        self.sub(self.sub(item, "complexType"), "anyAttribute", processContents="skip")

        entry = self.sub(self.schema, "complexType", name="model.entry")
        self.document(entry, "One node model of a <TreeNodesModel> (the Groot2 / BT.CPP format).")
        choice = self.sub(entry, "choice", minOccurs=0, maxOccurs="unbounded")
        for tag in ("input_port", "output_port", "inout_port", "bidirectional_port"):
            self.sub(choice, "element", name=tag, type="model.port")
        self.sub(choice, "element", name="description", type="xs:string")
        self.sub(choice, "element", name="MetadataFields", type="model.metadata")
        self.sub(entry, "attribute", name="ID", type="bt.id", use="required")
        self.sub(entry, "attribute", name="editable", type="bt.bool.literal")
        models = self.sub(self.schema, "complexType", name="model.list")
        self.document(models, "<TreeNodesModel>: node models for Groot2; BT.CPP reads the SubTree ones.")
        choice = self.sub(models, "choice", minOccurs=0, maxOccurs="unbounded")
        for tag in KIND_TAGS.values():
            element = self.sub(choice, "element", name=tag, type="model.entry")
            unique = self.sub(element, "unique", name=f"uniquePort.{tag}")
            self.sub(unique, "selector", xpath="input_port|output_port|inout_port|bidirectional_port")
            self.sub(unique, "field", xpath="@name")

    def root_element(self) -> None:
        tree = self.sub(self.schema, "complexType", name="tree")
        self.document(tree, "<BehaviorTree ID=\"Name\">: exactly one node.")
        self.sub(tree, "group", ref="anyNode")
        self.sub(tree, "attribute", name="ID", type="bt.id")

        include = self.sub(self.schema, "complexType", name="include")
        self.document(include, "<include path=\"other.xml\"/>: loads the trees of another file.")
        self.sub(include, "attribute", name="path", type="xs:string", use="required")
        self.sub(include, "attribute", name="ros_pkg", type="xs:string")

        group = self.sub(self.schema, "group", name="treesOrIncludes")
        choice = self.sub(group, "choice")
        self.sub(choice, "element", name="BehaviorTree", type="tree")
        self.sub(choice, "element", name="include", type="include")

        root = self.sub(self.schema, "element", name="root")
        self.document(root, f"A BT.CPP v4 document for the palette {self.palette.name!r}.")
        complex_type = self.sub(root, "complexType")
        sequence = self.sub(complex_type, "sequence")
        # (tree|include)*, (TreeNodesModel, (tree|include)*)? : the model anywhere, at most once,
        # written so that the content model stays deterministic (Unique Particle Attribution).
        self.sub(sequence, "group", ref="treesOrIncludes", minOccurs=0, maxOccurs="unbounded")
        after = self.sub(sequence, "sequence", minOccurs=0)
        models = self.sub(after, "element", name="TreeNodesModel", type="model.list")
        unique = self.sub(models, "unique", name="uniqueModelID")
        self.sub(unique, "selector", xpath="*")
        self.sub(unique, "field", xpath="@ID")
        self.sub(after, "group", ref="treesOrIncludes", minOccurs=0, maxOccurs="unbounded")
        self.sub(complex_type, "attribute", name="BTCPP_format", type="bt.format", use="required")
        self.sub(complex_type, "attribute", name="main_tree_to_execute", type="xs:string")

    def build(self) -> str:
        from .. import __version__

        self.collect_nodes()
        source = Path(self.palette.source).name if self.palette.source else "(in memory)"
        header = (f" Generated by btgen {__version__} (`btgen xsd`) from the palette {self.palette.name!r} "
                  f"({source}): {len(self.nodes)} node types, {len(BUILTINS.nodes)} of them BT.CPP 4.10 "
                  "built-ins. Do not edit; regenerate it. XSD 1.0 cannot check everything "
                  "`btgen validate` does (SubTree IDs, cycles, blackboard flow, thresholds, ports of the "
                  "explicit forms): see toolkit/verify/xsd.py. ")
        self.schema.append(etree.Comment(header.replace("--", "- -")))
        for name in self.skipped:
            self.schema.append(etree.Comment(f" left out: {name} ".replace("--", "- -")))
        self.base_types()
        self.common_attributes()
        self.root_element()
        self.models_type()
        self.any_node_group()
        self.explicit_types()
        for kind in ("control", "decorator", "action", "condition", "subtree"):
            nodes = [n for n in self.nodes if n.kind == kind]
            if nodes:
                self.schema.append(etree.Comment(f" {kind} nodes "))
            for node in nodes:
                self.node_type(node)
        # Every simpleType first, in the order they were created, for readability.
        for element in self.types.values():
            self.schema.remove(element)
        position = 1 + len(self.skipped)
        for offset, element in enumerate(self.types.values()):
            self.schema.insert(position + 1 + offset, element)
        etree.indent(self.schema, space="  ")
        # ASCII with character references, so that the blanks of bt.script stay visible.
        text = etree.tostring(self.schema, encoding="us-ascii", xml_declaration=False).decode("ascii")
        return '<?xml version="1.0" encoding="UTF-8"?>\n' + text + "\n"


def compile_xsd(palette: Palette) -> str:
    """An XSD 1.0 schema (text) for BT.CPP v4 trees over the built-ins and ``palette``."""
    return _Builder(palette).build()


def node_type_count(palette: Palette) -> int:
    """How many node types :func:`compile_xsd` gives an element of their own."""
    builder = _Builder(palette)
    builder.collect_nodes()
    return len(builder.nodes)
