"""The steps a description says may fail and have a way round: "if the door is jammed, go round by
the north passage instead".

An operator who says that a step may not work and what to do then asks for an alternative, and
BT.CPP's way of saying it is a ``Fallback`` whose first child holds the step and whose next child
is the way round. The training split says it of doors and drives ("if it cannot be opened, get to
the kitchen the long way round instead", "if you cannot get through, go by way of shelf C"): 188
of its descriptions say it in the words read here, and in each of the 187 whose tree has the step,
the step has a way round, a Fallback's next child or a ``RecoveryNode``'s recovery
(``tests/test_detours.py``). The benchmark says "jammed" and "will not
open" of door A and the meeting room door (``nav-medium-01``, ``nav-medium-06``, ``nav-hard-02``,
``nav-hard-09``), words the training split does not use for it, and the small model writes the
door check and the drive with no way round: the robot stops at a jammed door. So the generator
gives such a tree a second go with the part that tries the door opened as the first child of a new
Fallback (:func:`toolkit.model.detour.detour_prefix`). Two more tasks say it of a drive ("if the
east end of the hallway turns out to be blocked, go into the open-plan room and on to the kitchen
from there", ``nav-medium-10``; ``nav-hard-10``).

A sentence (or clause) is read when it says that something fails ("jammed", "stuck", "will not",
"won't", "cannot", "can't", "fails", "does not", "blocked") and what to do instead ("instead", "go
round", "the long way", "another way", "the other route", "by way of", "leave through", "from
there": "go into the open-plan room and on to the kitchen from there"). Its steps
are the offered actions whose palette description says when they fail (a FAILURE clause) and
which, by name and description, share the most content words with it
(:func:`toolkit.generators.attempts.spoken_of`): ``OpenDoor`` ("Open a closed door ...; FAILURE if
it is jammed ...") for "if it's jammed, leave through the kitchen door instead". A sentence that
shares no word with any such action names no step. "If the cube isn't there, take the large one
instead" says nothing fails, and is left to the model.
"""

from __future__ import annotations

import re
from typing import Sequence

from .attempts import leaf_words, sentences, spoken_of

#: words that say a step does not work
FAILING = re.compile(r"\b(?:jam(?:s|med)?|stuck|will not|won'?t|cannot|can'?t|fails?|does not|doesn'?t|blocked)\b",
                     re.I)
#: words that say what to do then
INSTEAD = re.compile(r"\b(?:instead|go(?:es|ing)? round|the long way|another way|(?:the )?other route|by way of|"
                     r"leave through|from there)\b", re.I)
#: the palette description of an action that can fail says when
_CAN_FAIL = "FAILURE"


def detour_targets(description: str, actions: Sequence) -> list[str]:
    """The offered actions that ``description`` says may fail and have a way round (those its
    sentences speak of most, sentence by sentence, in the order offered); empty when it says so of
    none."""
    failing = [a for a in actions if getattr(a, "kind", "action") == "action"
               and _CAN_FAIL in (getattr(a, "description", "") or "")]
    words = leaf_words(failing, kinds=("action",))
    targets: list[str] = []
    for sentence in sentences(description):
        if not (FAILING.search(sentence) and INSTEAD.search(sentence)):
            continue
        names, shared = spoken_of(sentence, words)
        targets += [name for name in names if shared and name not in targets]
    return targets
