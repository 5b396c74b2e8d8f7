"""Port types: canonical names, their C++ spellings, and literal conversion checks.

A palette port has one of the BT.CPP scalar types (``string``, ``int``,
``unsigned``, ``double``, ``bool``), ``NodeStatus``, ``any`` (untyped, as
``InputPort("x")`` without a template argument), ``enum`` with a list of values,
or an opaque type name (``Path``, ``geometry_msgs::msg::PoseStamped``, or a
world-bound kind such as ``location`` whose values a task's world supplies).

:func:`check_literal` decides whether a literal attribute value converts to the
port's type. It rejects everything BT.CPP 4.10's ``convertFromString`` rejects,
and is deliberately stricter in one documented way: BT.CPP parses numbers with
``std::from_chars`` and ignores trailing characters, so it accepts
``num_attempts="2.5x"`` as 2 and ``msec="10ms"`` as 10. Such values are almost
always mistakes that change behaviour silently, so here a number must be the
whole attribute value.
"""

from __future__ import annotations

import re

SCALARS = ("string", "int", "unsigned", "double", "bool")
SPECIAL = ("any", "NodeStatus", "enum")

#: the port types whose values are numbers
NUMBER_TYPES = ("int", "unsigned", "double")

#: what a number port may say it measures (a palette port's ``unit``): a fraction of a whole (0 to 1),
#: seconds, milliseconds, metres, metres per second, radians, hertz
UNITS = ("fraction", "s", "ms", "m", "m/s", "rad", "Hz")

NODE_STATUS_VALUES = ("IDLE", "RUNNING", "SUCCESS", "FAILURE", "SKIPPED")

#: canonical type -> the C++ spelling written into a TreeNodesModel file.
EXPORT_CPP = {
    "string": "std::string",
    "int": "int",
    "unsigned": "unsigned int",
    "double": "double",
    "bool": "bool",
    "NodeStatus": "BT::NodeStatus",
    "enum": "std::string",
}

#: C++ spellings seen in TreeNodesModel files -> canonical type.
IMPORT_ALIASES = {
    **{name: "string" for name in ("std::string", "string", "std::string_view", "BT::StringView")},
    **{name: "int" for name in ("int", "int32_t", "int64_t", "int16_t", "int8_t", "long", "long long",
                                "short", "int32", "int64", "int16", "int8")},
    **{name: "unsigned" for name in ("unsigned", "unsigned int", "uint32_t", "uint64_t", "uint16_t",
                                     "uint8_t", "uint32", "uint64", "uint16", "uint8", "unsigned long",
                                     "unsigned short", "size_t", "std::size_t")},
    **{name: "double" for name in ("double", "float")},
    "bool": "bool",
    **{name: "NodeStatus" for name in ("BT::NodeStatus", "NodeStatus")},
    **{name: "any" for name in ("BT::Any", "BT::AnyTypeAllowed", "AnyTypeAllowed", "")},
}

#: integer bounds by C++ spelling (BT.CPP converts through int64 and checks bounds).
_INT_BOUNDS = {
    "int": (-(2**31), 2**31 - 1), "int32_t": (-(2**31), 2**31 - 1), "int32": (-(2**31), 2**31 - 1),
    "int64_t": (-(2**63), 2**63 - 1), "int64": (-(2**63), 2**63 - 1), "long": (-(2**63), 2**63 - 1),
    "long long": (-(2**63), 2**63 - 1), "int16_t": (-(2**15), 2**15 - 1), "int16": (-(2**15), 2**15 - 1),
    "short": (-(2**15), 2**15 - 1), "int8_t": (-128, 127), "int8": (-128, 127),
    "unsigned": (0, 2**32 - 1), "unsigned int": (0, 2**32 - 1), "uint32_t": (0, 2**32 - 1),
    "uint32": (0, 2**32 - 1), "uint64_t": (0, 2**63 - 1), "uint64": (0, 2**63 - 1),
    "unsigned long": (0, 2**63 - 1), "size_t": (0, 2**63 - 1), "std::size_t": (0, 2**63 - 1),
    "uint16_t": (0, 2**16 - 1), "uint16": (0, 2**16 - 1), "unsigned short": (0, 2**16 - 1),
    "uint8_t": (0, 255), "uint8": (0, 255),
}

_INT_RE = re.compile(r"-?[0-9]+")
_DOUBLE_RE = re.compile(r"-?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|-?(?:inf|infinity|nan)", re.I | re.ASCII)
_BOOL_VALUES = ("0", "1", "true", "TRUE", "True", "false", "FALSE", "False")


def canonical_type(cpp_or_name: str | None) -> str:
    """Canonical type for a type string read from a palette or a TreeNodesModel."""
    if cpp_or_name is None:
        return "any"
    return IMPORT_ALIASES.get(cpp_or_name.strip(), cpp_or_name.strip())


def is_blackboard_pointer(value: str) -> bool:
    """BT.CPP's own test: at least three characters, starting '{' and ending '}'."""
    return len(value) >= 3 and value[0] == "{" and value[-1] == "}"


def blackboard_key(value: str) -> str | None:
    """The key a ``{key}`` (or ``{@key}``) pointer names, or None for a literal."""
    if not is_blackboard_pointer(value):
        return None
    return value[1:-1].strip()


def check_literal(value: str, type_name: str, values: tuple[str, ...] = (), cpp_type: str | None = None) -> str | None:
    """Why ``value`` does not convert to the type, or None when it does."""
    if type_name == "int" or type_name == "unsigned":
        if not _INT_RE.fullmatch(value):
            return f"{value!r} is not an integer"
        low, high = _INT_BOUNDS.get(cpp_type or ("int" if type_name == "int" else "unsigned"),
                                    _INT_BOUNDS["int" if type_name == "int" else "unsigned"])
        number = int(value)
        if not low <= number <= high:
            return f"{value!r} is out of range [{low}, {high}] for {cpp_type or type_name}"
        return None
    if type_name == "double":
        return None if _DOUBLE_RE.fullmatch(value) else f"{value!r} is not a number"
    if type_name == "bool":
        return None if value in _BOOL_VALUES else f"{value!r} is not a boolean (use true or false)"
    if type_name == "NodeStatus":
        return None if value in NODE_STATUS_VALUES else f"{value!r} is not a NodeStatus ({', '.join(NODE_STATUS_VALUES)})"
    if values:
        return None if value in values else f"{value!r} is not one of {', '.join(values)}"
    return None
