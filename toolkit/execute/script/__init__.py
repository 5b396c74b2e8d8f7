"""BT.CPP 4.10's script language: ``Script``, ``ScriptCondition``, ``Precondition``
and the ``_skipIf``/``_successIf``/``_failureIf``/``_while`` and
``_onSuccess``/``_onFailure``/``_onHalted``/``_post`` attributes.

Parse once with :func:`parse_script` (errors BT.CPP reports when it builds the
tree raise :class:`ScriptSyntaxError`), then run :meth:`Script.evaluate`
against a blackboard-like environment as often as needed (errors BT.CPP
throws while ticking raise :class:`ScriptRuntimeError`). Read a result as a
condition with :func:`to_bool`, which applies ``Any::cast<bool>()``.

The environment is duck-typed::

    env.enums                  mapping of registered enum names to ints
    env.find(name)             entry or None (the env resolves '@' and remapping)
    env.create(name)           a new, empty, untyped entry
    env.write(entry, value)    store a value (the env bumps the update counter)
    entry.value, entry.type_name

Values are Python ``int``, ``float``, ``str``, ``bool`` (only when the
blackboard already held one) and ``None`` for an empty value; see
``values.py`` for how they map onto BT.CPP's ``Any`` and why most script
results are floats.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Mapping

from .errors import ScriptRuntimeError, ScriptSyntaxError
from .evaluate import evaluate as _evaluate
from .nodes import Assignment, Binary, Comparison, Literal, Name, Ternary, Unary
from .parser import parse_statements
from .values import to_bool

__all__ = [
    "Script",
    "ScriptRuntimeError",
    "ScriptSyntaxError",
    "check_script",
    "parse_script",
    "to_bool",
]


class Script:
    """A parsed script: one or more statements, the last one giving the result."""

    __slots__ = ("source", "statements", "_read", "_written")

    def __init__(self, source: str, statements: tuple):
        self.source = source
        self.statements = statements
        self._read, self._written = _scan(statements)

    def evaluate(self, env) -> object:
        """Run every statement in order and return the last one's value (None when empty)."""
        result: object = None
        try:
            for statement in self.statements:
                result = _evaluate(statement, env)
        except ScriptRuntimeError as err:
            if err.script is None:
                err.script = self.source
            raise
        except RecursionError:
            raise ScriptRuntimeError("the script is nested too deeply to be evaluated",
                                     self.source) from None
        return result

    def variables_read(self, enums: Mapping[str, int] | None = None) -> set[str]:
        """Names whose value the script may read (compound assignment targets included).

        A name may turn out to be an enum at run time; pass ``enums`` to drop those.
        """
        return {n for n in self._read if not enums or n not in enums}

    def variables_written(self) -> set[str]:
        """Names the script assigns with ``:=``, ``=`` or a compound operator."""
        return set(self._written)

    def __repr__(self) -> str:
        return f"Script({self.source!r})"


def _scan(statements) -> tuple[frozenset[str], frozenset[str]]:
    read: set[str] = set()
    written: set[str] = set()
    stack = list(statements)
    while stack:
        node = stack.pop()
        if isinstance(node, Name):
            read.add(node.name)
        elif isinstance(node, Assignment):
            if isinstance(node.target, Name):
                written.add(node.target.name)
                if node.op not in (":=", "="):
                    read.add(node.target.name)
            stack.append(node.value)
        elif isinstance(node, Binary):
            stack.extend((node.lhs, node.rhs))
        elif isinstance(node, Unary):
            stack.append(node.operand)
        elif isinstance(node, Comparison):
            stack.extend(node.operands)
        elif isinstance(node, Ternary):
            stack.extend((node.condition, node.then, node.otherwise))
        else:
            assert isinstance(node, Literal), node
    return frozenset(read), frozenset(written)


@lru_cache(maxsize=2048)
def _parse_cached(code: str) -> Script:
    statements = parse_statements(code)
    if not statements:
        raise ScriptSyntaxError("empty script", 0)
    return Script(code, tuple(statements))


def parse_script(code: str) -> Script:
    """Parse ``code``; raise ScriptSyntaxError where BT.CPP's ``ParseScript`` fails.

    A script with no statement (empty or blank) is an error, as in BT.CPP.
    Scripts are immutable, so identical code returns the same cached object.
    """
    return _parse_cached(code)


def check_script(code: str) -> ScriptSyntaxError | None:
    """The syntax error ``code`` has, or None (BT.CPP's ``ValidateScript``)."""
    try:
        parse_script(code)
    except ScriptSyntaxError as err:
        return err
    return None
