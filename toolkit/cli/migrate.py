"""``btgen migrate``: upgrade BehaviorTree.CPP v3 trees to v4, keeping comments and layout."""

from __future__ import annotations

import argparse
import json
import sys

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "migrate",
        help="upgrade BT.CPP v3 trees to v4",
        description="Upgrade BehaviorTree.CPP v3 XML trees to v4 (BTCPP_format=\"4\", renamed nodes, SubTree "
                    "remapping, Parallel ports), keeping comments, attribute order and layout. Each change is "
                    "reported with its line and reason on stderr; what cannot be migrated is left in place and "
                    "reported as a M001 warning. Without -o a single tree is printed to stdout. "
                    "Exit 0 on success, 1 with --check when a file would change, 2 when a file cannot be read "
                    "or parsed (the other files are still migrated).",
        epilog=examples(
            "btgen migrate old_tree.xml > new_tree.xml",
            "btgen migrate trees/*.xml -o migrated/",
            "btgen migrate trees/*.xml --check",
            "btgen migrate old_tree.xml --format json",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("trees", nargs="+", metavar="TREE", help="BT.CPP v3 (or v4) XML files")
    parser.add_argument("--output-dir", "-o", metavar="DIR",
                        help="write each migrated file under DIR with the same file name (DIR is created)")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 if any file would change (like black --check)")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="json: a report on stdout (with the migrated text when nothing is written)")
    parser.set_defaults(func=run)


def _summary(result, check: bool) -> list[str]:
    file = result.source
    if not result.changed:
        head = f"{file}: unchanged" + (" (already v4)" if result.input_format == "4" else "")
        if result.unmigrated:
            head += f", {len(result.unmigrated)} not migrated"
    else:
        verb = "would change" if check else "migrated"
        head = f"{file}: {verb} ({len(result.changes)} change{'s' if len(result.changes) != 1 else ''}"
        if result.unmigrated:
            head += f", {len(result.unmigrated)} not migrated"
        head += ")"
    lines = [head]
    for change in result.changes:
        lines.append(f"  {file}:{change.line}: {change.what}")
    for diagnostic in result.diagnostics():
        lines.append("  " + diagnostic.format().replace("\n", "\n  "))
    return lines


def run(args) -> int:
    from pathlib import Path

    from ..errors import BtgenError, error
    from ..migrate import migrate_file

    write_stdout = not args.output_dir and not args.check
    if write_stdout and args.format == "text" and len(args.trees) > 1:
        raise BtgenError(error("U001", f"{len(args.trees)} trees given without -o DIR: only one migrated tree "
                                       "can be printed to stdout", hint="give -o DIR, or --check"))
    out_dir = Path(args.output_dir) if args.output_dir and not args.check else None
    if out_dir is not None:
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BtgenError(error("X006", f"cannot create {out_dir}: {exc.strerror or exc}",
                                   file=str(out_dir))) from None

    entries: list[dict] = []
    failed = changed = 0
    written: dict[str, str] = {}
    for tree in args.trees:
        try:
            result = migrate_file(tree)
        except BtgenError as exc:
            failed += 1
            diagnostics = [d.with_file(str(tree)) for d in exc.diagnostics]
            for diagnostic in diagnostics:
                print(diagnostic.format(), file=sys.stderr)
            entries.append({"file": str(tree), "changed": False, "errors": [d.to_dict() for d in diagnostics]})
            continue
        changed += result.changed
        entry = result.to_dict(include_text=write_stdout and args.format == "json")
        if out_dir is not None:
            name = Path(tree).name
            target = out_dir / name
            if name in written:
                failed += 1
                clash = error("U001", f"{tree} and {written[name]} would both be written to {target}; "
                                      "the second was not written", file=str(tree),
                              hint="migrate files with the same name into different -o folders")
                print(clash.format(), file=sys.stderr)
                entry["errors"] = [clash.to_dict()]
                entries.append(entry)
                continue
            try:
                target.write_bytes(result.text.encode(result.encoding, errors="xmlcharrefreplace"))
            except OSError as exc:
                failed += 1
                problem = error("X006", f"cannot write {target}: {exc.strerror or exc}", file=str(target))
                print(problem.format(), file=sys.stderr)
                entry["errors"] = [problem.to_dict()]
                entries.append(entry)
                continue
            written[name] = str(tree)
            entry["written"] = str(target)
        elif write_stdout and args.format == "text":
            sys.stdout.write(result.text)
            sys.stdout.flush()
        entries.append(entry)
        if args.format == "text":
            print("\n".join(_summary(result, args.check)), file=sys.stderr)

    total = len(args.trees)
    if args.format == "json":
        json.dump({"check": bool(args.check), "files": entries, "changed": changed, "failed": failed,
                   "total": total}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        verb = "would be migrated" if args.check else "migrated"
        print(f"{changed} of {total} file{'s' if total != 1 else ''} {verb}, {failed} failed", file=sys.stderr)
    if failed:
        return 2
    if args.check and changed:
        return 1
    return 0
