"""Read and write ``.btlog`` files, the replay logs of BehaviorTree.CPP's ``FileLogger2``.

Groot2 opens these files to replay a run. This module writes them from what our
executor knows about a tree (:func:`log_tree` turns an instantiated
:class:`~toolkit.execute.tree.ExecTree` into a :class:`LogTree`) and its status
transitions, and reads them back (:func:`read_btlog`), including files BT.CPP
itself wrote.

What is byte-identical to BT.CPP, and what is not
=================================================

Checked against files written by BT.CPP 4.8.2 (the ``behaviortreepy`` 0.1.4
bindings; see ``tests/test_btlog.py``):

* The file layout (below) is BT.CPP's byte for byte: given BT.CPP's own XML
  string and transitions, :class:`BtlogWriter` writes BT.CPP's file.
* The ``<BehaviorTree>`` sections of :func:`tree_xml` (node elements, names,
  ``_uid``, ``_fullpath``, port attributes in BT.CPP's order, default values
  filled in, scripts, escaping, indentation) are BT.CPP's byte for byte, for a
  tree whose nodes are described faithfully and whose models have BT.CPP's port
  names, directions and defaults. (The order in which a node's filled-in
  defaults are written also depends on the order its model declares its ports
  in; our catalog reproduces BT.CPP's wherever the tests looked.)
* The ``<TreeNodesModel>`` section is *not* BT.CPP's text. Its models are ours:
  the built-ins come from the project's catalog (:data:`toolkit.builtins.BUILTINS`,
  ``toolkit/data/btcpp_builtins.yaml``, which follows BT.CPP 4.10), the custom
  nodes from the palette. It has the same layout as BT.CPP's, and for the
  built-ins the same IDs, kinds, port names and port directions as BT.CPP
  4.8.2, except that our catalog has ``TryCatch`` (registered only from 4.10)
  and has no ``SubTree`` entry (the catalog reserves that name but does not
  model it; BT.CPP lists it with its ``_autoremap`` port). Defaults and port
  descriptions are our catalog's. Port types are our canonical types spelled in
  C++ (:meth:`toolkit.palette.PortModel.export_type`: ``std::string``,
  ``unsigned int``, ``BT::NodeStatus``, ...), and an untyped (``any``) port has
  no ``type`` attribute; BT.CPP writes the C++ type it was declared with, which
  for our ``any`` ports may be ``BT::AnyTypeAllowed``, ``BT::Any`` or, in 4.8.2,
  the queue type of ``LoopInt`` and its siblings. The order of the ports within
  a model follows from our declared order (see below), so it can differ from
  BT.CPP's as well.
* From a :class:`LogTree` built by :func:`log_tree`, two SubTree details
  differ, because the executor keeps only the resolved remapping: a ``{=}``
  remapping is written as ``{port}``, and ports that a subtree model in the
  document's ``<TreeNodesModel>`` supplies by default are written as well
  (BT.CPP writes the SubTree element's XML attributes only).

The source of BT.CPP 4.10.0 was read as well. The code that lays out the file
(``bt_file_logger_v2.cpp``) and the code that prints the XML (``addTreeToXML``
and ``addNodeModelToXML`` in ``xml_parsing.cpp``) differ between 4.8.2 and
4.10.0 in style only. UIDs and paths are assigned the same way in both. These
are the differences that matter here:

* How the logger shuts down. In 4.8.2, a logger destroyed before its writer
  thread has started writes no transitions at all, and one destroyed while the
  thread is writing a batch drops whatever was queued after that batch. 4.10.0
  waits for the thread to start and stops the callbacks first, so only the
  second case is still possible. The layout of the file is the same.
* The set of built-in node types differs (``TryCatch``), and so do some port
  types; our catalog follows 4.10.
* 4.10.0 accepts fewer port names (4.8.2 only asks for a leading letter; 4.10.0
  also rejects space, tab, CR, LF and ``< > & " ' / \\ : * ? | .``). We follow
  4.10 (:func:`toolkit.palette.port_name_problem`). Both versions treat
  ``name``, ``ID``, ``_autoremap`` and the ``_failureIf``-style script
  attributes as reserved.
* 4.10.0 also checks explicit ``name`` attributes, and it refuses a tree in
  which two subtree instances end up with the same path.

Byte layout (all integers little-endian)
========================================

=======  =====================  ================================================
offset   size                   content
=======  =====================  ================================================
0        18                     ASCII ``BTCPP4-FileLogger2`` (no terminator)
18       1                      protocol version, ``0x01``
19       4                      ``N``: byte length of the XML, signed 32-bit
23       N                      the tree XML, UTF-8, no terminator (see below)
23+N     8                      first timestamp: microseconds since the Unix
                                epoch (``system_clock``), signed 64-bit; taken
                                once the XML has been written, when the logger
                                starts
31+N     9 * k                  k transition records, in the order they happened
=======  =====================  ================================================

A transition record is 9 bytes:

======  ====  ===============================================================
offset  size  content
======  ====  ===============================================================
0       6     microseconds since the first timestamp: the low 48 bits of an
              unsigned 64-bit value
6       2     UID of the node, unsigned 16-bit
8       1     the node's new status: IDLE 0, RUNNING 1, SUCCESS 2, FAILURE 3,
              SKIPPED 4 (:data:`STATUS_CODES`)
======  ====  ===============================================================

Nothing marks the end of the file and there is no count: records run until
end of file. A record holds only the *new* status. :func:`read_btlog` works out
the previous one by following each node, starting from IDLE.

What gets logged: a node is logged each time its status actually changes
(``TreeNode::setStatus`` / ``resetStatus``), and that includes the change back
to IDLE (``FileLogger2`` turns on transitions to IDLE). Every node below the root
is logged, subtree contents included. A node that is ticked but keeps its status
is not logged. BT.CPP takes each timestamp from ``high_resolution_clock``, which
is ``system_clock`` under libstdc++, and stores it relative to the first
timestamp. A write happens after a batch of transitions, at least every 10 ms.

The embedded XML (``WriteTreeToXML(tree, add_metadata=true, add_builtin_models=true)``)
===================================================================================

BT.CPP builds the XML with tinyxml2's ``XMLPrinter``. Each element goes on its own
line, indented 4 spaces per level. A childless element closes itself as ``<X .../>``.
A port description is text printed inline (``<input_port ...>text</input_port>``).
There is no XML declaration and the file ends with ``</root>`` and a newline. In
attribute values ``& < > " '`` become ``&amp; &lt; &gt; &quot; &apos;``. In text
only ``& < >`` are escaped. Nothing else is escaped, newlines included. The
document is::

    <root BTCPP_format="4">
        <BehaviorTree ID="{tree ID}" _fullpath="{instance path, "" for the main tree}">
            ...nodes...
        </BehaviorTree>              (one per instantiated subtree, in creation order)
        <TreeNodesModel>
            ...one model per registered node type, sorted by registration ID...
        </TreeNodesModel>
    </root>

A node other than a SubTree is written as
``<{registration ID} name="{instance name}" _uid="{uid}" {ports} {scripts}>``,
with its children (controls and decorators) nested inside. A SubTree node is
``<SubTree ID="{subtree ID}" _fullpath="{the node's full path}" _uid="{uid}"
{ports} {scripts}/>`` and has no children: its contents are the later
``<BehaviorTree>`` whose ``_fullpath`` is that instance's path.

``{ports}``: BT.CPP writes ``config().input_ports``, then the entries of
``config().output_ports`` that are not inputs as well. For a SubTree node the
inputs are the XML attributes that are port names (unmodified, ``{=}``
included), and there are no outputs. For any other node, the port attributes of
the XML are split by the direction in the node's model (INOUT counts as both).
Then, for each model port with a non-empty default that the XML left out, the
default is added to the inputs (unless it is an OUTPUT port), and to the outputs
when it is a ``{blackboard}`` pointer (unless it is an INPUT port). Both maps
are ``std::unordered_map<std::string, std::string>``, so they are written in
libstdc++ hash order. :func:`tree_xml` works that order out by replaying the
insertions: XML attributes into the remapping map, that map's iteration order
into ``input_ports``, then the defaults in the model's port order. The emulation
was checked against g++ 12 and BT.CPP 4.8.2.

``{scripts}``: ``_failureIf _successIf _skipIf _while`` and then
``_onHalted _onFailure _onSuccess _post``, in that order and only those present
(:data:`toolkit.execute.nodes.base.PRE_CONDITIONS` and ``POST_CONDITIONS``, the
order of BT.CPP's ``PreCond`` and ``PostCond`` enums). Other attributes that are
not ports (``_autoremap``, ``_description`` etc.) are not written.

A model is ``<{Action|Condition|Control|Decorator|SubTree} ID="...">``
(:data:`toolkit.palette.KIND_TAGS`) with one
``<input_port|output_port|inout_port name=".." [type=".."] [default=".."]>description``
element per port. BT.CPP prints them in the order its ``PortsList`` (another
``unordered_map``) iterates; we print a model's ports in the order that map
would iterate after inserting them in the model's declared order (the order of
``NodeModel.ports``), which is what ``providedPorts()`` declaring them in that
order would give. BT.CPP adds ``<MetadataFields>`` for a manifest with metadata;
our models have none to write. Because FileLogger2 asks for built-in models
too, *every* node type registered in the factory is listed, used or not,
built-ins included. A ``<BehaviorTree>`` is not a node type and gets no model.

UIDs and full paths (how our executor must number nodes)
=========================================================

UIDs come from one counter per ``Tree``, starting at 1 (``Tree::getUID``,
``uint16_t``). BT.CPP takes the next UID as it creates each node. It creates the
nodes depth-first in pre-order, in document order, starting from the main tree.
A SubTree node takes its UID *before* any node of its subtree, the subtree's
nodes come right after it, and only then does numbering go on with the SubTree
node's next sibling. So every node is numbered in the order a pre-order walk of
the fully expanded tree visits it. The ``<BehaviorTree>`` sections
(:attr:`LogTree.subtrees`) follow the same order: first the main tree, then
each subtree instance in the order its SubTree node was numbered.

The full path (``TreeNode::fullPath()``, ``config().path``) of a node is
``prefix + instance_name``, plus ``"::" + uid`` when the instance name equals
the registration ID. That happens when there is no ``name`` attribute, or when
``name`` repeats the ID. For a SubTree node the "registration ID" here is the
subtree's ``ID``. ``prefix`` is ``""`` in the main tree, and inside a subtree
instance it is that instance's path followed by ``/``. The path of a subtree
instance is the parent instance's path plus ``/`` (left out when the parent is
the main tree), followed by the SubTree node's ``name`` attribute if it has
one, otherwise by ``ID::uid``. Examples: ``Sequence::1``, ``fb``,
``Sub::6``, ``Sub::6/Fallback::7``, ``Outer::22/Sub::24/B::26``. Watch for
``<SubTree ID="Sub" name="Sub"/>``: the node's path is ``Sub::14``, but the
subtree instance's path, and so the prefix of everything inside it, is ``Sub``.
Our tree builder (:mod:`toolkit.execute.build`) numbers and names nodes by
these rules.
"""

from __future__ import annotations

import os
import struct
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, BinaryIO, Iterable, Mapping

from ..builtins import BUILTINS
from ..palette import DIRECTION_TAGS, KIND_TAGS, NodeModel, Palette, PortModel, port_name_problem
from .nodes.base import POST_CONDITIONS, PRE_CONDITIONS

if TYPE_CHECKING:  # pragma: no cover
    from .nodes.base import TreeNode
    from .tree import ExecTree

__all__ = [
    "STATUS_CODES", "STATUS_NAMES", "MAGIC", "PROTOCOL_VERSION",
    "LogNode", "LogTree", "log_tree", "tree_xml",
    "BtlogWriter", "BtlogFile", "read_btlog", "unordered_order",
]

#: Status name -> the byte BT.CPP writes (``static_cast<uint8_t>(BT::NodeStatus)``).
STATUS_CODES: dict[str, int] = {"IDLE": 0, "RUNNING": 1, "SUCCESS": 2, "FAILURE": 3, "SKIPPED": 4}
#: The byte -> status name.
STATUS_NAMES: dict[int, str] = {code: name for name, code in STATUS_CODES.items()}

MAGIC = b"BTCPP4-FileLogger2"
PROTOCOL_VERSION = 1
_PREFIX_SIZE = len(MAGIC) + 1 + 4          # magic, protocol byte, XML length
_RECORD_SIZE = 9
_MAX_RELATIVE_US = (1 << 48) - 1

_SCRIPT_ATTRIBUTES = PRE_CONDITIONS + POST_CONDITIONS     # the PreCond, then the PostCond enum order


# --------------------------------------------------------------------------------------
# libstdc++ std::unordered_map<std::string, ...> iteration order
# --------------------------------------------------------------------------------------

_M64 = (1 << 64) - 1
_HASH_MUL = (0xC6A4A793 << 32) + 0x5BD1E995
_HASH_SEED = 0xC70F6907
# Bucket counts a default-constructed libstdc++ unordered_map passes through while it
# grows one insertion at a time (max_load_factor 1): it has 13 buckets once it holds
# anything, and it rehashes when the element count would exceed the bucket count.
_GROWTH = (13, 29, 59, 127, 257, 541, 1109, 2357, 5087, 10273, 20753, 42043, 85229, 172933)


def _shift_mix(v: int) -> int:
    return v ^ (v >> 47)


def _std_hash(text: str) -> int:
    """``std::hash<std::string>`` of 64-bit libstdc++ (``std::_Hash_bytes``, seed 0xc70f6907)."""
    data = text.encode("utf-8")
    n = len(data)
    aligned = n & ~7
    h = (_HASH_SEED ^ (n * _HASH_MUL)) & _M64
    for i in range(0, aligned, 8):
        word = int.from_bytes(data[i:i + 8], "little")
        h ^= (_shift_mix((word * _HASH_MUL) & _M64) * _HASH_MUL) & _M64
        h = (h * _HASH_MUL) & _M64
    if n & 7:
        h ^= int.from_bytes(data[aligned:], "little")
        h = (h * _HASH_MUL) & _M64
    h = (_shift_mix(h) * _HASH_MUL) & _M64
    return _shift_mix(h)


class _UnorderedMap:
    """Enough of libstdc++'s ``_Hashtable`` (unique keys) to know its iteration order.

    Every node sits on one singly linked list, and the nodes of a bucket are next to
    each other on it. A key whose bucket already has nodes goes in at the head of
    that bucket's run. A key whose bucket is empty goes in at the head of the whole
    list. A rehash walks the old list and inserts the nodes again by the same rule.
    Copies (copy construction or assignment) keep the order.
    """

    def __init__(self) -> None:
        self._buckets = 1
        self._keys: list[str] = []
        self._hashes: list[int] = []
        self._values: dict[str, str] = {}

    def __contains__(self, key: str) -> bool:
        return key in self._values

    def _place(self, keys: list[str], hashes: list[int], key: str, code: int) -> None:
        bucket = code % self._buckets
        for i, other in enumerate(hashes):
            if other % self._buckets == bucket:
                keys.insert(i, key)
                hashes.insert(i, code)
                return
        keys.insert(0, key)
        hashes.insert(0, code)

    def insert(self, key: str, value: str = "") -> None:
        """``insert``: no effect when the key is already present."""
        if key in self._values:
            return
        count = len(self._keys) + 1
        if count > (self._buckets if self._buckets > 1 else 0):
            self._rehash(next((g for g in _GROWTH if g >= count), None))
        self._place(self._keys, self._hashes, key, _std_hash(key))
        self._values[key] = value

    def set(self, key: str, value: str) -> None:
        """``operator[]`` assignment: a new key is inserted, an old one keeps its place."""
        if key in self._values:
            self._values[key] = value
        else:
            self.insert(key, value)

    def _rehash(self, buckets: int | None) -> None:
        if buckets is None:
            raise ValueError("too many keys for the unordered_map emulation")
        old = list(zip(self._keys, self._hashes))
        self._buckets = buckets
        self._keys, self._hashes = [], []
        for key, code in old:
            self._place(self._keys, self._hashes, key, code)

    def keys(self) -> list[str]:
        return list(self._keys)

    def items(self) -> list[tuple[str, str]]:
        return [(key, self._values[key]) for key in self._keys]


def unordered_order(keys: Iterable[str]) -> list[str]:
    """The order in which a ``std::unordered_map<std::string, T>`` (64-bit libstdc++) iterates.

    This is the order after the keys were inserted one by one into an empty map.
    g++ 12 builds a map from an initializer list the same way. Checked against g++
    12 for maps of up to 70 keys, and against BT.CPP 4.8.2's printed models.
    """
    table = _UnorderedMap()
    for key in keys:
        table.insert(key)
    return table.keys()


# --------------------------------------------------------------------------------------
# The instantiated tree, as the executor describes it
# --------------------------------------------------------------------------------------

@dataclass
class LogNode:
    """One node of the instantiated tree (see the module docstring for the uid/path rules).

    ``ports``: the node's XML attributes in document order, as written (values
    not escaped, ``{=}`` left alone). It may also hold the ``_failureIf``-style
    scripts. Anything that is not a port name (BT.CPP 4.10's rules,
    :func:`toolkit.palette.port_name_problem`) or one of those scripts is
    ignored, e.g. ``name``, ``ID``, ``_autoremap``, ``_description``. Default
    values from the model are filled in by :func:`tree_xml`; they need not be
    here. ``children``: the child nodes of a control or decorator. A SubTree
    node's children (empty, or the root of its subtree) are not written; its
    contents come from :attr:`LogTree.subtrees`. :func:`log_tree` leaves them
    empty.
    """

    uid: int
    registration_id: str
    name: str
    full_path: str
    ports: dict[str, str] = field(default_factory=dict)
    children: list["LogNode"] = field(default_factory=list)
    subtree_id: str | None = None


@dataclass
class LogTree:
    """What ``WriteTreeToXML`` needs to know about a tree and its factory.

    ``subtrees``: ``(BehaviorTree ID, root node)`` for each subtree *instance*,
    in BT.CPP's order: the main tree first, then the instances in the order of
    their SubTree nodes' UIDs. A tree instantiated twice appears twice. Each
    instance's ``_fullpath`` is worked out from its SubTree node: the node's
    ``full_path``, or that path without ``::uid`` when the node was given
    ``name`` equal to its ID. The two are told apart by the prefix of the
    instance root's ``full_path``.

    ``models``: registration ID -> :class:`toolkit.palette.NodeModel` of the
    node types *registered in the factory* that are not built-ins, i.e. the
    whole palette, used or not, because BT.CPP lists every registered type. The
    built-ins of :data:`toolkit.builtins.BUILTINS` are always added
    (FileLogger2 asks for them); a model here with a built-in's name replaces
    it. A registration ID that the tree uses but that has no model gets a
    guessed one: Action for a leaf, Decorator with one child, Control
    otherwise, with its ports untyped inputs in first-seen order. A port that a
    node uses but its model lacks is written as an input; BT.CPP itself would
    have refused such a tree.
    """

    subtrees: list[tuple[str, LogNode]]
    models: dict[str, NodeModel] = field(default_factory=dict)


def _log_node(node: "TreeNode") -> LogNode:
    ports = dict(node.ports)
    for names, scripts in ((PRE_CONDITIONS, node.pre_scripts), (POST_CONDITIONS, node.post_scripts)):
        for name, script in zip(names, scripts or ()):
            if script is not None:
                ports[name] = script.source
    if node.registration_id == "SubTree":
        # Its child is the root of the subtree instance, which has its own <BehaviorTree>.
        return LogNode(node.uid, "SubTree", node.name, node.full_path, ports, [],
                       getattr(node, "subtree_id", None))
    return LogNode(node.uid, node.registration_id, node.name, node.full_path, ports,
                   [_log_node(child) for child in node.children])


def log_tree(tree: "ExecTree", palette: Palette | None = None) -> LogTree:
    """The :class:`LogTree` of a tree our executor instantiated (:mod:`toolkit.execute.build`).

    UIDs, names, full paths and the order of the subtree instances are the
    builder's, which follows BT.CPP's rules. Each node's ``ports`` are its port
    attributes plus the sources of its ``_failureIf``-style scripts. The models
    are every non-built-in model the tree's nodes use, and all of
    ``palette.nodes`` when a palette is given (BT.CPP lists every registered
    type). A node without a model (a scripted stub, say) gets a guessed one
    unless the palette has its type. The module docstring says which SubTree
    details cannot be told from the instantiated tree.
    """
    models: dict[str, NodeModel] = dict(palette.nodes) if palette is not None else {}
    for node in tree.nodes:
        model = node.model
        if model is not None and node.registration_id not in BUILTINS.nodes:
            models[node.registration_id] = model
    subtrees = []
    for tree_id, _instance, root in tree.subtrees:
        if root is None:
            raise ValueError(f"subtree instance {tree_id!r} was not built")
        subtrees.append((tree_id, _log_node(root)))
    return LogTree(subtrees, models)


# --------------------------------------------------------------------------------------
# The XML
# --------------------------------------------------------------------------------------

def _is_port_name(name: str) -> bool:
    return port_name_problem(name) is None


def _is_blackboard_pointer(value: str) -> bool:
    stripped = value.strip(" ")
    return len(value) >= 3 and len(stripped) >= 3 and stripped[0] == "{" and stripped[-1] == "}"


def _escape_attr(value: str) -> str:
    return (value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;").replace("'", "&apos;"))


def _escape_text(value: str) -> str:
    return value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _attrs(pairs: Iterable[tuple[str, str]]) -> str:
    return "".join(f' {name}="{_escape_attr(str(value))}"' for name, value in pairs)


def _walk(node: LogNode) -> Iterable[LogNode]:
    stack = [node]
    while stack:
        current = stack.pop()
        yield current
        if current.registration_id != "SubTree":
            stack.extend(reversed(current.children))


def _ordered_ports(model: NodeModel) -> list[PortModel]:
    """The model's ports in the order a ``PortsList`` filled in declaration order iterates."""
    ports: Mapping[str, PortModel] = model.ports
    return [ports[name] for name in unordered_order(ports)]


def _port_attributes(node: LogNode, model: NodeModel | None) -> list[tuple[str, str]]:
    remap = _UnorderedMap()                      # PortsRemapping port_remap, filled by operator[]
    scripts: dict[str, str] = {}
    for name, value in node.ports.items():
        if name in _SCRIPT_ATTRIBUTES:
            scripts[name] = value
        elif _is_port_name(name):
            remap.set(name, value)

    inputs, outputs = _UnorderedMap(), _UnorderedMap()
    if node.registration_id == "SubTree":
        inputs = remap                           # config.input_ports = port_remap
    else:
        ordered = _ordered_ports(model) if model is not None else []
        direction = {port.name: port.direction for port in ordered}
        for name, value in remap.items():
            d = direction.get(name, "input")     # BT.CPP would have refused an unknown port
            if d != "output":
                inputs.insert(name, value)
            if d != "input":
                outputs.insert(name, value)
        for port in ordered:
            default = port.default or ""
            if not default:
                continue
            if port.direction != "output" and port.name not in inputs:
                inputs.insert(port.name, default)
            if port.direction != "input" and port.name not in outputs and _is_blackboard_pointer(default):
                outputs.insert(port.name, default)

    pairs = inputs.items() + [(k, v) for k, v in outputs.items() if k not in inputs]
    pairs += [(name, scripts[name]) for name in _SCRIPT_ATTRIBUTES if name in scripts]
    return pairs


def _subtree_paths(tree: LogTree) -> list[str]:
    subtree_nodes = sorted((n for _, root in tree.subtrees for n in _walk(root)
                            if n.registration_id == "SubTree"), key=lambda n: n.uid)
    if len(subtree_nodes) != len(tree.subtrees) - 1:
        raise ValueError(f"the tree has {len(subtree_nodes)} SubTree nodes but "
                         f"{len(tree.subtrees) - 1} subtree instances besides the main tree")
    paths = [""]
    for node, (tree_id, root) in zip(subtree_nodes, tree.subtrees[1:]):
        if node.subtree_id is not None and node.subtree_id != tree_id:
            raise ValueError(f"SubTree node {node.uid} instantiates {node.subtree_id!r}, "
                             f"but the subtree instance in its place is {tree_id!r}")
        path = node.full_path
        suffix = f"::{node.uid}"
        if path.endswith(suffix) and not root.full_path.startswith(path + "/"):
            shorter = path[:-len(suffix)]
            if root.full_path.startswith(shorter + "/"):
                path = shorter                   # <SubTree ID="X" name="X"/>
        paths.append(path)
    return paths


def _guess_model(rid: str, nodes: list[LogNode]) -> NodeModel:
    children = max(len(n.children) for n in nodes)
    kind = "action" if children == 0 else "decorator" if children == 1 else "control"
    seen: dict[str, None] = {}
    for node in nodes:
        for name in node.ports:
            seen.setdefault(name)
    return NodeModel(rid, kind, {name: PortModel(name, "input", "any") for name in seen if _is_port_name(name)})


def _all_models(tree: LogTree) -> dict[str, NodeModel]:
    models = dict(BUILTINS.nodes)
    models.update(tree.models)
    used: dict[str, list[LogNode]] = {}
    for _, root in tree.subtrees:
        for node in _walk(root):
            if node.registration_id != "SubTree":     # a SubTree's ports are its remapping
                used.setdefault(node.registration_id, []).append(node)
    for rid, nodes in used.items():
        if rid not in models:
            models[rid] = _guess_model(rid, nodes)
    return models


def _model_lines(rid: str, model: NodeModel, out: list[str]) -> None:
    indent = " " * 8
    body: list[str] = []
    for port in _ordered_ports(model):
        attrs = [("name", port.name)]
        cpp_type = port.export_type()
        if cpp_type:
            attrs.append(("type", cpp_type))
        if port.default is not None:
            attrs.append(("default", port.default))
        tag = DIRECTION_TAGS[port.direction]
        if port.description:
            body.append(f"{indent}    <{tag}{_attrs(attrs)}>{_escape_text(port.description)}</{tag}>")
        else:
            body.append(f"{indent}    <{tag}{_attrs(attrs)}/>")
    kind = KIND_TAGS[model.kind]
    head = f"{indent}<{kind}{_attrs([('ID', rid)])}"
    if body:
        out.append(head + ">")
        out.extend(body)
        out.append(f"{indent}</{kind}>")
    else:
        out.append(head + "/>")


def tree_xml(tree: LogTree) -> str:
    """The XML that BT.CPP's FileLogger2 embeds for this tree.

    This is ``WriteTreeToXML(tree, true, true)``; the module docstring describes it
    and says which parts are byte-identical to BT.CPP's output: the
    ``<BehaviorTree>`` sections are, for trees whose nodes are described
    faithfully (UIDs, names, paths, the XML attributes, models with BT.CPP's
    port directions and defaults); the ``<TreeNodesModel>`` holds our models.
    """
    if not tree.subtrees:
        raise ValueError("the tree has no subtrees: the main tree must come first")
    models = _all_models(tree)
    lines = ['<root BTCPP_format="4">']

    def add(node: LogNode, depth: int) -> None:
        indent = " " * (4 * depth)
        rid = node.registration_id
        if rid == "SubTree":
            if node.subtree_id is None:
                raise ValueError(f"SubTree node {node.uid} ({node.full_path}) has no subtree_id")
            head = [("ID", node.subtree_id), ("_fullpath", node.full_path)]
            children: list[LogNode] = []
        else:
            head = [("name", node.name)]
            children = node.children
        attrs = head + [("_uid", str(node.uid))] + _port_attributes(node, models.get(rid))
        if children:
            lines.append(f"{indent}<{rid}{_attrs(attrs)}>")
            for child in children:
                add(child, depth + 1)
            lines.append(f"{indent}</{rid}>")
        else:
            lines.append(f"{indent}<{rid}{_attrs(attrs)}/>")

    for (tree_id, root), path in zip(tree.subtrees, _subtree_paths(tree)):
        lines.append(f"    <BehaviorTree{_attrs([('ID', tree_id), ('_fullpath', path)])}>")
        add(root, 2)
        lines.append("    </BehaviorTree>")

    if models:
        lines.append("    <TreeNodesModel>")
        for rid in sorted(models, key=lambda r: r.encode("utf-8")):   # std::map<std::string>
            _model_lines(rid, models[rid], lines)
        lines.append("    </TreeNodesModel>")
    else:
        lines.append("    <TreeNodesModel/>")
    lines.append("</root>")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------
# Writing and reading
# --------------------------------------------------------------------------------------

def _status_code(status: str, what: str) -> int:
    try:
        return STATUS_CODES[status]
    except (KeyError, TypeError):
        raise ValueError(f"{what} status {status!r} is not one of {', '.join(STATUS_CODES)}") from None


class BtlogWriter:
    """Writes a ``.btlog`` file, header at construction, one record per :meth:`transition`.

    ``tree``: a :class:`LogTree`, whose :func:`tree_xml` gets embedded, or the
    XML itself as a ``str`` (e.g. the ``xml`` of a :class:`BtlogFile`, to rewrite
    a log). ``first_timestamp_us``: microseconds since the Unix epoch at which
    logging starts. Every transition must be at or after it and less than
    2**48 us (about 8.9 years) later. BT.CPP requires the ``.btlog`` suffix
    and so does Groot2, but this writer does not check it.
    """

    def __init__(self, path: str | os.PathLike, tree: LogTree | str, first_timestamp_us: int):
        xml = tree if isinstance(tree, str) else tree_xml(tree)
        data = xml.encode("utf-8")
        if len(data) > 0x7FFFFFFF:
            raise ValueError("the tree XML is longer than 2**31 - 1 bytes")
        first = int(first_timestamp_us)
        if not -(1 << 63) <= first < (1 << 63):
            raise ValueError(f"first timestamp {first} does not fit a signed 64-bit integer")
        self.path = path
        self.first_timestamp_us = first
        self._file: BinaryIO | None = open(path, "wb")
        self._file.write(MAGIC + bytes([PROTOCOL_VERSION]) + struct.pack("<i", len(data))
                         + data + struct.pack("<q", first))

    def transition(self, timestamp_us: int, uid: int, prev: str, new: str) -> None:
        """Record that node ``uid`` went from ``prev`` to ``new`` at ``timestamp_us`` (absolute).

        ``prev`` is checked to be a status name but is not stored: the format
        keeps only the new status.
        """
        if self._file is None:
            raise ValueError("the btlog writer is closed")
        _status_code(prev, "previous")
        code = _status_code(new, "new")
        if not 0 <= uid <= 0xFFFF:
            raise ValueError(f"uid {uid} does not fit the 16 bits of a btlog record")
        relative = int(timestamp_us) - self.first_timestamp_us
        if not 0 <= relative <= _MAX_RELATIVE_US:
            raise ValueError(f"timestamp {timestamp_us} us is {relative} us from the first "
                             f"timestamp; a btlog record holds 0 to 2**48 - 1")
        self._file.write(relative.to_bytes(6, "little") + uid.to_bytes(2, "little") + bytes([code]))

    def flush(self) -> None:
        if self._file is not None:
            self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> "BtlogWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class BtlogFile:
    """A decoded ``.btlog`` file.

    ``transitions``: ``(absolute timestamp in us, uid, previous status, new
    status)``. The previous status is not stored in the file. It is rebuilt by
    following each uid from IDLE, which is correct for a complete log (BT.CPP
    logs every change of status).
    """

    xml: str
    first_timestamp_us: int
    transitions: list[tuple[int, int, str, str]]


def read_btlog(path: str | os.PathLike) -> BtlogFile:
    """Decode a ``.btlog`` file; raises ``ValueError`` saying what is wrong if it is malformed."""
    with open(path, "rb") as handle:
        data = handle.read()
    where = os.fspath(path)
    if len(data) < _PREFIX_SIZE:
        raise ValueError(f"{where}: {len(data)} bytes is too short for a btlog header")
    if data[:len(MAGIC)] != MAGIC:
        raise ValueError(f"{where}: not a btlog file (it does not start with {MAGIC.decode()!r})")
    protocol = data[len(MAGIC)]
    if protocol != PROTOCOL_VERSION:
        raise ValueError(f"{where}: btlog protocol {protocol} is not supported (only {PROTOCOL_VERSION})")
    (xml_size,) = struct.unpack_from("<i", data, len(MAGIC) + 1)
    body = _PREFIX_SIZE + xml_size
    if xml_size < 0 or body + 8 > len(data):
        raise ValueError(f"{where}: the header announces {xml_size} bytes of XML and an 8-byte "
                         f"timestamp, but only {len(data) - _PREFIX_SIZE} bytes follow")
    try:
        xml = data[_PREFIX_SIZE:body].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{where}: the embedded XML is not UTF-8 ({exc})") from None
    (first,) = struct.unpack_from("<q", data, body)
    records = data[body + 8:]
    if len(records) % _RECORD_SIZE:
        raise ValueError(f"{where}: {len(records)} bytes of transitions is not a whole number of "
                         f"9-byte records (the file is truncated)")
    status: dict[int, str] = {}
    transitions: list[tuple[int, int, str, str]] = []
    for offset in range(0, len(records), _RECORD_SIZE):
        relative = int.from_bytes(records[offset:offset + 6], "little")
        uid = int.from_bytes(records[offset + 6:offset + 8], "little")
        code = records[offset + 8]
        new = STATUS_NAMES.get(code)
        if new is None:
            raise ValueError(f"{where}: transition {offset // _RECORD_SIZE} has status byte {code}, "
                             f"not one of 0-4")
        transitions.append((first + relative, uid, status.get(uid, "IDLE"), new))
        status[uid] = new
    return BtlogFile(xml=xml, first_timestamp_us=first, transitions=transitions)
