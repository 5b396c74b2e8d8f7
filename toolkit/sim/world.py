"""Load ``specs/worlds/*.yaml``: one loader, dispatching on the file's ``domain``."""

from __future__ import annotations

import importlib
from pathlib import Path

from ..errors import BtgenError, error
from ..yamlspec import load_yaml_file
from .base import World

#: domain -> module whose ``load(data: SpecMap, source: str) -> World`` reads the rest of the file
DOMAINS = {"navigation": "toolkit.sim.nav.world", "manipulation": "toolkit.sim.manip.world"}


def worlds_dir() -> Path:
    return Path(__file__).resolve().parents[2] / "specs" / "worlds"


def shipped_worlds() -> list[str]:
    return sorted(p.stem for p in worlds_dir().glob("*.yaml"))


def load_world(name_or_path: str | Path) -> World:
    """A world by shipped name (``warehouse``) or path; mistakes raise :class:`BtgenError`."""
    path = Path(name_or_path)
    if not path.suffix and not path.exists():
        path = worlds_dir() / f"{name_or_path}.yaml"
    if not path.is_file():
        raise BtgenError(error("P009", f"world {str(name_or_path)!r} not found",
                               hint=f"shipped worlds: {', '.join(shipped_worlds()) or 'none'}"))
    data = load_yaml_file(path)
    domain = data.get("domain")
    if domain not in DOMAINS:
        raise BtgenError(error("P006", f"domain must be one of {', '.join(DOMAINS)}, not {domain!r}",
                               file=str(path), line=getattr(data, "line", None)))
    module = importlib.import_module(DOMAINS[domain])
    return module.load(data, str(path))
