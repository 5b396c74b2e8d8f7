"""``btgen tick``: unit-test a tree's control flow with scripted leaves, no robot needed."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "tick",
        help="tick a tree whose named leaves follow outcome scripts",
        description="Tick TREE with BehaviorTree.CPP 4.10 semantics, replacing every node whose name attribute "
                    "appears in OUTCOMES.json by a scripted stub (whatever its type, so unknown leaf types are "
                    "fine). Each script is a string over S (SUCCESS), F (FAILURE), R (RUNNING), K (SKIPPED): one "
                    "letter per tick of that node, the last letter repeating. One line is printed per tick, "
                    "`<tick> <ROOT_STATUS> | <name>=<letter> <name>:halt ...`, listing in order each scripted "
                    "leaf ticked and each scripted leaf halted while RUNNING, until the root returns SUCCESS or "
                    "FAILURE or --ticks have passed. Where BT.CPP would throw (at load time or during a tick) "
                    "`EXC <message>` is printed and the exit code is 1; 2 means the files could not be read.",
        epilog=examples(
            "echo '{\"door_open\": \"F\", \"open_door\": \"RS\", \"go\": \"RRS\"}' > outcomes.json",
            "btgen tick tree.xml --script outcomes.json --ticks 10",
            "btgen tick tree.xml --script outcomes.json --ticks 10 --mode once",
            "btgen tick tree.xml --script outcomes.json --trace run.jsonl --btlog run.btlog",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("tree", metavar="TREE", help="BT.CPP v4 XML file")
    parser.add_argument("--script", "-s", required=True, metavar="OUTCOMES.json",
                        help="JSON object: node name -> outcome letters")
    parser.add_argument("--ticks", "-n", type=int, default=20, metavar="N", help="tick at most N times (default 20)")
    parser.add_argument("--palette", "-p", metavar="PALETTE",
                        help="palette (shipped name or file) describing the tree's custom nodes and their ports")
    parser.add_argument("--mode", choices=("exactly", "once"), default="exactly",
                        help="exactly: BT.CPP's tickExactlyOnce, one root tick per line (default); once: tickOnce, "
                             "which re-ticks at once while a wake-up signal is pending")
    parser.add_argument("--period-ms", type=float, default=100.0, metavar="MS",
                        help="simulated time between ticks, for Timeout, Delay, Sleep, RateController (default 100)")
    parser.add_argument("--main-tree", metavar="ID", help="BehaviorTree to run (default: main_tree_to_execute)")
    parser.add_argument("--trace", metavar="FILE.jsonl", help="write every transition, failure record and a summary")
    parser.add_argument("--btlog", metavar="FILE.btlog", help="write a Groot2 replay log (BT.CPP FileLogger2 format)")
    parser.set_defaults(func=run)


def _read_outcomes(path: str) -> dict:
    from ..errors import BtgenError, error
    from ..execute.scripted import OutcomeScriptError, check_outcomes

    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise BtgenError(error("X006", f"cannot read {path}: {exc.strerror or exc}", file=path)) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BtgenError(error("T001", f"not valid JSON: {exc.msg}", file=path, line=exc.lineno)) from None
    try:
        return check_outcomes(data)
    except OutcomeScriptError as exc:
        raise BtgenError(error("T001", str(exc), file=path)) from None


def run(args) -> int:
    from ..errors import BtgenError, error, warning
    from ..execute.build import build_tree
    from ..execute.errors import ExecutionError
    from ..execute.scripted import ScriptBook
    from ..execute.status import FAILURE, SUCCESS
    from ..execute.ticktest import TickLine
    from ..tree.parse import parse_file

    if args.ticks < 1:
        raise BtgenError(error("U001", "--ticks must be at least 1"))
    outcomes = _read_outcomes(args.script)
    document = parse_file(args.tree)
    palette = None
    if args.palette:
        from ..palette import find_palette

        palette = find_palette(args.palette)
    names = {node.attributes.get("name") for node, _ in document.walk()}
    for name in outcomes:
        if name not in names:
            print(warning("T002", f"{name!r} is scripted but no node in the tree has that name",
                          file=args.script).format(), file=sys.stderr)
    book = ScriptBook(outcomes)
    try:
        tree = build_tree(document, palette, stubs=book.stubs(), main_tree=args.main_tree)
    except ExecutionError as exc:
        print(TickLine(0, error=str(exc)).render())
        return 1
    tracer = None
    if args.trace or args.btlog:
        from ..execute.trace import Tracer

        try:
            tracer = Tracer(tree, jsonl=args.trace, btlog=args.btlog, palette=palette)
        except OSError as exc:
            raise BtgenError(error("X006", f"cannot write {exc.filename}: {exc.strerror}")) from None
    code = 0
    try:
        for number in range(1, args.ticks + 1):
            try:
                status = tree.tick(args.mode)
            except ExecutionError as exc:
                print(TickLine(number, error=str(exc)).render())
                code = 1
                break
            print(TickLine(number, str(status), book.take_events()).render(), flush=True)
            if status is SUCCESS or status is FAILURE:
                break
            tree.advance(args.period_ms)
    finally:
        if tracer is not None:
            tracer.close()
    return code
