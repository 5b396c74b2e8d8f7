"""Compile a world and a start layout to MJCF through the jinja2 template.

Why a template file: the scene's structure (bodies, joints, actuators, contact
classes) is easiest to review as MJCF, while the numbers come from the spec.
This module only computes the numbers; ``templates/tabletop.xml.j2`` is the
shape.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from .world import (BIN_FLOOR, BIN_WALL, FINGER_GAP, FINGER_TRAVEL, PAD_HALF_HEIGHT, PAD_HALF_THICK,
                    PAD_HALF_WIDTH, PALM_BOTTOM, TableWorld)

TEMPLATES = Path(__file__).resolve().parent / "templates"
TIMESTEP = 0.002
#: how far past closed the finger servos aim, so a closed gripper squeezes at grip_force
FINGER_SQUEEZE = 0.02
CUBE_FRICTION = (1.0, 0.01, 0.0001)
CUBE_DENSITY = 400.0
#: servo gains; damping near critical for the moving masses (kg): x 3.5, y 1.5, z 0.5
GAINS = {"kp_x": 6000.0, "kp_y": 4000.0, "kp_z": 3000.0, "damp_x": 250.0, "damp_y": 130.0, "damp_z": 70.0,
         "kp_finger": 400.0}


@lru_cache(maxsize=1)
def _template():
    import jinja2

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)), undefined=jinja2.StrictUndefined,
                             autoescape=False, keep_trailing_newline=True)
    return env.get_template("tabletop.xml.j2")


def _rgba(values) -> str:
    return " ".join(f"{v:.3g}" for v in values)


def _f(value: float) -> str:
    return f"{value:.6g}"


def render_scene(world: TableWorld, layout) -> str:
    table_z = world.table.height
    hx, hy = world.table.half
    ws = world.gantry
    beam_z = table_z + ws.z[1] + 0.2
    rail_y = hy + 0.05
    bins = []
    for name in world.bins():
        b = world.places[name]
        bins.append(dict(name=name, x=_f(b.x), y=_f(b.y), ox=b.half[0] + BIN_WALL, oy=b.half[1] + BIN_WALL,
                         wall=BIN_WALL, floor=BIN_FLOOR, height=b.height, rgba=_rgba(_tint(b.rgba, 0.8))))
    zones = [dict(name=n, x=_f(p.x), y=_f(p.y), hx=_f(p.half[0]), hy=_f(p.half[1]), rgba=_rgba(_tint(p.rgba, 0.45)))
             for n, p in world.places.items() if p.kind == "zone"]
    spots = [dict(name=n, x=_f(p.x), y=_f(p.y), r=_f(p.half[0]), rgba=_rgba(_tint(p.rgba, 0.6)))
             for n, p in world.places.items() if p.kind == "spot"]
    objects = []
    for name, (x, y, z) in layout.positions.items():
        obj = world.objects[name]
        objects.append(dict(name=name, x=_f(x), y=_f(y), z=_f(table_z + z + 1e-4), half=_f(obj.half),
                            rgba=_rgba(obj.rgba)))
    params = dict(
        name=world.name, timestep=TIMESTEP, table_z=table_z, table_hx=hx, table_hy=hy,
        legs=[(sx * (hx - 0.05), sy * (hy - 0.05)) for sx in (-1, 1) for sy in (-1, 1)],
        bins=bins, zones=zones, spots=spots, objects=objects,
        posts=[(sx * (ws.x[1] + 0.08), sy * rail_y) for sx in (-1, 1) for sy in (-1, 1)],
        beam_z=beam_z, rail_y=rail_y, rail_hx=ws.x[1] + 0.1,
        cam_y=-(hy + 0.35), cam_z=table_z + 0.52, top_z=table_z + 1.3,
        ws=dict(x=ws.x, y=ws.y, z=ws.z),
        palm_z=PALM_BOTTOM + 0.01, palm_hy=FINGER_GAP + 2 * PAD_HALF_THICK + FINGER_TRAVEL + 0.004,
        rod_half=(beam_z - table_z - ws.z[0]) / 2,
        travel=FINGER_TRAVEL, pad_y=FINGER_GAP + PAD_HALF_THICK, pad_hx=PAD_HALF_WIDTH, pad_ht=PAD_HALF_THICK,
        pad_hz=PAD_HALF_HEIGHT, finger_squeeze=FINGER_SQUEEZE, grip_force=ws.grip_force,
        cube_friction=" ".join(str(v) for v in CUBE_FRICTION), cube_density=CUBE_DENSITY, **GAINS)
    return _template().render(**params)


def _tint(rgba, alpha: float) -> tuple:
    return tuple(rgba[:3]) + (alpha,)
