"""Tick throughput of our executor beside BT.CPP (behaviortreepy) and py_trees, on the same trees.

Each tree is described once (the ``TREES`` specs below) and instantiated in
three engines, which are then ticked with ``tick_exactly_once`` semantics (one
root tick per call, no wake-up re-ticks) in the same run:

* **ours**: ``toolkit.execute`` -- ``build_tree_from_text(xml, stubs=...)``
  with one stub factory per leaf name, ticked with ``ExecTree.tick_exactly_once``;
* **BT.CPP** 4.8.2 through behaviortreepy 0.1.4 (the newest binding; BT.CPP
  4.8.2 and 4.10 tick the control nodes used here alike, see
  ``toolkit/execute/oracle.py``): the same XML, each leaf type registered
  with ``register_simple_stateful_action`` (port-less, as the oracle does),
  ticked with ``Tree.tick_exactly_once``. Its controls and decorators are C++,
  but every leaf tick and halt is a call from C++ into Python through
  pybind11, as it is for any Python-scripted leaf;
* **py_trees** 2.6.0: an equivalent tree of ``py_trees.composites`` and
  ``py_trees.decorators`` ticked with ``root.tick_once()`` (the bare generator
  walk; ``BehaviourTree.tick()`` would add visitors and pre/post handlers).

Leaves. Every leaf has a script of outcome letters (S, F, R) that it cycles
through endlessly: the letter after the last is the first again (unlike
``btgen tick``'s ``ScriptBook``, where the last letter repeats), so the trees
keep running and finishing for as many ticks as are timed. The three leaf
implementations run the same three lines per tick (read the cursor, advance it
modulo the script length, return the pre-converted status) from ``on_start`` /
``on_running`` (ours, a ``StatefulActionNode``), the stateful-action callbacks
(BT.CPP) or ``update()`` (py_trees); each engine's halt hook is a Python no-op.
Each leaf keeps its own cursor, and halting a leaf does not move it.

The py_trees mapping and its limits:

==========================  ==========================================================
BT.CPP node                 py_trees equivalent
==========================  ==========================================================
ReactiveSequence            ``composites.Sequence(memory=False)``
ReactiveFallback            ``composites.Selector(memory=False)``
Sequence                    ``composites.Sequence(memory=True)`` (BT.CPP's Sequence
                            keeps its child index while a child is RUNNING and
                            restarts from the first child after FAILURE or a halt)
Fallback                    ``composites.Selector(memory=True)``
Inverter                    ``decorators.Inverter``
RetryUntilSuccessful        ``RetryUntilSuccessful`` below: a ``decorators.Decorator``
                            subclass that ports BT.CPP's loop. py_trees' own
                            ``decorators.Retry`` re-ticks a failed child only on the
                            next tick, where BT.CPP re-ticks it within the same tick
                            when it failed after RUNNING (and returns RUNNING when it
                            failed at once), so the built-in would drift from the
                            other two engines after the first such failure.
stateful action (leaf)      ``behaviour.Behaviour`` subclass whose ``update()``
                            returns the scripted status
==========================  ==========================================================

Limits of the mapping: it holds for the node types above and for children
that return SUCCESS, FAILURE or RUNNING only (py_trees has no SKIPPED, no
pre/post-condition scripts, no blackboard remapping). py_trees keeps a
finished child in SUCCESS/FAILURE until it is re-entered, where BT.CPP resets
it to IDLE; both re-start the child on its next tick, so leaf behaviour is the
same. py_trees calls a leaf's ``terminate()`` on every completion as well as on
interruption, BT.CPP only calls ``on_halted`` on interruption; the benchmark's
hooks do nothing either way. py_trees formats a debug log message on every
node tick even when debug logging is off; that is part of what it costs.

Before anything is timed, the three engines tick fresh copies of each tree
(leaves that also log their ticks and halts) for ``--check-ticks`` ticks (50);
the root status of every tick and the leaf trace of every tick must agree, or
a WARNING line says where they first differ. Timed runs use other fresh
copies whose leaves do not log.

Timing: ``time.perf_counter`` around a loop of N ``tick_exactly_once`` calls
(``root.tick_once`` for py_trees), the best of ``--repeat`` runs, with the
garbage collector left on and collected before each run. By default N is
calibrated per engine and tree so that the repeats of one engine on one tree
take about ``--seconds`` (1.0) in all; ``--ticks N`` fixes N for every engine. The
engines take turns within each round of repeats, so a change in the load of
a shared machine hits all three alike.
Trees keep their state between repeats (the scripts cycle, so the mix of
outcomes over many ticks is the same). ``--quick`` is a smoke run (few ticks,
no calibration). Usage::

    python benchmarks/bench_execute.py [--trees nav,wide] [--ticks N] [--seconds 1.0]
                                       [--repeat 5] [--quick] [--json results.json]
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from toolkit.execute.build import build_tree_from_text  # noqa: E402
from toolkit.execute.nodes.base import StatefulActionNode  # noqa: E402
from toolkit.execute.status import LETTERS  # noqa: E402

ENGINES = ("ours", "btcpp", "py_trees")
LABELS = {"ours": "ours", "btcpp": "BT.CPP", "py_trees": "py_trees"}
CHECK_TICKS = 50


# --- tree specs ---------------------------------------------------------------------------
@dataclass
class Spec:
    """One node: a BT.CPP type (or ``leaf``), its name, its attributes and its children."""

    kind: str
    name: str
    children: list["Spec"] = field(default_factory=list)
    attrs: dict[str, str] = field(default_factory=dict)
    letters: str = ""

    def walk(self):
        yield self
        for child in self.children:
            yield from child.walk()


def leaf(name: str, letters: str) -> Spec:
    return Spec("leaf", name, letters=letters)


def node(kind: str, name: str, *children: Spec, **attrs: str) -> Spec:
    return Spec(kind, name, list(children), {k: str(v) for k, v in attrs.items()})


def nav_tree() -> Spec:
    """Nav2's navigate-with-replanning-and-recovery shape in BT.CPP built-ins (19 nodes).

    RetryUntilSuccessful stands for Nav2's RecoveryNode: when navigation fails the
    recovery branch runs to completion (a Fallback with memory) and ends in failure
    (the inverted BackUp), so the retry re-ticks navigation within the same tick.
    """
    return node(
        "RetryUntilSuccessful", "NavigateRecovery",
        node("Fallback", "NavigateOrRecover",
             node("ReactiveSequence", "NavigateWithReplanning",
                  node("Inverter", "NotStuck", leaf("IsStuck", "FFFFFFFFFFFFFFFFFFFFFFFS")),
                  node("Fallback", "ComputePathToPose",
                       leaf("ComputePath", "SSSSSSRSSF"),
                       leaf("ClearGlobalCostmap", "RS")),
                  node("Fallback", "FollowPathRecovery",
                       leaf("FollowPath", "RRRRRRRSRRRRF"),
                       leaf("ClearLocalCostmap", "FRS"))),
             node("ReactiveFallback", "RecoveryFallback",
                  leaf("GoalUpdated", "FFFFFFFFFFFFFS"),
                  node("Sequence", "RecoveryActions",
                       leaf("ClearCostmaps", "S"),
                       leaf("Spin", "RRS"),
                       leaf("Wait", "RSF"),
                       node("Inverter", "BackUpThenRetry", leaf("BackUp", "RS"))))),
        num_attempts=2)


def wide_tree(kind: str = "Sequence", width: int = 50) -> Spec:
    """``width`` leaves under one control: mostly instant SUCCESS, every 10th runs a tick, one fails."""
    leaves = []
    for index in range(width):
        letters = "RS" if index % 10 == 9 else "S"
        if index == 23:
            letters = "SSSF"
        leaves.append(leaf(f"L{index:02d}", letters))
    return node(kind, f"Wide{kind}", *leaves)


def deep_tree(depth: int = 20) -> Spec:
    """``depth`` nested controls alternating Sequence/Fallback, a guard leaf beside each level."""
    inner = leaf("Work", "RRS")
    for level in reversed(range(depth)):
        if level % 2 == 0:
            guard = leaf(f"Guard{level:02d}", "SSSSSSSSF" if level == 6 else "S")
            inner = node("Sequence", f"Seq{level:02d}", guard, inner)
        else:
            guard = leaf(f"Guard{level:02d}", "FFFFFFFS" if level == 11 else "F")
            inner = node("Fallback", f"Fb{level:02d}", guard, inner)
    return inner


TREES = {
    "nav": ("Nav2-like navigate + recovery", nav_tree),
    "wide": ("Sequence of 50 leaves", lambda: wide_tree("Sequence")),
    "wide-reactive": ("ReactiveSequence of 50 leaves", lambda: wide_tree("ReactiveSequence")),
    "deep": ("20 nested Sequence/Fallback", deep_tree),
}


def to_xml(spec: Spec) -> str:
    def element(s: Spec, indent: str) -> str:
        if s.kind == "leaf":
            return f'{indent}<{s.name} name="{s.name}"/>'
        attrs = "".join(f' {k}="{v}"' for k, v in s.attrs.items())
        inner = "\n".join(element(c, indent + "  ") for c in s.children)
        return f'{indent}<{s.kind} name="{s.name}"{attrs}>\n{inner}\n{indent}</{s.kind}>'

    return ('<root BTCPP_format="4" main_tree_to_execute="Bench">\n  <BehaviorTree ID="Bench">\n'
            + element(spec, "    ") + "\n  </BehaviorTree>\n</root>\n")


def leaves_of(spec: Spec) -> list[Spec]:
    return [s for s in spec.walk() if s.kind == "leaf"]


# --- ours -----------------------------------------------------------------------------------
class OursLeaf(StatefulActionNode):
    def __init__(self, *args, statuses, **kwargs):
        super().__init__(*args, **kwargs)
        self.statuses = statuses
        self.n = len(statuses)
        self.i = 0

    def step(self):
        i = self.i
        self.i = (i + 1) % self.n
        return self.statuses[i]

    on_start = on_running = step

    def on_halted(self) -> None:
        pass


class OursLoggingLeaf(OursLeaf):
    log: list

    def step(self):
        i = self.i
        self.i = (i + 1) % self.n
        self.log.append(f"{self.name}={self.letters[i]}")
        return self.statuses[i]

    on_start = on_running = step

    def on_halted(self) -> None:
        self.log.append(f"{self.name}:halt")


class Ours:
    label = "ours"

    def __init__(self, spec: Spec, log: list | None = None):
        stubs = {}
        for s in leaves_of(spec):
            statuses = tuple(LETTERS[c] for c in s.letters)
            stubs[s.name] = self._factory(statuses, s.letters, log)
        self.tree = build_tree_from_text(to_xml(spec), stubs=stubs)
        self.tick = self.tree.tick_exactly_once

    @staticmethod
    def _factory(statuses, letters, log):
        def make(*args, **kwargs):
            if log is None:
                return OursLeaf(*args, statuses=statuses, **kwargs)
            leaf_node = OursLoggingLeaf(*args, statuses=statuses, **kwargs)
            leaf_node.letters, leaf_node.log = letters, log
            return leaf_node
        return make

    def status_name(self, status) -> str:
        return status.value

    def close(self) -> None:
        pass


# --- BT.CPP ----------------------------------------------------------------------------------
class BtCursor:
    def __init__(self, statuses):
        self.statuses = statuses
        self.n = len(statuses)
        self.i = 0

    def step(self, node):
        i = self.i
        self.i = (i + 1) % self.n
        return self.statuses[i]

    def halted(self, node) -> None:
        pass


class BtLoggingCursor(BtCursor):
    def __init__(self, statuses, name, letters, log):
        super().__init__(statuses)
        self.name, self.letters, self.log = name, letters, log

    def step(self, node):
        i = self.i
        self.i = (i + 1) % self.n
        self.log.append(f"{self.name}={self.letters[i]}")
        return self.statuses[i]

    def halted(self, node) -> None:
        self.log.append(f"{self.name}:halt")


class BtCpp:
    label = "BT.CPP"

    def __init__(self, spec: Spec, log: list | None = None):
        import behaviortreepy as bt

        mapping = {"S": bt.NodeStatus.SUCCESS, "F": bt.NodeStatus.FAILURE, "R": bt.NodeStatus.RUNNING}
        self.names = {getattr(bt.NodeStatus, n): n for n in ("SUCCESS", "FAILURE", "RUNNING", "IDLE", "SKIPPED")}
        self.factory = bt.BehaviorTreeFactory()
        self.cursors = []
        for s in leaves_of(spec):
            statuses = tuple(mapping[c] for c in s.letters)
            cursor = BtCursor(statuses) if log is None else BtLoggingCursor(statuses, s.name, s.letters, log)
            self.cursors.append(cursor)
            self.factory.register_simple_stateful_action(s.name, cursor.step, cursor.step, cursor.halted)
        self.tree = self.factory.create_tree_from_text(to_xml(spec))
        self.tick = self.tree.tick_exactly_once

    def status_name(self, status) -> str:
        return self.names[status]

    def close(self) -> None:
        self.tick = None
        self.tree = None  # a BT.CPP tree must not outlive its factory
        self.factory = None


# --- py_trees --------------------------------------------------------------------------------
def _py_trees_classes():
    import py_trees
    from py_trees.common import Status

    class PtLeaf(py_trees.behaviour.Behaviour):
        def __init__(self, name, statuses):
            super().__init__(name)
            self.statuses = statuses
            self.n = len(statuses)
            self.i = 0

        def update(self):
            i = self.i
            self.i = (i + 1) % self.n
            return self.statuses[i]

        def terminate(self, new_status) -> None:
            pass

    class PtLoggingLeaf(PtLeaf):
        def __init__(self, name, statuses, letters, log):
            super().__init__(name, statuses)
            self.letters, self.log = letters, log

        def update(self):
            i = self.i
            self.i = (i + 1) % self.n
            self.log.append(f"{self.name}={self.letters[i]}")
            return self.statuses[i]

        def terminate(self, new_status) -> None:
            # stop(INVALID) of a RUNNING leaf is an interruption: BT.CPP's halt
            if new_status == Status.INVALID and self.status == Status.RUNNING:
                self.log.append(f"{self.name}:halt")

    class RetryUntilSuccessful(py_trees.decorators.Decorator):
        """BT.CPP's RetryUntilSuccessful on py_trees (see the module docstring)."""

        def __init__(self, name, child, num_attempts: int):
            super().__init__(name=name, child=child)
            self.num_attempts = num_attempts
            self.tries = 0

        def tick(self):
            if self.status != Status.RUNNING:
                self.initialise()
            child = self.decorated
            attempts = self.num_attempts
            new = Status.FAILURE
            while self.tries < attempts or attempts == -1:
                # a child that is not RUNNING is what BT.CPP calls IDLE (it resets finished children)
                was_running = child.status == Status.RUNNING
                yield from child.tick()
                result = child.status
                if result == Status.FAILURE:
                    self.tries += 1
                    if not was_running and (self.tries < attempts or attempts == -1):
                        new = Status.RUNNING  # BT.CPP: emitWakeUpSignal() and return RUNNING
                        break
                    continue
                new = result
                break
            if new != Status.RUNNING:
                self.stop(new)
            self.status = new
            yield self

        def update(self):  # not used: tick() decides (Decorator.update is abstract)
            return self.decorated.status

        def terminate(self, new_status) -> None:
            self.tries = 0  # BT.CPP resets try_count_ on SUCCESS, on final FAILURE and in halt()

    return py_trees, Status, PtLeaf, PtLoggingLeaf, RetryUntilSuccessful


class PyTrees:
    label = "py_trees"

    def __init__(self, spec: Spec, log: list | None = None):
        py_trees, Status, PtLeaf, PtLoggingLeaf, Retry = _py_trees_classes()
        mapping = {"S": Status.SUCCESS, "F": Status.FAILURE, "R": Status.RUNNING}
        composites = py_trees.composites

        def build(s: Spec):
            if s.kind == "leaf":
                statuses = tuple(mapping[c] for c in s.letters)
                return PtLeaf(s.name, statuses) if log is None else PtLoggingLeaf(s.name, statuses, s.letters, log)
            children = [build(c) for c in s.children]
            if s.kind == "ReactiveSequence":
                return composites.Sequence(s.name, memory=False, children=children)
            if s.kind == "ReactiveFallback":
                return composites.Selector(s.name, memory=False, children=children)
            if s.kind == "Sequence":
                return composites.Sequence(s.name, memory=True, children=children)
            if s.kind == "Fallback":
                return composites.Selector(s.name, memory=True, children=children)
            if s.kind == "Inverter":
                return py_trees.decorators.Inverter(s.name, children[0])
            if s.kind == "RetryUntilSuccessful":
                return Retry(s.name, children[0], int(s.attrs["num_attempts"]))
            raise ValueError(f"no py_trees mapping for {s.kind}")

        self.root = build(spec)
        self.root.setup_with_descendants()
        self.tick = self.root.tick_once

    def status_name(self, status) -> str:
        return self.root.status.value

    def close(self) -> None:
        pass


# --- availability, checks, timing -----------------------------------------------------------------
def available_engines() -> tuple[dict[str, type], dict[str, str]]:
    """Engine classes that can run here, and why the others cannot."""
    engines: dict[str, type] = {"ours": Ours}
    missing: dict[str, str] = {}
    try:
        import behaviortreepy  # noqa: F401
        engines["btcpp"] = BtCpp
    except ImportError as error:
        missing["btcpp"] = f"behaviortreepy is not installed ({error})"
    try:
        import py_trees  # noqa: F401
        engines["py_trees"] = PyTrees
    except ImportError as error:
        missing["py_trees"] = f"py_trees is not installed ({error})"
    return engines, missing


def trace(engine_cls, spec: Spec, ticks: int) -> list[tuple[str, tuple[str, ...]]]:
    """(root status, leaf events) of each of the first ``ticks`` ticks of a fresh copy."""
    log: list[str] = []
    engine = engine_cls(spec, log)
    lines = []
    try:
        for _ in range(ticks):
            status = engine.tick()
            lines.append((engine.status_name(status), tuple(log)))
            log.clear()
    finally:
        engine.close()
    return lines


def check_agreement(spec: Spec, engines: dict[str, type], ticks: int) -> tuple[bool, list[str], dict]:
    """Do all engines give the same root status and leaf trace per tick? (ok, warnings, root statuses)."""
    traces = {}
    warnings = []
    for key, cls in engines.items():
        try:
            traces[key] = trace(cls, spec, ticks)
        except Exception as error:  # an engine that cannot run the tree is a disagreement, not a crash
            warnings.append(f"{LABELS[key]} failed to run the tree: {type(error).__name__}: {error}")
    reference = traces.get("ours")
    ok = not warnings and reference is not None
    for key, lines in traces.items():
        if key == "ours":
            continue
        for number, (mine, theirs) in enumerate(zip(reference, lines), start=1):
            if mine[0] != theirs[0]:
                warnings.append(f"root status differs from {LABELS[key]} at tick {number}: "
                                f"ours {mine[0]}, {LABELS[key]} {theirs[0]}")
                ok = False
                break
            if mine[1] != theirs[1]:
                warnings.append(f"leaf trace differs from {LABELS[key]} at tick {number}: "
                                f"ours {' '.join(mine[1])} | {LABELS[key]} {' '.join(theirs[1])}")
                ok = False
                break
    roots = {key: [line[0] for line in lines] for key, lines in traces.items()}
    return ok, warnings, roots


def run_ticks(engine, count: int) -> float:
    tick = engine.tick
    gc.collect()
    start = time.perf_counter()
    for _ in range(count):
        tick()
    return time.perf_counter() - start


def calibrate(engine_cls, spec: Spec, budget: float) -> int:
    """Ticks that take about ``budget`` seconds, measured on a throwaway copy."""
    engine = engine_cls(spec)
    try:
        count = 64
        while True:
            elapsed = run_ticks(engine, count)
            if elapsed >= 0.05 or count >= 1 << 24:
                break
            count *= 2
    finally:
        engine.close()
    return max(100, int(count * budget / max(elapsed, 1e-9)))


def time_engines(engines: dict[str, type], spec: Spec, counts: dict[str, int], repeat: int, say) -> dict:
    """Best-of-``repeat`` timings; the engines take turns each round, so a change of load hits all of them."""
    built, times = {}, {}
    try:
        for key, cls in engines.items():
            try:
                built[key] = cls(spec)
                times[key] = []
            except Exception as error:
                say(f"WARNING: {LABELS[key]} failed to build the tree: {type(error).__name__}: {error}")
        for _ in range(repeat):
            for key in list(times):
                try:
                    times[key].append(run_ticks(built[key], counts[key]))
                except Exception as error:
                    say(f"WARNING: {LABELS[key]} failed while timed: {type(error).__name__}: {error}")
                    del times[key]
    finally:
        for engine in built.values():
            engine.close()
    return {key: {"ticks": counts[key], "repeat": repeat, "best_s": min(t), "times_s": t,
                  "ticks_per_s": counts[key] / min(t)} for key, t in times.items()}


def machine_info() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    return {"cpu": cpu, "cpus": os.cpu_count(), "usable_cpus": usable,
            "python": f"{platform.python_implementation()} {platform.python_version()}",
            "platform": platform.platform()}


def engine_versions(engines) -> dict:
    from importlib.metadata import PackageNotFoundError, version

    def ver(package):
        try:
            return version(package)
        except PackageNotFoundError:
            return None

    versions = {"ours": f"btgen {ver('btgen') or '?'} (toolkit.execute, BT.CPP 4.10 semantics)"}
    if "btcpp" in engines:
        versions["btcpp"] = f"BT.CPP 4.8.2 via behaviortreepy {ver('behaviortreepy')}"
    if "py_trees" in engines:
        versions["py_trees"] = f"py_trees {ver('py_trees')}"
    return versions


def geomean(values) -> float | None:
    values = [v for v in values if v is not None and v > 0]
    return math.exp(sum(map(math.log, values)) / len(values)) if values else None


def run_benchmark(trees=None, *, quick: bool = False, ticks: int | None = None, seconds: float = 1.0,
                  repeat: int = 5, check_ticks: int = CHECK_TICKS, progress=None) -> dict:
    """Check and time every selected tree in every available engine; returns the results as a dict."""
    say = progress or (lambda text: None)
    names = list(trees or TREES)
    unknown = [n for n in names if n not in TREES]
    if unknown:
        raise ValueError(f"unknown tree(s) {', '.join(unknown)}; choose from {', '.join(TREES)}")
    engines, missing = available_engines()
    if quick:
        ticks = ticks or 300
        repeat = 1
    results = {"machine": machine_info(), "engines": engine_versions(engines), "missing": missing,
               "mode": "tick_exactly_once", "check_ticks": check_ticks, "quick": quick, "trees": {}}
    for name in names:
        description, make = TREES[name]
        spec = make()
        entry = {"description": description, "nodes": sum(1 for _ in spec.walk()),
                 "leaves": len(leaves_of(spec)), "engines": {}}
        ok, warnings, roots = check_agreement(spec, engines, check_ticks)
        entry["agree"] = ok
        entry["warnings"] = warnings
        seen = {status: roots["ours"].count(status) for status in ("SUCCESS", "FAILURE", "RUNNING")}
        entry["check_root_statuses"] = seen
        entry["compared_with"] = [k for k in engines if k != "ours"]
        if not entry["compared_with"]:
            verdict = "run (no other engine to compare them with)"
        else:
            verdict = "agree across " + ", ".join(LABELS[k] for k in engines) if ok else "DO NOT AGREE"
        say(f"{name}: {entry['nodes']} nodes; first {check_ticks} ticks " + verdict
            + f" (root {seen['RUNNING']} RUNNING, {seen['SUCCESS']} SUCCESS, {seen['FAILURE']} FAILURE)")
        for warning in warnings:
            say(f"WARNING {name}: {warning}")
        counts = {key: ticks or calibrate(cls, spec, seconds / repeat) for key, cls in engines.items()}
        entry["engines"] = time_engines(engines, spec, counts, repeat, lambda text: say(f"{name}: {text}"))
        for key, timing in entry["engines"].items():
            say(f"  {LABELS[key]:9s} {timing['ticks_per_s']:>12,.0f} ticks/s "
                f"({timing['ticks']:,} ticks, best of {repeat}: {timing['best_s']:.3f} s)")
        rates = {k: v["ticks_per_s"] for k, v in entry["engines"].items()}
        entry["ratios"] = {f"ours/{other}": (rates["ours"] / rates[other]
                                              if "ours" in rates and other in rates else None)
                           for other in ("btcpp", "py_trees")}
        results["trees"][name] = entry
    results["geomean"] = {
        **{f"{k}_ticks_per_s": geomean(t["engines"].get(k, {}).get("ticks_per_s") for t in results["trees"].values())
           for k in engines},
        **{ratio: geomean(t["ratios"][ratio] for t in results["trees"].values())
           for ratio in ("ours/btcpp", "ours/py_trees")},
    }
    results["all_agree"] = all(t["agree"] for t in results["trees"].values())
    return results


def render_table(results: dict) -> str:
    def rate(entry, key):
        value = entry["engines"].get(key, {}).get("ticks_per_s")
        return f"{value:,.0f}" if value else "n/a"

    def ratio(value):
        return f"{value:.2f}x" if value else "n/a"

    def agreed(entry):
        return "n/a" if not entry["compared_with"] else "yes" if entry["agree"] else "NO"

    head = (f"{'tree':15s} {'nodes':>5s} {'ours ticks/s':>13s} {'BT.CPP ticks/s':>15s} "
            f"{'py_trees ticks/s':>17s} {'ours/BT.CPP':>12s} {'ours/py_trees':>14s}  agree")
    lines = [head, "-" * len(head)]
    for name, entry in results["trees"].items():
        lines.append(f"{name:15s} {entry['nodes']:5d} {rate(entry, 'ours'):>13s} {rate(entry, 'btcpp'):>15s} "
                     f"{rate(entry, 'py_trees'):>17s} {ratio(entry['ratios']['ours/btcpp']):>12s} "
                     f"{ratio(entry['ratios']['ours/py_trees']):>14s}  {agreed(entry)}")
    g = results["geomean"]

    def grate(key):
        value = g.get(f"{key}_ticks_per_s")
        return f"{value:,.0f}" if value else "n/a"

    lines.append("-" * len(head))
    lines.append(f"{'geometric mean':15s} {'':5s} {grate('ours'):>13s} {grate('btcpp'):>15s} {grate('py_trees'):>17s} "
                 f"{ratio(g['ours/btcpp']):>12s} {ratio(g['ours/py_trees']):>14s}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trees", default=",".join(TREES),
                        help=f"comma-separated subset of {', '.join(TREES)} (default: all)")
    parser.add_argument("--ticks", type=int, default=None,
                        help="ticks per timed run for every engine (default: calibrated to --seconds)")
    parser.add_argument("--seconds", type=float, default=1.0,
                        help="about how long each engine spends on each tree, all repeats together (default 1.0)")
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per engine and tree; the best counts")
    parser.add_argument("--check-ticks", type=int, default=CHECK_TICKS,
                        help="ticks compared across engines before timing (default 50)")
    parser.add_argument("--quick", action="store_true", help="smoke run: 300 ticks, one repeat, no calibration")
    parser.add_argument("--json", type=Path, default=None, metavar="PATH", help="also write the results as JSON")
    args = parser.parse_args(argv)
    if args.ticks is not None and args.ticks < 1 or args.repeat < 1 or args.seconds <= 0 or args.check_ticks < 1:
        parser.error("--ticks, --repeat, --seconds and --check-ticks must be positive")

    def progress(text: str) -> None:
        print(text, flush=True)

    engines, missing = available_engines()
    info = machine_info()
    print(f"CPU: {info['cpu']} ({info['usable_cpus']} of {info['cpus']} CPUs usable); "
          f"Python: {info['python']} on {info['platform']}")
    for key, text in engine_versions(engines).items():
        print(f"engine {LABELS[key]:9s}: {text}")
    for key, reason in missing.items():
        print(f"engine {LABELS[key]:9s}: SKIPPED, {reason}")
    try:
        results = run_benchmark([t for t in args.trees.split(",") if t], quick=args.quick, ticks=args.ticks,
                                seconds=args.seconds, repeat=args.repeat, check_ticks=args.check_ticks,
                                progress=progress)
    except ValueError as error:
        parser.error(str(error))
    print()
    print(render_table(results))
    print("ratios > 1 mean ours ticks faster; every engine ticks with tick_exactly_once semantics "
          "(py_trees: root.tick_once())")
    if not results["all_agree"]:
        print("WARNING: the engines do not agree on every tree (see the WARNING lines above); "
              "their timings are not like for like")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
        print(f"results written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
