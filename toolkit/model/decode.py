"""The decoding loop: KV cache, grammar masks, jump-forward over forced tokens, k samples per batch.

:class:`Decoder` owns a loaded model (:class:`~toolkit.model.load.LoadedModel`), the xgrammar
tokenizer description, a cache of compiled grammars (one per action list) and the KV caches of
registered prompt heads (:meth:`Decoder.share_head`: a prompt that starts with one is prefilled
from a copy of it). Each step runs one forward pass over the tokens added since the last one
(the KV cache holds the rest):

* constrained: before choosing a token, xgrammar fills a bitmask of the tokens the grammar
  allows and the disallowed logits become -inf; after it, the tokens the grammar forces
  (``find_jump_forward_tokens``: ``location="`` after ``<MoveTo``, a closing tag's name) are
  accepted at once and fed with the chosen token in the same forward pass, so they cost no
  sequential step. With k samples the rows advance in lockstep in one batch (one forward pass
  for all rows); a row that feeds fewer tokens than another in a step is padded at its end,
  and the pads are masked out of every later step (an attention mask over the whole cache,
  and each row's own position ids), so every row jumps forward as far as its grammar lets it.
  With ``speculate`` (greedy, one sample) the pass also carries a draft: a guess of the next
  tokens from :attr:`Decoder.drafts` (an n-gram table of training trees,
  :mod:`toolkit.model.drafts`) or, without one, prompt lookup (the tokens that followed the
  latest earlier occurrence of the last few, in the prompt or the answer so far). The grammar walks the draft
  as far as it allows; one forward pass scores every position, the longest prefix that greedy
  decoding would have chosen itself (same mask, same pointer rule) is kept, and the matcher and
  the KV cache are rolled back over the rest, so the answer is the one decoding without a draft
  writes, in fewer sequential passes.
  With ``dataflow`` (the default for main trees) :class:`~toolkit.model.dataflow.PointerGuard`
  then narrows the mask inside an input port's value to pointers to keys written earlier, and
  with ``repeats`` :class:`~toolkit.model.repeats.RepeatGuard` refuses a world value (in a repair,
  or a tag) that would make a leaf repeat its previous sibling in a sequence (in a repair, in a
  fallback too) or name one value in two ports. With
  ``require`` (the offered actions) :class:`~toolkit.model.cover.CoverGuard` looks at the chosen
  token: one that would close the top sequence while a required action has no element is
  replaced by the opening of that action's tag (the model's best-scored opener toward it, and
  the rest of the name, fed as forced tokens). ``prefix`` starts every row from text already
  written (the cover guard's reopened tree);
* unconstrained: plain sampling, stopping at the end-of-sequence token or after ``</root>``.

Closing guarantee: when a sample reaches ``max_new_tokens - reserve`` tokens, tokens that open a
new element (any token containing ``<``) are refused whenever the grammar allows something
else, so the current tag ends; at the next point between elements the document is closed with
:func:`~toolkit.model.grammar.closing_suffix` (checked against the grammar), and the sample is
marked ``closed``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

from .copying import CopyBias, skeleton
from .cover import CoverGuard
from .dataflow import PointerGuard, port_signatures
from .drafts import hint_draft, lookup_draft
from .grammar import GrammarLimits, between_elements, child_rules_for, closing_suffix, compile_ebnf
from .repeats import RepeatGuard, repeat_policy


@dataclass
class Sample:
    text: str
    tokens: int              # completion tokens (chosen + forced)
    forced: int = 0          # tokens accepted by jump-forward without a step of their own
    drafted: int = 0         # draft tokens offered to a forward pass (speculate)
    accepted: int = 0        # draft tokens kept: greedy decoding chose them itself
    steps: int = 0           # forward passes after the prompt
    seconds: float = 0.0
    closed: bool = False     # the token budget ran out and the closer finished the document
    finished: bool = True    # the document is complete (always true when constrained)
    token_ids: list[int] = field(default_factory=list)  # the completion's tokens, as decoded
    # where the cover guard first wrote a missing leaf instead of a close (index in token_ids); None also
    # when it wrote a set-up step first (a Pick for a Stack), which cover placement must not split off
    redirected: int | None = None


@dataclass
class DecodeStats:
    prompt_tokens: int = 0
    prefill_seconds: float = 0.0
    grammar_seconds: float = 0.0
    seconds: float = 0.0
    timed_out: bool = False
    samples: list[Sample] = field(default_factory=list)


#: the shortest prompt head :meth:`Decoder.share_head` keeps a KV cache for
MIN_HEAD = 16


class Decoder:
    """Grammar-constrained (or free) sampling from one loaded model."""

    def __init__(self, loaded, limits: GrammarLimits | None = None, reserve: int = 24):
        import torch

        self.loaded = loaded
        self.model = loaded.model
        self.tokenizer = loaded.tokenizer
        self.limits = limits or GrammarLimits()
        self.reserve = reserve
        self.overrun = 160
        self.vocab_size = int(self.model.get_output_embeddings().weight.shape[0])
        self._info = None
        self._compiler = None
        self._grammars: dict[str, object] = {}
        self.eos_ids = {i for i in (self.tokenizer.eos_token_id, getattr(self.model.generation_config,
                                                                          "eos_token_id", None)) if isinstance(i, int)}
        pieces = self.tokenizer.convert_ids_to_tokens(list(range(len(self.tokenizer))))
        texts = [self.tokenizer.convert_tokens_to_string([p]) if p is not None else "" for p in pieces]
        opens = torch.zeros(self.vocab_size, dtype=torch.bool)
        gt = torch.zeros(self.vocab_size, dtype=torch.bool)
        for i, text in enumerate(texts[: self.vocab_size]):
            opens[i] = "<" in text
            gt[i] = ">" in text
        self._opens = opens
        self._has_gt = gt.tolist()
        self.pointer_guard = PointerGuard(texts[: self.vocab_size])
        self.repeat_guard = RepeatGuard(self.pointer_guard.index)
        self.cover_guard = CoverGuard(self.pointer_guard.index)
        self.copy_bias = CopyBias(self.cover_guard)
        #: where speculative drafts come from (:class:`~toolkit.model.drafts.NgramDrafts`); None: prompt lookup
        self.drafts = None
        self._draft_masks: list = []  # one bitmask per draft position, reused from pass to pass
        #: registered prompt heads (token ids) -> their KV cache (:meth:`share_head`)
        self._heads: dict[tuple[int, ...], object] = {}
        #: the heads a caller worked out for its kinds of prompt, by the caller's key (its cache)
        self.head_ids: dict[tuple, list[int]] = {}

    # ------------------------------------------------------------------ grammar
    def compiled(self, actions, repair: bool = False, child_rules: dict | None = None, names: bool = True,
                 without: frozenset = frozenset(), stated=None, together=None):
        """The compiled grammar for ``actions`` (cached by its EBNF text); ``child_rules`` as in
        :func:`~toolkit.model.grammar.child_rules_for` (looked up in the shipped palettes when None);
        ``names``: nodes may carry a ``name`` attribute; ``without``, ``stated`` and ``together`` as in
        :func:`compile_ebnf`."""
        import xgrammar as xgr

        if child_rules is None:
            child_rules = child_rules_for(actions)
        ebnf = compile_ebnf(actions, repair=repair, limits=self.limits, child_rules=child_rules, names=names,
                            without=frozenset(without), stated=stated, together=together)
        found = self._grammars.get(ebnf)
        if found is None:
            if self._compiler is None:
                self._info = xgr.TokenizerInfo.from_huggingface(self.tokenizer, vocab_size=self.vocab_size,
                                                                stop_token_ids=sorted(self.eos_ids))
                self._compiler = xgr.GrammarCompiler(self._info)
            found = self._compiler.compile_grammar(ebnf)
            self._grammars[ebnf] = found
        return found

    # ------------------------------------------------------------------ prompt
    def encode_chat(self, prompt: str) -> list[int]:
        """Token ids of ``prompt`` as the one user message of the model's chat template."""
        messages = [{"role": "user", "content": prompt}]
        if getattr(self.tokenizer, "chat_template", None):
            ids = self.tokenizer.apply_chat_template(messages, add_generation_prompt=True, tokenize=True,
                                                     return_dict=True)["input_ids"]
        else:
            ids = self.tokenizer(prompt, add_special_tokens=True)["input_ids"]
        return list(ids)

    def share_head(self, ids: Sequence[int]) -> None:
        """Register ``ids`` as a prompt head: its KV cache is computed once, here, and every later
        prompt that starts with it is prefilled from a copy of that cache plus its own rest. The
        instruction and the chat template's opening are the same in every request of one kind
        (about a quarter of a zero-shot prompt). Registered before any prompt uses it, a head makes
        every such prompt's prefill the same two chunks, whatever was decoded before; shorter than
        :data:`MIN_HEAD` tokens it is not worth a copy and is ignored."""
        import torch

        key = tuple(int(i) for i in ids)
        if len(key) < MIN_HEAD or key in self._heads:
            return
        with torch.inference_mode():
            self._heads[key] = self.model(input_ids=torch.tensor([list(key)]), use_cache=True, logits_to_keep=1).cache

    def _prefill(self, ids: list[int]):
        """The forward pass over a prompt: from the longest registered head it starts with, if any."""
        import copy

        import torch

        head = max((h for h in self._heads if len(h) < len(ids) and tuple(ids[:len(h)]) == h), key=len, default=None)
        if head is None:
            return self.model(input_ids=torch.tensor([ids]), use_cache=True, logits_to_keep=1)
        return self.model(input_ids=torch.tensor([ids[len(head):]]), cache=copy.deepcopy(self._heads[head]),
                          use_cache=True, logits_to_keep=1)

    # ------------------------------------------------------------------ decoding
    def sample(self, prompt_ids: list[int], k: int = 1, grammar=None, actions=(), max_new_tokens: int = 512,
               temperature: float = 0.0, seed: int = 0, jump_forward: bool = True,
               deadline: float | None = None, tree_id: str = "MainTree",
               child_rules: dict | None = None, dataflow: bool = True, speculate: int = 0,
               repeats: bool = True, require: Sequence[str] = (), prefix: str = "",
               copy_from: str = "", copy_weight: float = 0.0, hint: Sequence[int] = (),
               setups: dict | None = None) -> DecodeStats:
        """``k`` samples continuing ``prompt_ids``; ``grammar`` from :meth:`compiled` (None: unconstrained).
        ``dataflow``: input ports point only to keys written earlier (constrained main trees only).
        ``repeats``: no leaf repeats its previous sibling in a sequence, no node names one world
        value in two ports (:mod:`toolkit.model.repeats`; constrained decoding only).
        ``speculate``: up to this many draft tokens per forward pass (from :attr:`drafts`, else
        prompt lookup; used for one constrained greedy sample with jump-forward, ignored otherwise).
        ``require``: names of leaves the top sequence may not close without (:mod:`toolkit.model.cover`;
        constrained decoding only, lifted inside the closing reserve).
        ``prefix``: answer text already written (from the document's start, as a sample's ``text``)
        that every row goes on from; it must be a start the grammar accepts (constrained only).
        ``copy_from``: a worked example's tree; with ``copy_weight`` > 0 the tokens that write the
        element its skeleton has next get that much added to their logits, while the
        answer keeps to that skeleton (:mod:`toolkit.model.copying`; constrained main trees only).
        ``hint``: the tokens of an earlier answer this one is likely to repeat (one decoded again from
        a ``prefix`` inside it); drafts come from it first (:func:`~toolkit.model.drafts.hint_draft`).
        ``setups``: the palette's set-up pairs (:func:`~toolkit.model.placement.setup_steps`): with
        ``repeats``, a step right after its set-up in a sequence takes the set-up's shared values.

        ``deadline`` (a :func:`time.perf_counter` value) stops every row still running, unfinished, and
        sets :attr:`DecodeStats.timed_out`."""
        import torch
        import xgrammar as xgr

        started = time.perf_counter()
        stats = DecodeStats(prompt_tokens=len(prompt_ids))
        if grammar is not None and child_rules is None:
            child_rules = child_rules_for(actions)
        k = max(1, int(k))
        jump = jump_forward and grammar is not None
        draft_size = int(speculate) if jump and k == 1 and not (temperature and temperature > 0) else 0
        drafted = accepted = 0
        matchers = [xgr.GrammarMatcher(grammar, terminate_without_stop_token=True) for _ in range(k)] \
            if grammar is not None else None
        bitmask = xgr.allocate_token_bitmask(k, self.vocab_size) if grammar is not None else None
        rng = torch.Generator().manual_seed(int(seed))
        rows = [[] for _ in range(k)]
        forced = [0] * k
        steps = [0] * k
        closed = [False] * k
        done = [False] * k
        finished = [False] * k
        suffix = [""] * k
        row_seconds = [0.0] * k
        redirected: list[int | None] = [None] * k
        paired = [False] * k   # the cover guard wrote a set-up step in this row (see below)
        pad = next(iter(self.eos_ids), 0)
        ports = port_signatures(actions) if grammar is not None and dataflow and tree_id != "Repair" else None
        # a repair's fallback may not say its previous child again either (the leaf has just failed)
        policy = repeat_policy(actions, repair=tree_id == "Repair", setups=setups) \
            if grammar is not None and repeats else None
        guards = (ports, policy if policy is not None and (policy.values or policy.fixed) else None)
        require = tuple(require) if grammar is not None else ()
        copy = (skeleton(copy_from), float(copy_weight)) \
            if grammar is not None and copy_from and copy_weight and tree_id != "Repair" else None
        limit = max_new_tokens - self.reserve

        first = list(prompt_ids)
        if jump:  # the document frame is forced (the same for every row): prefill it with the prompt
            head = matchers[0].find_jump_forward_tokens()
            for i in range(k):
                for token in head:
                    matchers[i].accept_token(token)
                rows[i].extend(head)
                forced[i] += len(head)
            first += head
        if prefix:
            written = self._written_prefix(prefix, rows[0], matchers)
            for i in range(k):
                if i:
                    for token in written:
                        matchers[i].accept_token(token)
                rows[i].extend(written)
                forced[i] += len(written)
            first += written
        ragged = jump and k > 1   # rows may feed different numbers of tokens in one pass
        attention = torch.ones(k, len(first), dtype=torch.long) if ragged else None
        with torch.inference_mode():
            t0 = time.perf_counter()
            out = self._prefill(first)
            past = out.cache
            logits = out.logits[:, -1, :].float()
            if k > 1:
                past.batch_repeat_interleave(k)
                logits = logits.repeat(k, 1)
            stats.prefill_seconds = time.perf_counter() - t0
            while not all(done):
                if deadline is not None and time.perf_counter() > deadline:
                    stats.timed_out = True
                    break
                if grammar is not None:
                    tg = time.perf_counter()
                    for i in range(k):
                        if not done[i]:
                            matchers[i].fill_next_token_bitmask(bitmask, i)
                    xgr.apply_token_bitmask_inplace(logits, bitmask)
                    if any(guards) or copy is not None:
                        for i in range(k):
                            if done[i]:
                                continue
                            text = self._text(rows[i])   # decoded once for the guards and the bias
                            if any(guards):
                                self._apply_value_rule(logits, i, self._value_rule(text, guards))
                            if copy is not None:
                                self._apply_copy(logits, i, self.copy_bias.boosted(text, copy[0]), copy[1])
                    stats.grammar_seconds += time.perf_counter() - tg
                for i in range(k if grammar is not None else 0):
                    if not done[i] and len(rows[i]) >= limit:
                        limited = logits[i].masked_fill(self._opens, float("-inf"))
                        if torch.isfinite(limited).any():
                            logits[i] = limited
                if temperature and temperature > 0:
                    probs = torch.softmax(logits / float(temperature), dim=-1)
                    chosen = torch.multinomial(probs, 1, generator=rng).squeeze(1).tolist()
                else:
                    chosen = torch.argmax(logits, dim=-1).tolist()
                covering = [None] * k   # the rest of a missing leaf's tag, for a row the cover guard redirected
                for i in range(k if require else 0):
                    redirect = self._redirect(rows[i], chosen[i], require, policy) \
                        if not done[i] and len(rows[i]) < limit else None
                    found = self.cover_guard.instead(redirect, logits[i]) if redirect is not None else None
                    if found is not None:
                        chosen[i], covering[i] = found
                        # cover placement moves one missing leaf; a set-up the guard wrote (a Pick for
                        # the Stack after it) goes with what follows it, so such a row is not moved
                        paired[i] = paired[i] or redirect.setup
                        if redirected[i] is None and not paired[i]:
                            redirected[i] = len(rows[i])
                feed: list[list[int]] = []
                for i in range(k):
                    if done[i]:
                        feed.append([pad])
                        continue
                    token = chosen[i]
                    new = [token]
                    steps[i] += 1
                    if grammar is not None:
                        matchers[i].accept_token(token)
                        rows[i].append(token)
                        if covering[i]:
                            rest = self._accepted(covering[i], matchers[i])
                            rows[i].extend(rest)
                            forced[i] += len(rest)
                            new += rest
                        if matchers[i].is_completed() or matchers[i].is_terminated():
                            done[i] = finished[i] = True
                        elif jump:
                            extra = matchers[i].find_jump_forward_tokens()
                            for t in extra:
                                matchers[i].accept_token(t)
                            rows[i].extend(extra)
                            forced[i] += len(extra)
                            new += extra
                            if matchers[i].is_completed():
                                done[i] = finished[i] = True
                    else:
                        if token in self.eos_ids:
                            done[i] = True
                        else:
                            rows[i].append(token)
                            if self._has_gt[token] and "</root>" in self.tokenizer.decode(rows[i][-8:]):
                                done[i] = finished[i] = True
                    if not done[i] and len(rows[i]) >= limit:
                        done[i], finished[i], closed[i], suffix[i] = self._try_close(
                            rows[i], matchers[i] if matchers else None, actions, len(rows[i]) >= max_new_tokens,
                            tree_id, child_rules)
                    if done[i]:
                        row_seconds[i] = time.perf_counter() - started
                    feed.append(new)
                    if not done[i] and len(rows[i]) >= max_new_tokens + self.overrun:
                        done[i] = True  # a tag longer than the grammar allows cannot happen; a last resort
                        row_seconds[i] = time.perf_counter() - started
                if all(done):
                    break
                draft = None
                if draft_size and len(rows[0]) + draft_size < limit:
                    draft = self._draft(matchers[0], rows[0], list(prompt_ids), guards, draft_size, limit, require,
                                        copy, hint)
                    feed[0] += draft.tokens
                    drafted += len(draft.checks)
                # every row feeds its token and the tokens it forces (k == 1: and a draft)
                # with a draft, the logits from the position before it to the end score it
                scored = len(draft.tokens) + 1 if draft and draft.checks else 1
                if ragged:
                    out, attention = self._ragged_step(feed, past, attention, pad)
                    past = out.cache
                    ends = torch.tensor([len(f) - 1 for f in feed])
                    logits = out.logits[torch.arange(k), ends, :].float()
                else:
                    out = self.model(input_ids=torch.tensor(feed), cache=past, use_cache=True, logits_to_keep=scored)
                    past = out.cache
                    logits = out.logits[:, -1, :].float()
                if draft:
                    kept = self._verify(out.logits[0], draft)
                    accepted += sum(1 for at, *_ in draft.checks if at < kept)
                    forced[0] += sum(draft.forced[:kept])
                    if kept < len(draft.tokens):  # go on from the first refused position
                        matchers[0].rollback(len(draft.tokens) - kept)
                        del rows[0][len(rows[0]) - (len(draft.tokens) - kept):]
                        past.crop(kept - len(draft.tokens))  # this transformers crops by a negative count
                        logits = out.logits[:, kept, :].float()
                    if matchers[0].is_completed() or matchers[0].is_terminated():
                        done[0] = finished[0] = True
                    elif len(rows[0]) >= limit:  # forced tokens reached the closing reserve, as in a plain step
                        done[0], finished[0], closed[0], suffix[0] = self._try_close(
                            rows[0], matchers[0], actions, len(rows[0]) >= max_new_tokens, tree_id, child_rules)
                    if done[0]:
                        row_seconds[0] = time.perf_counter() - started
        stats.seconds = time.perf_counter() - started
        for i in range(k):
            text = self.tokenizer.decode(rows[i], skip_special_tokens=True) + suffix[i]
            stats.samples.append(Sample(text=text, tokens=len(rows[i]), forced=forced[i], steps=steps[i],
                                        seconds=row_seconds[i] or stats.seconds, closed=closed[i],
                                        finished=finished[i] or closed[i], token_ids=list(rows[i]),
                                        drafted=drafted if i == 0 else 0, accepted=accepted if i == 0 else 0,
                                        redirected=redirected[i]))
        return stats

    def log_likelihood(self, prompt_ids: list[int], continuations: list[list[int]]) -> list[float]:
        """The model's log-probability of each continuation after ``prompt_ids``, unconstrained
        (the grammar is not applied): how likely the model itself finds an answer, whatever decoding
        drew it. The prompt is run once (:meth:`continuation_scores`, every cut at the prompt's
        end). An empty continuation scores 0."""
        return self.continuation_scores(prompt_ids, [], [(0, list(ids)) for ids in continuations])

    def continuation_scores(self, prompt_ids: list[int], row: list[int],
                            cuts: Sequence[tuple[int, list[int]]]) -> list[float]:
        """For each ``(boundary, ids)`` of ``cuts``: the model's log-probability of ``ids`` right after
        ``prompt_ids`` and the first ``boundary`` tokens of ``row``, unconstrained (the cover
        placement's question: how much does the model want to open this tag here). One pass runs the
        prompt and the row, keeping the logits from the earliest boundary on; each continuation goes
        on from its cache, cut back to its boundary."""
        import torch

        if not cuts:
            return []
        scores: dict[int, float] = {}
        start = len(prompt_ids)
        head = list(prompt_ids) + list(row[:max(b for b, _ in cuts)])
        first = start + min(b for b, _ in cuts) - 1   # the position that scores the earliest cut's first token
        with torch.inference_mode():
            out = self.model(input_ids=torch.tensor([head]), use_cache=True, logits_to_keep=len(head) - first)
            past, logits = out.cache, out.logits[0]
            for n in sorted(range(len(cuts)), key=lambda j: -cuts[j][0]):
                boundary, ids = cuts[n]
                if not ids:
                    scores[n] = 0.0
                    continue
                extra = past.get_seq_length() - (start + boundary)
                if extra > 0:
                    past.crop(-extra)  # this transformers crops by a negative count only
                step = self.model(input_ids=torch.tensor([list(ids)]), cache=past, use_cache=True)
                past = step.cache
                before = logits[start + boundary - 1 - first].float().unsqueeze(0)
                scored = torch.cat([before, step.logits[0, :-1].float()])
                chosen = torch.log_softmax(scored, dim=-1)[torch.arange(len(ids)), torch.tensor(ids)]
                scores[n] = float(chosen.sum())
        return [scores[n] for n in range(len(cuts))]

    def _ragged_step(self, feed: list[list[int]], past, attention, pad: int):
        """One forward pass for rows that feed different numbers of tokens: each row is padded at
        its end to the longest, the pads are masked (now and, through ``attention``, in every later
        pass) and each row's position ids count its own tokens only (the ones ``attention`` keeps).
        Returns the model's output (logits for every fed position) and the grown attention mask."""
        import torch

        width = max(len(f) for f in feed)
        ids = torch.full((len(feed), width), pad, dtype=torch.long)
        fresh = torch.zeros(len(feed), width, dtype=torch.long)
        for i, tokens in enumerate(feed):
            ids[i, :len(tokens)] = torch.tensor(tokens)
            fresh[i, :len(tokens)] = 1
        where = attention.sum(dim=1, keepdim=True) + torch.arange(width)
        attention = torch.cat([attention, fresh], dim=1)
        out = self.model(input_ids=ids, attention_mask=attention, position_ids=where, cache=past, use_cache=True,
                         logits_to_keep=width)
        return out, attention

    # ------------------------------------------------------------------ speculation
    def _draft(self, matcher, row: list[int], prompt_ids: list[int], guards, size: int, limit: int,
               require: Sequence[str] = (), copy=None, hint: Sequence[int] = ()) -> "_Draft":
        """Walk ``matcher`` (and ``row``) through a draft of ``size`` tokens as far as the grammar allows.

        Each draft token is followed by the tokens the grammar then forces; the walk stops there,
        at the closing reserve (``limit`` tokens) and at the end of the document. For each draft
        token the mask and value rule in force before it are kept, for :meth:`_verify`. A draft stops
        before a token the cover guard would redirect: the plain step after it does that (so a kept
        draft token is never one the guard would have turned into another). With ``copy`` the copy
        bias's tokens at each position are kept too: greedy decoding scores with them."""
        draft = _Draft(weight=copy[1] if copy is not None else 0.0)
        propose = self.drafts.propose if self.drafts is not None else lookup_draft
        guess = (hint_draft(hint, row, size) if hint else []) or propose(prompt_ids + row, size)
        for token in guess:
            if len(row) >= limit or matcher.is_completed() or matcher.is_terminated():
                break
            mask = self._mask_buffer(len(draft.checks))
            matcher.fill_next_token_bitmask(mask, 0)
            word, bit = divmod(token, 32)
            if not (int(mask[0, word]) >> bit) & 1:
                break
            text = self._text(row) if any(guards) or copy is not None else ""
            rule = self._value_rule(text, guards) if any(guards) else None
            if rule is not None and rule[1] and (token in rule[1]) != (rule[0] == "only"):
                break  # a guard would refuse it
            if self._redirect(row, token, require) is not None:
                break  # the cover guard would write another child instead
            boost = self.copy_bias.boosted(text, copy[0]) if copy is not None else ()
            matcher.accept_token(token)
            draft.checks.append((len(draft.tokens), mask, rule, boost))
            draft.tokens.append(token)
            draft.forced.append(0)
            row.append(token)
            extra = [] if matcher.is_completed() else matcher.find_jump_forward_tokens()
            for t in extra:
                matcher.accept_token(t)
            draft.tokens.extend(extra)
            draft.forced.extend([1] * len(extra))
            row.extend(extra)
            if extra:
                break  # the lookup's continuation was found for a text without them
        return draft

    def _mask_buffer(self, index: int):
        import xgrammar as xgr

        while len(self._draft_masks) <= index:
            self._draft_masks.append(xgr.allocate_token_bitmask(1, self.vocab_size))
        return self._draft_masks[index]

    def _verify(self, logits, draft: "_Draft") -> int:
        """How many of ``draft.tokens`` greedy decoding keeps: ``logits[j]`` (the pass's logits from
        the position before the draft on) scores draft position ``j``; a draft token is kept when it
        is the argmax there under the mask, pointer rule and copy bias it was drafted with."""
        import torch
        import xgrammar as xgr

        for at, mask, rule, boost in draft.checks:
            scores = logits[at].unsqueeze(0).float().clone()
            xgr.apply_token_bitmask_inplace(scores, mask)
            if rule is not None:
                self._apply_value_rule(scores, 0, rule)
            if boost:
                self._apply_copy(scores, 0, boost, draft.weight)
            if int(torch.argmax(scores[0])) != draft.tokens[at]:
                return at
        return len(draft.tokens)

    # ------------------------------------------------------------------ value guards
    def _text(self, row: list[int]) -> str:
        """A row's answer so far, as the guards and the copy bias read it."""
        return self.tokenizer.decode(row, skip_special_tokens=True)

    def _value_rule(self, text: str, guards):
        """The rule for the token after ``text`` (a row's answer so far): :meth:`PointerGuard.rule` (``guards[0]``, the port
        signatures, or None) and :meth:`RepeatGuard.rule` (``guards[1]``, the repeat policy, or None)
        together. Inside a pointer only the pointer guard has a say; elsewhere their refusals add up."""
        ports, values = guards
        rule = self.pointer_guard.rule(text, ports) if ports else None
        if values and (rule is None or rule[0] == "refuse"):
            more = self.repeat_guard.rule(text, values)
            if more is not None:
                rule = ("refuse", sorted(set(rule[1] if rule else ()) | set(more[1])))
        return rule

    @staticmethod
    def _apply_copy(logits, i: int, ids, weight: float) -> None:
        """Add the copy bias's ``weight`` to row ``i``'s logits at ``ids`` (a refused token stays refused)."""
        if ids:
            logits[i, ids] += weight

    def _redirect(self, row: list[int], token: int, require: Sequence[str], policy=None):
        """The cover guard's :class:`~toolkit.model.cover.Redirect` when ``token`` after ``row`` would
        close the top sequence while one of ``require`` is unused, else None (the text is decoded
        only for a token that can close something). ``policy``, the repeat guard's, chooses what it
        opens, not whether it redirects, so a draft can be checked without it."""
        if not require or token not in self.cover_guard.closers:
            return None
        redirect = self.cover_guard.redirect(self._text(row), require, policy)
        return redirect if redirect is not None and token in redirect.closing else None

    def _accepted(self, text: str, matcher, strict: bool = False) -> list[int]:
        """The tokens of ``text``, accepted by ``matcher`` one by one as far as it allows; with
        ``strict`` a token it refuses is a ValueError instead of the end."""
        tokens = []
        for token in self.tokenizer(text, add_special_tokens=False)["input_ids"] if text else []:
            if not matcher.accept_token(token):
                if strict:
                    raise ValueError(f"the grammar refuses the prefix at {self.tokenizer.decode([token])!r}")
                break
            tokens.append(token)
        return tokens

    def _written_prefix(self, prefix: str, head: list[int], matchers) -> list[int]:
        """The tokens of ``prefix`` after the frame already in ``head``, accepted by ``matchers[0]``
        (and the tokens the grammar forces after them); ValueError when the grammar refuses it."""
        if matchers is None:
            raise ValueError("a prefix needs constrained decoding")
        before = self.tokenizer.decode(head, skip_special_tokens=True)
        if not prefix.startswith(before):
            raise ValueError("the prefix does not start with the document frame")
        tokens = self._accepted(prefix[len(before):], matchers[0], strict=True)
        extra = list(matchers[0].find_jump_forward_tokens())
        for token in extra:
            matchers[0].accept_token(token)
        return list(tokens) + extra

    def _apply_value_rule(self, logits, i: int, rule) -> None:
        """Narrow row ``i``'s logits as ``rule`` says, unless that leaves no token."""
        if rule is None:
            return
        mode, ids = rule
        if mode == "refuse":
            if not ids:
                return
            narrowed = logits[i].clone()
            narrowed[ids] = float("-inf")
        else:
            narrowed = logits[i].new_full(logits[i].shape, float("-inf"))
            narrowed[ids] = logits[i][ids]
        if narrowed.isfinite().any():
            logits[i] = narrowed

    def _try_close(self, row, matcher, actions, hard: bool, tree_id: str = "MainTree", child_rules=None):
        """``(done, finished, closed, suffix)`` for a sample at the end of its budget."""
        text = self.tokenizer.decode(row, skip_special_tokens=True)
        if matcher is None:
            return (True, False, False, "") if hard else (False, False, False, "")
        if not between_elements(text):
            return False, False, False, ""
        suffix = closing_suffix(text, actions, tree_id, child_rules)
        probe = matcher.fork()
        if probe.accept_string(suffix) and probe.is_completed():
            return True, True, True, suffix
        return (True, False, True, suffix) if hard else (False, False, False, "")


@dataclass
class _Draft:
    """Tokens fed after a step's own ones: draft tokens, each followed by the tokens it forces."""

    tokens: list[int] = field(default_factory=list)
    forced: list[int] = field(default_factory=list)   # 1 where ``tokens`` holds a forced token
    checks: list[tuple] = field(default_factory=list)  # (index in tokens, bitmask before it, pointer rule, copy ids)
    weight: float = 0.0   # the copy bias's bonus for those ids

