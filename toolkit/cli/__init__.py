"""The ``btgen`` command: one small module per subcommand.

Each module in :data:`COMMANDS` defines ``register(subparsers)``, which adds its
parser (with runnable examples in the epilog) and sets ``func`` to a function
``run(args) -> int``. Modules are imported only when listed here, and heavy
libraries only inside ``run``, so ``btgen --help`` starts instantly.

Exit codes: 0 success, 1 the input is invalid (or a check failed), 2 usage or
input errors the user must fix before anything can be checked.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ..errors import BtgenError

COMMANDS = ("validate", "palette", "xsd", "migrate", "tick", "run", "task", "compare", "generate", "fuzz",
            "synth", "mix", "eval_text", "serve", "train")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="btgen",
        description="Specs, validators and compilers for BehaviorTree.CPP v4 trees written by language models.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Run `btgen COMMAND --help` for the examples of each command.",
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"btgen {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except BtgenError as exc:
        for diagnostic in exc.diagnostics:
            print(diagnostic.format(), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def examples(*lines: str) -> str:
    """An epilog listing runnable examples."""
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
