"""The skill registry: how a palette's leaf types get their behaviour.

A *skill* implements one primitive (``MoveTo``, ``Pick``...). An action skill
is stateful, with BT.CPP's StatefulActionNode life cycle: ``on_start`` when
the leaf is ticked while IDLE, ``on_running`` on later ticks while it is
RUNNING, and ``on_halted`` when a parent interrupts it. A *condition* skill
(the palette says ``kind: condition``) is asked afresh on every tick, as BT.CPP
ticks a ConditionNode: its ``on_start`` runs each time. A skill registered
with :meth:`SkillRegistry.function` is a synchronous action, run on every
tick and never RUNNING, like BT.CPP's SimpleActionNode. Each leaf instance in a tree gets
its own skill object from the registered factory, and reads and writes ports
through the node it receives (``node.get_input("location")``,
``node.set_output("pose", p)``).

Adding a primitive is: its YAML entry in a palette, plus one registered skill::

    registry = SkillRegistry()

    @registry.skill("MoveTo")
    class MoveTo(Skill):
        def on_start(self, node):
            self.goal = node.get_input("location")
            return RUNNING
        def on_running(self, node):
            return SUCCESS if arrived(self.goal) else RUNNING

    @registry.function("IsDoorOpen")
    def is_door_open(node):
        return SUCCESS if door_open(node.get_input("door")) else FAILURE
"""

from __future__ import annotations

from typing import Callable

from .nodes.base import ConditionNode, StatefulActionNode, SyncActionNode, TreeNode
from .status import SUCCESS, Status


class Skill:
    """Base class for a primitive's implementation (override what you need)."""

    def on_start(self, node: TreeNode) -> Status:
        raise NotImplementedError(f"{type(self).__name__}.on_start")

    def on_running(self, node: TreeNode) -> Status:
        return SUCCESS

    def on_halted(self, node: TreeNode) -> None:
        """Stop the motion or release what ``on_start`` acquired."""


class FunctionSkill(Skill):
    """A skill that finishes within the tick: one function from node to status."""

    def __init__(self, function: Callable[[TreeNode], Status]):
        self.function = function

    def on_start(self, node: TreeNode) -> Status:
        return self.function(node)

    def on_running(self, node: TreeNode) -> Status:
        return self.function(node)


class SkillRegistry:
    """Node type name -> factory of :class:`Skill` objects (one per leaf instance)."""

    def __init__(self):
        self._factories: dict[str, Callable[[], Skill]] = {}

    def register(self, name: str, factory: Callable[[], Skill], *, replace: bool = False) -> None:
        if name in self._factories and not replace:
            raise ValueError(f"a skill named {name!r} is already registered")
        self._factories[name] = factory

    def skill(self, name: str, *, replace: bool = False):
        """Class decorator: ``@registry.skill("MoveTo")``."""

        def decorate(cls):
            self.register(name, cls, replace=replace)
            return cls

        return decorate

    def function(self, name: str, *, replace: bool = False):
        """Function decorator for a leaf that finishes within its tick."""

        def decorate(function):
            self.register(name, lambda: FunctionSkill(function), replace=replace)
            return function

        return decorate

    def create(self, name: str) -> Skill:
        return self._factories[name]()

    def names(self) -> list[str]:
        return sorted(self._factories)

    def __contains__(self, name: str) -> bool:
        return name in self._factories

    def merged(self, other: "SkillRegistry") -> "SkillRegistry":
        out = SkillRegistry()
        out._factories = {**self._factories, **other._factories}
        return out


def skill_node_class(skill: Skill, kind: str) -> type:
    """The node type BT.CPP would use for this leaf: condition, synchronous or stateful action."""
    if kind == "condition":
        return SkillCondition
    if isinstance(skill, FunctionSkill):
        return SkillFunction
    return SkillNode


class SkillCondition(ConditionNode):
    """A palette condition: its skill's ``on_start`` answers on every tick."""

    def __init__(self, *args, skill: Skill, kind: str = "condition", **kwargs):
        super().__init__(*args, **kwargs)
        self.skill = skill

    def tick(self) -> Status:
        return self.skill.on_start(self)


class SkillFunction(SyncActionNode):
    """A palette action registered as a function: run on every tick, finishing within it."""

    def __init__(self, *args, skill: Skill, kind: str = "action", **kwargs):
        super().__init__(*args, **kwargs)
        self.skill = skill

    def tick(self) -> Status:
        return self.skill.on_start(self)


class SkillNode(StatefulActionNode):
    """A palette action whose behaviour is a stateful skill."""

    def __init__(self, *args, skill: Skill, kind: str = "action", **kwargs):
        super().__init__(*args, **kwargs)
        self.skill = skill
        self.kind = kind

    def on_start(self) -> Status:
        return self.skill.on_start(self)

    def on_running(self) -> Status:
        return self.skill.on_running(self)

    def on_halted(self) -> None:
        self.skill.on_halted(self)
