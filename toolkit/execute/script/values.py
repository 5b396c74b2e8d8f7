"""BT.CPP's ``Any`` as the script language sees it, on plain Python values.

BT.CPP stores every number as one of three machine types and the script
operators branch on that storage type, so the mapping here is:

============  ================================  ==============
Python value  BT.CPP storage                    "kind" below
============  ================================  ==============
``None``      empty ``Any``                     ``empty``
``int``       ``int64_t`` (any integral type)   ``int``
``bool``      ``int64_t`` whose original type   ``int``
              is ``bool`` (a bool port value)
``float``     ``double``                        ``double``
``str``       ``SimpleString``                  ``string``
anything      a custom type                     ``other``
============  ================================  ==============

What the language itself produces (the reason results are floats so often):

* integer literals (``42``, ``0x2A``) are ``int``; real literals are ``float``;
* ``true``/``false`` are the *doubles* 1.0 and 0.0, not bools;
* every arithmetic, bitwise, logical, unary and comparison result is a
  double (``1 + 2`` is ``3.0``, ``3 > 2`` is ``1.0``);
* an enum name evaluates to the double of its value.

So a script never computes a Python ``bool``; one only comes back when it
returns a bool the blackboard already held, or a value just stored into a
``bool`` entry (BT.CPP keeps such an entry's original type).

The casts below copy ``Any::cast<T>()``'s rules, including where it refuses:
an integer beyond 2**53-1 cannot become a double, a double with a fraction
cannot become an integer, an integer other than 0/1 cannot become a bool,
and a string never becomes a bool. Strings become numbers the way
``std::from_chars`` reads them: leading ``-`` allowed, ``+`` and spaces not,
and trailing junk ignored (``'12abc'`` reads as 12).
"""

from __future__ import annotations

import math
import re
from typing import Mapping

from .errors import ScriptRuntimeError

INT64_MIN = -(2**63)
INT64_MAX = 2**63 - 1
UINT64_MAX = 2**64 - 1
#: the largest integer magnitude BT.CPP accepts when turning an integer into a double
MAX_EXACT_INT = 2**53 - 1
TWO_63 = 2.0**63

_FLOAT_PREFIX = re.compile(
    r"-?(?:(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
    r"|(?i:infinity|inf|nan(?:\([A-Za-z0-9_]*\))?))"
)
_INT_PREFIX = re.compile(r"-?[0-9]+")
_HEX_PREFIX = re.compile(r"[0-9a-fA-F]+")


def kind(value: object) -> str:
    """The storage class BT.CPP's operators branch on (see the table above)."""
    if value is None:
        return "empty"
    if isinstance(value, bool) or isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "double"
    if isinstance(value, str):
        return "string"
    return "other"


def is_number(value: object) -> bool:
    return kind(value) in ("int", "double")


def type_label(value: object, declared: str | None = None) -> str:
    """A C++-flavoured type name for messages."""
    if declared is not None and value is None:
        return declared
    if isinstance(value, bool):
        return "bool"
    return {"empty": "empty", "int": "int64_t", "double": "double",
            "string": "std::string"}.get(kind(value), type(value).__name__)


# ---------------------------------------------------------------- from_chars

def parse_double_prefix(text: str) -> float | None:
    """``std::from_chars`` for a double: the longest valid prefix, or None.

    Out-of-range results (overflow to infinity, or a non-zero mantissa that
    underflows to zero) count as failures, as they do for ``from_chars``.
    """
    m = _FLOAT_PREFIX.match(text)
    if m is None:
        return None
    body = m.group(0)
    lowered = body.lower().lstrip("-")
    if lowered.startswith(("inf", "nan")):
        value = float("nan") if lowered.startswith("nan") else float("inf")
        return -value if body.startswith("-") else value
    value = float(body)
    if math.isinf(value):
        return None
    if value == 0.0:
        mantissa = re.split(r"[eE]", body)[0]
        if any(ch in "123456789" for ch in mantissa):
            return None
    return value


def parse_int_prefix(text: str, *, signed: bool = True, base: int = 10,
                     low: int = INT64_MIN, high: int = INT64_MAX) -> int | None:
    """``std::from_chars`` for an integer in [low, high]: the prefix's value, or None."""
    pattern = _HEX_PREFIX if base == 16 else _INT_PREFIX
    m = pattern.match(text)
    if m is None or (not signed and m.group(0).startswith("-")):
        return None
    value = int(m.group(0), base)
    if value < low or value > high:
        return None
    return value


# ---------------------------------------------------------------- casts

def _fail(message: str) -> ScriptRuntimeError:
    return ScriptRuntimeError(message)


def to_double(value: object) -> float:
    """``Any::cast<double>()``."""
    k = kind(value)
    if k == "double":
        return value  # type: ignore[return-value]
    if k == "int":
        number = int(value)  # type: ignore[arg-type]
        if abs(number) > MAX_EXACT_INT:
            raise _fail(f"the integer {number} is too large to be converted to a double "
                        f"without losing precision")
        return float(number)
    if k == "string":
        parsed = parse_double_prefix(value)  # type: ignore[arg-type]
        if parsed is None:
            raise _fail(f"the string '{value}' cannot be read as a number")
        return parsed
    if k == "empty":
        raise _fail("cannot read a number from an empty value")
    raise _fail(f"no safe conversion from [{type_label(value)}] to [double]")


def double_to_int64(number: float) -> int:
    """A double to ``int64_t`` as ``Any`` allows it: integral and in range only."""
    if math.isnan(number) or number >= TWO_63 or number < -TWO_63 or number != math.floor(number):
        raise _fail(f"the number {format_double(number)} is not an integer that fits in 64 bits")
    return int(number)


def to_int64(value: object) -> int:
    """``Any::cast<int64_t>()``."""
    k = kind(value)
    if k == "int":
        number = int(value)  # type: ignore[arg-type]
        if number > INT64_MAX:
            raise _fail(f"the integer {number} exceeds the largest 64-bit signed value")
        return number
    if k == "double":
        return double_to_int64(value)  # type: ignore[arg-type]
    if k == "string":
        parsed = parse_int_prefix(value)  # type: ignore[arg-type]
        if parsed is None:
            raise _fail(f"the string '{value}' cannot be read as an integer")
        return parsed
    if k == "empty":
        raise _fail("cannot read an integer from an empty value")
    raise _fail(f"no safe conversion from [{type_label(value)}] to [int64_t]")


def to_bool(value: object) -> bool:
    """``Any::cast<bool>()``: how ScriptCondition, Precondition and ``_skipIf`` read a result.

    A double is true when non-zero (NaN included); an integer must be 0 or 1;
    a string, an empty value or a custom type is an error.
    """
    if isinstance(value, bool):
        return value
    k = kind(value)
    if k == "double":
        return value != 0.0
    if k == "int":
        if value in (0, 1):
            return value == 1
        raise _fail(f"the integer {value} is neither 0 nor 1 and cannot be read as a bool")
    if k == "string":
        raise _fail(f"the string '{value}' cannot be read as a bool")
    if k == "empty":
        raise _fail("cannot read a bool from an empty value")
    raise _fail(f"no safe conversion from [{type_label(value)}] to [bool]")


def format_double(number: float) -> str:
    """``std::to_string(double)``: six decimals, glibc's spelling of inf and nan."""
    if math.isnan(number):
        return "-nan" if math.copysign(1.0, number) < 0 else "nan"
    if math.isinf(number):
        return "-inf" if number < 0 else "inf"
    return "%f" % number


def to_text(value: object) -> str:
    """``Any::cast<std::string>()``: integers plainly, doubles with six decimals."""
    k = kind(value)
    if k == "string":
        return value  # type: ignore[return-value]
    if k == "int":
        return str(int(value))  # type: ignore[arg-type]
    if k == "double":
        return format_double(value)  # type: ignore[arg-type]
    if k == "empty":
        raise _fail("cannot read a string from an empty value")
    raise _fail(f"no safe conversion from [{type_label(value)}] to [std::string]")


def string_to_double(text: str, enums: Mapping[str, int] | None) -> float:
    """A string operand next to a number: ``true``/``false``, an enum name, or numeric text."""
    if text == "true":
        return 1.0
    if text == "false":
        return 0.0
    if enums and text in enums:
        return float(enums[text])
    return to_double(text)


# ---------------------------------------------------------------- string converters

NODE_STATUS_NAMES = ("IDLE", "RUNNING", "SUCCESS", "FAILURE", "SKIPPED")
#: the declared types whose entries can parse a string assigned to them
CONVERTIBLE_TYPES = ("string", "int", "unsigned", "double", "bool", "NodeStatus")


def convert_string(text: str, type_name: str) -> object:
    """Parse ``text`` as a port of ``type_name`` would (``convertFromString``).

    ``int`` and ``unsigned`` are 32-bit and, like ``from_chars``, ignore
    trailing characters (``'3.5'`` gives 3). Only types listed in
    :data:`CONVERTIBLE_TYPES` are accepted here.
    """
    if type_name == "string":
        return text
    if type_name in ("int", "unsigned"):
        whole = parse_int_prefix(text)
        if whole is None:
            raise _fail(f"cannot convert the string [{text}] to an integer")
        low, high = (-(2**31), 2**31 - 1) if type_name == "int" else (0, 2**32 - 1)
        if not low <= whole <= high:
            raise _fail(f"the string [{text}] is out of range for type [{type_name}]")
        return whole
    if type_name == "double":
        number = parse_double_prefix(text)
        if number is None:
            raise _fail(f"cannot convert the string [{text}] to a double")
        return number
    if type_name == "bool":
        if text in ("1", "true", "TRUE", "True"):
            return True
        if text in ("0", "false", "FALSE", "False"):
            return False
        raise _fail(f"cannot convert the string [{text}] to a bool")
    if type_name == "NodeStatus":
        if text in NODE_STATUS_NAMES:
            return text
        raise _fail(f"cannot convert the string [{text}] to a NodeStatus")
    raise ValueError(f"no string converter for type {type_name!r}")
