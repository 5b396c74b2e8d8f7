"""Which blackboard keys are certain to be written when a node starts: data flow along every path.

Text order is tick order, so "some node earlier in the text writes the key" (G201/G207) is
necessary for a read to succeed, but not sufficient. In
``<Fallback><Sequence><DetectObject location="{spot}"/>...</Sequence><MoveTo location="{spot}"/></Fallback>``
the ``MoveTo`` runs exactly when the first child failed, perhaps before ``DetectObject``
wrote anything, and BT.CPP's ``getInput`` then fails. The rules here say, for each kind of
control, which keys its children start with and which keys it guarantees when it returns
SUCCESS (a parent only goes on after a child's SUCCESS, or tries the next child after a
FAILURE, which guarantees nothing beyond what held when that child started):

* sequences: each child starts with what the previous child's success guaranteed;
* fallbacks, RoundRobin and Parallel: each child starts with what the node started with;
  the node's success guarantees what *every* child's success guarantees (one of them succeeded);
* IfThenElse / WhileDoElse: the ``then`` branch starts after the condition's success, the
  ``else`` branch without it; success guarantees what both branches do;
* RecoveryNode: success is its first child's success;
* decorators whose success is their child's success (retries, repeats, timeouts, rate
  controllers) pass it on; Inverter, ForceSuccess and ForceFailure guarantee nothing new;
* loops (``LoopString`` ...) write their value before each tick of the child, but may
  succeed at once on an empty queue: the child sees the value, the parent does not;
* any other control: each child starts with what the node started with, and success adds
  nothing (the safe assumption about a control whose rules we do not know).

The validator (:mod:`toolkit.verify.graph`, G208) and the decoder's pointer guard
(:mod:`toolkit.model.dataflow`) both apply these rules, to a parsed document and to an
unfinished one.
"""

from __future__ import annotations

from typing import Sequence

SEQUENCE = "sequence"
ALTERNATIVES = "alternatives"
BRANCH = "branch"
FIRST = "first"
PASS = "pass"
LOOP = "loop"
OPAQUE = "opaque"

KINDS = {
    **dict.fromkeys(("Sequence", "SequenceWithMemory", "ReactiveSequence", "AsyncSequence", "PipelineSequence",
                     "root", "BehaviorTree"), SEQUENCE),
    **dict.fromkeys(("Fallback", "ReactiveFallback", "AsyncFallback", "RoundRobin", "Parallel", "ParallelAll"),
                    ALTERNATIVES),
    **dict.fromkeys(("IfThenElse", "WhileDoElse"), BRANCH),
    "RecoveryNode": FIRST,
    **dict.fromkeys(("RetryUntilSuccessful", "Repeat", "Timeout", "Delay", "RunOnce", "RateController",
                     "DistanceController", "SpeedController", "SingleTrigger", "KeepRunningUntilFailure",
                     "Precondition", "SkipUnlessUpdated", "WaitValueUpdate"), PASS),
    **dict.fromkeys(("LoopInt", "LoopDouble", "LoopString", "LoopBool"), LOOP),
}


def kind_of(name: str | None) -> str:
    return KINDS.get(name or "", OPAQUE)


def child_entry(kind: str, entry: frozenset, outs: Sequence[frozenset]) -> frozenset:
    """What the next child (``outs`` holds the finished ones' success sets) starts with."""
    if kind == SEQUENCE and outs:
        return outs[-1]
    if kind == BRANCH and len(outs) == 1:
        return outs[0]
    return entry


def success_set(kind: str, entry: frozenset, outs: Sequence[frozenset]) -> frozenset:
    """What the node's SUCCESS guarantees, given what it started with and its children's success sets."""
    if not outs:
        return entry
    if kind == SEQUENCE:
        return outs[-1]
    if kind == ALTERNATIVES:
        common = outs[0]
        for out in outs[1:]:
            common = common & out
        return entry | common
    if kind == BRANCH:
        branches = outs[1:]
        if not branches:
            return entry
        common = branches[0]
        for out in branches[1:]:
            common = common & out
        return entry | common
    if kind in (FIRST, PASS):
        return outs[0]
    return entry
