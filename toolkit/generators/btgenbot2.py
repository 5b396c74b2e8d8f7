"""``btgenbot2``: the embedded small model, with grammar-constrained decoding.

The prompt is :func:`~toolkit.generators.prompt.render_prompt`'s text (the request's ``prompt``),
sent as the one user message of the model's chat template. An adapter trained with another
instruction (``btgen.json`` beside it, e.g. the compact one) gets that instruction in place of
the standard one at the head of the prompt: the model is asked in the words it learnt. With ``constrained`` (the default)
the answer is decoded under the grammar compiled from the request's action list
(:mod:`toolkit.model.grammar`), so every candidate is a document the validator accepts for that
action list; a repair request gets the ``<BehaviorTree ID="Repair">`` form. ``n`` candidates
are sampled in one batch.

Options (``--generator-option KEY=VALUE`` / ``-O``; strings are accepted for every one):

================  =====================================================================
``base_model``    embedded SmolLM2-135M-Instruct by default; a checkpoint folder or a hub id
``adapter``       PEFT LoRA folder; default the adapter shipped with btgen when present,
                  else the base model alone (``model_info["notes"]`` says so); ``none`` turns it off
``one_shot_adapter`` the adapter for requests that carry a worked example (``--shots 1``); by
                  default the shipped one-shot adapter when present and ``adapter`` is not
                  given, else ``adapter``; ``same`` uses ``adapter`` for every request
``repair_adapter`` the adapter for runtime repair requests (error recovery); by default the shipped
                  repair adapter when present and ``adapter`` is not given, else ``adapter``;
                  ``same`` uses ``adapter`` for them
``constrained``   ``true`` (default) or ``false`` (free decoding, for comparison)
``max_new_tokens`` token budget per candidate (default 384); a constrained answer that reaches
                  it is closed to a valid document (``closed`` in ``model_info``)
``dtype``         ``fp32`` (default) or ``bf16``
``jump_forward``  ``true`` (default): tokens the grammar forces go in with the next forward pass
``speculate``     ``N`` draft tokens per forward pass for a greedy single answer, guessed from
                  an n-gram table of the training split's trees (:mod:`toolkit.model.drafts`),
                  else by prompt lookup, and checked by the same pass: the answer does not
                  change, the passes get fewer; ``0`` turns it off; default 8
``dataflow``      ``true`` (default): an input port's ``{key}`` must be a key an earlier element's
                  output wrote (:mod:`toolkit.model.dataflow`), so no read finds the key missing
``repeats``       ``true`` (default): no leaf repeats its previous sibling in a sequence and no
                  node names one world value in two ports (``MoveTo X`` twice in a row,
                  ``Stack object="A" on="A"``): those values are refused; in a repair, no
                  fallback's child repeats its previous sibling either, refused at the tag where
                  its value cannot differ; in a new tree, a step right after its set-up (the
                  palette's ``after``: ``Place`` after ``Pick``) takes the set-up's shared values
                  (:mod:`toolkit.model.repeats`)
``names``         ``false`` (default): the grammar offers no ``name`` attribute. The embedded
                  model, trained on trees without one, put places there
                  (``<GoToDock name="shelf_d"/>``); ``true`` allows a name on every node
``sample_temperature`` temperature used when ``n > 1`` but the request asks for 0 (default 0.7),
                  since k greedy samples would be identical
``palette``       palette (name or file) whose child-count rules the offered custom controls
                  follow; without it they are looked up in the shipped palettes
``ground``        ``true`` (default): a new tree's world-bound ports (places, doors, objects,
                  poses) take only the values the description names, for a port that takes
                  at least one (:func:`~toolkit.generators.coverage.grounded_actions`), so the
                  model cannot wander to a place nobody mentioned; repairs keep every value;
                  ``false`` offers every value of the world
``numbers``       ``true`` (default): a new tree's number ports that declare a ``unit`` in their
                  palette (seconds, metres, radians, hertz, a fraction) take only the quantities the
                  description states in that unit ("30 cm" is 0.3 for a port in metres), for a port
                  whose kind of quantity it states at all (:mod:`toolkit.generators.quantities`);
                  counts, unit-less ports and repairs keep every number; ``false`` turns it off
``stacks``        ``true`` (default): when the description states which cube goes on which ("the
                  large red cube at the bottom, the medium green cube on it", "put A on top of
                  B"), a new tree's ``Stack`` may write only those (object, on) pairs, with
                  no place named, ``Pick`` is not offered a tower's base that stays where it is
                  (:mod:`toolkit.generators.stacks`), and a finished tree that leaves out a stated
                  pair is decoded again with its ``Pick`` and ``Stack`` written where the model
                  scores them best, bottom up (:func:`~toolkit.model.placement.stack_points`;
                  ``model_info["stacked"]``); ``false`` turns it off
``trim``          ``true`` (default): once the top sequence of a new tree has used every place and
                  object the description names (as often as it names them), later children that
                  go to a world value are dropped (:mod:`toolkit.generators.trim`; not when the
                  description asks for repetition), unless one holds the only element of an action
                  the cover guard requires; ``model_info["trimmed"]`` lists them
``cover``         ``true`` (default): when the request's action list names what the task needs
                  (``actions_needed``: benchmark tasks, ``btgen generate --actions``), a new
                  tree's top sequence may not close while one of its actions is unused; a
                  finished tree whose top node is not a sequence and leaves one out is put into
                  a new ``<Sequence>`` and goes on from there (:mod:`toolkit.model.cover`);
                  ``model_info["wrapped"]`` says which
``place``         ``true`` (default): the leaf the cover guard adds is decoded again where the
                  model scores its tag best (a set-up step, per the palette's ``after``, only
                  before what needs it), and a top sequence's set-up leaf written after what
                  needs it is decoded again before it (:mod:`toolkit.model.placement`);
                  ``model_info["placed"]`` and ``["ordered"]`` say what moved
``retry_once``    ``true`` (default): a repair of a leaf that fails inside a ``RetryUntilSuccessful``
                  (its attempts ran out) is not offered ``RetryUntilSuccessful`` again
                  (:func:`spent_retries`): another retry of the same step nests retries
                  and fails the same way; the model has to write some other recovery
``retries``       ``true`` (default): when the description states an attempt count ("up to three
                  times", "4 attempts"; :mod:`toolkit.generators.attempts`), a new tree's
                  ``num_attempts`` takes only the stated counts, and a finished tree that retries
                  nothing is decoded again with a ``RetryUntilSuccessful`` of that count opened
                  around the leaf where the model scores it best
                  (:func:`~toolkit.model.placement.retry_points`); ``model_info["retried"]`` says
                  which; ``false`` turns both off
``detours``       ``true`` (default): when the description says a step may fail and what to do
                  instead ("if it's jammed, go round by the north passage instead";
                  :mod:`toolkit.generators.detours`), a finished new tree in which that step has
                  no way round is decoded again with the part that tries it opened as the first
                  child of a new ``Fallback``, the next child begun with the part's drive through
                  (:func:`~toolkit.model.detour.detour_prefix`); ``model_info["detoured"]`` says
                  which step; ``false`` turns it off
``copy``          ``2`` (default): for a request with a worked example (``--shots 1``), the logit
                  bonus for the tokens that write the element the example's tree has next where
                  the answer stands, while the answer keeps to the example's skeleton
                  (:mod:`toolkit.model.copying`); ``0`` turns it off. Repairs and zero-shot
                  requests are not affected
``rerank``        ``1`` (default): one candidate per request. ``N`` > 1: for a request of one
                  candidate, decode the greedy one and ``N - 1`` samples (one batch, at
                  ``sample_temperature``), and answer with the one that best agrees with the
                  description: the most named values, then in the order named, then the
                  model's likelihood (:mod:`toolkit.generators.rerank`); the greedy one wins
                  ties. About N/2 times the time per tree
================  =====================================================================

Failures are recorded in the result (``L00x`` when the model cannot be loaded, ``R003`` when the
time budget runs out), never raised.
"""

from __future__ import annotations

import re
import threading
import time

from ..errors import BtgenError
from .base import Candidate, GenerationRequest, GenerationResult, Generator, failure

_TRUE = ("1", "true", "yes", "on")
_FALSE = ("0", "false", "no", "off")
#: loaded models shared by every generator of the process: (base, adapter, dtype) -> (LoadedModel, Decoder)
_MODELS: dict[tuple, tuple] = {}
_LOCK = threading.Lock()


def _flag(name: str, value) -> bool:
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    raise ValueError(f"option {name} must be true or false, not {value!r}")


#: the decorators whose attempts a failure inside them has used up
RETRIES = frozenset({"RetryUntilSuccessful"})


def spent_retries(failure: dict | None) -> frozenset:
    """The retry decorators a repair should not be offered: those the failing node already sits in
    (its failure record's ``path``, ``MainTree/Sequence/RetryUntilSuccessful/Pick``), since their
    attempts are what ran out."""
    path = str((failure or {}).get("path") or "")
    above = {m.group(0) for m in (re.match(r"[A-Za-z_][A-Za-z0-9_]*", part) for part in path.split("/")[:-1]) if m}
    return frozenset(RETRIES & above)


def _special_adapter(chosen, adapter, shipped):
    """The adapter for one kind of request (one-shot, repair): ``chosen`` when given (``same``:
    ``adapter``), else the ``shipped`` one when it is there and the user named no ``adapter``, else
    ``adapter``: an adapter the user names answers every request unless they name this one too."""
    if chosen is None:
        return str(shipped) if adapter is None and (shipped / "adapter_config.json").is_file() else adapter
    return adapter if str(chosen).lower() == "same" else chosen


def shared_decoder(base_model=None, adapter=None, dtype="fp32"):
    """The process-wide (LoadedModel, Decoder) for these settings, loaded on first use."""
    from ..model.decode import Decoder
    from ..model.load import load_model

    key = (base_model, adapter, dtype)
    with _LOCK:
        found = _MODELS.get(key)
        if found is None:
            loaded = load_model(base_model, adapter, dtype)
            found = (loaded, Decoder(loaded))
            _MODELS[key] = found
        return found


def model_prompt(request: GenerationRequest, instruction: str | None) -> str:
    """The request's prompt, its standard instruction swapped for ``instruction`` (generate requests)."""
    from .prompt import INSTRUCTION

    text = request.rendered_prompt()
    head = "### Instruction:\n" + INSTRUCTION
    if instruction and request.kind != "repair" and text.startswith(head):
        return "### Instruction:\n" + instruction + text[len(head):]
    return text


def prompt_head(decoder, instruction: str | None, request: GenerationRequest) -> list[int]:
    """The token ids every prompt of ``request``'s kind starts with (zero-shot, with a worked example,
    or repair; ``instruction`` as in :func:`model_prompt`): the common start of two probe prompts of
    that kind, less two tokens, so the tokenizer's merges at its end cannot differ in a real prompt.
    The decoder keeps its KV cache (:meth:`~toolkit.model.decode.Decoder.share_head`)."""
    key = (instruction, request.kind, bool(request.examples))
    heads = decoder.head_ids
    if key not in heads:
        probes = []
        for word in ("alpha", "omega"):
            probe = GenerationRequest(kind=request.kind, description=f"{word} probe", tree=f"<{word}/>",
                                      failure={"reason": word},
                                      examples=[{"input": word, "output": f"<{word}/>"}] if request.examples else [])
            probes.append(decoder.encode_chat(model_prompt(probe, instruction)))
        common = 0
        while common < min(map(len, probes)) and probes[0][common] == probes[1][common]:
            common += 1
        heads[key] = probes[0][:max(0, common - 2)]
    return heads[key]


class BtgenBot2Generator(Generator):
    name = "btgenbot2"

    def __init__(self, base_model: str | None = None, adapter: str | None = None, constrained=True,
                 max_new_tokens=384, dtype: str = "fp32", jump_forward=True, sample_temperature=0.7,
                 palette=None, dataflow=True, rerank=1, speculate=8, ground=True, repeats=True, names=False,
                 one_shot_adapter=None, repair_adapter=None, trim=True, cover=True, retry_once=True,
                 copy=2.0, place=True, numbers=True, stacks=True, retries=True, detours=True, **options):
        if options:
            raise TypeError(f"unknown btgenbot2 options: {', '.join(sorted(options))}")
        self.base_model = base_model or None
        self.adapter = adapter
        from ..model.load import SHIPPED_ONE_SHOT_ADAPTER, SHIPPED_REPAIR_ADAPTER

        self.one_shot_adapter = _special_adapter(one_shot_adapter, adapter, SHIPPED_ONE_SHOT_ADAPTER)
        self.repair_adapter = _special_adapter(repair_adapter, adapter, SHIPPED_REPAIR_ADAPTER)
        self.constrained = _flag("constrained", constrained)
        self.jump_forward = _flag("jump_forward", jump_forward)
        self.dataflow = _flag("dataflow", dataflow)
        self.repeats = _flag("repeats", repeats)
        self.names = _flag("names", names)
        self.ground = _flag("ground", ground)
        self.numbers = _flag("numbers", numbers)
        self.stacks = _flag("stacks", stacks)
        self.trim = _flag("trim", trim)
        self.cover = _flag("cover", cover)
        self.place = _flag("place", place)
        self.retry_once = _flag("retry_once", retry_once)
        self.retries = _flag("retries", retries)
        self.detours = _flag("detours", detours)
        self.copy = float(copy)
        if self.copy < 0:
            raise ValueError("copy must be 0 (off) or a positive logit bonus")
        self.max_new_tokens = int(max_new_tokens)
        if self.max_new_tokens < 32:
            raise ValueError("max_new_tokens must be at least 32")
        if dtype not in ("fp32", "bf16"):
            raise ValueError(f"dtype must be fp32 or bf16, not {dtype!r}")
        self.dtype = dtype
        self.sample_temperature = float(sample_temperature)
        self.rerank = int(rerank)
        self.speculate = int(speculate)
        if self.speculate < 0:
            raise ValueError("speculate must be 0 (off) or a number of draft tokens")
        if self.rerank < 1:
            raise ValueError("rerank must be at least 1")
        self.model_info: dict = {}
        self._lock = threading.Lock()
        self.palette = None
        if palette is not None:
            from ..palette import find_palette

            self.palette = find_palette(str(palette)) if isinstance(palette, str) else palette

    def use_palette(self, palette) -> None:
        """Follow ``palette``'s child-count rules for offered controls (``btgen generate``/``serve`` call it)."""
        self.palette = palette

    # ---------------------------------------------------------------- model
    def decoder(self, one_shot: bool = False, repair: bool = False):
        """The (LoadedModel, Decoder) pair, with :attr:`repair_adapter` for a repair, else with
        :attr:`one_shot_adapter` when ``one_shot``; raises :class:`BtgenError` when the model cannot
        be loaded."""
        adapter = self.repair_adapter if repair else self.one_shot_adapter if one_shot else self.adapter
        loaded, decoder = shared_decoder(self.base_model, adapter, self.dtype)
        self.model_info = {"model": loaded.describe(), "base": loaded.base, "adapter": loaded.adapter,
                           "dtype": loaded.dtype, "constrained": self.constrained, "notes": list(loaded.notes),
                           "load_seconds": round(loaded.seconds, 3)}
        return loaded, decoder

    # ---------------------------------------------------------------- generation
    def _answer(self, request: GenerationRequest, repair: bool) -> GenerationResult:
        started = time.perf_counter()
        try:
            # a request with a worked example goes to the adapter trained on such prompts
            loaded, decoder = self.decoder(one_shot=bool(request.examples) and not repair, repair=repair)
        except BtgenError as exc:
            first = exc.diagnostics[0]
            return GenerationResult([], time.perf_counter() - started, failure(first.code, first.message))
        deadline = started + float(request.time_budget_s)
        with self._lock:
            if self.speculate and decoder.drafts is None:
                from ..model.drafts import drafts_for_corpus
                from .corpus import shot_corpus

                decoder.drafts = drafts_for_corpus(shot_corpus(), decoder.tokenizer)
            decoder.share_head(prompt_head(decoder, loaded.instruction, request))
            prompt_ids = decoder.encode_chat(model_prompt(request, loaded.instruction))
            from ..model.grammar import child_rules_for

            rules = child_rules_for(request.actions, self.palette)
            actions = request.actions
            if self.ground and not repair:
                from .coverage import grounded_actions

                actions = grounded_actions(request.description, request.actions)
            stated = None
            if self.numbers and not repair:
                from .quantities import builtin_stated, grounded_numbers

                actions = grounded_numbers(request.description, actions)
                stated = builtin_stated(request.description)
            attempts = ()
            if self.retries and not repair:
                from .attempts import ATTEMPTS_PORT, stated_attempts

                attempts = stated_attempts(request.description)
                if attempts:
                    stated = {**(stated or {}), ATTEMPTS_PORT: [str(count) for count in attempts]}
            together = None
            if self.stacks and not repair:
                from .stacks import grounded_stacks

                actions, together = grounded_stacks(request.description, actions)
            without = spent_retries(request.failure) if repair and self.retry_once else frozenset()
            grammar = decoder.compiled(actions, repair=repair, child_rules=rules, names=self.names,
                                       without=without, stated=stated, together=together) \
                if self.constrained else None
            k = max(1, int(request.n))
            # a request's max_tokens can only shorten the budget, and no further than the closing guarantee needs
            budget = self.max_new_tokens if request.max_tokens is None else \
                max(32, min(self.max_new_tokens, int(request.max_tokens)))
            temperature = float(request.temperature)
            if k > 1 and temperature <= 0:
                temperature = self.sample_temperature
            from ..model.cover import required_leaves
            from ..model.placement import setup_steps
            from ..model.repeats import repeat_policy

            require = required_leaves(request.actions) \
                if self.cover and request.actions_needed and grammar is not None and not repair else ()

            # a new tree leans towards its worked example's structure (the copy bias)
            copy_from = str(request.examples[0].get("output", "")) if request.examples and not repair else ""

            after = setup_steps(request.actions, self.palette) if grammar is not None and not repair else {}

            def decode(count: int, temp: float, prefix: str = "", hint=()):
                return decoder.sample(prompt_ids, k=count, grammar=grammar, actions=actions,
                                      max_new_tokens=budget, temperature=temp,
                                      seed=request.seed, jump_forward=self.jump_forward, deadline=deadline,
                                      dataflow=self.dataflow, speculate=self.speculate, repeats=self.repeats,
                                      tree_id="Repair" if repair else "MainTree", child_rules=rules,
                                      require=require, prefix=prefix, copy_from=copy_from,
                                      copy_weight=self.copy, hint=hint, setups=after)

            stats = decode(k, temperature)
            reranked = None
            if self.rerank > 1 and k == 1 and not repair and not stats.timed_out:
                stats, reranked = self._rerank(stats, decode, request, decoder, prompt_ids)
            policy = repeat_policy(actions, setups=after) if self.repeats and grammar is not None else None
            placed = self._place_missing(stats, decode, decoder, prompt_ids, require, temperature, after, policy) \
                if require and self.place else []
            wrapped = self._wrap_uncovered(stats, decode, require, temperature) if require else []
            ordered = self._order_setups(stats, decode, require, temperature, after) if after and self.place else []
            retried = []
            if attempts and grammar is not None:
                from .attempts import retry_targets

                retried = self._retry_stated(stats, decode, decoder, prompt_ids, require, temperature,
                                             retry_targets(request.description, request.actions))
            stacked = self._stack_stated(stats, decode, decoder, prompt_ids, require, temperature, together) \
                if together and grammar is not None else []
            detoured = []
            if self.detours and grammar is not None and not repair:
                from .detours import detour_targets

                detoured = self._detour_stated(stats, decode, require, temperature,
                                               detour_targets(request.description, request.actions), after)
        from .trim import trim_after_coverage

        candidates = []
        trimmed = []
        for sample in stats.samples:
            text = sample.text
            if self.trim and not repair:
                cut = trim_after_coverage(text, request.description, request.actions, keep=require)
                text = cut.text
                trimmed.append(cut.dropped)
            candidate = Candidate.from_text(text, sample.seconds, prompt_tokens=stats.prompt_tokens,
                                            completion_tokens=sample.tokens)
            if stats.timed_out and not sample.finished:
                candidate.error = failure("R003", f"time budget of {request.time_budget_s:g} s ran out after "
                                                  f"{sample.tokens} tokens")
            candidates.append(candidate)
        self.model_info.update({"prompt_tokens": stats.prompt_tokens,
                                "completion_tokens": [s.tokens for s in stats.samples],
                                "forced_tokens": [s.forced for s in stats.samples],
                                "steps": [s.steps for s in stats.samples],
                                "draft_tokens": [s.drafted for s in stats.samples],
                                "draft_tokens_kept": [s.accepted for s in stats.samples],
                                "closed": [s.closed for s in stats.samples],
                                "seconds": round(stats.seconds, 3)})
        if reranked is not None:
            self.model_info["rerank"] = reranked
        if any(trimmed):
            self.model_info["trimmed"] = trimmed
        if wrapped:
            self.model_info["wrapped"] = wrapped
        if placed:
            self.model_info["placed"] = placed
        if ordered:
            self.model_info["ordered"] = ordered
        if retried:
            self.model_info["retried"] = retried
        if stacked:
            self.model_info["stacked"] = stacked
        if detoured:
            self.model_info["detoured"] = detoured
        error = None
        if stats.timed_out:
            error = failure("R003", f"time budget of {request.time_budget_s:g} s ran out")
        answered = {key: self.model_info.get(key) for key in ("base", "adapter", "dtype")}
        return GenerationResult(candidates, time.perf_counter() - started, error, model=answered)

    @staticmethod
    def _second_go(stats, i: int, decode, prefix: str, require, temperature: float, hint=(),
                   scoring: float = 0.0, fewer: bool = False) -> bool | None:
        """Decode sample ``i`` of ``stats`` again from ``prefix`` (its own answer's text, changed).
        The new answer replaces it, with the time and passes of both and ``scoring`` seconds, unless
        it is unfinished or leaves out more of ``require`` (with ``fewer``: unless it leaves out
        fewer); True when it did, False when it did not, None when the grammar refuses ``prefix``
        (a decorator's second child, the depth or indentation limit) and nothing was decoded."""
        from dataclasses import replace

        from ..model.cover import unused

        sample = stats.samples[i]
        try:
            more = decode(1, temperature, prefix, hint)
        except ValueError:
            return None
        stats.seconds += scoring + more.seconds
        again = more.samples[0]
        before, after = len(unused(sample.text, require)), len(unused(again.text, require))
        if more.timed_out or not again.finished or (after >= before if fewer else after > before):
            return False
        stats.samples[i] = replace(again, seconds=sample.seconds + scoring + again.seconds,
                                   steps=sample.steps + again.steps)
        return True

    @classmethod
    def _place_missing(cls, stats, decode, decoder, prompt_ids, require, temperature: float,
                       after: dict | None = None, policy=None) -> list[dict]:
        """Give each finished sample that the cover guard redirected a second go (:meth:`_second_go`)
        from the place where the model itself scores the missing leaf's tag best
        (:mod:`toolkit.model.placement`; a set-up step, per ``after``, only before what needs it,
        and a step only where ``policy``, the repeat guard's, lets it follow its previous sibling),
        when that is not the end where the guard put it. The old
        answer drafts the new one: after the leaf it mostly goes on as before. What was moved is
        returned (sample, leaf, character offset of the new place)."""
        from ..model.placement import placed_name, ranked_insertions

        moved = []
        for i, sample in enumerate(stats.samples):
            if sample.redirected is None or not sample.finished or sample.closed or stats.timed_out:
                continue
            t0 = time.perf_counter()
            ranked = ranked_insertions(decoder, prompt_ids, sample.token_ids, sample.redirected, after, policy)
            scoring = time.perf_counter() - t0
            for _, point in ranked:
                if point.at_end:
                    break  # the guard's own place is the model's best: keep the answer
                kept = cls._second_go(stats, i, decode, sample.text[:point.cut] + point.continuation, require,
                                      temperature, hint=sample.token_ids, scoring=scoring)
                if kept is None:
                    continue  # the grammar takes no such child there: the next best place
                if kept:
                    moved.append({"sample": i, "leaf": placed_name(point.continuation), "at": point.cut})
                break
        return moved

    @classmethod
    def _order_setups(cls, stats, decode, require, temperature: float, after: dict) -> list[dict]:
        """Give each finished sample whose top sequence has a set-up step after what needs it
        (:func:`~toolkit.model.placement.misplaced_setup`: ``after`` is the palette's, as from
        :func:`~toolkit.model.placement.setup_steps`) a second go (:meth:`_second_go`) with that
        step written first, before the child that needs it; the old answer drafts the new one.
        What was moved is returned (sample, leaf, character offset of the new place)."""
        from ..model.placement import misplaced_setup, placed_name

        moved = []
        for i, sample in enumerate(stats.samples):
            found = misplaced_setup(sample.text, after) if sample.finished and not sample.closed else None
            if found is None or stats.timed_out:
                continue
            cut, leaf = found
            indent = re.match(r"[ ]*", sample.text[cut:]).group(0)
            if cls._second_go(stats, i, decode, sample.text[:cut] + indent + leaf, require, temperature,
                              hint=sample.token_ids):
                moved.append({"sample": i, "leaf": placed_name(leaf), "at": cut})
        return moved

    @classmethod
    def _go_on_at_best(cls, stats, i: int, decode, decoder, prompt_ids, require, temperature: float,
                       points_of):
        """Give sample ``i`` a second go (:meth:`_second_go`, the old answer drafting the new one)
        from the best-scored of the places ``points_of(text)`` finds in it
        (:func:`~toolkit.model.placement.ranked_points`), trying the next where the grammar refuses
        one; the place kept, or None."""
        from ..model.placement import ranked_points

        sample = stats.samples[i]
        t0 = time.perf_counter()
        ranked = ranked_points(decoder, prompt_ids, sample.token_ids, points_of)
        scoring = time.perf_counter() - t0
        for _, point in ranked:
            kept = cls._second_go(stats, i, decode, sample.text[:point.cut] + point.continuation, require,
                                  temperature, hint=sample.token_ids, scoring=scoring)
            if kept is not None:   # None: the grammar takes nothing there (the depth limit)
                return point if kept else None
        return None

    @classmethod
    def _retry_stated(cls, stats, decode, decoder, prompt_ids, require, temperature: float, targets) -> list[dict]:
        """Give each finished sample that retries nothing (:func:`~toolkit.generators.attempts.retries_something`)
        a second go (:meth:`_go_on_at_best`) with a ``RetryUntilSuccessful`` opened around the one
        of ``targets`` (leaf -> stated count, :func:`~toolkit.generators.attempts.retry_targets`)
        where the model scores it best (:func:`~toolkit.model.placement.retry_points`), with that
        leaf's count; the model writes the leaf's ports and what follows. What was wrapped is
        returned (sample, leaf, character offset)."""
        from ..model.placement import placed_name, retry_points
        from .attempts import retries_something

        wrapped = []
        for i, sample in enumerate(stats.samples):
            if not sample.finished or sample.closed or stats.timed_out or retries_something(sample.text):
                continue
            point = cls._go_on_at_best(stats, i, decode, decoder, prompt_ids, require, temperature,
                                       lambda text: retry_points(text, targets))
            if point is not None:
                wrapped.append({"sample": i, "leaf": placed_name(point.continuation.split(">", 1)[1]), "at": point.cut})
        return wrapped

    @classmethod
    def _stack_stated(cls, stats, decode, decoder, prompt_ids, require, temperature: float, together) -> list[dict]:
        """Give each finished sample that leaves out a stated stacking (``together``, as from
        :func:`~toolkit.generators.stacks.grounded_stacks`) a second go (:meth:`_go_on_at_best`)
        with its Pick and Stack written where the model scores them best
        (:func:`~toolkit.model.placement.stack_points`), one pair at a time in the order stated.
        What was added is returned (sample, object, on, character offset)."""
        from ..model.placement import stack_points
        from .stacks import LOWER, STACK, UPPER

        added = []
        pairs = [(pair.get(UPPER), pair.get(LOWER)) for pair in (together or {}).get(STACK, [])]
        for i in range(len(stats.samples)):
            for upper, lower in pairs:
                sample = stats.samples[i]
                if not sample.finished or sample.closed or stats.timed_out or not upper or not lower:
                    break
                if re.search(f'<{STACK}\\s[^>]*{UPPER}="{re.escape(upper)}"[^>]*{LOWER}="{re.escape(lower)}"',
                             sample.text):
                    continue
                point = cls._go_on_at_best(stats, i, decode, decoder, prompt_ids, require, temperature,
                                           lambda text: stack_points(text, upper, lower))
                if point is not None:
                    added.append({"sample": i, "object": upper, "on": lower, "at": point.cut})
        return added

    @classmethod
    def _detour_stated(cls, stats, decode, require, temperature: float, targets, after) -> list[dict]:
        """Give each finished sample in which a step the description says may fail (``targets``,
        :func:`~toolkit.generators.detours.detour_targets`) has no way round a second go
        (:meth:`_second_go`, the old answer drafting the new one) with the part that tries the step
        opened as the first child of a new Fallback (:func:`~toolkit.model.detour.detour_prefix`;
        ``after``, the palette's set-up steps); the model writes the way round. What was opened is
        returned (sample, leaf, character offset of the way round)."""
        from ..model.detour import detour_prefix, lacks_way_round

        opened = []
        for i, sample in enumerate(stats.samples):
            if not targets or not sample.finished or sample.closed or stats.timed_out:
                continue
            prefix = detour_prefix(sample.text, targets, after)
            if prefix is None:
                continue
            step = lacks_way_round(sample.text, targets).name
            if cls._second_go(stats, i, decode, prefix, require, temperature, hint=sample.token_ids):
                opened.append({"sample": i, "leaf": step, "at": len(prefix)})
        return opened

    @classmethod
    def _wrap_uncovered(cls, stats, decode, require, temperature: float) -> list[int]:
        """Give each finished sample whose top node is not a sequence and leaves out one of
        ``require`` a second go (:meth:`_second_go`) inside a new top ``<Sequence>``
        (:func:`~toolkit.model.cover.wrapped_prefix`), kept when it leaves out fewer. The indices
        replaced are returned."""
        from ..model.cover import unused, wrapped_prefix

        replaced = []
        for i, sample in enumerate(stats.samples):
            missing = unused(sample.text, require) if sample.finished and not sample.closed else []
            prefix = wrapped_prefix(sample.text) if missing else None
            if prefix is None or stats.timed_out:
                continue
            if cls._second_go(stats, i, decode, prefix, require, temperature, fewer=True):
                replaced.append(i)
        return replaced

    def _rerank(self, first, decode, request: GenerationRequest, decoder, prompt_ids):
        """``first`` (the request's own, greedy candidate) against ``rerank - 1`` samples, ranked by
        :mod:`toolkit.generators.rerank` (named values used, their order, then the model's
        likelihood); the stats of the winner, with the time of every decode and of the scoring,
        and what was compared. A sample cut off by the deadline is left out."""
        from dataclasses import replace

        from .coverage import named_values
        from .rerank import agreement, best_candidate

        named = named_values(request.description, request.actions)
        more = decode(self.rerank - 1, self.sample_temperature)
        pool = list(first.samples) + [sample for sample in more.samples if sample.finished]
        t0 = time.perf_counter()
        likelihoods = decoder.log_likelihood(prompt_ids, [sample.token_ids for sample in pool])
        found = [agreement(sample.text, request.description, named, likelihood)
                 for sample, likelihood in zip(pool, likelihoods)]
        best = best_candidate(found)
        seconds = first.seconds + more.seconds + (time.perf_counter() - t0)
        stats = replace(first, samples=[replace(pool[best], seconds=seconds)], seconds=seconds)
        return stats, {"named": named, "candidates": [a.as_dict() for a in found], "chosen": best}

    def generate(self, request: GenerationRequest) -> GenerationResult:
        return self._answer(request, repair=False)

    def repair(self, request: GenerationRequest) -> GenerationResult:
        return self._answer(request, repair=True)
