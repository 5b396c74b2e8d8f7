"""Simulation speed: real-time factor of whole episodes, and rendering frame rate.

For each benchmark task with a reference tree (a navigation and a manipulation
episode by default) the episode runs exactly as ``btgen run`` runs it: tree
ticks every ``tick_ms`` of simulated time, physics in between, goal check at
the end. The real-time factor is simulated seconds per wall second, without
rendering. Rendering is then timed separately: offscreen 640x480 frames of the
same scene (OSMesa on the CPU) per wall second. Usage::

    MUJOCO_GL=osmesa python benchmarks/bench_sim.py [--tasks nav-easy-01 manip-easy-01] [--frames 40]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from toolkit.sim.episode import run_episode  # noqa: E402
from toolkit.sim.task import load_task, tasks_dir  # noqa: E402
from toolkit.sim.world import load_world  # noqa: E402

DEFAULT_TASKS = ("nav-easy-01", "manip-easy-01")


def episode_speed(task_id: str, repeat: int) -> dict:
    task = load_task(tasks_dir() / f"{task_id}.yaml")
    tree = task.reference_path().read_text()
    best = None
    for _ in range(repeat):
        result = run_episode(tree, task, seed=0)
        if best is None or result.wall_seconds < best.wall_seconds:
            best = result
    return {"task": task_id, "success": best.success, "ticks": best.ticks, "sim_s": best.sim_seconds,
            "wall_s": best.wall_seconds, "rtf": best.sim_seconds / best.wall_seconds}


def render_speed(task_id: str, frames: int, width: int, height: int) -> dict:
    task = load_task(tasks_dir() / f"{task_id}.yaml")
    sim = load_world(task.world).simulation(task.initial, task.faults, 0)
    sim.render(width, height)               # the first frame creates the GL context
    started = time.perf_counter()
    for _ in range(frames):
        sim.step(50)
        sim.render(width, height)
    wall = time.perf_counter() - started
    return {"task": task_id, "frames": frames, "fps": frames / wall}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", default=list(DEFAULT_TASKS))
    parser.add_argument("--repeat", type=int, default=2, help="best of N episode runs (default 2)")
    parser.add_argument("--frames", type=int, default=40, help="frames to render per task (default 40)")
    parser.add_argument("--size", default="640x480")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.split("x"))
    print(f"CPU: {platform.processor() or platform.machine()} ({os.cpu_count()} cores); Python {platform.python_version()}; "
          f"MUJOCO_GL={os.environ['MUJOCO_GL']}")
    print(f"{'task':<16} {'ok':>3} {'ticks':>6} {'sim s':>7} {'wall s':>7} {'real-time x':>12} {'render fps':>11}")
    for task_id in args.tasks:
        print(f"running {task_id} ...", file=sys.stderr, flush=True)
        speed = episode_speed(task_id, args.repeat)
        try:
            fps = f"{render_speed(task_id, args.frames, width, height)['fps']:11.1f}"
        except Exception as exc:  # no OpenGL backend
            fps = f"{'n/a':>11}"
            print(f"rendering unavailable: {exc}", file=sys.stderr)
        print(f"{task_id:<16} {'yes' if speed['success'] else 'NO':>3} {speed['ticks']:>6} {speed['sim_s']:>7.1f} "
              f"{speed['wall_s']:>7.2f} {speed['rtf']:>11.1f}x {fps}")
    print("real-time x: simulated seconds per wall second (physics + tree + skills, no rendering); "
          f"render fps: {width}x{height} offscreen frames per wall second")
    return 0


if __name__ == "__main__":
    sys.exit(main())
