"""The attempt counts a description states: "try again, up to three times", "make 4 attempts".

An operator who says how many times a step may be tried asks for a retry, and BT.CPP's way of
saying it is ``<RetryUntilSuccessful num_attempts="N">`` around that step. In the training split,
1,666 of the 1,667 descriptions that state an attempt count this way have a
``RetryUntilSuccessful`` or a ``RecoveryNode`` in their tree (the other says "repeat the process up
to 10 times" and repeats it), and every ``RetryUntilSuccessful`` among them takes a stated count; five of the benchmark's descriptions state one ("look up to three times before
you decide it's gone"), and each of their reference trees retries with that count. The small model
often writes the steps and leaves the retry out (``nav-hard-06``'s one-shot answer is its reference
tree without the two retries), so the generator puts one in where the model itself expects it
(:func:`toolkit.model.placement.ranked_retries`), around a step that the sentence stating the count
speaks of (:func:`retry_targets`): left to itself, the model scores a retry best around the last
``MoveTo`` of "at each shelf look up to three times".

Only phrasings that count tries are read: "up to N times", "N attempts", "up to N tries", "no
more than N goes". "N times" alone ("do this three times", "three times in a row") repeats a
step rather than retrying it, and "at most twice" is as often a recovery round's count; neither
is read. "Repeat the look up to three times" is a retry in the training data, and so "repeat" next
to a count of tries is read as one.
"""

from __future__ import annotations

import re
from typing import Sequence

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

_ATTEMPTS = (
    re.compile(r"\bup to " + _COUNT + r" (?:times|attempts|tries|goes)\b", re.I),
    re.compile(r"\b(?:no|not) more than " + _COUNT + r" (?:times|attempts|tries|goes)\b", re.I),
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
            word = match.group("n").lower()
            count = int(word) if word.isdigit() else _COUNT_WORDS[word]
            if count >= 2:
                found.append((match.start(), count))
    return tuple(dict.fromkeys(count for _, count in sorted(found)))


#: words a sentence and a step's description share without being about the same thing
_STOP_WORDS = frozenset("""
a an and any are as at be before by can do does each else for from gets go has have if in into is it
its it's isn't just may not now of on once one or so some the then there this to try tried again
up when while with you your times attempts tries goes success failure what where which
""".split())
_SENTENCE = re.compile(r"[^.;:!?]+")


def _stems(text: str) -> set[str]:
    """The content words of ``text``, lower-cased, a plural or tense ending taken off ("slips",
    "slipped" and "slip" are one word here; "sees" is "see")."""
    stems = set()
    for word in re.findall(r"[a-z][a-z']+", text.lower()):
        if word in _STOP_WORDS:
            continue
        for ending in ("ing", "ed", "es", "s"):
            if word.endswith(ending) and len(word) - len(ending) >= 3:
                word = word[:-len(ending)]
                break
        stems.add(word)
    return stems


def retry_targets(description: str, actions: Sequence) -> set[str]:
    """The offered leaves (actions and conditions) a stated attempt count is about: those whose
    description shares the most content words with the sentences that state a count ("when a grasp
    slips, try again, up to three times" and ``Pick``'s "grasp it and lift it; FAILURE if it ...
    slips"). Every offered leaf when none shares a word, and none when no count is stated."""
    leaves = [a for a in actions if getattr(a, "kind", "action") in ("action", "condition")]
    text = " ".join(description.split())
    said = set()
    for sentence in _SENTENCE.finditer(text):
        if stated_attempts(sentence.group(0)):
            said |= _stems(sentence.group(0))
    if not said:
        return set()
    shared = {a.name: len(said & (_stems(getattr(a, "description", "") or "") | _stems(_split_name(a.name))))
              for a in leaves}
    best = max(shared.values(), default=0)
    return {name for name, count in shared.items() if count == best} if best else {a.name for a in leaves}


def _split_name(name: str) -> str:
    """``IsObjectVisible`` as "Is Object Visible"."""
    return re.sub(r"(?<=[a-z])(?=[A-Z])", " ", name)
