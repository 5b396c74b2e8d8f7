"""``btgen generate``: ask a generator for a task's tree and print the candidate(s)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "generate",
        help="generate candidate trees for a task with a generator",
        description="Build the task's generation request (its description, its action list with ports bound "
                    "to the task's world, optionally one worked example; never its reference tree), hand it to "
                    "the generator and print the candidate tree(s) on stdout, timing and errors on stderr. "
                    "Generators: reference, file:DIR, command:CMD, openai:MODEL, retrieval[:CORPUS], or a "
                    "'btgen.generators' entry point. Exit 0 when every candidate holds a tree, 1 when the "
                    "generator failed or a candidate has none, 2 on usage errors.",
        epilog=examples(
            "btgen generate --generator retrieval --task nav-medium-01",
            "btgen generate --generator reference --task specs/tasks/manip-easy-01.yaml -o tree.xml",
            "btgen generate --generator 'command:python my_gen.py' --task nav-easy-01 --n 3 --seed 7",
            "btgen generate --generator openai:gpt-4o-mini --task nav-hard-01 --shots 1 "
            "-O base_url=http://127.0.0.1:8000/v1",
            "btgen generate --generator retrieval --task nav-easy-01 --show-prompt",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--generator", "-g", required=True, metavar="SPEC", help="generator spec")
    parser.add_argument("--task", "-t", required=True, metavar="TASK.yaml", help="task spec (file or shipped id)")
    parser.add_argument("--n", type=int, default=1, help="number of candidates (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="sampling seed (default 0)")
    parser.add_argument("--temperature", type=float, default=0.0, help="sampling temperature (default 0)")
    parser.add_argument("--shots", type=int, choices=(0, 1), default=0,
                        help="worked examples in the prompt: 0 (zero-shot, default) or 1")
    parser.add_argument("--time-budget", type=float, default=60.0, metavar="SECONDS",
                        help="time the generator may take for the request (default 60)")
    parser.add_argument("--option", "-O", action="append", default=[], metavar="KEY=VALUE",
                        help="generator option, e.g. base_url=http://127.0.0.1:8000/v1 (repeatable)")
    parser.add_argument("--output", "-o", metavar="OUT.xml",
                        help="write the tree to OUT.xml (OUT.0.xml, OUT.1.xml ... with --n above 1)")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="text: the trees; json: the request's task id and every candidate with timing")
    parser.add_argument("--show-prompt", action="store_true", help="print the exact prompt on stderr first")
    parser.set_defaults(func=run)


def _options(pairs: list[str]) -> dict[str, str]:
    from ..errors import BtgenError, error

    options = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise BtgenError(error("U001", f"--option {pair!r} is not KEY=VALUE"))
        options[key.strip()] = value
    return options


def _outputs(path: str, n: int) -> list[Path]:
    base = Path(path)
    if n == 1:
        return [base]
    suffix = base.suffix or ".xml"
    stem = base.name[: -len(base.suffix)] if base.suffix else base.name
    return [base.with_name(f"{stem}.{i}{suffix}") for i in range(n)]


def run(args) -> int:
    from ..errors import BtgenError, error
    from ..generators import get_generator, request_for_task
    from ..sim.task import load_task

    if args.n < 1:
        raise BtgenError(error("U001", "--n must be at least 1"))
    if args.time_budget <= 0:
        raise BtgenError(error("U001", "--time-budget must be positive"))
    task = load_task(args.task)
    generator = get_generator(args.generator, **_options(args.option))
    request = request_for_task(task, shots=args.shots, n=args.n, seed=args.seed, temperature=args.temperature,
                               time_budget_s=args.time_budget)
    if args.show_prompt:
        print(request.prompt, file=sys.stderr)
        print("-" * 72, file=sys.stderr)
    try:
        result = generator.generate(request)
    finally:
        generator.close()
    if args.format == "json":
        json.dump({"task": task.id, "generator": args.generator, **result.to_json()}, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for i, candidate in enumerate(result.candidates):
            if len(result.candidates) > 1:
                print(f"<!-- candidate {i + 1} of {len(result.candidates)} -->")
            if candidate.xml is not None:
                print(candidate.xml.strip())
            elif candidate.text.strip():
                print(candidate.text.strip())
    if args.output:
        for path, candidate in zip(_outputs(args.output, len(result.candidates)), result.candidates):
            if candidate.xml is not None:
                path.write_text(candidate.xml.strip() + "\n", encoding="utf-8")
    for i, candidate in enumerate(result.candidates):
        tokens = ""
        if candidate.prompt_tokens is not None or candidate.completion_tokens is not None:
            tokens = f", {candidate.prompt_tokens} prompt + {candidate.completion_tokens} completion tokens"
        state = candidate.error or ("no XML tree in the answer" if candidate.xml is None else "ok")
        print(f"candidate {i + 1}: {candidate.seconds:.3f} s{tokens}: {state}", file=sys.stderr)
    if result.error:
        print(f"error {result.error}", file=sys.stderr)
    print(f"{generator.name}: {len(result.candidates)} candidate(s) for {task.id} in {result.seconds:.3f} s",
          file=sys.stderr)
    good = result.error is None and result.candidates and all(c.xml is not None for c in result.candidates)
    return 0 if good else 1
