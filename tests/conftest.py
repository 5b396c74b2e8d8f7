"""Shared fixtures: the real corpora in ../shared/corpus and small palettes."""

from __future__ import annotations

import os
from pathlib import Path

# MuJoCo picks its OpenGL backend at import: headless CPU rendering goes through OSMesa.
os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

import pytest

from toolkit.palette import Palette, find_palette, load_palette, palette_from_data
from toolkit.yamlspec import load_yaml_text

REPO = Path(__file__).resolve().parents[1]
CORPUS = REPO.parent / "shared" / "corpus"


def corpus(*parts: str) -> Path:
    path = CORPUS.joinpath(*parts)
    if not path.exists():
        pytest.fail(f"corpus missing: {path} (tests read ../shared/corpus beside the repository)")
    return path


@pytest.fixture(scope="session")
def nav2_dir() -> Path:
    return corpus("nav2")


@pytest.fixture(scope="session")
def nav2_palette(nav2_dir) -> Palette:
    return load_palette(nav2_dir / "nav2_tree_nodes.xml")


@pytest.fixture(scope="session")
def mobile_base() -> Palette:
    return find_palette("mobile_base")


@pytest.fixture(scope="session")
def manipulator() -> Palette:
    return find_palette("tabletop_manipulator")


def small_palette(text: str) -> Palette:
    return palette_from_data(load_yaml_text(text, "test.yaml"), "test.yaml")


def doc(body: str, root_attrs: str = 'BTCPP_format="4"') -> str:
    """A one-file document around ``body`` (BehaviorTree elements)."""
    return f"<root {root_attrs}>\n{body}\n</root>\n"


def tree(node_xml: str, tree_id: str = "Main") -> str:
    return doc(f'<BehaviorTree ID="{tree_id}">\n{node_xml}\n</BehaviorTree>')


def write_drawn_tree(node, out: list, leaves: list, port=lambda name: "object") -> None:
    """Serialise a tree drawn by a Hypothesis strategy into ``out``: a leaf is ``(name, value,
    written as a pair?)`` with its one port named by ``port(name)``, a parent ``(name, children)``.
    Each leaf's start offset in the text, name and value go into ``leaves``."""
    if len(node) == 3:
        name, value, pair = node
        leaves.append((sum(map(len, out)), name, value))
        attribute = f'{port(name)}="{value}"'
        out.append(f"<{name} {attribute}></{name}>" if pair else f"<{name} {attribute}/>")
        return
    name, children = node
    out.append(f"<{name}>")
    for child in children:
        write_drawn_tree(child, out, leaves, port)
    out.append(f"</{name}>")
