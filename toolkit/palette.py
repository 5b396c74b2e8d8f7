"""Robot palettes: the nodes a robot offers, loaded and checked in one place.

A palette lists a robot's primitives (actions and conditions, plus any custom
controls or decorators) with typed ports. It is read from our YAML format
(``specs/primitives/*.yaml``) or from a BT.CPP/Groot2 ``<TreeNodesModel>`` XML
file, and written back to both. The BehaviorTree.CPP built-in nodes are never
listed in a palette: :mod:`toolkit.builtins` supplies them, and a palette node
may not reuse a built-in's name.

YAML format::

    palette: mobile_base
    description: A wheeled base that drives between named locations.
    nodes:
      MoveTo:
        kind: action
        description: Drive to a named location; FAILURE if no path exists.
        ports:
          location: {type: location, required: true, description: Where to go.}
          planner_id: {type: {enum: [AStar, Dijkstra]}, default: AStar}
          path: {direction: output, type: Path}
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterable, Mapping

from . import porttypes
from .errors import BtgenError, Diagnostic, error
from .yamlspec import SpecMap, check_keys, load_yaml_file, load_yaml_text

KINDS = ("action", "condition", "control", "decorator", "subtree")
DIRECTIONS = ("input", "output", "inout")
LEAF_KINDS = ("action", "condition", "subtree")

#: XML tag of the TreeNodesModel entry for each kind, and back.
KIND_TAGS = {"action": "Action", "condition": "Condition", "control": "Control",
             "decorator": "Decorator", "subtree": "SubTree"}
TAG_KINDS = {tag: kind for kind, tag in KIND_TAGS.items()}
PORT_TAGS = {"input_port": "input", "output_port": "output", "inout_port": "inout",
             "bidirectional_port": "inout"}
DIRECTION_TAGS = {"input": "input_port", "output": "output_port", "inout": "inout_port"}

#: Attribute names BT.CPP reserves on every node (never ports).
PRECONDITIONS = ("_failureIf", "_successIf", "_skipIf", "_while")
POSTCONDITIONS = ("_onSuccess", "_onFailure", "_onHalted", "_post")
RESERVED_ATTRIBUTES = ("name", "ID", "_autoremap") + PRECONDITIONS + POSTCONDITIONS

_FORBIDDEN_CHARS = set(" \t\n\r<>&\"'/\\:*?|.")

_PORT_KEYS = ("direction", "type", "required", "default", "description", "cpp_type", "unit")
_NODE_KEYS = ("kind", "description", "ports", "children", "after")
_PALETTE_KEYS = ("palette", "description", "nodes")


class PortDirection:
    """``is_input``/``is_output`` for any port-like record with a ``direction`` of input, output or inout."""

    direction: str

    @property
    def is_input(self) -> bool:
        return self.direction in ("input", "inout")

    @property
    def is_output(self) -> bool:
        return self.direction in ("output", "inout")


@dataclass(frozen=True)
class PortModel(PortDirection):
    """One typed port of a node, as BT.CPP's ``providedPorts()`` would declare it."""

    name: str
    direction: str = "input"
    type: str = "string"
    values: tuple[str, ...] = ()
    required: bool = False
    default: str | None = None
    description: str = ""
    cpp_type: str | None = None
    line: int | None = field(default=None, compare=False)
    #: what a number on this port measures (one of ``porttypes.UNITS``), or ""
    unit: str = ""

    def check_literal(self, value: str) -> str | None:
        """Why a literal (non-``{key}``) value cannot be given to this port, or None."""
        return porttypes.check_literal(value, self.type, self.values, self.cpp_type)

    def export_type(self) -> str | None:
        if self.cpp_type:
            return self.cpp_type
        if self.type == "any":
            return None
        return porttypes.EXPORT_CPP.get(self.type, self.type)


@dataclass(frozen=True)
class NodeModel:
    """A node type: kind, ports and the child-count rule the parser enforces."""

    name: str
    kind: str
    ports: Mapping[str, PortModel] = field(default_factory=dict)
    description: str = ""
    min_children: int = 0
    max_children: int | None = 0
    builtin: bool = False
    line: int | None = field(default=None, compare=False)
    source: str | None = field(default=None, compare=False)
    #: set-up steps: node name -> the ports whose values it shares with this one (``Place`` of an
    #: object comes after a ``Pick`` of that object: ``{"Pick": ("object",)}``; no ports: any one)
    after: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def children_rule(self) -> str:
        low, high = self.min_children, self.max_children
        if high is None:
            return f"{low} or more children"
        if low == high:
            return "no children" if low == 0 else f"exactly {low} child{'ren' if low != 1 else ''}"
        return f"{low} to {high} children"

    def accepts_children(self, count: int) -> bool:
        return count >= self.min_children and (self.max_children is None or count <= self.max_children)


def default_children(kind: str) -> tuple[int, int | None]:
    """BT.CPP's rule by kind: leaves none, decorators one, controls at least one."""
    return {"decorator": (1, 1), "control": (1, None)}.get(kind, (0, 0))


@dataclass
class Palette:
    """A named set of custom node models; built-ins are looked up alongside."""

    name: str
    nodes: dict[str, NodeModel] = field(default_factory=dict)
    description: str = ""
    source: str | None = None

    def get(self, name: str) -> NodeModel | None:
        """The model for a node type: the palette's own, else a BT.CPP built-in."""
        from .builtins import BUILTINS

        return self.nodes.get(name) or BUILTINS.nodes.get(name)

    def __contains__(self, name: str) -> bool:
        return self.get(name) is not None

    def known_names(self) -> list[str]:
        from .builtins import BUILTINS

        return list(self.nodes) + list(BUILTINS.nodes)

    def bind(self, domains: Mapping[str, Iterable[str]]) -> "Palette":
        """A copy whose ports of the given (world-bound) types accept only those values.

        ``palette.bind({"location": ["dock", "packing"]})`` makes
        ``MoveTo location="kitchen"`` a conversion error in that world.
        """
        bound = {}
        for name, node in self.nodes.items():
            ports = {pname: replace(port, values=tuple(domains[port.type]))
                     if port.type in domains else port for pname, port in node.ports.items()}
            bound[name] = replace(node, ports=ports)
        return Palette(self.name, bound, self.description, self.source)

    def merged(self, other: "Palette") -> "Palette":
        nodes = dict(self.nodes)
        nodes.update(other.nodes)
        return Palette(self.name, nodes, self.description, self.source)


# --------------------------------------------------------------------------- names
def name_problem(name: str) -> str | None:
    """Why BT.CPP 4.10 would refuse ``name`` as a node type name, or None."""
    if not isinstance(name, str) or not name:
        return "a node type name cannot be empty"
    if name in ("Root", "root"):
        return "'Root' is reserved and cannot be a node type"
    for char in name:
        if ord(char) < 32 or ord(char) == 127:
            return f"{name!r} contains a control character"
        if char in _FORBIDDEN_CHARS:
            return f"{name!r} contains the forbidden character {char!r}"
    return None


def port_name_problem(name: str) -> str | None:
    """Why BT.CPP 4.10 would not treat ``name`` as a port name, or None."""
    if not isinstance(name, str) or not name:
        return "a port name cannot be empty"
    if not name[0].isalpha():
        return f"port name {name!r} must start with a letter"
    if name in RESERVED_ATTRIBUTES:
        return f"{name!r} is a reserved attribute, not a port"
    problem = name_problem(name)
    return problem.replace("node type", "port") if problem else None


# --------------------------------------------------------------------------- YAML
def _scalar_text(value) -> str:
    """YAML scalars as the strings BT.CPP stores defaults as."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _port_from_yaml(node_name: str, port_name, spec, source: str | None, line: int | None,
                    problems: list[Diagnostic]) -> PortModel | None:
    where = f"port {node_name}.{port_name}"
    if spec is None:
        spec = SpecMap()
        spec.line, spec.key_lines = line, {}
    problems.extend(check_keys(spec, allowed=_PORT_KEYS, what=where, source=source))
    if not isinstance(spec, dict):
        return None
    line = getattr(spec, "line", line)
    bad_name = port_name_problem(port_name if isinstance(port_name, str) else str(port_name))
    if bad_name:
        problems.append(error("P005", bad_name, file=source, line=line))
    direction = spec.get("direction", "input")
    if direction not in DIRECTIONS:
        problems.append(error("P006", f"{where}: direction must be one of {', '.join(DIRECTIONS)}, not {direction!r}",
                              file=source, line=spec.line_of("direction")))
        direction = "input"
    raw_type = spec.get("type", "string")
    values: tuple[str, ...] = ()
    if isinstance(raw_type, dict):
        if set(raw_type) != {"enum"} or not isinstance(raw_type.get("enum"), list) or not raw_type["enum"]:
            problems.append(error("P006", f"{where}: a structured type must be {{enum: [A, B, ...]}}",
                                  file=source, line=spec.line_of("type")))
            type_name = "string"
        else:
            type_name, values = "enum", tuple(_scalar_text(v) for v in raw_type["enum"])
    elif isinstance(raw_type, str) and raw_type.strip():
        type_name = porttypes.canonical_type(raw_type)
    else:
        problems.append(error("P006", f"{where}: type must be a type name or {{enum: [...]}}",
                              file=source, line=spec.line_of("type")))
        type_name = "string"
    if type_name == "NodeStatus":
        values = porttypes.NODE_STATUS_VALUES
    required = spec.get("required", False)
    if not isinstance(required, bool):
        problems.append(error("P006", f"{where}: required must be true or false", file=source,
                              line=spec.line_of("required")))
        required = False
    default = spec.get("default")
    if default is not None:
        default = _scalar_text(default)
        if required:
            problems.append(error("P004", f"{where} is both required and given a default ({default!r})",
                                  file=source, line=spec.line_of("default")))
        if type_name == "enum" and default not in values:
            problems.append(error("P006", f"{where}: default {default!r} is not one of {', '.join(values)}",
                                  file=source, line=spec.line_of("default")))
        # Other defaults are not type-checked: TreeNodesModel files document C++
        # defaults such as `numeric_limits<double>::infinity()` as text.
    description = spec.get("description", "")
    cpp_type = spec.get("cpp_type")
    unit = spec.get("unit", "")
    if unit:
        problem = None
        if unit not in porttypes.UNITS:
            problem = f"unit must be one of {', '.join(porttypes.UNITS)}, not {unit!r}"
        elif type_name not in porttypes.NUMBER_TYPES:
            problem = f"a unit is for a number port (double, int, unsigned), not a {type_name} one"
        if problem:
            problems.append(error("P006", f"{where}: {problem}", file=source, line=spec.line_of("unit")))
            unit = ""
    return PortModel(str(port_name), direction, type_name, values, required, default,
                     str(description or "").strip(), str(cpp_type) if cpp_type else None, line, str(unit or ""))


def _node_from_yaml(name, spec, source: str | None, line: int | None, builtin: bool,
                    problems: list[Diagnostic]) -> NodeModel | None:
    what = f"node {name}"
    problems.extend(check_keys(spec, allowed=_NODE_KEYS, required=("kind",), what=what, source=source))
    if not isinstance(spec, dict):
        return None
    line = getattr(spec, "line", line)
    bad = name_problem(name if isinstance(name, str) else str(name))
    if bad:
        problems.append(error("P005", bad, file=source, line=line))
    kind = spec.get("kind", "action")
    if kind not in KINDS:
        problems.append(error("P006", f"{what}: kind must be one of {', '.join(KINDS)}, not {kind!r}",
                              file=source, line=spec.line_of("kind")))
        kind = "action"
    low, high = default_children(kind)
    children = spec.get("children")
    if children is not None:
        if kind not in ("control", "decorator"):
            problems.append(error("P006", f"{what}: only controls and decorators declare children",
                                  file=source, line=spec.line_of("children")))
        elif isinstance(children, int) and not isinstance(children, bool) and children >= 0:
            low = high = children
        elif isinstance(children, dict) and set(children) <= {"min", "max"}:
            low = children.get("min", low)
            high = children.get("max", None if kind == "control" else high)
            if not isinstance(low, int) or (high is not None and (not isinstance(high, int) or high < low)):
                problems.append(error("P006", f"{what}: children needs integers with min <= max",
                                      file=source, line=spec.line_of("children")))
                low, high = default_children(kind)
        else:
            problems.append(error("P006", f"{what}: children is a count or {{min: N, max: M}}",
                                  file=source, line=spec.line_of("children")))
    ports: dict[str, PortModel] = {}
    raw_ports = spec.get("ports") or {}
    if not isinstance(raw_ports, dict):
        problems.append(error("P006", f"{what}: ports must be a mapping of port name to spec",
                              file=source, line=spec.line_of("ports")))
        raw_ports = {}
    for port_name, port_spec in raw_ports.items():
        port_line = raw_ports.line_of(port_name) if isinstance(raw_ports, SpecMap) else line
        port = _port_from_yaml(str(name), port_name, port_spec, source, port_line, problems)
        if port is not None:
            ports[port.name] = port
    after = _after_from_yaml(what, spec, ports, source, problems)
    return NodeModel(str(name), kind, ports, str(spec.get("description", "") or "").strip(),
                     low, high, builtin, line, source, after)


def _after_from_yaml(what: str, spec, ports: Mapping[str, PortModel], source: str | None,
                     problems: list[Diagnostic]) -> dict[str, tuple[str, ...]]:
    """A node's ``after`` (``{Node: [port, ...]}``): checked here for shape and for this node's own
    ports; :func:`_check_after` checks the named nodes once every node is read."""
    raw = spec.get("after")
    if raw is None:
        return {}
    line = spec.line_of("after") if isinstance(spec, SpecMap) else None
    if not isinstance(raw, dict) or not all(isinstance(v, list) or v is None for v in raw.values()):
        problems.append(error("P006", f"{what}: after is a mapping of node name to a list of shared ports "
                                      "(e.g. {Pick: [object]})", file=source, line=line))
        return {}
    after = {}
    for setup, shared in raw.items():
        shared = tuple(str(port) for port in shared or ())
        missing = [port for port in shared if port not in ports]
        if missing:
            problems.append(error("P006", f"{what}: after {setup} shares {', '.join(missing)}, which it has no "
                                          "port of", file=source, line=line))
        after[str(setup)] = shared
    return after


def _check_after(nodes: Mapping[str, NodeModel], source: str | None, problems: list[Diagnostic]) -> None:
    """Every set-up step a node's ``after`` names is a node of the palette with the shared ports."""
    for node in nodes.values():
        for setup, shared in node.after.items():
            model = nodes.get(setup)
            if model is None:
                problems.append(error("P006", f"node {node.name}: after names {setup}, which is not a node of "
                                              "this palette", file=source, line=node.line))
                continue
            missing = [port for port in shared if port not in model.ports]
            if missing:
                problems.append(error("P006", f"node {node.name}: after {setup} shares {', '.join(missing)}, "
                                              f"which {setup} has no port of", file=source, line=node.line))


def palette_from_data(data, source: str | None = None, *, builtin: bool = False) -> Palette:
    """Check a parsed YAML palette and build it; all problems are raised together."""
    problems: list[Diagnostic] = []
    problems.extend(check_keys(data, allowed=_PALETTE_KEYS, required=("palette", "nodes"),
                               what="palette", source=source))
    if not isinstance(data, dict):
        raise BtgenError(*problems)
    nodes: dict[str, NodeModel] = {}
    raw_nodes = data.get("nodes") or {}
    if not isinstance(raw_nodes, dict):
        problems.append(error("P006", "nodes must be a mapping of node name to spec", file=source,
                              line=data.line_of("nodes")))
        raw_nodes = {}
    builtin_names = set() if builtin else _builtin_names()
    for name, spec in raw_nodes.items():
        line = raw_nodes.line_of(name) if isinstance(raw_nodes, SpecMap) else None
        if name in builtin_names and not name_problem(str(name)):
            what = "built-in node" if name in _builtin_names(reserved=False) else "reserved name"
            problems.append(error("P008", f"{name!r} is a BehaviorTree.CPP {what}", file=source, line=line))
            continue
        node = _node_from_yaml(name, spec, source, line, builtin, problems)
        if node is not None:
            nodes[node.name] = node
    _check_after(nodes, source, problems)
    if problems:
        raise BtgenError(*problems)
    return Palette(str(data.get("palette")), nodes, str(data.get("description", "") or "").strip(), source)


def _builtin_names(reserved: bool = True) -> set[str]:
    from .builtins import BUILTINS, RESERVED_NAMES

    return set(BUILTINS.nodes) | (RESERVED_NAMES if reserved else set())


def palette_to_data(palette: Palette) -> dict:
    """Plain data for YAML output, in the same format :func:`palette_from_data` reads."""
    nodes = {}
    for node in palette.nodes.values():
        entry: dict = {"kind": node.kind}
        if node.description:
            entry["description"] = node.description
        if (node.min_children, node.max_children) != default_children(node.kind):
            entry["children"] = (node.min_children if node.min_children == node.max_children
                                 else {k: v for k, v in (("min", node.min_children), ("max", node.max_children))
                                       if v is not None})
        if node.after:
            entry["after"] = {setup: list(shared) for setup, shared in node.after.items()}
        if node.ports:
            ports = {}
            for port in node.ports.values():
                spec: dict = {}
                if port.direction != "input":
                    spec["direction"] = port.direction
                if port.type == "enum":
                    spec["type"] = {"enum": list(port.values)}
                elif port.type != "string":
                    spec["type"] = port.type
                if port.cpp_type and port.cpp_type != porttypes.EXPORT_CPP.get(port.type):
                    spec["cpp_type"] = port.cpp_type
                if port.required:
                    spec["required"] = True
                if port.default is not None:
                    spec["default"] = port.default
                if port.description:
                    spec["description"] = port.description
                if port.unit:
                    spec["unit"] = port.unit
                ports[port.name] = spec
            entry["ports"] = ports
        nodes[node.name] = entry
    data: dict = {"palette": palette.name}
    if palette.description:
        data["description"] = palette.description
    data["nodes"] = nodes
    return data


def palette_to_yaml(palette: Palette) -> str:
    import yaml

    class _Dumper(yaml.SafeDumper):
        pass

    def _str(dumper, value):
        style = None
        if value == "" or value != value.strip() or _looks_non_string(value):
            style = "'"
        return dumper.represent_scalar("tag:yaml.org,2002:str", value, style=style)

    _Dumper.add_representer(str, _str)
    return yaml.dump(palette_to_data(palette), Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)


def _looks_non_string(value: str) -> bool:
    """True when YAML would read the unquoted text back as something else."""
    import yaml

    try:
        return not isinstance(yaml.safe_load(value), str)
    except yaml.YAMLError:
        return True


# --------------------------------------------------------------------------- TreeNodesModel XML
def nodes_from_treenodesmodel(models_element, source: str | None) -> tuple[dict[str, NodeModel], list[Diagnostic]]:
    """Node models from a ``<TreeNodesModel>`` element (Groot2 / BT.CPP format)."""
    nodes: dict[str, NodeModel] = {}
    problems: list[Diagnostic] = []
    for entry in models_element:
        if not isinstance(entry.tag, str):
            continue
        kind = TAG_KINDS.get(entry.tag)
        if kind is None:
            problems.append(error("P006", f"unexpected <{entry.tag}> in <TreeNodesModel>", file=source,
                                  line=entry.sourceline))
            continue
        name = entry.get("ID")
        if not name:
            problems.append(error("P007", f"<{entry.tag}> in <TreeNodesModel> needs an ID", file=source,
                                  line=entry.sourceline))
            continue
        bad = name_problem(name)
        if bad:
            problems.append(error("P005", bad, file=source, line=entry.sourceline))
        if name in nodes:
            problems.append(error("P003", f"node {name!r} is declared twice (first at line {nodes[name].line})",
                                  file=source, line=entry.sourceline))
            continue
        ports: dict[str, PortModel] = {}
        description = ""
        for item in entry:
            if not isinstance(item.tag, str):
                continue
            if item.tag in PORT_TAGS:
                port_name = item.get("name")
                if not port_name:
                    problems.append(error("P007", "a port needs a name", file=source, line=item.sourceline))
                    continue
                if port_name in ports:
                    problems.append(error("P003", f"port {name}.{port_name} is declared twice", file=source,
                                          line=item.sourceline))
                    continue
                cpp = item.get("type")
                type_name = porttypes.canonical_type(cpp)
                keep_cpp = cpp if cpp is not None and cpp != porttypes.EXPORT_CPP.get(type_name) and type_name != cpp else None
                values = porttypes.NODE_STATUS_VALUES if type_name == "NodeStatus" else ()
                ports[port_name] = PortModel(port_name, PORT_TAGS[item.tag], type_name, values, False,
                                             item.get("default"), (item.text or "").strip(), keep_cpp,
                                             item.sourceline)
            elif item.tag == "description":
                description = (item.text or "").strip()
            elif item.tag == "MetadataFields":
                for meta in item:
                    if isinstance(meta.tag, str) and meta.get("description") is not None:
                        description = meta.get("description").strip()
        low, high = default_children(kind)
        nodes[name] = NodeModel(name, kind, ports, description, low, high, False, entry.sourceline, source)
    return nodes, problems


def palette_from_treenodesmodel(text: str | bytes, source: str | None = None, name: str | None = None) -> Palette:
    from .tree.xmlsafe import parse_xml

    root = parse_xml(text, source=source)
    models = root if root.tag == "TreeNodesModel" else root.find("TreeNodesModel")
    if models is None:
        raise BtgenError(error("P007", "no <TreeNodesModel> element in the file", file=source, line=root.sourceline))
    nodes, problems = nodes_from_treenodesmodel(models, source)
    builtin_names = _builtin_names()
    clashes = [n for n in nodes if n in builtin_names]
    for clash in clashes:
        # Models of built-ins are legal in TreeNodesModel (Groot2 writes them); they add nothing.
        del nodes[clash]
    if problems:
        raise BtgenError(*problems)
    stem = name or (Path(source).stem if source else "imported")
    return Palette(stem, nodes, "", source)


def palette_to_treenodesmodel(palette: Palette) -> str:
    """A ``<root BTCPP_format="4"><TreeNodesModel>`` document that Groot2 loads."""
    from lxml import etree

    root = etree.Element("root", BTCPP_format="4")
    models = etree.SubElement(root, "TreeNodesModel")
    for node in palette.nodes.values():
        entry = etree.SubElement(models, KIND_TAGS[node.kind], ID=node.name)
        for port in node.ports.values():
            element = etree.SubElement(entry, DIRECTION_TAGS[port.direction], name=port.name)
            cpp = port.export_type()
            if cpp:
                element.set("type", cpp)
            if port.default is not None:
                element.set("default", port.default)
            if port.description:
                element.text = port.description
        if node.description:
            meta = etree.SubElement(entry, "MetadataFields")
            etree.SubElement(meta, "Metadata", description=node.description)
    etree.indent(root, space="  ")
    return etree.tostring(root, encoding="unicode", xml_declaration=False) + "\n"


# --------------------------------------------------------------------------- loading
def load_palette(path: str | Path) -> Palette:
    """Load a palette from YAML or from a TreeNodesModel XML file (by content)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise BtgenError(error("P009", f"cannot read palette {path}: {exc.strerror or exc}", file=str(path))) from None
    if raw.lstrip()[:1] == b"<":
        return palette_from_treenodesmodel(raw, source=str(path))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise BtgenError(error("P001", "palette is not UTF-8 text", file=str(path))) from None
    return palette_from_data(load_yaml_text(text, source=str(path)), source=str(path))


def find_palette(name_or_path: str, search_dirs: Iterable[Path] = ()) -> Palette:
    """Resolve ``--palette``: a file path, or the name of a shipped palette."""
    candidate = Path(name_or_path)
    if candidate.exists():
        return load_palette(candidate)
    for directory in list(search_dirs) + [specs_dir() / "primitives"]:
        for suffix in (".yaml", ".yml", ".xml"):
            file = Path(directory) / f"{name_or_path}{suffix}"
            if file.exists():
                return load_palette(file)
    raise BtgenError(error("P009", f"no palette file or shipped palette named {name_or_path!r}",
                           hint="give a path, or one of: " + ", ".join(shipped_palettes()) if shipped_palettes() else None))


def specs_dir() -> Path:
    """The repository's ``specs/`` folder (the data the toolkit ships with)."""
    return Path(__file__).resolve().parent.parent / "specs"


def shipped_palettes() -> list[str]:
    folder = specs_dir() / "primitives"
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.exists() else []


def load_builtin_catalog(path: Path) -> Palette:
    return palette_from_data(load_yaml_file(path), source=str(path), builtin=True)
