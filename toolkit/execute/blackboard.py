"""The blackboard: typed entries shared by the nodes of one (sub)tree.

It follows BT.CPP 4.10's ``Blackboard``: each SubTree instance gets its own
blackboard whose parent is the caller's; a key is looked up locally, then
through the SubTree's explicit remapping (``port="{parent_key}"``), then, with
``_autoremap``, under the same name in the parent (keys starting with ``_``
stay private). ``@key`` always names the root blackboard. Every write bumps
the entry's ``sequence_id``, which ``WasEntryUpdated``, ``SkipUnlessUpdated``
and ``WaitValueUpdate`` compare.

Entries carry the declared type of the first port (or script) that created
them. Storage types are BT.CPP's scalars; enums and world-bound kinds such as
``location`` are stored as strings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from ..porttypes import NUMBER_TYPES, check_literal

STRING_LIKE = "string"
#: types whose entries refuse a value of another type (BT.CPP's "strongly typed")
_SCALARS = ("string", "int", "unsigned", "double", "bool", "NodeStatus")


#: entry types of ports declared without a type: BT.CPP's ``AnyTypeAllowed`` and ``BT::Any``
ANY_ALLOWED = "any"
ANY_VALUE = "Any"
UNTYPED = (None, ANY_ALLOWED, ANY_VALUE)


def storage_type(type_name: str | None, cpp_type: str | None = None) -> str | None:
    """How a port type is stored: scalars as themselves, untyped ports as ``any``/``Any``, the rest as strings.

    ``any`` (``AnyTypeAllowed``) and ``Any`` (``BT::Any``) differ in one place:
    SetBlackboard's string conversion, which BT.CPP cannot do for either (it
    stores nothing for the first and throws for the second).
    """
    if type_name is None:
        return None
    if type_name == "any":
        return ANY_VALUE if cpp_type in ("BT::Any", "Any") else ANY_ALLOWED
    return type_name if type_name in _SCALARS else STRING_LIKE


class BlackboardError(ValueError):
    pass


@dataclass
class Entry:
    value: Any = None
    type_name: str | None = None
    sequence_id: int = 0
    stamp_ms: float = 0.0


def convert(value: Any, type_name: str | None) -> Any:
    """Convert a value for an entry or port of ``type_name``; strings are parsed."""
    if type_name in UNTYPED or value is None:
        return value
    if isinstance(value, str):
        if type_name == STRING_LIKE:
            return value
        problem = check_literal(value.strip(), type_name)
        if problem:
            raise BlackboardError(f"cannot convert {value!r} to {type_name}: {problem}")
        text = value.strip()
        if type_name in ("int", "unsigned"):
            return int(text)
        if type_name == "double":
            return float(text)
        if type_name == "bool":
            return text in ("1", "true", "TRUE", "True")
        return text
    if type_name == STRING_LIKE:
        if isinstance(value, bool):
            return "true" if value else "false"
        if isinstance(value, (int, float)):
            return _number_text(value)
        return value
    if type_name in ("int", "unsigned"):
        if isinstance(value, bool):
            return int(value)
        if isinstance(value, float):
            if not value.is_integer():
                raise BlackboardError(f"{value!r} has a fractional part and cannot be stored as {type_name}")
            value = int(value)
        if type_name == "unsigned" and isinstance(value, int) and value < 0:
            raise BlackboardError(f"{value!r} is negative and cannot be stored as unsigned")
        return value
    if type_name == "double":
        if isinstance(value, bool):
            return float(value)
        return float(value) if isinstance(value, int) else value
    if type_name == "bool":
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return value != 0
        return value
    return value


def _number_text(value: float | int) -> str:
    if isinstance(value, float) and math.isfinite(value) and value.is_integer() and abs(value) < 1e15:
        return repr(value)
    return repr(value) if isinstance(value, float) else str(value)


class Blackboard:
    """One scope of entries, optionally remapped into a parent scope."""

    def __init__(self, parent: "Blackboard | None" = None, *, autoremap: bool = False,
                 clock=None, enums: Mapping[str, int] | None = None):
        self.parent = parent
        self.autoremap = autoremap
        self._storage: dict[str, Entry] = {}
        self._remap: dict[str, str] = {}
        self._clock = clock if clock is not None else (parent._clock if parent else None)
        self.enums: Mapping[str, int] = enums if enums is not None else (parent.enums if parent else {})

    # --- structure -------------------------------------------------------------
    @property
    def root(self) -> "Blackboard":
        board = self
        while board.parent is not None:
            board = board.parent
        return board

    def add_remapping(self, internal: str, external: str) -> None:
        self._remap[internal] = external

    def child(self, *, autoremap: bool = False) -> "Blackboard":
        return Blackboard(self, autoremap=autoremap)

    # --- lookup ----------------------------------------------------------------
    def find(self, key: str) -> Entry | None:
        """The entry a key names, following ``@``, remapping and autoremapping."""
        if key.startswith("@"):
            return self.root.find(key[1:])
        entry = self._storage.get(key)
        if entry is not None:
            return entry
        if self.parent is not None:
            if key in self._remap:
                return self.parent.find(self._remap[key])
            if self.autoremap and not key.startswith("_"):
                return self.parent.find(key)
        return None

    def create(self, key: str, type_name: str | None = ANY_ALLOWED) -> Entry:
        """The entry for ``key``, created where remapping says it lives if missing.

        Without a type the entry is ``AnyTypeAllowed``, as a script's ``:=`` creates it.
        """
        if key.startswith("@"):
            if "@" in key[1:]:
                raise BlackboardError("character '@' used multiple times in the key")
            return self.root.create(key[1:], type_name)
        existing = self._storage.get(key)
        if existing is not None:
            return existing
        if self.parent is not None:
            if key in self._remap:
                return self.parent.create(self._remap[key], type_name)
            if self.autoremap and not key.startswith("_"):
                return self.parent.create(key, type_name)
        entry = Entry(type_name=type_name if type_name in UNTYPED else storage_type(type_name))
        self._storage[key] = entry
        return entry

    def declare(self, key: str, type_name: str | None, cpp_type: str | None = None) -> str | None:
        """Create the entry a port points at, as BT.CPP does when it builds the tree.

        The first declaration fixes the entry's type. Returns a message when the
        key was already declared with another strongly-typed type (BT.CPP refuses
        such a tree, unless the first type was string), else None.
        """
        wanted = storage_type(type_name, cpp_type)
        entry = self.find(key)
        if entry is None:
            self.create(key, wanted)
            return None
        if (entry.type_name not in UNTYPED and wanted not in UNTYPED and entry.type_name != wanted
                and entry.type_name != STRING_LIKE):
            return (f"blackboard entry [{key}] was declared with type [{entry.type_name}] "
                    f"and is used as [{wanted}] elsewhere")
        return None

    # --- values ----------------------------------------------------------------
    def get(self, key: str, default: Any = None) -> Any:
        entry = self.find(key)
        return default if entry is None or entry.value is None else entry.value

    def __contains__(self, key: str) -> bool:
        entry = self.find(key)
        return entry is not None and entry.value is not None

    def set(self, key: str, value: Any, type_name: str | None = None) -> Entry:
        """Write a value from a port or the API, converting it to the entry's declared type."""
        entry = self.find(key)
        if entry is None:
            entry = self.create(key, type_name if type_name is not None else _type_of(value))
        self.write(entry, convert(value, entry.type_name))
        return entry

    def write(self, entry: Entry, value: Any) -> None:
        """Store a value as it is (scripts compute BT.CPP's conversions themselves)."""
        entry.value = value
        entry.sequence_id += 1
        entry.stamp_ms = self._clock.now_ms() if self._clock is not None else 0.0

    def unset(self, key: str) -> None:
        """Remove a local entry (BT.CPP's ``unset`` only touches this scope)."""
        self._storage.pop(key, None)

    # --- inspection ------------------------------------------------------------
    def keys(self) -> list[str]:
        return list(self._storage)

    def snapshot(self) -> dict[str, Any]:
        """JSON-friendly copy of every entry visible here (local ones win)."""
        out: dict[str, Any] = {}
        chain = []
        board: Blackboard | None = self
        while board is not None:
            chain.append(board)
            board = board.parent
        for board in reversed(chain):
            for key, entry in board._storage.items():
                out[key] = _jsonable(entry.value)
        return out


def _type_of(value: Any) -> str | None:
    """The declared type a script or setOutput gives to an entry it creates."""
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "double"
    if isinstance(value, str):
        return "string"
    return None


def _jsonable(value: Any) -> Any:
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    return repr(value)
