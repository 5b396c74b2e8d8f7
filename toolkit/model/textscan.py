"""What the value guards read: an unfinished document's tags, and the tokenizer's texts.

The decoder's guards (:mod:`toolkit.model.dataflow`, :mod:`toolkit.model.repeats`) look at the
text decoded so far, which stops in the middle of a document, and answer with token ids. Both
need the same tag patterns and the same index from token text to ids, so they live here once.
"""

from __future__ import annotations

import bisect
import re

#: an element being written, inside the quotes of one of its attributes: (name, attributes, attribute, value so far)
OPEN_VALUE = re.compile(r'<([A-Za-z_][A-Za-z0-9_]*)((?:\s+[^\s=<>/"]+="[^"]*")*)\s+([^\s=<>/"]+)="([^"]*)$')
#: one finished attribute: (name, value)
ATTRIBUTE = re.compile(r'([^\s=<>/"]+)="([^"]*)"')
#: any finished tag: (closing "/", name, attributes, self-closing "/")
ANY_TAG = re.compile(r'<(/?)([A-Za-z_][A-Za-z0-9_]*)((?:\s+[^\s=<>/"]+="[^"]*")*)\s*(/?)>')
#: how far back an open element can start (attributes are short: see GrammarLimits.max_text)
TAIL = 600


def open_value(text: str) -> tuple[re.Match, int] | None:
    """The :data:`OPEN_VALUE` match at the end of ``text`` and the offset its groups count from."""
    offset = max(0, len(text) - TAIL)
    found = OPEN_VALUE.search(text[offset:])
    return None if found is None else (found, offset)


class TokenIndex:
    """Token ids by their decoded text, and the texts in sorted order for prefix lookups."""

    def __init__(self, token_texts: list[str]):
        self.token_texts = token_texts
        self.ids_by_text: dict[str, list[int]] = {}
        for token_id, text in enumerate(token_texts):
            if text:
                self.ids_by_text.setdefault(text, []).append(token_id)
        self._sorted = sorted(self.ids_by_text)

    def ids(self, text: str) -> list[int]:
        """The tokens whose text is exactly ``text``."""
        return self.ids_by_text.get(text, [])

    def texts_toward(self, rest: str) -> list[str]:
        """The token texts that could come next on the way to writing ``rest``: a prefix of it,
        or all of it and perhaps more after."""
        found = [rest[:end] for end in range(1, len(rest)) if rest[:end] in self.ids_by_text]
        at = bisect.bisect_left(self._sorted, rest)
        while at < len(self._sorted) and self._sorted[at].startswith(rest):
            found.append(self._sorted[at])
            at += 1
        return found
