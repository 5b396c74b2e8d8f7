"""Pull the XML tree out of a language model's answer.

Models wrap trees in prose ("Here is your tree:") or Markdown fences. The
extractor finds the tree and says whether it had to: the strict validator
reports the surrounding text (X008) as an error, the lenient one as a warning,
so a generator is never credited for output a robot's parser would reject.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_FENCE_RE = re.compile(r"```[ \t]*(?:xml|XML)?[^\n]*\n(.*?)```", re.S)
_ROOT_RE = re.compile(r"<root\b.*?</root\s*>", re.S)
_DECL_RE = re.compile(r"<\?xml[^>]*\?>\s*")


@dataclass(frozen=True)
class Extraction:
    xml: str | None
    extracted: bool
    leading: str = ""
    trailing: str = ""
    how: str = "verbatim"

    @property
    def found(self) -> bool:
        return self.xml is not None


def extract_candidate(text: str) -> Extraction:
    """The tree in ``text``: verbatim when the text is only the tree, else extracted."""
    stripped = text.strip()
    body = _DECL_RE.sub("", stripped, count=1) if stripped.startswith("<?xml") else stripped
    if body.startswith("<root") and re.search(r"</root\s*>$", body):
        return Extraction(text, False)
    for fence in _FENCE_RE.finditer(text):
        inner = fence.group(1)
        match = _ROOT_RE.search(inner)
        if match:
            return Extraction(match.group(0), True, text[:fence.start()].strip(), text[fence.end():].strip(), "markdown fence")
    match = _ROOT_RE.search(text)
    if match:
        return Extraction(match.group(0), True, text[:match.start()].strip(), text[match.end():].strip(), "surrounding prose")
    return Extraction(None, False, how="none")
