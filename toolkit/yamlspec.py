"""Reading YAML spec files with line numbers, for every spec kind.

PyYAML forgets where a value came from. Specs must report the file and line of
each mistake, so this loader builds :class:`SpecMap` mappings that remember the
line of the mapping itself and of each key, and rejects duplicate keys (PyYAML
silently keeps the last one, which would hide a duplicated node name).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable

import yaml

from .errors import BtgenError, error


class SpecMap(dict):
    """A dict that knows the line of itself and of each of its keys (1-based)."""

    line: int | None = None
    key_lines: dict

    def line_of(self, key: str) -> int | None:
        return self.key_lines.get(key, self.line)


class SpecList(list):
    line: int | None = None


class _LineLoader(yaml.SafeLoader):
    """SafeLoader that records lines and refuses duplicate keys."""

    source: str | None = None


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> SpecMap:
    loader.flatten_mapping(node)
    result = SpecMap()
    result.line = node.start_mark.line + 1
    result.key_lines = {}
    for key_node, value_node in node.value:
        # Keys are names in every spec: take the text as written, so that YAML 1.1
        # does not turn a port called `on`, `off`, `yes` or `no` into a boolean.
        if isinstance(key_node, yaml.ScalarNode):
            key = key_node.value
        else:
            key = str(loader.construct_object(key_node, deep=True))
        line = key_node.start_mark.line + 1
        if key in result:
            raise BtgenError(error(
                "P003", f"duplicate key {key!r} (first at line {result.key_lines[key]})",
                file=loader.source, line=line))
        result[key] = loader.construct_object(value_node, deep=True)
        result.key_lines[key] = line
    return result


def _construct_sequence(loader: _LineLoader, node: yaml.SequenceNode) -> SpecList:
    result = SpecList(loader.construct_object(child, deep=True) for child in node.value)
    result.line = node.start_mark.line + 1
    return result


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def load_yaml_text(text: str, source: str | None = None) -> Any:
    """Parse YAML text into SpecMap/SpecList values; syntax errors become P001."""
    loader = _LineLoader(text)
    loader.source = source
    try:
        return loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = exc.problem or str(exc)
        raise BtgenError(error("P001", f"YAML syntax error: {problem}", file=source, line=line)) from None
    except yaml.YAMLError as exc:
        raise BtgenError(error("P001", f"YAML error: {exc}", file=source)) from None
    finally:
        loader.dispose()


def load_yaml_file(path: str | Path) -> Any:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise BtgenError(error("P009", f"cannot read {path}: {exc}", file=str(path))) from None
    return load_yaml_text(text, source=str(path))


def check_keys(mapping: Any, *, allowed: Iterable[str], required: Iterable[str] = (),
               what: str, source: str | None) -> list:
    """Diagnostics for unknown and missing keys of one spec mapping."""
    problems = []
    line = getattr(mapping, "line", None)
    if not isinstance(mapping, dict):
        return [error("P006", f"{what} must be a mapping, got {type(mapping).__name__}", file=source, line=line)]
    allowed = list(allowed)
    for key in mapping:
        if key not in allowed:
            hint = _did_you_mean(str(key), allowed)
            problems.append(error("P002", f"unknown key {key!r} in {what}", file=source,
                                  line=mapping.line_of(key) if isinstance(mapping, SpecMap) else line,
                                  hint=hint or f"allowed keys: {', '.join(allowed)}"))
    for key in required:
        if key not in mapping:
            problems.append(error("P007", f"{what} needs the key {key!r}", file=source, line=line))
    return problems


def _did_you_mean(word: str, choices: Iterable[str]) -> str | None:
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1)
    return f"did you mean {close[0]!r}?" if close else None


did_you_mean = _did_you_mean
