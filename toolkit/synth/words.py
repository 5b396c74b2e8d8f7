"""The words of the synthetic descriptions: the lexicon, the templates, names said aloud.

Two data files sit beside this module: ``lexicon.yaml`` (how a world's named
things and each palette node are said) and ``templates.yaml`` (jinja2 templates
that combine the phrases of a node's children). Both are read once. This
module also says identifiers (``ComputePathToPose`` -> "compute path to
pose"), world values (``shelf_a`` -> "shelf A") and numbers ("3" or "three"),
for the describer and for the mention check alike.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

import jinja2
import yaml

HERE = Path(__file__).resolve().parent
WORLD_BOUND = ("location", "door", "object", "place", "arm_pose")
NUMBER_WORDS = ("zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen "
                "fifteen sixteen seventeen eighteen nineteen twenty").split()


@lru_cache(maxsize=1)
def lexicon() -> dict:
    return yaml.safe_load((HERE / "lexicon.yaml").read_text(encoding="utf-8"))


@lru_cache(maxsize=1)
def templates() -> dict:
    return yaml.safe_load((HERE / "templates.yaml").read_text(encoding="utf-8"))


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:] if text else text


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    env = jinja2.Environment(undefined=jinja2.StrictUndefined, autoescape=False, keep_trailing_newline=False)
    env.filters["cap"] = _cap
    return env


@lru_cache(maxsize=4096)
def compiled(source: str) -> jinja2.Template:
    return environment().from_string(source)


def render(source: str, **variables) -> str:
    """One template rendered, whitespace collapsed."""
    return " ".join(compiled(source).render(**variables).split())


def split_identifier(name: str) -> list[str]:
    """``ComputePathToPose`` -> [Compute, Path, To, Pose]; ``go_to_goal`` -> [go, to, goal]."""
    parts: list[str] = []
    for chunk in re.split(r"[^A-Za-z0-9]+", name):
        parts += re.findall(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+|\d+", chunk) or ([chunk] if chunk else [])
    return parts


def humanize(name: str) -> str:
    """An identifier as lower-case words, acronyms kept (``IsGPSFixOK`` -> "is GPS fix OK")."""
    return " ".join(p if (p.isupper() and len(p) > 1) else p.lower() for p in split_identifier(name))


def value_forms(value: str) -> list[str]:
    """How a world value may be said; the first form is the neutral one."""
    known = lexicon()["values"].get(value)
    if known:
        return list(known)
    match = re.fullmatch(r"(red|green|blue|yellow)_(small|medium|large)", value)
    if match:
        color, size = match.groups()
        return [f"the {size} {color} cube"]
    match = re.fullmatch(r"bin_(\w+)", value)
    if match:
        return [f"the {match.group(1)} bin"]
    words = [w.upper() if len(w) == 1 else w for w in value.split("_")]
    return [" ".join(words)]


def preposition(target: str) -> str:
    """How something is put at a place: into a bin, on a spot or an object, in a zone."""
    if target.startswith("bin_"):
        return "into"
    if target.startswith("zone_") or target == "corner":
        return "in"
    return "on"


def number_forms(value: str) -> list[str]:
    """Ways a numeric literal may be written: as given, without a trailing .0, in words."""
    forms = [value]
    try:
        number = float(value)
    except ValueError:
        return forms
    if number.is_integer():
        whole = int(number)
        forms.append(str(whole))
        if 0 <= whole < len(NUMBER_WORDS):
            forms.append(NUMBER_WORDS[whole])
    else:
        forms.append(f"{number:g}")
    if 0 < number < 1:
        forms.append(f"{number * 100:g}%")
        forms.append(f"{number * 100:g} percent")
    return list(dict.fromkeys(forms))


def seconds(msec: str) -> str:
    """Milliseconds said in seconds: "30000" -> "30", "2500" -> "2.5"."""
    value = int(msec) / 1000
    return f"{value:g}"
