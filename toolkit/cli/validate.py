"""``btgen validate``: check trees against a palette the way BT.CPP 4.10 would."""

from __future__ import annotations

import json
import sys

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "validate",
        help="validate BT.CPP v4 trees against a palette",
        description="Validate BehaviorTree.CPP v4 XML trees against a palette (YAML or TreeNodesModel XML). "
                    "Exit 0 when every tree is valid, 1 when any is not, 2 on usage errors.",
        epilog=examples(
            "btgen validate examples/trees/*.xml --palette mobile_base",
            "btgen validate tree.xml --palette nav2_tree_nodes.xml --format json",
            "btgen validate answer.txt --palette tabletop_manipulator --actions Pick,Place --extract",
        ),
        formatter_class=__import__("argparse").RawDescriptionHelpFormatter,
    )
    parser.add_argument("trees", nargs="+", metavar="TREE", help="XML files (or text files with --extract)")
    parser.add_argument("--palette", "-p", required=True,
                        help="palette: a YAML or TreeNodesModel XML file, or a shipped palette name")
    parser.add_argument("--actions", help="comma-separated action list offered by the prompt; other palette "
                                          "nodes are then errors (action coherency)")
    parser.add_argument("--main-tree", help="validate with this tree as the main tree")
    parser.add_argument("--format", choices=("text", "json"), default="text")
    parser.add_argument("--extract", action="store_true",
                        help="accept a tree inside prose or a Markdown fence (reported as a warning)")
    parser.add_argument("--blackboard", metavar="KEYS",
                        help="comma-separated keys the robot's blackboard holds before the first tick ('' for "
                             "none); a main tree reading any other key before writing it is then invalid (G207)")
    parser.add_argument("--description", metavar="TEXT",
                        help="the task in words: a number on a port with a unit that is none of the quantities "
                             "it states (V122), a Stack that is none of the stackings it states (V123), no "
                             "retry (or another count) where it states an attempt count (V124), or no way round "
                             "for a step it says may fail and gives one for (V125), is reported as a warning")
    parser.add_argument("--no-graph-checks", action="store_true", help="only the checks BT.CPP itself does")
    parser.add_argument("--max-depth", type=int, default=64, help="nesting limit of a tree (default 64)")
    parser.add_argument("--max-nodes", type=int, default=2000, help="node limit of a tree (default 2000)")
    parser.add_argument("--quiet", "-q", action="store_true", help="text format: print only invalid files")
    parser.set_defaults(func=run)


def run(args) -> int:
    from ..errors import BtgenError, error
    from ..palette import find_palette
    from ..verify.validator import ValidationOptions, validate_files

    palette = find_palette(args.palette)
    actions = None
    if args.actions is not None:
        actions = frozenset(a.strip() for a in args.actions.split(",") if a.strip())
        unknown = sorted(a for a in actions if palette.get(a) is None)
        if unknown:
            raise BtgenError(error("U001", f"--actions names nodes the palette does not have: {', '.join(unknown)}"))
    options = ValidationOptions(actions=actions, main_tree=args.main_tree, graph_checks=not args.no_graph_checks,
                                max_depth=args.max_depth, max_nodes=args.max_nodes, extract=args.extract,
                                blackboard_keys=None if args.blackboard is None else
                                frozenset(k.strip() for k in args.blackboard.split(",") if k.strip()),
                                description=args.description)
    reports = validate_files(args.trees, palette, options)
    if args.format == "json":
        json.dump({"palette": palette.name, "valid": all(r.valid for r in reports),
                   "files": [r.to_dict() for r in reports]}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for report in reports:
            if args.quiet and report.valid:
                continue
            status = "valid" if report.valid else "INVALID"
            counts = f"{len(report.errors)} error(s), {len(report.warnings)} warning(s)"
            print(f"{report.file}: {status} ({counts})")
            for diagnostic in report.diagnostics:
                print("  " + diagnostic.format().replace("\n", "\n  "))
        good = sum(r.valid for r in reports)
        print(f"{good}/{len(reports)} valid against palette {palette.name!r}", file=sys.stderr)
    return 0 if all(r.valid for r in reports) else 1
