"""The paper's Table I metrics, per level and overall, from attempt records.

* success rate: share of attempts whose tree succeeded in every scenario;
* pass@k: the unbiased estimator 1 - C(n-c, k) / C(n, k) per task, averaged
  (n samples of which c succeeded);
* mean generation time (seconds per attempt, recovery included);
* action coherency: share of answers using only the offered actions and built-ins;
* XML syntax validity: share of answers that are well-formed trees;
* structural correctness: share of answers meeting the task's structural
  requirements (tasks without requirements count when the tree is valid);
* error recovery attempts: regenerations after a validation error plus runtime
  repairs (the runtime validator's subtree regenerations), in total and per
  attempt; both kinds are also counted apart, and runtime repairs that were
  spliced in (accepted) too.
"""

from __future__ import annotations

from collections import defaultdict
from math import comb
from typing import Iterable

from .attempt import AttemptRecord

LEVELS = ("easy", "medium", "hard")


def pass_at_k(n: int, c: int, k: int) -> float:
    if n - c < k:
        return 1.0
    return 1.0 - comb(n - c, k) / comb(n, k)


def _summary(records: list[AttemptRecord], k: int) -> dict:
    if not records:
        return {"tasks": 0, "attempts": 0}
    by_task: dict[str, list[AttemptRecord]] = defaultdict(list)
    for record in records:
        by_task[record.task].append(record)
    n_attempts = len(records)

    def share(test) -> float:
        return sum(1 for r in records if test(r)) / n_attempts

    pass_k = {}
    for kk in sorted({1, k}):
        values = [pass_at_k(len(rs), sum(r.success for r in rs), min(kk, len(rs))) for rs in by_task.values()]
        pass_k[f"pass@{kk}"] = sum(values) / len(values)
    return {
        "tasks": len(by_task),
        "attempts": n_attempts,
        "success_rate": share(lambda r: r.success),
        **pass_k,
        "mean_generation_s": sum(r.generation_seconds for r in records) / n_attempts,
        "action_coherency": share(lambda r: r.coherent),
        "xml_syntax": share(lambda r: r.xml_valid),
        "structural_correctness": share(lambda r: r.valid and r.structure_ok is not False),
        "recovery_attempts": sum(r.recovery_attempts + r.runtime_repairs for r in records),
        "validation_repairs": sum(r.recovery_attempts for r in records),
        "runtime_repairs": sum(r.runtime_repairs for r in records),
        "runtime_repairs_accepted": sum(r.runtime_repairs_accepted for r in records),
        "recovery_per_attempt": sum(r.recovery_attempts + r.runtime_repairs for r in records) / n_attempts,
        "generator_errors": sum(1 for r in records if r.outcome == "generator_error"),
    }


def aggregate(records: Iterable[AttemptRecord], k: int = 1) -> dict:
    records = list(records)
    table = {level: _summary([r for r in records if r.level == level], k) for level in LEVELS}
    table["overall"] = _summary(records, k)
    for domain in ("navigation", "manipulation"):
        table[domain] = _summary([r for r in records if r.domain == domain], k)
    return table
