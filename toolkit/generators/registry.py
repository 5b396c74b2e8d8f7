"""Resolve a generator spec (``--generator SPEC``) to a :class:`Generator`.

Built-in specs:

=====================  ===========================================================
``reference``          the task's own reference tree (an upper bound for the harness)
``file:DIR``           pre-generated trees ``DIR/<task_id>.xml`` / ``DIR/<task_id>.<i>.xml``
``command:CMD``        a program speaking the JSON contract on stdin/stdout
``openai:MODEL``       an OpenAI-compatible chat-completions endpoint
``retrieval[:CORPUS]`` nearest-example TF-IDF retrieval with rebinding (non-LLM baseline)
``btgenbot2``          the embedded small model with grammar-constrained decoding
=====================  ===========================================================

Third-party generators are entry points in the group ``btgen.generators``
(``name = "package.module:Class"``). ``NAME`` or ``NAME:ARG`` loads the entry
point ``NAME`` and calls it as ``Class(ARG, **options)`` (``Class(**options)``
without an argument); it must return an object with ``generate(request)``.
Built-in names take precedence over entry points of the same name.

A spec that names no generator, a generator that cannot be loaded, or options
it does not accept raise :class:`~toolkit.errors.BtgenError` with code
``R001``; everything a generator does wrong at generation time is recorded in
its results instead.
"""

from __future__ import annotations

import importlib
import importlib.metadata

from ..errors import BtgenError, error
from .base import Generator

ENTRY_POINT_GROUP = "btgen.generators"

#: name -> ("module:Class", what the argument after ':' is, or None when it takes none)
BUILTIN = {
    "reference": ("toolkit.generators.reference:ReferenceGenerator", None),
    "file": ("toolkit.generators.files:FileGenerator", "DIR"),
    "command": ("toolkit.generators.command:CommandGenerator", "CMD"),
    "openai": ("toolkit.generators.openai_compat:OpenAIGenerator", "MODEL"),
    "retrieval": ("toolkit.generators.retrieval:RetrievalGenerator", None),
    "btgenbot2": ("toolkit.generators.btgenbot2:BtgenBot2Generator", None),
}
REQUIRED_ARGUMENT = {"file", "command", "openai"}


def parse_spec(spec: str) -> tuple[str, str | None]:
    """``"command:python gen.py"`` -> ``("command", "python gen.py")``; ``"reference"`` -> ``("reference", None)``."""
    name, sep, arg = spec.strip().partition(":")
    return name.strip(), (arg if sep else None)


def entry_points() -> dict:
    """Installed ``btgen.generators`` entry points by name."""
    try:
        found = importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)
    except TypeError:  # pragma: no cover - Python < 3.10 selection API
        found = importlib.metadata.entry_points().get(ENTRY_POINT_GROUP, [])
    return {ep.name: ep for ep in found}


def available_generators() -> list[str]:
    """Every spec form this installation resolves, built-ins first."""
    forms = [name + (f":{BUILTIN[name][1]}" if BUILTIN[name][1] else "") for name in BUILTIN]
    return forms + sorted(n for n in entry_points() if n not in BUILTIN)


def _fail(message: str, hint: str | None = None) -> BtgenError:
    return BtgenError(error("R001", message, hint=hint))


def _load(target: str):
    module, _, attr = target.partition(":")
    return getattr(importlib.import_module(module), attr)


def get_generator(spec: str, **options) -> Generator:
    """The generator for ``spec`` (see the module docstring); ``options`` go to its constructor."""
    if not isinstance(spec, str) or not spec.strip():
        raise _fail("no generator given", hint="use one of: " + ", ".join(available_generators()))
    name, arg = parse_spec(spec)
    if name in BUILTIN:
        factory = _load(BUILTIN[name][0])
        if name in REQUIRED_ARGUMENT and not (arg or "").strip():
            raise _fail(f"generator {name!r} needs an argument: {name}:{BUILTIN[name][1]}",
                        hint=f"e.g. --generator {name}:{BUILTIN[name][1]}")
    else:
        found = entry_points().get(name)
        if found is None:
            raise _fail(f"unknown generator {spec!r}",
                        hint="use one of: " + ", ".join(available_generators())
                             + f", or install a package with a {ENTRY_POINT_GROUP!r} entry point")
        try:
            factory = found.load()
        except Exception as exc:  # noqa: BLE001 - any import problem of a plugin is reported
            raise _fail(f"generator {name!r} ({found.value}) cannot be loaded: {type(exc).__name__}: {exc}",
                        hint="check that the package providing it is installed and imports") from None
    options = {k: v for k, v in options.items() if v is not None}
    try:
        generator = factory(arg, **options) if arg is not None else factory(**options)
    except (TypeError, ValueError) as exc:
        raise _fail(f"generator {spec!r}: {exc}",
                    hint="check the spec's argument and the --option KEY=VALUE settings") from None
    if not callable(getattr(generator, "generate", None)):
        raise _fail(f"generator {name!r} did not give an object with a generate(request) method")
    if not getattr(generator, "name", None) or getattr(generator, "name") == Generator.name:
        try:
            generator.name = spec
        except AttributeError:
            pass
    return generator
