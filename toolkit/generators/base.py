"""Generation requests, candidates and the :class:`Generator` interface.

A :class:`GenerationRequest` is everything a tree generator may see about a
task: the operator's description, the actions the prompt offers (with their
ports, and the values world-bound ports accept in the task's world), optional
worked examples and sampling settings, and ``prompt``, the exact text a model
would see. Its JSON form (:meth:`GenerationRequest.to_json`) is the stdin of a
``command:`` generator (DESIGN.md, "The ``command:`` generator contract")::

    {"kind": "generate", "task_id": "nav-medium-01", "description": "...",
     "actions": [{"name": "MoveTo", "kind": "action", "description": "...",
                  "ports": [{"name": "location", "direction": "input", "type": "location",
                             "required": true, "values": ["dock", "packing"],
                             "default": null, "description": "..."}]}],
     "examples": [{"input": "...", "output": "<root ...>"}],
     "n": 1, "seed": 0, "sample": 0, "temperature": 0.0, "time_budget_s": 60.0, "prompt": "..."}

A number port whose palette says what it measures carries ``"unit"`` as well (``"s"``, ``"m"``,
``"fraction"``, ...: :data:`toolkit.porttypes.UNITS`), so a generator can read the task's
quantities in it ("wait a second" is ``1`` for a port in seconds).

A repair request has ``"kind": "repair"`` plus ``"failure"`` (the runtime
validator's failure record) and ``"tree"`` (the current tree); the answer is a
document whose main tree (``Repair``) holds the replacement for the failing
node. A generate request may carry ``"feedback"`` (``{"tree": the rejected
answer, "errors": [the validator's messages]}``) when the suite's
inference-time loop asks again after a rejected answer; the answer is then a
whole corrected tree. ``"actions_needed": true`` says the action list names the primitives the
task needs (a benchmark task's ``actions``, ``btgen generate --actions``), not a menu to choose
from (a whole palette, or a list with distractors); a generator may then expect every action of
it to have a step (``btgenbot2``'s ``cover``). The benchmark's
reference tree is never part of a request: :func:`request_for_task` never reads
it except to make sure no worked example repeats it.

A generator answers with a :class:`GenerationResult`: candidates (raw ``text``,
the ``xml`` extracted from it by :func:`toolkit.tree.extract.extract_candidate`
or None, wall ``seconds``, token counts when known, a per-candidate ``error``)
and a whole-call ``error``. Generators record failures (a crashed command, an
HTTP error, a timeout) in ``error`` as ``"R00x: message"`` and never raise for
them; only a mistake in the generator spec itself raises :class:`BtgenError`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

from ..palette import PortDirection
from ..tree.extract import extract_candidate

KINDS = ("generate", "repair")


@dataclass
class PortSpec(PortDirection):
    """One port of an offered action, as the prompt describes it."""

    name: str
    direction: str = "input"
    type: str = "string"
    required: bool = False
    #: allowed literal values: a world-bound type's names in the task's world, or an enum's members
    values: list[str] = field(default_factory=list)
    default: str | None = None
    description: str = ""
    #: what a number on this port measures (``fraction``, ``s``, ``m``, ...: ``toolkit.porttypes.UNITS``), or ""
    unit: str = ""

    def to_json(self) -> dict:
        found = {"name": self.name, "direction": self.direction, "type": self.type, "required": self.required,
                 "values": list(self.values), "default": self.default, "description": self.description}
        if self.unit:
            found["unit"] = self.unit
        return found

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "PortSpec":
        return cls(name=str(data["name"]), direction=str(data.get("direction", "input")),
                   type=str(data.get("type", "string")), required=bool(data.get("required", False)),
                   values=[str(v) for v in data.get("values") or []],
                   default=None if data.get("default") is None else str(data["default"]),
                   description=str(data.get("description") or ""), unit=str(data.get("unit") or ""))


@dataclass
class ActionSpec:
    """One node the prompt offers: name, kind (action, condition, control, decorator) and ports."""

    name: str
    kind: str = "action"
    ports: list[PortSpec] = field(default_factory=list)
    description: str = ""

    def to_json(self) -> dict:
        return {"name": self.name, "kind": self.kind, "description": self.description,
                "ports": [p.to_json() for p in self.ports]}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "ActionSpec":
        return cls(name=str(data["name"]), kind=str(data.get("kind", "action")),
                   ports=[PortSpec.from_json(p) for p in data.get("ports") or []],
                   description=str(data.get("description") or ""))

    def port(self, name: str) -> PortSpec | None:
        return next((p for p in self.ports if p.name == name), None)


@dataclass
class GenerationRequest:
    """What a generator is asked; see the module docstring for the JSON form."""

    kind: str = "generate"
    task_id: str = ""
    description: str = ""
    actions: list[ActionSpec] = field(default_factory=list)
    examples: list[dict] = field(default_factory=list)
    n: int = 1
    seed: int = 0
    temperature: float = 0.0
    time_budget_s: float = 60.0
    prompt: str | None = None
    #: which sample of the task this request is for (the suite asks once per sample, ``n=1``); candidate
    #: ``i`` of the answer stands for sample ``sample + i``
    sample: int = 0
    #: the inference-time validation loop: ``{"tree": rejected answer, "errors": [validator messages]}``;
    #: a ``generate`` request with feedback asks for a corrected whole tree
    feedback: dict | None = None
    failure: dict | None = None
    tree: str | None = None
    #: a cap on the answer's length in tokens (an OpenAI ``max_tokens``); None: the generator's own budget
    max_tokens: int | None = None
    #: the action list names what the task needs, each with a step (not a menu; see the module docstring)
    actions_needed: bool = False

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"request kind must be one of {', '.join(KINDS)}, not {self.kind!r}")

    def to_json(self) -> dict:
        data: dict[str, Any] = {
            "kind": self.kind, "task_id": self.task_id, "description": self.description,
            "actions": [a.to_json() for a in self.actions],
            "examples": [{"input": e["input"], "output": e["output"]} for e in self.examples],
            "n": self.n, "seed": self.seed, "sample": self.sample, "temperature": self.temperature,
            "time_budget_s": self.time_budget_s,
        }
        if self.prompt is not None:
            data["prompt"] = self.prompt
        if self.feedback is not None:
            data["feedback"] = self.feedback
        if self.max_tokens is not None:
            data["max_tokens"] = self.max_tokens
        if self.actions_needed:
            data["actions_needed"] = True
        if self.kind == "repair" or self.failure is not None or self.tree is not None:
            data["failure"] = self.failure
            data["tree"] = self.tree
        return data

    def dumps(self) -> str:
        return json.dumps(self.to_json(), ensure_ascii=False)

    @classmethod
    def from_json(cls, data: Mapping[str, Any] | str | bytes) -> "GenerationRequest":
        if isinstance(data, (str, bytes)):
            data = json.loads(data)
        return cls(kind=str(data.get("kind", "generate")), task_id=str(data.get("task_id") or ""),
                   description=str(data.get("description") or ""),
                   actions=[ActionSpec.from_json(a) for a in data.get("actions") or []],
                   examples=[{"input": str(e["input"]), "output": str(e["output"])}
                             for e in data.get("examples") or []],
                   n=int(data.get("n", 1)), seed=int(data.get("seed", 0)), sample=int(data.get("sample", 0)),
                   temperature=float(data.get("temperature", 0.0)),
                   time_budget_s=float(data.get("time_budget_s", 60.0)),
                   prompt=data.get("prompt"), failure=data.get("failure"), tree=data.get("tree"),
                   feedback=data.get("feedback"),
                   max_tokens=int(data["max_tokens"]) if data.get("max_tokens") is not None else None,
                   actions_needed=bool(data.get("actions_needed", False)))

    @property
    def action_names(self) -> list[str]:
        return [a.name for a in self.actions]

    def action(self, name: str) -> ActionSpec | None:
        return next((a for a in self.actions if a.name == name), None)

    def rendered_prompt(self, instruction: str | None = None) -> str:
        """``prompt`` when set, else the text :func:`toolkit.generators.prompt.render_prompt` gives."""
        if self.prompt is not None:
            return self.prompt
        from .prompt import render_prompt

        return render_prompt(self, instruction)


@dataclass
class Candidate:
    """One answer: the raw text, the tree extracted from it (None when there is none), timing."""

    text: str
    xml: str | None = None
    seconds: float = 0.0
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    error: str | None = None

    @classmethod
    def from_text(cls, text: str, seconds: float, **extra) -> "Candidate":
        """A candidate whose ``xml`` is what the extractor finds in ``text``."""
        return cls(text=text, xml=extract_candidate(text).xml if text else None, seconds=seconds, **extra)

    @classmethod
    def failed(cls, message: str, seconds: float = 0.0) -> "Candidate":
        return cls(text="", xml=None, seconds=seconds, error=message)

    def to_json(self) -> dict:
        return {"text": self.text, "xml": self.xml, "seconds": self.seconds, "prompt_tokens": self.prompt_tokens,
                "completion_tokens": self.completion_tokens, "error": self.error}


@dataclass
class GenerationResult:
    """All candidates of one call, its wall time, and the error that stopped it (if any)."""

    candidates: list[Candidate] = field(default_factory=list)
    seconds: float = 0.0
    error: str | None = None
    #: what answered, when the generator says (``btgenbot2``: base model, adapter, dtype)
    model: dict | None = None

    @property
    def ok(self) -> bool:
        return self.error is None and any(c.xml is not None for c in self.candidates)

    def to_json(self) -> dict:
        data = {"candidates": [c.to_json() for c in self.candidates], "seconds": self.seconds, "error": self.error}
        if self.model is not None:
            data["model"] = dict(self.model)
        return data


def failure(code: str, message: str) -> str:
    """The text recorded in ``error`` fields: ``"R002: message"``."""
    return f"{code}: {message}"


class Generator:
    """Turns a :class:`GenerationRequest` into candidate trees.

    Subclasses implement :meth:`generate` (and :meth:`repair` when they can
    regenerate a failing subtree). Neither raises for a failure of the
    underlying model or program: that is recorded in the result's ``error``.
    """

    name: str = "generator"

    def generate(self, request: GenerationRequest) -> GenerationResult:
        raise NotImplementedError

    def repair(self, request: GenerationRequest) -> GenerationResult:
        raise NotImplementedError(f"generator {self.name!r} cannot repair subtrees")

    def __call__(self, request: GenerationRequest) -> GenerationResult:
        return self.repair(request) if request.kind == "repair" else self.generate(request)

    def close(self) -> None:
        """Release processes, connections or models; the default holds none."""

    def __enter__(self) -> "Generator":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"


# --------------------------------------------------------------------------- requests from tasks
def action_specs(palette, names: Iterable[str]) -> list[ActionSpec]:
    """ActionSpecs for ``names`` from a (world-bound) palette; unknown names get no ports."""
    specs = []
    for name in names:
        node = palette.get(name)
        if node is None:
            specs.append(ActionSpec(name))
            continue
        ports = [PortSpec(p.name, p.direction, p.type, p.required, list(p.values), p.default, p.description, p.unit)
                 for p in node.ports.values()]
        specs.append(ActionSpec(name, node.kind, ports, node.description))
    return specs


def _normal(text: str) -> str:
    return " ".join(text.split())


def request_for_task(task, shots: int = 0, examples: Sequence[Mapping[str, str]] = (), n: int = 1, seed: int = 0,
                     temperature: float = 0.0, time_budget_s: float = 60.0, sample: int = 0) -> GenerationRequest:
    """The request for a benchmark task (a :class:`toolkit.sim.task.Task`).

    Actions come from the task's action list, with ports from the task's
    palette bound to its world (so world-bound ports list their values). With
    ``shots=1`` the first of ``examples`` is the worked example; when none is
    given, the nearest example of the training split (``datasets/btgen-synth/train.jsonl``)
    over the same palette is used (:func:`toolkit.generators.corpus.nearest_examples`).
    An example whose tree is the task's own reference tree, or whose
    description is the task's, is never used. ``prompt`` is the exact text of
    :func:`toolkit.generators.prompt.render_prompt`.
    """
    from ..palette import find_palette
    from ..sim.world import load_world
    from .prompt import render_prompt

    palette = find_palette(task.palette).bind(load_world(task.world).bindings())
    actions = action_specs(palette, task.actions)
    reference = None
    path = task.reference_path()
    if path is not None and path.is_file():
        reference = _normal(path.read_text(encoding="utf-8"))
    chosen: list[dict] = []
    if shots > 0:
        pool = [{"input": str(e["input"]), "output": str(e["output"])} for e in examples]
        if not pool:
            from .corpus import nearest_examples

            pool = nearest_examples(task.description, actions, palette=palette, k=shots + 1)
        for example in pool:
            if reference is not None and reference in _normal(example["output"]):
                continue
            if _normal(example["input"]).startswith(_normal(task.description)):
                continue
            chosen.append(example)
            if len(chosen) == shots:
                break
    request = GenerationRequest(kind="generate", task_id=task.id, description=task.description, actions=actions,
                                examples=chosen, n=n, seed=seed, temperature=temperature,
                                time_budget_s=float(time_budget_s), sample=sample, actions_needed=True)
    request.prompt = render_prompt(request)
    return request
