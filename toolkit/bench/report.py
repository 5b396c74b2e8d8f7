"""Conformance reports: JSON for machines, Markdown in the paper's Table I layout, JUnit XML
for CI, and a static HTML page with every generated tree drawn and colored by the status
each node last reached in its episode."""

from __future__ import annotations

import html
import json
from pathlib import Path
from xml.sax.saxutils import escape as xml_escape

from .attempt import AttemptRecord
from .metrics import LEVELS

ROWS = (("success_rate", "Success rate (SR)", "pct"), ("pass@1", "pass@1", "pct"), ("pass@k", "pass@k", "pct"),
        ("mean_generation_s", "Mean generation time (s)", "float"), ("action_coherency", "Action coherency", "pct"),
        ("xml_syntax", "XML syntax validity", "pct"), ("structural_correctness", "Structural correctness", "pct"),
        ("recovery_attempts", "Error recovery attempts", "int"),
        ("runtime_repairs", "of which runtime repairs", "int"),
        ("runtime_repairs_accepted", "runtime repairs spliced in", "int"))
COLORS = {"SUCCESS": "#b7e4c7", "FAILURE": "#f4a7a7", "RUNNING": "#ffe8a3", "SKIPPED": "#d9d9d9"}


def write_reports(directory: str | Path, run: dict, records: list[AttemptRecord], metrics: dict) -> dict[str, Path]:
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"json": out / "results.json", "markdown": out / "report.md", "junit": out / "junit.xml",
             "html": out / "index.html"}
    paths["json"].write_text(json.dumps({"run": run, "metrics": metrics, "attempts": [r.to_json() for r in records]},
                                        indent=2), encoding="utf-8")
    paths["markdown"].write_text(markdown(run, metrics, records), encoding="utf-8")
    paths["junit"].write_text(junit(run, records), encoding="utf-8")
    paths["html"].write_text(html_page(run, metrics, records), encoding="utf-8")
    return paths


def _cell(value, kind: str) -> str:
    if value is None:
        return "n/a"
    if kind == "pct":
        return f"{100 * value:.2f}%"
    if kind == "float":
        return f"{value:.2f}"
    return str(value)


def _rows(metrics: dict) -> list[tuple[str, list[str]]]:
    scopes = list(LEVELS) + ["overall"]
    k = run_k(metrics)
    rows = []
    for key, label, kind in ROWS:
        if key == "pass@k":
            if k == 1:
                continue
            key, label = f"pass@{k}", f"pass@{k}"
        rows.append((label, [_cell(metrics.get(s, {}).get(key), kind) for s in scopes]))
    return rows


def run_k(metrics: dict) -> int:
    keys = [key for key in metrics.get("overall", {}) if key.startswith("pass@")]
    return max((int(key[5:]) for key in keys), default=1)


def markdown(run: dict, metrics: dict, records: list[AttemptRecord]) -> str:
    lines = [f"# Conformance: `{run['generator']}`", "",
             f"run `{run['run_id']}`, options: {json.dumps(run.get('options', {}), sort_keys=True)}", "",
             "| metric | easy | medium | hard | overall |", "| --- | ---: | ---: | ---: | ---: |"]
    for label, cells in _rows(metrics):
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    counts = " / ".join(f"{metrics.get(s, {}).get('tasks', 0)} {s}" for s in LEVELS)
    lines += ["", f"Tasks: {counts}; attempts: {metrics['overall'].get('attempts', 0)}.", "",
              "| task | sample | outcome | scenarios | structure | ER |", "| --- | ---: | --- | --- | --- | --- |"]
    for r in records:
        scenarios = ", ".join(f"{s['name']}: {'ok' if s['success'] else s['outcome']}" for s in r.scenarios) or "-"
        structure = "-" if r.structure_ok is None else ("ok" if r.structure_ok else "missing")
        lines.append(f"| {r.task} | {r.sample} | {r.outcome} | {scenarios} | {structure} | {_er_cell(r)} |")
    return "\n".join(lines) + "\n"


def _er_cell(record: AttemptRecord) -> str:
    """Error recovery of one attempt: validation regenerations and runtime repairs (spliced in / asked)."""
    parts = []
    if record.recovery_attempts:
        parts.append(f"{record.recovery_attempts} regenerated")
    if record.runtime_repairs:
        parts.append(f"{record.runtime_repairs_accepted}/{record.runtime_repairs} repairs spliced")
    return ", ".join(parts) or "-"


def _repairs_html(record: AttemptRecord) -> str:
    items = []
    for scenario in record.scenarios:
        for repair in scenario.get("repairs") or []:
            verdict = "spliced in" if repair.get("accepted") else f"refused: {repair.get('error')}"
            items.append(f"<li>{html.escape(scenario['name'])}, tick {repair.get('tick')}: "
                         f"{html.escape(repair.get('path') or '')} failed ({html.escape(str(repair.get('reason')))}); "
                         f"{html.escape(verdict)}<pre>{html.escape(repair.get('before') or '')}</pre>&#8594;"
                         f"<pre>{html.escape(repair.get('after') or '')}</pre></li>")
    return f"<h3>runtime repairs</h3><ul>{''.join(items)}</ul>" if items else ""


def junit(run: dict, records: list[AttemptRecord]) -> str:
    failures = sum(1 for r in records if not r.success)
    total = sum(r.generation_seconds for r in records)
    cases = []
    for r in records:
        name = xml_escape(f"{r.task}[{r.sample}]", {'"': "&quot;"})
        case = f'  <testcase classname="conformance.{xml_escape(r.level)}" name="{name}" time="{r.generation_seconds:.3f}"'
        if r.success:
            cases.append(case + "/>")
        else:
            message = xml_escape(f"{r.outcome}: {r.error or ''}".strip(), {'"': "&quot;"})
            detail = xml_escape(json.dumps({"scenarios": r.scenarios, "diagnostics": r.diagnostics[:5]}, indent=1))
            cases.append(case + f'>\n    <failure message="{message}">{detail}</failure>\n  </testcase>')
    suite = xml_escape(f"btgen conformance {run['generator']}", {'"': "&quot;"})
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name="{suite}" tests="{len(records)}" '
            f'failures="{failures}" time="{total:.3f}">\n' + "\n".join(cases) + "\n</testsuite>\n")


def _tree_html(xml: str | None, status: dict) -> str:
    """The main tree with SubTrees expanded, as nested lists colored by each node's last status."""
    if not xml:
        return "<p><em>no tree</em></p>"
    try:
        from ..tree.parse import parse_document

        document = parse_document(xml)
    except Exception as exc:  # an answer that is not a tree is shown as text
        return f"<pre>{html.escape(xml[:4000])}</pre><p>{html.escape(str(exc))}</p>"
    main = document.main_tree_id()
    definition = document.tree(main) if main else (document.trees[0] if document.trees else None)
    if definition is None or definition.root is None:
        return f"<pre>{html.escape(xml[:4000])}</pre>"

    def node_html(node, parent_path: str, stack: tuple) -> str:
        path = f"{parent_path}/{node.label}"
        state = status.get(path)
        color = COLORS.get(state, "#ffffff")
        ports = " ".join(f"{html.escape(k)}={html.escape(v)}" for k, v in node.port_attributes().items())
        label = f"<b>{html.escape(node.label)}</b> <small>{ports}</small>"
        title = html.escape(f"{path}: {state or 'not ticked'}")
        children = ""
        if node.is_subtree:
            sub = document.tree(node.attributes.get("ID", ""))
            if sub is not None and sub.root is not None and sub.id not in stack:
                children = "<ul>" + node_html(sub.root, path, stack + (sub.id,)) + "</ul>"
        elif node.children:
            children = "<ul>" + "".join(node_html(c, path, stack) for c in node.children) + "</ul>"
        return f'<li><span class="node" style="background:{color}" title="{title}">{label}</span>{children}</li>'

    return '<ul class="tree">' + node_html(definition.root, definition.id or "BehaviorTree", (definition.id,)) + "</ul>"


def html_page(run: dict, metrics: dict, records: list[AttemptRecord]) -> str:
    header = "".join(f"<th>{s}</th>" for s in ("metric",) + LEVELS + ("overall",))
    table = "".join("<tr><td>" + html.escape(label) + "</td>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>"
                    for label, cells in _rows(metrics))
    sections = []
    for r in records:
        verdict = "pass" if r.success else "fail"
        failures = "".join(f"<li>{html.escape(f.get('path', ''))}: {html.escape(str(f.get('reason') or f.get('node')))}"
                           f"{' (recovered)' if f.get('recovered') else ''}</li>" for f in r.failures)
        scenarios = ", ".join(f"{html.escape(s['name'])}: {'ok' if s['success'] else html.escape(s['outcome'])}"
                              for s in r.scenarios)
        diagnostics = "".join(f"<li>{html.escape(d.get('code', ''))}: {html.escape(d.get('message', ''))}</li>"
                              for d in r.diagnostics[:8])
        frames = "".join(f'<img src="{html.escape(p)}" alt="episode frame">' for p in getattr(r, "frames", []) or [])
        sections.append(
            f'<section class="{verdict}"><h2>{html.escape(r.task)} <small>sample {r.sample}, {r.level}, '
            f'{html.escape(r.outcome)}</small></h2><p>scenarios: {scenarios or "-"}; generation '
            f'{r.generation_seconds:.2f} s; error recovery: {html.escape(_er_cell(r))}</p>'
            f'{_tree_html(r.tree, r.node_status)}' + _repairs_html(r)
            + (f"<h3>diagnostics</h3><ul>{diagnostics}</ul>" if diagnostics else "")
            + (f"<h3>failure records</h3><ul>{failures}</ul>" if failures else "") + frames + "</section>")
    legend = " ".join(f'<span class="node" style="background:{c}">{s}</span>' for s, c in COLORS.items())
    return f"""<!doctype html>
<html><head><meta charset="utf-8"><title>btgen conformance: {html.escape(run['generator'])}</title>
<style>
body {{ font-family: sans-serif; margin: 2em; }} table {{ border-collapse: collapse; }}
td, th {{ border: 1px solid #ccc; padding: 4px 8px; text-align: right; }} td:first-child {{ text-align: left; }}
section {{ border-top: 1px solid #ddd; margin-top: 1.5em; }} section.fail h2 {{ color: #a00; }}
ul.tree, ul.tree ul {{ list-style: none; padding-left: 1.4em; border-left: 1px dashed #bbb; }}
.node {{ display: inline-block; border: 1px solid #888; border-radius: 4px; padding: 1px 6px; margin: 2px 0; }}
img {{ max-width: 320px; margin: 4px; }}
</style></head><body>
<h1>Conformance: <code>{html.escape(run['generator'])}</code></h1>
<p>run {html.escape(run['run_id'])}; options {html.escape(json.dumps(run.get('options', {}), sort_keys=True))}</p>
<table><tr>{header}</tr>{table}</table>
<p>node colors: {legend}; white: never ticked</p>
{''.join(sections)}
</body></html>
"""
