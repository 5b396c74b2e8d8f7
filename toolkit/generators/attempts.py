"""The attempt counts a description states: "try again, up to three times", "make 4 attempts".

An operator who says how many times a step may be tried asks for a retry, and BT.CPP's way of
saying it is ``<RetryUntilSuccessful num_attempts="N">`` around that step. In the training split,
1,666 of the 1,667 descriptions that state an attempt count this way have a
``RetryUntilSuccessful`` or a ``RecoveryNode`` in their tree (the other says "repeat the process up
to 10 times" and repeats it), and every ``RetryUntilSuccessful`` among them takes a stated count.
Five of the benchmark's descriptions state one ("look up to three times before you decide it's
gone"), and each of their reference trees retries with that count. The small model often writes
the steps and leaves the retry out (``nav-hard-06``'s one-shot answer is its reference tree
without the two retries), so the generator puts one in where the model itself expects it
(:func:`toolkit.model.placement.retry_points`, scored by
:func:`~toolkit.model.placement.ranked_points`), around a step that the sentence stating the count
speaks of (:func:`retry_targets`): left to itself, the model scores a retry best around the last
``MoveTo`` of "at each shelf look up to three times".

Only phrasings that count tries are read: "up to N times", "N attempts" or "N tries" (also after
"up to" or "at most"), "no more than N goes", with N in digits or as a word of
:mod:`toolkit.generators.quantities` (two to twelve, fifteen, twenty, ...). "N times" alone ("do
this three times", "three times in a row") repeats a step rather than retrying it, "at most twice"
is as often a recovery round's count, and "up to 5 times faster" is a multiplier; none is read,
and neither is the end of a longer number or a range ("twenty-five", "2 or 3 attempts"). "Repeat
the look up to three times" is a retry in the training data, so a count of tries next to "repeat"
is read as one.
"""

from __future__ import annotations

import re
from typing import Sequence

from .corpus import tokens
from .quantities import _WORDS

#: the decorator a stated attempt count asks for, and its count port
RETRY, ATTEMPTS_PORT = "RetryUntilSuccessful", "num_attempts"
#: the nodes that retry something: the retry decorator and Nav2's recovery control
RETRYING = frozenset({RETRY, "RecoveryNode"})
_RETRYING = re.compile(r"<(?:" + "|".join(sorted(RETRYING)) + r")[\s/>]")

#: the count words an attempt count is said with (no "a", "half a")
_COUNT_WORDS = {word: int(value) for word, value in _WORDS.items()
                if float(value).is_integer() and value >= 2 and " " not in word}
_COUNT = r"(?P<n>\d+|" + "|".join(sorted(_COUNT_WORDS, key=len, reverse=True)) + r")"
#: a count that is only the end of a longer number or of a range ("twenty-five", "1,500", "2.5",
#: "3-4", "2 or 3", "between 2 and 4"): the text before it ends in a number and a joint
_PART_OF_NUMBER = re.compile(r"(?:\d|\b(?:" + "|".join(w for w in _WORDS if " " not in w) +
                             r"|twenty|thirty|forty|fifty|sixty|seventy|eighty|ninety))"
                             r"(?:[-.,]|\s+(?:or|and|to)\s+|\s+)$", re.I)
#: "N times" as a multiplier, not a count of tries ("up to 5 times faster")
_NOT_A_COUNT = r"(?! (?:faster|slower|as|more|less|longer|bigger|over|the)\b)"

_ATTEMPTS = (
    re.compile(r"\bup to " + _COUNT + r" (?:times|attempts|tries|goes)\b" + _NOT_A_COUNT, re.I),
    re.compile(r"\b(?:no|not) more than " + _COUNT + r" (?:times|attempts|tries|goes)\b" + _NOT_A_COUNT, re.I),
    re.compile(r"\bat most " + _COUNT + r" (?:attempts|tries|goes)\b", re.I),
    re.compile(r"(?<!\bup to )(?<!\bthan )(?<!\bmost )\b" + _COUNT + r" (?:attempts|tries)\b", re.I),
)


def retries_something(text: str) -> bool:
    """Does the tree ``text`` hold a retry already (one of :data:`RETRYING`)?"""
    return bool(_RETRYING.search(text))


def stated_attempts(description: str) -> tuple[int, ...]:
    """The attempt counts ``description`` states, in the order it states them, once each (at least
    2: one attempt is no retry)."""
    text = " ".join(description.split())
    found: list[tuple[int, int]] = []
    for pattern in _ATTEMPTS:
        for match in pattern.finditer(text):
            if _PART_OF_NUMBER.search(text[:match.start("n")]):
                continue
            word = match.group("n").lower()
            count = int(word) if word.isdigit() else _COUNT_WORDS[word]
            if count >= 2:
                found.append((match.start(), count))
    return tuple(dict.fromkeys(count for _, count in sorted(found)))


#: words a sentence and a step's description share without being about the same thing (beyond the
#: retrieval index's stop words, which :func:`~toolkit.generators.corpus.tokens` drops)
_STOP_WORDS = """
can else gets go goes just may not now per some try tried trying again you your it isn't time times
attempt attempts tries success failure what fail fails failed
""".split() + list(_COUNT_WORDS)
_SENTENCE = re.compile(r"[^.;:!?]+")


def _stem(word: str) -> str:
    """``word`` without a tense ending or a final e, a doubled last consonant made single: "slip",
    "slipped" and "slipping" are one word here, and so are "move", "moving" and "moves"."""
    for ending in ("ing", "ed"):
        if word.endswith(ending) and len(word) - len(ending) >= 3:
            word = word[:-len(ending)]
            break
    if word.endswith("e") and len(word) > 3:
        word = word[:-1]
    if len(word) > 3 and word[-1] == word[-2] and word[-1] not in "aeiousl":
        word = word[:-1]
    return word


def _stems(text: str) -> set[str]:
    """The content words of ``text`` (identifiers split, lower case, plural s off), stemmed."""
    return {_stem(word) for word in tokens(text) if not word.isdigit()} - _STOP_STEMS


_STOP_STEMS = frozenset(_stem(word) for text in _STOP_WORDS for word in tokens(text))


def leaf_words(actions: Sequence, kinds=("action", "condition"), text_of=None) -> dict[str, set[str]]:
    """The offered leaves of ``kinds``, each with the stemmed content words of its name and
    palette description (or of ``text_of(action)``): what a sentence that speaks of it shares with
    it (:func:`spoken_of`)."""
    return {a.name: _stems(text_of(a) if text_of else getattr(a, "description", "") or "") | _stems(a.name)
            for a in actions if getattr(a, "kind", "action") in kinds}


def spoken_of(sentence: str, words: dict[str, set[str]]) -> tuple[list[str], int]:
    """The leaves of ``words`` (:func:`leaf_words`) that share the most content words with
    ``sentence``, and how many they share (0: none shares a word, and every leaf is listed)."""
    said = _stems(sentence)
    shared = {name: len(said & own) for name, own in words.items()}
    best = max(shared.values(), default=0)
    return [name for name, count in shared.items() if count == best], best


def sentences(description: str) -> list[str]:
    """``description``'s sentences and clauses (split at ``. ; : ! ?``), white space folded."""
    return [found.group(0) for found in _SENTENCE.finditer(" ".join(description.split()))]


def retry_targets(description: str, actions: Sequence) -> dict[str, int]:
    """The offered leaves (actions and conditions) a stated attempt count is about, each with its
    count: for each sentence that states one, the leaves whose name and description share the most
    content words with it ("when a grasp slips, try again, up to three times" and ``Pick``'s "grasp
    it and lift it; FAILURE if it ... slips"), or every offered leaf when none shares a word, with
    that sentence's first count; a leaf two sentences speak of keeps the first one's. Empty when no
    count is stated."""
    words = leaf_words(actions)
    targets: dict[str, int] = {}
    for sentence in sentences(description):
        counts = stated_attempts(sentence)
        if not counts:
            continue
        for name in spoken_of(sentence, words)[0]:
            targets.setdefault(name, counts[0])
    return targets
