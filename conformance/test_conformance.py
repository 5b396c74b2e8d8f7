"""One test per benchmark task and sample: the generator's tree must succeed in the task's world."""

from __future__ import annotations

import json

PROPERTY = "btgen_attempt"  # read back by the plugin in conftest.py


def test_task(task_case, generator, btgen_state, recorded, record_property):
    from toolkit.bench.attempt import run_attempt

    task, sample = task_case
    option = btgen_state.config.option
    record = recorded.get((task.id, sample))
    if record is None:
        record = run_attempt(generator, task, sample, seed=option.seed, shots=option.shots,
                             error_recovery=option.error_recovery, time_budget_s=option.time_budget,
                             temperature=option.temperature)
    record_property(PROPERTY, json.dumps(record.to_json()))
    if not record.success:
        scenarios = ", ".join(f"{s['name']}: {s['outcome']}" for s in record.scenarios)
        detail = record.error or "; ".join(d["message"] for d in record.diagnostics[:3]) or scenarios
        raise AssertionError(f"{task.id} [{record.outcome}] {detail}")
