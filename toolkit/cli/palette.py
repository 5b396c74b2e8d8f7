"""``btgen palette``: check, import, export and infer robot palettes."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "palette", help="check, import, export or infer palettes",
        description="Work with palettes: YAML files in specs/primitives/ or Groot2/BT.CPP TreeNodesModel XML.",
        epilog=examples(
            "btgen palette check specs/primitives/mobile_base.yaml",
            "btgen palette import ../shared/corpus/nav2/nav2_tree_nodes.xml -o nav2.yaml",
            "btgen palette export mobile_base -o mobile_base_models.xml",
            "btgen palette infer some/corpus/*.xml -o inferred.yaml",
            "btgen palette list",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="palette_command", metavar="ACTION")

    check = commands.add_parser("check", help="load palettes and report every problem with file and line")
    check.add_argument("palettes", nargs="+", metavar="PALETTE")
    check.set_defaults(func=run_check)

    imp = commands.add_parser("import", help="convert a TreeNodesModel XML file to palette YAML")
    imp.add_argument("model", metavar="MODEL.xml")
    imp.add_argument("--name", help="palette name (default: the file's stem)")
    imp.add_argument("-o", "--output", help="output YAML file (default: stdout)")
    imp.set_defaults(func=run_import)

    exp = commands.add_parser("export", help="write a palette as a TreeNodesModel XML file Groot2 can load")
    exp.add_argument("palette", metavar="PALETTE")
    exp.add_argument("-o", "--output", help="output XML file (default: stdout)")
    exp.set_defaults(func=run_export)

    infer = commands.add_parser("infer", help="the palette implied by trees that come without a model file")
    infer.add_argument("trees", nargs="+", metavar="TREE")
    infer.add_argument("--name", default="inferred")
    infer.add_argument("--format", choices=("yaml", "xml"), default="yaml")
    infer.add_argument("-o", "--output", help="output file (default: stdout)")
    infer.set_defaults(func=run_infer)

    lst = commands.add_parser("list", help="list the shipped palettes")
    lst.set_defaults(func=run_list)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


def _write(text: str, output: str | None, summary: str) -> None:
    if output:
        Path(output).write_text(text, encoding="utf-8")
        print(f"wrote {output}: {summary}", file=sys.stderr)
    else:
        sys.stdout.write(text)


def run_check(args) -> int:
    from ..errors import BtgenError
    from ..palette import find_palette

    failed = 0
    for name in args.palettes:
        try:
            palette = find_palette(name)
        except BtgenError as exc:
            failed += 1
            for diagnostic in exc.diagnostics:
                print(diagnostic.format(), file=sys.stderr)
            continue
        kinds = {}
        for node in palette.nodes.values():
            kinds[node.kind] = kinds.get(node.kind, 0) + 1
        detail = ", ".join(f"{count} {kind}{'s' if count > 1 else ''}" for kind, count in sorted(kinds.items()))
        print(f"{palette.source}: palette {palette.name!r} ok ({detail or 'no nodes'})")
    return 1 if failed else 0


def run_import(args) -> int:
    from ..palette import palette_from_treenodesmodel, palette_to_yaml
    from ..tree.xmlsafe import read_file

    palette = palette_from_treenodesmodel(read_file(args.model), source=args.model, name=args.name)
    _write(palette_to_yaml(palette), args.output, f"{len(palette.nodes)} nodes")
    return 0


def run_export(args) -> int:
    from ..palette import find_palette, palette_to_treenodesmodel

    palette = find_palette(args.palette)
    _write(palette_to_treenodesmodel(palette), args.output, f"{len(palette.nodes)} nodes")
    return 0


def run_infer(args) -> int:
    from ..errors import BtgenError
    from ..infer import infer_palette
    from ..palette import palette_to_treenodesmodel, palette_to_yaml
    from ..tree.parse import parse_file

    documents, failed = [], 0
    for path in args.trees:
        try:
            documents.append(parse_file(path))
        except BtgenError as exc:
            failed += 1
            for diagnostic in exc.diagnostics:
                print(diagnostic.format(), file=sys.stderr)
    palette = infer_palette(documents, name=args.name)
    text = palette_to_yaml(palette) if args.format == "yaml" else palette_to_treenodesmodel(palette)
    _write(text, args.output, f"{len(palette.nodes)} nodes from {len(documents)} file(s)")
    if failed:
        print(f"{failed} file(s) could not be parsed and were left out", file=sys.stderr)
    return 2 if failed else 0


def run_list(args) -> int:
    from ..palette import find_palette, shipped_palettes

    for name in shipped_palettes():
        palette = find_palette(name)
        print(f"{name:24s} {len(palette.nodes):3d} nodes  {palette.description}")
    return 0
