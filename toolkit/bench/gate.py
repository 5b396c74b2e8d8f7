"""Release gates: YAML thresholds that turn a conformance run into pass or fail.

```yaml
min_success_rate: {easy: 0.9, medium: 0.8, hard: 0.6, overall: 0.85}
min_xml_syntax: 1.0          # every answer well-formed
min_action_coherency: 1.0
min_structural_correctness: 0.8
no_regression_against: latest   # or a run id: no task that passed there may fail now
```
"""

from __future__ import annotations

from pathlib import Path

from ..errors import BtgenError, error
from ..yamlspec import check_keys, load_yaml_file
from .history import History, compare

GATE_KEYS = ("min_success_rate", "min_xml_syntax", "min_action_coherency", "min_structural_correctness",
             "no_regression_against")
SCOPES = ("easy", "medium", "hard", "overall", "navigation", "manipulation")


def load_gate(path: str | Path) -> dict:
    data = load_yaml_file(path)
    problems = check_keys(data, allowed=GATE_KEYS, what="gate", source=str(path))
    rates = data.get("min_success_rate", {}) if isinstance(data, dict) else {}
    if isinstance(rates, dict):
        problems += check_keys(rates, allowed=SCOPES, what="min_success_rate", source=str(path))
    if problems:
        raise BtgenError(*problems)
    return {str(k): v for k, v in data.items()}


def evaluate_gate(gate: dict, metrics: dict, history: History | None = None, run_id: str | None = None
                  ) -> tuple[bool, list[str]]:
    lines: list[str] = []
    passed = True

    def need(label: str, value: float | None, minimum: float) -> None:
        nonlocal passed
        ok = value is not None and value + 1e-12 >= float(minimum)
        passed &= ok
        shown = "n/a" if value is None else f"{value:.3f}"
        lines.append(f"{'PASS' if ok else 'FAIL'} {label}: {shown} (minimum {float(minimum):.3f})")

    for scope, minimum in (gate.get("min_success_rate") or {}).items():
        need(f"success rate ({scope})", metrics.get(scope, {}).get("success_rate"), minimum)
    for key, metric in (("min_xml_syntax", "xml_syntax"), ("min_action_coherency", "action_coherency"),
                        ("min_structural_correctness", "structural_correctness")):
        if key in gate:
            need(metric.replace("_", " "), metrics["overall"].get(metric), gate[key])
    baseline = gate.get("no_regression_against")
    if baseline:
        resolved = history.resolve(str(baseline), before=run_id) if history is not None else None
        if resolved is None:
            lines.append(f"PASS no regression: no baseline run {baseline!r} in the history yet")
        else:
            diff = compare(history, resolved, run_id)
            ok = not diff["regressions"]
            passed &= ok
            lines.append(f"{'PASS' if ok else 'FAIL'} no regression against {resolved}: "
                         + (", ".join(diff["regressions"]) if diff["regressions"] else "none"))
    return passed, lines
