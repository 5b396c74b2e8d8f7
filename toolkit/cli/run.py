"""``btgen run``: tick a tree against a task's MuJoCo world and check the goal on the final state."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "run",
        help="run a tree in a task's simulated world and check its goal",
        description="Validate TREE against the task's palette bound to its world, then tick it with BT.CPP 4.10 "
                    "semantics while MuJoCo moves the robot, until the root finishes or the task's limits "
                    "(simulated seconds, ticks) are hit. The goal is checked on the final physical state and a "
                    "JSON result is printed: success, which goal predicates held, final poses, simulated and "
                    "wall time, ticks and failure records. Exit 0 when the episode succeeds, 1 when it does "
                    "not, 2 when the files cannot be read.",
        epilog=examples(
            "btgen run examples/trees/nav_door_fallback.xml --task specs/tasks/nav-medium-03.yaml",
            "btgen run tree.xml --task specs/tasks/manip-easy-01.yaml --seed 3 --render episode.mp4",
            "btgen run tree.xml --task TASK.yaml --render final.png --trace run.jsonl",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("tree", metavar="TREE", help="BT.CPP v4 XML file")
    parser.add_argument("--task", "-t", required=True, metavar="TASK.yaml", help="task spec (file or shipped id)")
    parser.add_argument("--seed", type=int, default=0, help="seed for the task's faults (default 0)")
    parser.add_argument("--render", metavar="OUT.mp4|OUT.png",
                        help="stream a video (.mp4, .gif) or save the final frame (.png); headless on CPU")
    parser.add_argument("--fps", type=int, default=20, help="video frames per simulated second (default 20)")
    parser.add_argument("--trace", metavar="FILE.jsonl", help="write transitions, failure records and a summary")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")
    parser.set_defaults(func=run)


def run(args) -> int:
    os.environ.setdefault("MUJOCO_GL", "osmesa")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
    from ..errors import BtgenError, error
    from ..sim.episode import run_episode
    from ..sim.task import load_task

    task = load_task(args.task)
    try:
        text = Path(args.tree).read_text(encoding="utf-8")
    except OSError as exc:
        raise BtgenError(error("X006", f"cannot read {args.tree}: {exc.strerror or exc}", file=args.tree)) from None
    progress = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    result = run_episode(text, task, args.seed, render=args.render, trace=args.trace, progress=progress,
                         fps=args.fps)
    print(json.dumps(result.to_json(), indent=2))
    return 0 if result.success else 1
