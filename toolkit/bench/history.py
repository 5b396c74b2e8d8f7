"""Results history in SQLite: every attempt of every run, so runs resume and compare.

Each finished attempt is written (and committed) as soon as it is known, so a
crash or a kill loses at most the attempt in flight, and ``--resume RUN`` skips
what is already recorded. ``btgen compare RUN_A RUN_B`` reads two runs back.
"""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

from .attempt import AttemptRecord

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    run_id TEXT PRIMARY KEY,
    started REAL NOT NULL,
    finished REAL,
    generator TEXT NOT NULL,
    options TEXT NOT NULL,
    metrics TEXT
);
CREATE TABLE IF NOT EXISTS attempts (
    run_id TEXT NOT NULL REFERENCES runs(run_id),
    task TEXT NOT NULL,
    sample INTEGER NOT NULL,
    success INTEGER NOT NULL,
    outcome TEXT NOT NULL,
    record TEXT NOT NULL,
    PRIMARY KEY (run_id, task, sample)
);
"""


def default_history_path() -> Path:
    return Path.home() / ".cache" / "btgen" / "history.sqlite"


class History:
    def __init__(self, path: str | Path | None = None):
        self.path = Path(path) if path else default_history_path()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.db = sqlite3.connect(str(self.path), timeout=30)
        self.db.executescript(SCHEMA)
        self.db.commit()

    def close(self) -> None:
        self.db.close()

    def start_run(self, run_id: str, generator: str, options: dict) -> None:
        self.db.execute("INSERT OR IGNORE INTO runs (run_id, started, generator, options) VALUES (?, ?, ?, ?)",
                        (run_id, time.time(), generator, json.dumps(options, sort_keys=True)))
        self.db.commit()

    def add(self, run_id: str, record: AttemptRecord) -> None:
        self.db.execute("INSERT OR REPLACE INTO attempts (run_id, task, sample, success, outcome, record) "
                        "VALUES (?, ?, ?, ?, ?, ?)",
                        (run_id, record.task, record.sample, int(record.success), record.outcome,
                         json.dumps(record.to_json())))
        self.db.commit()

    def finish_run(self, run_id: str, metrics: dict) -> None:
        self.db.execute("UPDATE runs SET finished = ?, metrics = ? WHERE run_id = ?",
                        (time.time(), json.dumps(metrics), run_id))
        self.db.commit()

    def records(self, run_id: str) -> list[AttemptRecord]:
        rows = self.db.execute("SELECT record FROM attempts WHERE run_id = ? ORDER BY task, sample", (run_id,))
        return [AttemptRecord.from_json(json.loads(row[0])) for row in rows]

    def done(self, run_id: str) -> set[tuple[str, int]]:
        return {(task, sample) for task, sample in
                self.db.execute("SELECT task, sample FROM attempts WHERE run_id = ?", (run_id,))}

    def runs(self) -> list[dict]:
        rows = self.db.execute("SELECT run_id, started, finished, generator, options FROM runs ORDER BY started")
        return [{"run_id": r[0], "started": r[1], "finished": r[2], "generator": r[3], "options": json.loads(r[4])}
                for r in rows]

    def resolve(self, run: str, before: str | None = None) -> str | None:
        """A run id, or ``latest`` (the newest finished run other than ``before``)."""
        if run != "latest":
            return run if any(r["run_id"] == run for r in self.runs()) else None
        finished = [r for r in self.runs() if r["finished"] and r["run_id"] != before]
        return finished[-1]["run_id"] if finished else None


def compare(history: History, run_a: str, run_b: str) -> dict:
    """Per-task changes from run A to run B (success of sample 0, else of any sample)."""
    def by_task(run_id: str) -> dict[str, bool]:
        out: dict[str, bool] = {}
        for record in history.records(run_id):
            out[record.task] = out.get(record.task, False) or record.success
        return out

    a, b = by_task(run_a), by_task(run_b)
    tasks = sorted(set(a) | set(b))
    return {
        "run_a": run_a, "run_b": run_b,
        "regressions": [t for t in tasks if a.get(t) and not b.get(t, False)],
        "fixes": [t for t in tasks if b.get(t) and not a.get(t, False)],
        "only_in_a": [t for t in tasks if t not in b],
        "only_in_b": [t for t in tasks if t not in a],
        "success_a": sum(a.values()), "success_b": sum(b.values()), "tasks": len(tasks),
    }
