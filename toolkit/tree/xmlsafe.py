"""The one safe XML parser: no DTDs, no entities, no network, bounded size and depth.

Model output and files mined from the internet are untrusted. Behavior trees
never need a DOCTYPE, so any DTD or entity declaration is refused outright
(this closes XXE and "billion laughs" before the parser sees them), the input
size is checked before parsing, libxml2's own depth guard is kept on, and the
tree's depth and element count are checked after parsing. Every refusal is a
:class:`~toolkit.errors.BtgenError` with a stable code, in well under a second.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from lxml import etree

from ..errors import BtgenError, error


@dataclass(frozen=True)
class Limits:
    """Resource bounds for one XML input."""

    max_bytes: int = 8 * 1024 * 1024
    max_depth: int = 128
    max_elements: int = 50_000


DEFAULT_LIMITS = Limits()

_DTD_RE = re.compile(rb"<!\s*(DOCTYPE|ENTITY|ELEMENT|ATTLIST)", re.I)
_DECL_ENCODING_RE = re.compile(r"^(\s*<\?xml[^>]*?)\sencoding=(['\"])[^'\"]*\2")


def _parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_comments=False,
        remove_pis=False,
        collect_ids=False,
    )


def to_bytes(text: str | bytes) -> bytes:
    if isinstance(text, bytes):
        return text
    # lxml refuses str input that declares an encoding; the str is already decoded.
    return _DECL_ENCODING_RE.sub(r"\1", text, count=1).encode("utf-8")


def parse_xml(text: str | bytes, source: str | None = None, limits: Limits = DEFAULT_LIMITS) -> etree._Element:
    """Parse untrusted XML into an lxml element (line numbers in ``sourceline``)."""
    data = to_bytes(text)
    if len(data) > limits.max_bytes:
        raise BtgenError(error("X003", f"input is {len(data):,} bytes, over the limit of {limits.max_bytes:,}",
                               file=source))
    match = _DTD_RE.search(data)
    if match:
        line = data.count(b"\n", 0, match.start()) + 1
        raise BtgenError(error("X002", f"<!{match.group(1).decode().upper()} ...> declarations are refused",
                               file=source, line=line))
    try:
        root = etree.fromstring(data, _parser())
    except etree.XMLSyntaxError as exc:
        message = str(exc.msg or exc)
        line = exc.lineno or (exc.position[0] if getattr(exc, "position", None) else None)
        if "depth" in message.lower():
            raise BtgenError(error("X004", f"nesting deeper than the parser allows ({message})",
                                   file=source, line=line)) from None
        raise BtgenError(error("X001", message, file=source, line=line)) from None
    _check_shape(root, source, limits)
    return root


def _check_shape(root: etree._Element, source: str | None, limits: Limits) -> None:
    count = 0
    stack = [(root, 1)]
    while stack:
        element, depth = stack.pop()
        count += 1
        if count > limits.max_elements:
            raise BtgenError(error("X009", f"more than {limits.max_elements:,} elements",
                                   file=source, line=element.sourceline))
        if depth > limits.max_depth:
            raise BtgenError(error("X004", f"elements nested {depth} deep, over the limit of {limits.max_depth}",
                                   file=source, line=element.sourceline))
        stack.extend((child, depth + 1) for child in element if isinstance(child.tag, str))


def read_file(path: str | Path, limits: Limits = DEFAULT_LIMITS) -> bytes:
    """Read a file for parsing, refusing oversized files before reading them whole."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > limits.max_bytes:
            raise BtgenError(error("X003", f"file is {size:,} bytes, over the limit of {limits.max_bytes:,}",
                                   file=str(path)))
        return path.read_bytes()
    except OSError as exc:
        raise BtgenError(error("X006", f"cannot read {path}: {exc.strerror or exc}", file=str(path))) from None


def parse_xml_file(path: str | Path, limits: Limits = DEFAULT_LIMITS) -> etree._Element:
    return parse_xml(read_file(path, limits), source=str(path), limits=limits)
