"""``btgen generate``: ask a generator for a tree (for a benchmark task, or a free description over a
palette) and print the candidate(s) with their validation report."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "generate",
        help="generate candidate trees for a task, or for a description over a palette",
        description="Build a generation request and hand it to a generator: either a benchmark task's "
                    "(--task: its description, its action list with ports bound to the task's world, optionally "
                    "one worked example; never its reference tree) or a free DESCRIPTION over --palette (the "
                    "offered actions are --actions, or every action and condition of the palette; --world binds "
                    "world-bound ports to a world's names). Print the candidate tree(s) on stdout, and each "
                    "one's validation report against the offered actions, timing and errors on stderr. "
                    "Generators: btgenbot2 (the embedded model, the default with a DESCRIPTION), reference, "
                    "file:DIR, command:CMD, openai:MODEL, retrieval[:CORPUS], or a 'btgen.generators' entry "
                    "point. --er sends an invalid answer back with its diagnostics (at most twice). Exit 0 when "
                    "every candidate holds a tree (and, with a DESCRIPTION, a valid one), 1 when the generator "
                    "failed or a candidate has none, 2 on usage errors.",
        epilog=examples(
            "btgen generate \"Drive to the packing station, through door A if it is open\" --palette mobile_base "
            "--world warehouse --actions MoveTo,IsDoorOpen",
            "btgen generate \"Pick the red cube and place it in the bin\" --palette tabletop_manipulator "
            "--world tabletop --n 3 --shots 1",
            "btgen generate --task nav-easy-01 --generator btgenbot2 -O dtype=bf16",
            "btgen generate --generator retrieval --task nav-medium-01",
            "btgen generate --generator reference --task specs/tasks/manip-easy-01.yaml -o tree.xml",
            "btgen generate --generator 'command:python my_gen.py' --task nav-easy-01 --n 3 --seed 7",
            "btgen generate --generator openai:gpt-4o-mini --task nav-hard-01 --shots 1 "
            "-O base_url=http://127.0.0.1:8000/v1",
            "btgen generate --generator retrieval --task nav-easy-01 --show-prompt",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("description", nargs="?", metavar="DESCRIPTION",
                        help="what the robot should do (with --palette); leave out with --task")
    parser.add_argument("--generator", "-g", metavar="SPEC",
                        help="generator spec (default btgenbot2 with a DESCRIPTION; required with --task)")
    parser.add_argument("--task", "-t", metavar="TASK.yaml", help="task spec (file or shipped id)")
    parser.add_argument("--palette", "-p", metavar="P", help="palette for a DESCRIPTION (file or shipped name)")
    parser.add_argument("--actions", metavar="A,B", help="the actions the task needs, each to get a step "
                                                         "(default: every action and condition of the palette, "
                                                         "offered as a menu)")
    parser.add_argument("--world", metavar="WORLD", help="world whose names bind the palette's world-bound ports")
    parser.add_argument("--er", action="store_true",
                        help="error recovery: send an invalid answer back with its diagnostics (at most twice)")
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


def description_request(args):
    """``(request, palette)`` for a free DESCRIPTION over ``--palette``."""
    from ..errors import BtgenError, error
    from ..generators import GenerationRequest
    from ..generators.base import action_specs
    from ..generators.prompt import render_prompt
    from ..palette import find_palette

    palette = find_palette(args.palette)
    if args.world:
        from ..sim.world import load_world

        palette = palette.bind(load_world(args.world).bindings())
    if args.actions:
        names = [a.strip() for a in args.actions.split(",") if a.strip()]
        unknown = sorted(a for a in names if palette.get(a) is None)
        if unknown:
            raise BtgenError(error("U001", f"--actions names nodes the palette does not have: {', '.join(unknown)}"))
    else:
        names = [name for name, node in palette.nodes.items() if node.kind in ("action", "condition")]
    if not names:
        raise BtgenError(error("U001", f"palette {palette.name!r} offers no actions; give --actions"))
    actions = action_specs(palette, names)
    examples: list[dict] = []
    if args.shots:
        from ..generators.corpus import nearest_examples

        examples = nearest_examples(args.description, actions, palette=palette, k=args.shots)
    # --actions names the task's primitives; without it the whole palette is a menu (no cover guard)
    request = GenerationRequest(kind="generate", task_id="description", description=args.description,
                                actions=actions, examples=examples, n=args.n, seed=args.seed,
                                temperature=args.temperature, time_budget_s=args.time_budget,
                                actions_needed=bool(args.actions))
    request.prompt = render_prompt(request)
    return request, palette


def _report(xml: str | None, palette, request):
    from ..verify.validator import ValidationOptions, validate_text

    if xml is None:
        return None
    options = ValidationOptions(actions=frozenset(request.action_names), description=request.description)
    return validate_text(xml, palette, source="candidate", options=options)


def run(args) -> int:
    from ..errors import BtgenError, error
    from ..generators import get_generator, request_for_task

    if args.n < 1:
        raise BtgenError(error("U001", "--n must be at least 1"))
    if args.time_budget <= 0:
        raise BtgenError(error("U001", "--time-budget must be positive"))
    if (args.task is None) == (args.description is None):
        raise BtgenError(error("U001", "give either a DESCRIPTION (with --palette) or --task, not both or neither"))
    if args.description is not None:
        if not args.palette:
            raise BtgenError(error("U001", "a DESCRIPTION needs --palette (a palette file or a shipped name)"))
        request, palette = description_request(args)
        spec = args.generator or "btgenbot2"
        label = "the description"
    else:
        from ..sim.task import load_task
        from ..palette import find_palette
        from ..sim.world import load_world

        if not args.generator:
            raise BtgenError(error("U001", "--task needs --generator SPEC"))
        task = load_task(args.task)
        request = request_for_task(task, shots=args.shots, n=args.n, seed=args.seed, temperature=args.temperature,
                                   time_budget_s=args.time_budget)
        palette = find_palette(task.palette).bind(load_world(task.world).bindings())
        spec = args.generator
        label = task.id
    args.generator = spec
    generator = get_generator(spec, **_options(args.option))
    if hasattr(generator, "use_palette"):
        generator.use_palette(palette)
    if args.show_prompt:
        print(request.prompt, file=sys.stderr)
        print("-" * 72, file=sys.stderr)
    try:
        result = generator.generate(request)
        rounds = 0
        while args.er and rounds < 2 and result.candidates:
            bad = [(i, c, _report(c.xml, palette, request)) for i, c in enumerate(result.candidates)]
            bad = [(i, c, r) for i, c, r in bad if r is None or not r.valid]
            if not bad:
                break
            rounds += 1
            for i, candidate, report in bad:
                from dataclasses import replace

                problems = [d.format() for d in report.errors] if report else ["no XML tree in the answer"]
                again = replace(request, n=1, seed=request.seed + 1000 * rounds + i,
                                feedback={"tree": candidate.xml or candidate.text, "errors": problems})
                again.prompt = None
                again.prompt = again.rendered_prompt()
                retry = generator.generate(again)
                if retry.candidates:
                    result.candidates[i] = retry.candidates[0]
            print(f"error recovery: round {rounds} asked again for {len(bad)} candidate(s)", file=sys.stderr)
    finally:
        generator.close()
    reports = [_report(c.xml, palette, request) for c in result.candidates]
    if args.format == "json":
        data = {"task": label if args.task else None, "generator": args.generator, **result.to_json(),
                "reports": [r.to_dict() if r else None for r in reports]}
        if getattr(generator, "model_info", None):
            data["model"] = generator.model_info
        json.dump(data, sys.stdout, indent=2)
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
        report = reports[i]
        if report is not None:
            state += ", valid" if report.valid else f", invalid ({len(report.errors)} error(s))"
        print(f"candidate {i + 1}: {candidate.seconds:.3f} s{tokens}: {state}", file=sys.stderr)
        if report is not None:
            for diagnostic in report.diagnostics:
                print("  " + diagnostic.format().replace("\n", "\n  "), file=sys.stderr)
    info = getattr(generator, "model_info", None) or {}
    if info.get("model"):
        print(f"model: {info['model']}" + "".join(f"; {note}" for note in info.get("notes") or []),
              file=sys.stderr)
    if result.error:
        print(f"error {result.error}", file=sys.stderr)
    print(f"{generator.name}: {len(result.candidates)} candidate(s) for {label} in {result.seconds:.3f} s",
          file=sys.stderr)
    good = result.error is None and result.candidates and all(c.xml is not None for c in result.candidates)
    if good and args.description is not None:
        good = all(r is not None and r.valid for r in reports)
    return 0 if good else 1
