"""The BehaviorTree.CPP 4.10 built-in node catalog, the only one in the project.

The catalog is data (``toolkit/data/btcpp_builtins.yaml``, in the palette
format) read once at import. ``SubTree`` is special in BT.CPP's parser (its
``ID`` names a tree, not a node type) and is handled by the validator, but its
name is reserved here so no palette can redefine it.

:data:`V3_RENAMES` records the v3 names that v4 dropped; migration reads it.
"""

from __future__ import annotations

from pathlib import Path

from .palette import Palette, load_builtin_catalog

CATALOG_FILE = Path(__file__).resolve().parent / "data" / "btcpp_builtins.yaml"

BUILTINS: Palette = load_builtin_catalog(CATALOG_FILE)

#: Element names that are tags of the explicit form, not node types.
EXPLICIT_TAGS = ("Action", "Condition", "Control", "Decorator", "SubTree")

#: Names reserved by BT.CPP beyond the catalog.
RESERVED_NAMES = frozenset({"SubTree", "BehaviorTree", "root", "Root", "TreeNodesModel", "include",
                            "Action", "Condition", "Control", "Decorator"})

#: v3 node names and their v4 replacements.
V3_RENAMES = {
    "SequenceStar": "SequenceWithMemory",
    "RetryUntilSuccesful": "RetryUntilSuccessful",
    "SubTreePlus": "SubTree",
}


def is_builtin(name: str) -> bool:
    return name in BUILTINS.nodes


def reserved_or_builtin(name: str) -> bool:
    return name in BUILTINS.nodes or name in RESERVED_NAMES
