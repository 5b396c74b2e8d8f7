"""The measured quantities a description states, in the units a palette's ports take.

A small model that reads "if it's below half" writes ``min_battery="0.5555"``, and one that reads
"wait a second" writes ``wait_duration="5000"``: a grammar that offers every number lets it. A
palette port that declares a ``unit`` (``fraction``, ``s``, ``ms``, ``m``, ``m/s``, ``rad``,
``Hz``) says what its number measures, so the generator can offer such a port only the values
the operator said, converted to the port's unit ("30 cm" is ``0.3`` for a port in metres, "a
quarter turn" ``1.57`` for one in radians, "once a second" ``1`` for one in hertz), when the
description says at least one quantity of that kind; a port whose kind the description never
mentions keeps every number. This is :func:`~toolkit.generators.coverage.grounded_actions` for
numbers. Counts are not quantities with a unit: an attempt count ("try again up to three times")
is read by :mod:`toolkit.generators.attempts`, and cycles and retry rounds are left alone (a count
is often implied rather than said: "until it's full, it holds four").

The reader works on the description text alone, like the rest of the grounding: a quantity is a
number (digits, or a word such as "two", "a", "half a") followed by a unit word, or one of
a few fixed phrasings ("below half", "once a second", "a quarter turn", "every 5 seconds").
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping, Sequence

from ..porttypes import UNITS

_WORDS = {"a": 1, "an": 1, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7,
          "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "fifteen": 15, "twenty": 20,
          "thirty": 30, "forty": 40, "fifty": 50, "sixty": 60, "ninety": 90, "a hundred": 100,
          "half a": 0.5, "half an": 0.5, "a quarter of a": 0.25, "a couple of": 2}
_DIGITS = r"(?P<n>\d+(?:\.\d+)?)"
_NUMBER = r"(?P<n>\d+(?:\.\d+)?|" + "|".join(sorted((re.escape(w) for w in _WORDS), key=len, reverse=True)) + r")"

#: unit words after a number: (pattern, kind, factor to the kind's base unit, also after a number word)
_UNIT_WORDS = (
    (r"%|per ?cent", "fraction", 0.01, False),
    (r"milliseconds?", "s", 0.001, True),
    (r"msecs?|ms", "s", 0.001, False),
    (r"seconds?", "s", 1.0, True),
    (r"secs?|s", "s", 1.0, False),
    (r"minutes?", "s", 60.0, True),
    (r"mins?", "s", 60.0, False),
    (r"millimet(?:er|re)s?", "m", 0.001, True),
    (r"mm", "m", 0.001, False),
    (r"centimet(?:er|re)s?", "m", 0.01, True),
    (r"cm", "m", 0.01, False),
    (r"met(?:er|re)s?", "m", 1.0, True),
    (r"m", "m", 1.0, False),
    (r"met(?:er|re)s? per second", "m/s", 1.0, True),
    (r"m ?/ ?s", "m/s", 1.0, False),
    (r"centimet(?:er|re)s? per second", "m/s", 0.01, True),
    (r"cm ?/ ?s", "m/s", 0.01, False),
    (r"degrees?", "rad", math.pi / 180, True),
    (r"deg|°", "rad", math.pi / 180, False),
    (r"(?:full )?turns?", "rad", 2 * math.pi, False),   # "2 turns"; "take a turn round the hall" is no angle
    (r"hertz", "Hz", 1.0, True),
    (r"hz", "Hz", 1.0, False),
    (r"times (?:a|per) second", "Hz", 1.0, True),
)

#: phrasings without a number in digits or a unit after it: (pattern, kind, value)
_PHRASES = (
    (r"\b(?:below|under|above|over|less than|more than|at least|at most|drops? (?:below|under)|"
     r"falls? (?:below|under)|reaches|hits) (?:about |roughly )?half\b", "fraction", 0.5),
    (r"\b(?:below|under|above|over|less than|more than) (?:a |one )?quarter\b", "fraction", 0.25),
    (r"\b(?:below|under|above|over|less than|more than) (?:a |one )?third\b", "fraction", 1 / 3),
    (r"\b(?:a|one) quarter[- ]turn\b|\bquarter of a turn\b", "rad", math.pi / 2),
    (r"\bhalf[- ](?:a[- ])?turn\b|\bturn (?:a|right) ?round\b|\bturn around\b", "rad", math.pi),
    (r"\b(?:a )?full (?:turn|circle|rotation)\b", "rad", 2 * math.pi),
    (r"\bonce (?:a|per|every) second\b|\bevery second\b", "Hz", 1.0),
    (r"\btwice (?:a|per) second\b", "Hz", 2.0),
)

_EVERY = re.compile(r"\bevery " + _NUMBER + r" (?P<u>seconds?|secs?|s|minutes?|mins?)\b", re.I)


def _number(text: str) -> float:
    text = text.lower()
    return float(text) if text[0].isdigit() else float(_WORDS[text])


def described_quantities(description: str) -> dict[str, list[float]]:
    """Each kind of quantity (``fraction``, ``s``, ``m``, ``m/s``, ``rad``, ``Hz``) the description
    states, with its values in the kind's base unit, in the order they are said (no repeats)."""
    text = " ".join(description.split())
    found: list[tuple[int, str, float]] = []
    for pattern, kind, factor, after_words in _UNIT_WORDS:
        # a unit word may follow a number word ("two seconds"); an abbreviation only digits ("2 s", "30cm")
        number, gap = (_NUMBER, r"[ -]") if after_words else (_DIGITS, r"[ -]?")
        after = r")(?![\w/])(?! per second)"   # "5 cm/s" and "2 metres per second" are speeds
        for match in re.finditer(r"(?<![\w.])" + number + gap + r"(?:" + pattern + after, text, re.I):
            found.append((match.start(), kind, _number(match.group("n")) * factor))
    for pattern, kind, value in _PHRASES:
        for match in re.finditer(pattern, text, re.I):
            found.append((match.start(), kind, value))
    for match in _EVERY.finditer(text):
        seconds = _number(match.group("n")) * (60.0 if match.group("u").lower().startswith("m") else 1.0)
        if seconds > 0:
            found.append((match.start(), "Hz", 1.0 / seconds))
    kinds: dict[str, list[float]] = {}
    for _, kind, value in sorted(found, key=lambda item: item[0]):
        values = kinds.setdefault(kind, [])
        if not any(math.isclose(value, v, rel_tol=1e-9) for v in values):
            values.append(value)
    return kinds


def _in_unit(kinds: Mapping[str, list[float]], unit: str) -> list[float]:
    """The stated quantities that a port in ``unit`` can take (a port in ms takes the durations)."""
    if unit == "ms":
        return [v * 1000.0 for v in kinds.get("s", ())]
    return list(kinds.get(unit, ()))


def literal(value: float, type_name: str = "double") -> str:
    """The number as a port literal BT.CPP converts: ``0.5``, ``1.57``, ``1000``; integers for int ports."""
    if type_name in ("int", "unsigned"):
        return str(int(round(value)))
    rounded = round(value, 2) if abs(value) >= 0.1 else round(value, 4)
    text = f"{rounded:.4f}".rstrip("0").rstrip(".")
    return text if text not in ("", "-0") else "0"


def stated_values(description: str, port) -> list[str]:
    """The literals ``port`` may take under grounding: the description's quantities in the port's
    ``unit``, or none (every number) when the port declares no unit or the description states no
    quantity of its kind."""
    return stated_literals(described_quantities(description), port)


def stated_literals(kinds: Mapping[str, list[float]], port, builtin: bool = False) -> list[str]:
    """The quantities ``kinds`` (:func:`described_quantities`) holds in ``port``'s unit, as its
    literals: the unit its palette declares, or for a BT.CPP built-in (``builtin``) the one
    :data:`BUILTIN_UNITS` gives its port; none for an output or a port without a unit."""
    unit, type_name = port_unit(port, builtin)
    if unit not in UNITS or getattr(port, "direction", "input") == "output":
        return []
    return literals_in_unit(kinds, unit, type_name)


def port_unit(port, builtin: bool = False) -> tuple[str, str]:
    """``(unit, type)`` of a port: its palette's ``unit``, or a built-in's from :data:`BUILTIN_UNITS`
    (``""`` when it has none)."""
    unit, type_name = getattr(port, "unit", "") or "", getattr(port, "type", "double")
    if not unit and builtin and getattr(port, "name", None) in BUILTIN_UNITS:
        unit, type_name = BUILTIN_UNITS[port.name]
    return unit, type_name


def literals_in_unit(kinds: Mapping[str, list[float]], unit: str, type_name: str) -> list[str]:
    """The stated quantities in ``unit`` as distinct literals of ``type_name`` (no negative integers)."""
    values = [literal(v, type_name) for v in _in_unit(kinds, unit)]
    if type_name in ("int", "unsigned"):
        values = [v for v in values if not v.startswith("-")]
    return list(dict.fromkeys(values))


#: the number ports of BT.CPP's built-ins that measure something, with their units and types
#: (``Timeout``'s and ``Sleep``'s ``msec``, ``Delay``'s ``delay_msec``; ``num_attempts`` and
#: ``num_cycles`` are counts)
BUILTIN_UNITS = {"msec": ("ms", "unsigned"), "delay_msec": ("ms", "unsigned")}


def builtin_stated(description: str) -> dict[str, list[str]]:
    """For :func:`~toolkit.model.grammar.compile_ebnf`'s ``stated``: each built-in decorator port
    with a unit (``Timeout``'s ``msec``) -> the description's quantities in that unit, when it
    states any ("give up after 30 seconds": ``30000``)."""
    kinds = described_quantities(description)
    found = {port: literals_in_unit(kinds, unit, type_name) for port, (unit, type_name) in BUILTIN_UNITS.items()}
    return {port: values for port, values in found.items() if values}


#: units whose stated quantity is never the port's default in disguise: a threshold ("below half")
#: is said when it matters, while "wait a moment" or "back up a little" next to "give up after 60
#: seconds" mean the default wait and distance (the training data's grammar records say so)
EXPLICIT_UNITS = ("fraction",)


def default_differs(port, stated: Sequence[str]) -> bool:
    """Whether leaving ``port`` out (a port in one of :data:`EXPLICIT_UNITS`) would give it a default
    that none of ``stated`` is ("under 25%" and ``IsBatteryLow``'s default threshold 0.2): the
    validator's V122 for a port left out."""
    default = getattr(port, "default", None)
    if default is None or not stated or getattr(port, "unit", "") not in EXPLICIT_UNITS:
        return False
    try:
        return not is_stated(float(default), stated)
    except ValueError:
        return True


def is_stated(number: float, stated: Sequence[str]) -> bool:
    """Whether ``number`` is one of the ``stated`` literals, within 2% (``1.5708`` is ``1.57``)."""
    return any(math.isclose(number, float(v), rel_tol=0.02, abs_tol=1e-6) for v in stated)


def grounded_numbers(description: str, actions: Sequence) -> list:
    """Copies of ``actions`` whose numeric ports with a ``unit`` offer only the description's
    quantities of that unit (see :func:`stated_values`); other ports are unchanged. A port left out
    keeps its default: making a stated threshold's port required (:func:`default_differs`) was
    measured and cost a task, since the forced attribute changes what the model writes after it."""
    kinds = described_quantities(description)
    grounded = []
    for action in actions:
        action = copy.deepcopy(action)
        for port in getattr(action, "ports", ()) or ():
            stated = stated_literals(kinds, port)
            if stated:
                port.values = stated
        grounded.append(action)
    return grounded


