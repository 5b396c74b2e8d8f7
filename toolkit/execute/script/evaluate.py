"""Evaluation of parsed statements, operator by operator as BT.CPP 4.10 does it.

Rules that surprise people, all deliberate copies of BT.CPP:

* ``&&`` and ``||`` evaluate both sides (no short-circuit) and refuse an
  integer other than 0/1 (``2 && 1`` is an error, ``(1+1) && 1`` is not,
  because ``1+1`` is the double 2.0).
* ``..`` between two numbers yields an empty value (Python ``None``);
  ``..`` with a string on either side formats numbers with
  ``std::to_string`` (``'n=' .. 1.5`` is ``'n=1.500000'``, ``'n=' .. 3`` is
  ``'n=3'``). ``+`` joins two strings; a string plus a number is an error.
* ``==`` and ``!=`` on numbers compare with a tolerance of FLT_EPSILON
  (about 1.19e-7); ``<``, ``>``, ``<=``, ``>=`` are exact and are computed as
  the negation of the opposite test, so ``nan < 1`` is true.
* A string compared with a number is read as a number: ``'true'`` is 1,
  ``'false'`` 0, an enum name its value, otherwise the leading numeric text;
  anything else is an error. Two strings compare byte-wise.
* The ternary condition is read as a number: a non-numeric string is an
  error, not "true because non-empty".
* ``:=`` creates a missing entry *before* evaluating its right side, so
  ``x := x`` leaves an empty ``x`` behind and fails; ``=`` (and the compound
  operators) on a missing entry fail without evaluating the right side.
* Assignment keeps the storage type of a non-empty entry: an int entry
  takes ``x = 2.0`` as 2 but refuses ``x = 2.5``; a number entry fed a string
  parses it (``'true'``, enum names, numeric text); a string entry refuses a
  number. An empty entry takes any value as it is, whatever its declared
  type, except that a string is first parsed by the declared type's
  converter (``int``, ``unsigned``, ``double``, ``bool``, ``NodeStatus``).
* Compound operators compute in double and store back into the entry's type
  (``i := 3; i /= 2`` fails since 1.5 is not an integer). ``s += 1`` on a
  string entry is an error, ``n += 'x'`` on a number entry formats ``n`` and
  then fails to store the string back.
"""

from __future__ import annotations

import math
from typing import Mapping

from .errors import ScriptRuntimeError
from .nodes import Assignment, Binary, Comparison, Literal, Name, Ternary, Unary
from .values import (
    CONVERTIBLE_TYPES,
    INT64_MIN,
    TWO_63,
    convert_string,
    format_double,
    is_number,
    kind,
    string_to_double,
    to_bool,
    to_double,
    to_int64,
    to_text,
    type_label,
)

#: the tolerance BT.CPP's ``==`` uses on doubles (FLT_EPSILON)
FLOAT_EPSILON = 1.1920928955078125e-07


def _not_initialized(side: str, op: str) -> ScriptRuntimeError:
    return ScriptRuntimeError(f"the {side} operand of [{op}] holds no value")


def _enums(env) -> Mapping[str, int]:
    return getattr(env, "enums", None) or {}


def evaluate(node, env) -> object:
    """The value of one expression (see the module docstring for the rules)."""
    if isinstance(node, Literal):
        return node.value
    if isinstance(node, Name):
        return _lookup(node.name, env)
    if isinstance(node, Binary):
        return _binary_chain(node, env)
    if isinstance(node, Comparison):
        return _comparison(node, env)
    if isinstance(node, Assignment):
        return _assignment(node, env)
    if isinstance(node, Unary):
        return _unary(node.op, evaluate(node.operand, env))
    if isinstance(node, Ternary):
        condition = evaluate(node.condition, env)
        chosen = node.then if to_double(condition) != 0.0 else node.otherwise
        return evaluate(chosen, env)
    raise TypeError(f"not a script node: {node!r}")


# ---------------------------------------------------------------- names

def _lookup(name: str, env) -> object:
    enums = _enums(env)
    if name in enums:
        return float(enums[name])
    entry = env.find(name)
    if entry is None:
        raise ScriptRuntimeError(f"variable [{name}] not found on the blackboard")
    return entry.value


# ---------------------------------------------------------------- arithmetic

def arithmetic(op: str, lv: float, rv: float) -> float:
    """IEEE double arithmetic, including division by zero (inf or nan, never an error)."""
    if op == "+":
        return lv + rv
    if op == "-":
        return lv - rv
    if op == "*":
        return lv * rv
    if rv != 0.0:
        return lv / rv
    if math.isnan(lv):
        return lv
    if lv == 0.0:
        return math.inf - math.inf  # the platform's default NaN, as C++ produces it
    return math.copysign(math.inf, lv) * math.copysign(1.0, rv)


def _unary(op: str, value: object) -> float:
    k = kind(value)
    if k in ("int", "double"):
        rv = to_double(value)
        if op == "-":
            return -rv
        if op == "!":
            return 1.0 if rv == 0.0 else 0.0
        if rv > TWO_63 or rv < -TWO_63:
            raise ScriptRuntimeError(f"the number {format_double(rv)} is out of range for [~]")
        whole = INT64_MIN if (math.isnan(rv) or rv == TWO_63) else int(rv)
        return float(~whole)
    if k == "string":
        raise ScriptRuntimeError(f"the unary operator [{op}] cannot be applied to a string")
    raise ScriptRuntimeError(f"the unary operator [{op}] needs a number, got [{type_label(value)}]")


def _binary_chain(node: Binary, env) -> object:
    # Left-associative chains ("1+2+3+...") nest on the left; walk that spine
    # iteratively so long chains do not exhaust Python's stack.
    spine = []
    current = node
    while isinstance(current, Binary):
        spine.append(current)
        current = current.lhs
    acc = evaluate(current, env)
    for step in reversed(spine):
        acc = binary(step.op, acc, evaluate(step.rhs, env))
    return acc


def binary(op: str, lhs: object, rhs: object) -> object:
    """One binary operator on two already evaluated operands."""
    if lhs is None:
        raise _not_initialized("left", op)
    if rhs is None:
        raise _not_initialized("right", op)
    kl, kr = kind(lhs), kind(rhs)
    numbers = ("int", "double")
    if kl in numbers and kr in numbers:
        lv, rv = to_double(lhs), to_double(rhs)
        if op in ("+", "-", "*", "/"):
            return arithmetic(op, lv, rv)
        if op in ("&", "|", "^"):
            try:
                li, ri = to_int64(lhs), to_int64(rhs)
            except ScriptRuntimeError:
                raise ScriptRuntimeError(
                    f"the bitwise operator [{op}] needs integer operands") from None
            return float(li & ri if op == "&" else li | ri if op == "|" else li ^ ri)
        if op in ("&&", "||"):
            try:
                lb, rb = to_bool(lhs), to_bool(rhs)
            except ScriptRuntimeError:
                raise ScriptRuntimeError(
                    f"the logical operator [{op}] needs operands readable as bool") from None
            return 1.0 if ((lb and rb) if op == "&&" else (lb or rb)) else 0.0
        return None  # ".." between two numbers: BT.CPP yields an empty value
    if kl == "string" and kr == "string" and op == "+":
        return lhs + rhs  # type: ignore[operator]
    if op == ".." and "string" in (kl, kr) and kl in ("string", *numbers) and kr in ("string", *numbers):
        return to_text(lhs) + to_text(rhs)
    raise ScriptRuntimeError(
        f"the operator [{op}] cannot be applied to [{type_label(lhs)}] and [{type_label(rhs)}]")


# ---------------------------------------------------------------- comparison

def _holds(op: str, lv, rv) -> bool:
    if op == "==":
        return _same(lv, rv)
    if op == "!=":
        return not _same(lv, rv)
    if op == "<":
        return not lv >= rv
    if op == ">":
        return not lv <= rv
    if op == "<=":
        return not lv > rv
    return not lv < rv  # ">="


def _same(lv, rv) -> bool:
    if isinstance(lv, float):
        return abs(lv - rv) <= FLOAT_EPSILON
    return lv == rv


def compare_pair(op: str, lhs: object, rhs: object, enums: Mapping[str, int]) -> bool:
    """Whether ``lhs op rhs`` holds, with BT.CPP's mixing of strings and numbers."""
    if lhs is None:
        raise _not_initialized("left", op)
    if rhs is None:
        raise _not_initialized("right", op)
    kl, kr = kind(lhs), kind(rhs)
    numbers = ("int", "double")
    if kl in numbers and kr in numbers:
        lv, rv = to_double(lhs), to_double(rhs)
    elif kl == "string" and kr == "string":
        lv, rv = lhs, rhs
    elif kl == "string" and kr in numbers:
        lv, rv = string_to_double(lhs, enums), to_double(rhs)  # type: ignore[arg-type]
    elif kl in numbers and kr == "string":
        lv, rv = to_double(lhs), string_to_double(rhs, enums)  # type: ignore[arg-type]
    else:
        raise ScriptRuntimeError(
            f"cannot compare [{type_label(lhs)}] with [{type_label(rhs)}] using [{op}]")
    return _holds(op, lv, rv)


def _comparison(node: Comparison, env) -> float:
    enums = _enums(env)
    lhs = evaluate(node.operands[0], env)
    for op, operand in zip(node.ops, node.operands[1:]):
        rhs = evaluate(operand, env)
        if not compare_pair(op, lhs, rhs, enums):
            return 0.0
        lhs = rhs
    return 1.0


# ---------------------------------------------------------------- assignment

def _as_declared(number: int, current: object, declared: str | None) -> object:
    """An integer stored into an entry keeps the entry's bool-ness (BT.CPP keeps the original type)."""
    if (isinstance(current, bool) or declared == "bool") and number in (0, 1):
        return number == 1
    return int(number)


def copy_into(value: object, current: object, declared: str | None) -> object:
    """``Any::copyInto``: the value to store so that a non-empty entry keeps its storage type."""
    if current is None:
        return value
    kv, kc = kind(value), kind(current)
    if kv == kc and kv != "other":
        return _as_declared(value, current, declared) if kv == "int" else value  # type: ignore[arg-type]
    if kv in ("int", "double") and kc in ("int", "double"):
        if kc == "int":
            return _as_declared(to_int64(value), current, declared)
        return to_double(value)
    if kv == "other" and type(value) is type(current):
        return value
    raise ScriptRuntimeError(
        f"a value of type [{type_label(value)}] cannot be stored where [{type_label(current)}] is kept")


def _assign_plain(key: str, current: object, declared: str | None, value: object,
                  enums: Mapping[str, int]) -> object:
    if current is None and declared is None:
        return value
    target_label = type_label(current, declared)
    prefix = f"cannot assign to entry [{key}] of type [{target_label}]: "
    # NodeStatus is kept as its name here (BT.CPP keeps the enum), so its
    # converter must still vet a string assigned over a stored status.
    if kind(value) == "string" and (kind(current) != "string" or declared == "NodeStatus"):
        if declared in CONVERTIBLE_TYPES:
            return convert_string(value, declared)  # type: ignore[arg-type]
        if is_number(current):
            try:
                return string_to_double(value, enums)  # type: ignore[arg-type]
            except ScriptRuntimeError as err:
                raise ScriptRuntimeError(prefix + err.message) from None
        if declared is not None:
            # A domain or enum type whose converter lives in C++; this toolkit
            # stores such values as strings, so the string is kept as it is.
            return value
        raise ScriptRuntimeError(prefix + f"a string cannot be converted to [{target_label}]")
    try:
        return copy_into(value, current, declared)
    except ScriptRuntimeError:
        raise ScriptRuntimeError(
            prefix + f"a value of type [{type_label(value)}] cannot be converted to it") from None


def _assign_compound(op: str, current: object, declared: str | None, value: object) -> object:
    if current is None:
        raise _not_initialized("left", op)
    result = current
    if is_number(value):
        if not is_number(current):
            raise ScriptRuntimeError(f"the operator [{op}] needs an entry holding a number")
        result = arithmetic(op[0], to_double(current), to_double(value))
    elif kind(value) == "string":
        if op != "+=":
            raise ScriptRuntimeError(f"the operator [{op}] cannot be used with strings")
        result = to_text(current) + value  # type: ignore[operator]
    return copy_into(result, current, declared)


def _env_call(function, *args):
    try:
        return function(*args)
    except ScriptRuntimeError:
        raise
    except Exception as exc:  # the blackboard refused: report it as a script failure
        raise ScriptRuntimeError(str(exc)) from exc


def _assignment(node: Assignment, env) -> object:
    op = node.op
    if not isinstance(node.target, Name):
        raise ScriptRuntimeError(f"the left side of [{op}] is not a blackboard entry")
    key = node.target.name
    entry = env.find(key)
    if entry is None:
        if op != ":=":
            raise ScriptRuntimeError(
                f"the blackboard entry [{key}] does not exist; "
                f"use [:=] instead of [=] to create it")
        entry = _env_call(env.create, key)
    value = evaluate(node.value, env)
    if value is None:
        raise _not_initialized("right", op)
    current, declared = entry.value, entry.type_name
    if op in (":=", "="):
        new_value = _assign_plain(key, current, declared, value, _enums(env))
    else:
        new_value = _assign_compound(op, current, declared, value)
    _env_call(env.write, entry, new_value)
    return entry.value
