"""The steps a description says may fail and have a way round: "if the door is jammed, go round by
the north passage instead".

An operator who says that a step may not work and what to do then asks for an alternative, and
BT.CPP's way of saying it is a ``Fallback`` whose first child holds the step and whose next child is
the way round. The training split says it of doors and drives ("if it cannot be opened, get to the
kitchen the long way round instead", "when the direct way is blocked, take the route past the
reception desk instead"): 96 of its descriptions say it in the words read here, and in each tree the
step is there with a way round, a Fallback's next child (``tests/test_detours.py``). The benchmark
says "jammed" and "will not open" of door A and the meeting room door (``nav-medium-01``,
``nav-medium-06``, ``nav-hard-02``, ``nav-hard-09``), words the training split does not use for it,
and the small model writes the door check and the drive with no way round: the robot stops at a
jammed door. So the generator gives such a tree a second go with the part that tries the door opened
as the first child of a new Fallback (:func:`toolkit.model.detour.detour_prefix`). Two more tasks
say it of a drive ("if the east end of the hallway turns out to be blocked, go into the open-plan
room and on to the kitchen from there", ``nav-medium-10``; ``nav-hard-10``).

A sentence (or a clause between ``. ; : ! ?``) is read when a clause in it that opens with "if",
"when", "whenever", "should" or "in case" says that something fails ("jammed", "stuck", "will
not", "won't", "cannot", "can't", "fails", "does not", "blocked"; up to the next comma) and the
sentence says what to do then ("instead", but not "instead of", "go round", "the long way",
"another way", "the other route", "by way of", "leave through", "from there": "go into the
open-plan room and on to the kitchen from there"). Its steps are the offered actions whose palette
description says when they fail (a FAILURE clause) and whose name and FAILURE clause share the
most content words with that clause (:func:`toolkit.generators.attempts.spoken_of`): ``OpenDoor``
("FAILURE if it is jammed or out of reach") for "if it's jammed", and for "if that door is shut
and will not open" by its name; ``MoveTo`` ("FAILURE if no path exists or the way is blocked") for
"if the east end of the hallway turns out to be blocked". A clause that shares no word with them
("if it stays stuck") is about what the sentence named before it ("use the meeting room door,
opening it when it is shut, and if it stays stuck, go by the other route"). "If the cube isn't
there, take the large one instead" says nothing fails, "if the bin cannot take another cube"
speaks of no action that fails, and "the jam jar" or "instead of the tray" say neither; all are
left to the model.
"""

from __future__ import annotations

import re
from typing import Sequence

from .attempts import leaf_words, sentences, spoken_of

#: words that say a step does not work ("jam" alone is a noun as often)
FAILING = re.compile(r"\b(?:jam(?:s|med)|stuck|will not|won'?t|cannot|can'?t|fails?|does not|doesn'?t|blocked)\b",
                     re.I)
#: words that say what to do then ("instead of" says what not to do)
INSTEAD = re.compile(r"\b(?:instead(?! of\b)|go(?:es|ing)? round|the long way|another way|(?:the )?other route|"
                     r"by way of|leave through|from there)\b", re.I)
#: the words that open the clause a failure is said in
_CONDITION = re.compile(r"\b(?:if|when|whenever|should|in case)\b", re.I)
#: the palette description of an action that can fail says when, from this word on
_CAN_FAIL = "FAILURE"
#: words the palette says of what any step does
_EVERY_STEP = frozenset({"robot"})


def _failure_clause(sentence: str) -> tuple[str, str] | None:
    """The clause of ``sentence`` that says something fails (from an "if" or "when" to the next
    comma, holding a word of :data:`FAILING`) and the words before it; None when there is none."""
    for opening in _CONDITION.finditer(sentence):
        clause = sentence[opening.start():].split(",", 1)[0]
        if FAILING.search(clause):
            return clause, sentence[:opening.start()]
    return None


def _failure_words(action) -> str:
    """What ``action``'s palette description says of when it fails (its FAILURE clause)."""
    description = getattr(action, "description", "") or ""
    return description[description.index(_CAN_FAIL):]


def detour_targets(description: str, actions: Sequence) -> list[str]:
    """The offered actions that ``description`` says may fail and have a way round (see the
    module), sentence by sentence, in the order offered; empty when it says so of none."""
    failing = [a for a in actions if _CAN_FAIL in (getattr(a, "description", "") or "")]
    # "the robot" is every mobile action's subject ("FAILURE if the robot is not docked"), no step's own word
    words = {name: own - _EVERY_STEP for name, own in leaf_words(failing, ("action",), _failure_words).items()}
    targets: list[str] = []
    for sentence in sentences(description):
        found = _failure_clause(sentence)
        if found is None or not INSTEAD.search(sentence):
            continue
        clause, before = found
        names, shared = spoken_of(clause, words)
        if not shared:   # "use the door, opening it when it is shut, and if it stays stuck": said before
            names, shared = spoken_of(before, words)
        targets += [name for name in names if shared and name not in targets]
    return targets
