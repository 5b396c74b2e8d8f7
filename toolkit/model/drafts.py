"""Draft tokens for speculative decoding: an n-gram table of the training trees, then prompt lookup.

Speculative decoding (:meth:`toolkit.model.decode.Decoder.sample` with ``speculate``) needs a
cheap guess of the next few tokens; the model then checks the whole guess in one forward pass.
The trees the adapter writes are the trees it was trained on, in style: the same indentation,
closing tags, attribute order and node sequences. So the guess comes from a table of the
training trees' token n-grams: for the longest context of up to :data:`LONGEST` tokens seen
in them, the token that most often came next, chained up to the draft size. Where the table
has no entry, the guess is the continuation of the latest earlier occurrence of the text's tail
in the prompt or the answer so far (:func:`lookup_draft`): names and values from the
description, repeated blocks. An answer decoded again from inside an earlier one drafts from that
one first (:func:`hint_draft`).

The table is built once per (corpus file, tokenizer) and kept in the cache folder
(``$BTGEN_CACHE`` or ``~/.cache/btgen``, ``drafts/``) as JSON; a few seconds to build.
A guess only costs positions in a forward pass; what the answer is does not depend on it.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections import Counter, defaultdict
from pathlib import Path
from typing import Iterable, Sequence

#: the longest context the n-gram table keys on, and the shortest it trusts
LONGEST = 6
SHORTEST = 2
#: a continuation seen fewer times than this is left out of the table
MIN_COUNT = 2


def _after_latest(source: list[int], context: list[int], size: int, longest: int, shortest: int,
                  own: bool) -> list[int]:
    """Up to ``size`` tokens that followed, in ``source``, the latest occurrence of ``context``'s
    last ``longest`` (down to ``shortest``) tokens; with ``own`` (``source`` is ``context``) only
    an occurrence before the tail itself counts. Empty when there is none with tokens after it."""
    for n in range(min(longest, len(context) - 1 if own else len(context)), shortest - 1, -1):
        tail = context[len(context) - n:]
        last = len(source) - n - 1 if own else len(source) - n
        for start in range(last, -1, -1):
            if source[start] == tail[0] and source[start:start + n] == tail:
                found = source[start + n:start + n + size]
                if found:
                    return found
    return []


def lookup_draft(context: Sequence[int], size: int, longest: int = 4) -> list[int]:
    """Up to ``size`` tokens that followed the latest earlier occurrence of ``context``'s last
    ``longest`` (down to 1) tokens: prompt lookup, a draft that needs no second model. Empty when
    the tail has not occurred before."""
    context = list(context)
    return _after_latest(context, context, size, longest, 1, own=True)


def hint_draft(hint: Sequence[int], context: Sequence[int], size: int) -> list[int]:
    """Up to ``size`` tokens that followed, in ``hint`` (an earlier answer to the same prompt), the
    latest occurrence of ``context``'s last :data:`LONGEST` (down to :data:`SHORTEST`) tokens; empty
    when ``hint`` holds none of them. An answer decoded again from a point inside an earlier one
    (cover placement) mostly goes on as that one did, so its tokens are the best guess there."""
    return _after_latest(list(hint), list(context), size, LONGEST, SHORTEST, own=False)


class NgramDrafts:
    """The most frequent next token after each n-gram (``SHORTEST`` to ``LONGEST`` tokens) of a
    set of token sequences."""

    def __init__(self, table: dict[tuple[int, ...], int]):
        self.table = table

    @classmethod
    def from_sequences(cls, sequences: Iterable[Sequence[int]]) -> "NgramDrafts":
        counts: dict[tuple[int, ...], Counter] = defaultdict(Counter)
        for tokens in sequences:
            tokens = list(tokens)
            for i in range(SHORTEST, len(tokens)):
                for n in range(SHORTEST, min(LONGEST, i) + 1):
                    counts[tuple(tokens[i - n:i])][tokens[i]] += 1
        table = {}
        for key, seen in counts.items():
            token, count = seen.most_common(1)[0]
            if count >= MIN_COUNT:
                table[key] = token
        return cls(table)

    def continue_(self, context: Sequence[int], size: int) -> list[int]:
        """Chain the table's next tokens after ``context`` (longest known context first)."""
        out: list[int] = []
        window = list(context[-LONGEST:])
        for _ in range(size):
            for n in range(min(LONGEST, len(window)), SHORTEST - 1, -1):
                token = self.table.get(tuple(window[-n:]))
                if token is not None:
                    break
            else:
                break
            out.append(token)
            window = (window + [token])[-LONGEST:]
        return out

    def propose(self, context: Sequence[int], size: int) -> list[int]:
        """The table's draft after ``context``, else prompt lookup's."""
        return self.continue_(context, size) or lookup_draft(context, size)

    # ---------------------------------------------------------------- storage
    def to_json(self) -> str:
        return json.dumps({"longest": LONGEST, "shortest": SHORTEST, "min_count": MIN_COUNT,
                           "table": [[list(key), token] for key, token in self.table.items()]})

    @classmethod
    def from_json(cls, text: str) -> "NgramDrafts":
        data = json.loads(text)
        return cls({tuple(key): token for key, token in data["table"]})


def drafts_for_corpus(corpus: Path, tokenizer) -> NgramDrafts | None:
    """The n-gram drafts of the trees (``output`` fields) of a JSONL corpus, cached on disk; None
    when the corpus is not a JSONL file."""
    from ..train.data import read_jsonl
    from .cache import cache_root

    corpus = Path(corpus)
    if corpus.suffix != ".jsonl" or not corpus.is_file():
        return None
    digest = hashlib.sha256(corpus.read_bytes())
    digest.update(json.dumps([tokenizer.name_or_path.rsplit("/", 1)[-1], len(tokenizer),
                              LONGEST, SHORTEST, MIN_COUNT]).encode())
    path = cache_root() / "drafts" / f"{digest.hexdigest()[:20]}.json"
    if path.is_file():
        try:
            return NgramDrafts.from_json(path.read_text(encoding="utf-8"))
        except (ValueError, KeyError):
            pass  # a damaged cache entry is rebuilt
    trees = [record["output"] for record in read_jsonl(corpus)]
    drafts = NgramDrafts.from_sequences(tokenizer(trees, add_special_tokens=False)["input_ids"])
    path.parent.mkdir(parents=True, exist_ok=True)
    # a name of this process's own: the suite's workers (pytest -n) may build the same table at once
    partial = path.with_name(f"{path.stem}.{os.getpid()}.tmp")
    partial.write_text(drafts.to_json(), encoding="utf-8")
    partial.replace(path)
    return drafts
