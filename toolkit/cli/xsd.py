"""``btgen xsd``: compile a palette into an XSD 1.0 schema for editors and xmllint."""

from __future__ import annotations

import argparse
import sys

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "xsd",
        help="compile a palette into an XSD 1.0 schema",
        description=(
            "Write an XSD 1.0 schema for BehaviorTree.CPP v4 trees over the built-in nodes and a palette's "
            "nodes: element and attribute names, required ports, literal types and child counts. XSD cannot "
            "check everything `btgen validate` does (SubTree IDs, cycles, blackboard flow, thresholds, the "
            "ports of explicit <Action ID=...> forms); use the schema for editors and xmllint, and the "
            "validator for the verdict."),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=examples(
            "btgen xsd --palette ../shared/corpus/nav2/nav2_tree_nodes.xml -o nav2.xsd",
            "xmllint --noout --schema nav2.xsd ../shared/corpus/nav2/follow_point.xml",
            "btgen xsd --palette mobile_base > mobile_base.xsd",
            "btgen xsd -o builtins.xsd    # the BT.CPP built-ins only",
        ),
    )
    parser.add_argument("--palette", metavar="P",
                        help="palette file (YAML or TreeNodesModel XML) or shipped palette name; "
                             "default: the BT.CPP built-ins only")
    parser.add_argument("-o", "--output", metavar="FILE", help="write the schema to FILE (default: stdout)")
    parser.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    from ..errors import BtgenError, error
    from ..palette import Palette, find_palette
    from ..verify.xsd import compile_xsd, node_type_count

    palette = find_palette(args.palette) if args.palette else Palette("btcpp-builtins")
    text = compile_xsd(palette)
    if not args.output or args.output == "-":
        sys.stdout.write(text)
        return 0
    try:
        Path(args.output).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise BtgenError(error("U001", f"cannot write {args.output}: {exc.strerror or exc}")) from None
    print(f"wrote {args.output}: {node_type_count(palette)} node types", file=sys.stderr)
    return 0
