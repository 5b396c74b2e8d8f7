"""Syntax tree of a parsed script: plain immutable records, no behaviour.

Evaluation lives in ``evaluate.py`` so that static walks (which variables a
script reads or writes) need nothing but these classes.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Literal:
    value: object  # int, float or str, already typed the way BT.CPP types it
    pos: int


@dataclass(frozen=True)
class Name:
    name: str
    pos: int


@dataclass(frozen=True)
class Unary:
    op: str  # "-", "~", "!"
    operand: object
    pos: int


@dataclass(frozen=True)
class Binary:
    op: str  # "+", "-", "*", "/", "..", "&", "|", "^", "&&", "||"
    lhs: object
    rhs: object
    pos: int


@dataclass(frozen=True)
class Comparison:
    """``a < b <= c``: every adjacent pair must hold (operands evaluated lazily)."""

    ops: tuple[str, ...]
    operands: tuple[object, ...]
    pos: int


@dataclass(frozen=True)
class Ternary:
    condition: object
    then: object
    otherwise: object
    pos: int


@dataclass(frozen=True)
class Assignment:
    op: str  # ":=", "=", "+=", "-=", "*=", "/="
    target: object  # any expression; only a Name is accepted when it runs
    value: object
    pos: int
