"""Evaluation on the test split after each epoch: free (unconstrained) greedy answers, scored.

* ``xml_syntax``: the share of answers holding a ``<root>`` document that parses;
* ``valid``: the share the validator accepts, over the records whose ``palette`` is a shipped
  palette (bound to the record's ``world``), with the record's action list as the offered actions;
  records of inferred palettes count for ``xml_syntax`` only;
* ROUGE/BLEU, node-type F1 and tree edit distance from :func:`toolkit.synth.textmetrics.evaluate`
  when that module and its packages are installed (``text_metrics`` says why not otherwise).

Decoding is unconstrained on purpose: constrained answers are valid by construction, so only
free answers show what training taught.
"""

from __future__ import annotations

import time

from ..errors import BtgenError
from .data import prompt_text


class _Loaded:  # the attributes :class:`toolkit.model.decode.Decoder` reads
    def __init__(self, model, tokenizer):
        self.model, self.tokenizer = model, tokenizer


def _palette_for(record: dict):
    from ..palette import find_palette

    name, world = record.get("palette"), record.get("world")
    if not name or name == "inferred":
        return None
    try:
        palette = find_palette(name)
        if world:
            from ..sim.world import load_world

            palette = palette.bind(load_world(world).bindings())
        return palette
    except BtgenError:
        return None


def evaluate_records(model, tokenizer, records: list[dict], max_new_tokens: int = 384, decoder=None,
                     instruction: str | None = None) -> dict:
    from ..generators.prompt import parse_alpaca_input
    from ..model.decode import Decoder
    from ..tree.extract import extract_candidate
    from ..tree.parse import parse_document
    from ..verify.validator import ValidationOptions, validate_text

    started = time.perf_counter()
    was_training = model.training
    model.eval()
    decoder = decoder or Decoder(_Loaded(model, tokenizer))
    predictions, syntax, checked, valid, tokens = [], 0, 0, 0, 0
    for record in records:
        stats = decoder.sample(decoder.encode_chat(prompt_text(record, instruction)), grammar=None,
                               max_new_tokens=max_new_tokens)
        text = stats.samples[0].text
        tokens += stats.samples[0].tokens
        xml = extract_candidate(text).xml
        predictions.append(xml or text)
        if xml is not None:
            try:
                parse_document(xml)
                syntax += 1
            except BtgenError:
                pass
        palette = _palette_for(record)
        if palette is not None:
            checked += 1
            _, names = parse_alpaca_input(record.get("input", ""))
            report = validate_text(xml or text, palette,
                                   options=ValidationOptions(actions=frozenset(names) if names else None))
            valid += report.valid
    if was_training:
        model.train()
    n = len(records)
    result = {"count": n, "xml_syntax": 100.0 * syntax / n if n else 0.0,
              "valid": 100.0 * valid / checked if checked else None, "valid_checked": checked,
              "tokens": tokens, "seconds": round(time.perf_counter() - started, 2)}
    try:
        from ..synth.textmetrics import evaluate as text_metrics

        result["text_metrics"] = text_metrics(predictions, [r["output"] for r in records])
    except ImportError as exc:
        result["text_metrics"] = f"not computed: {exc}"
    except BtgenError as exc:
        result["text_metrics"] = f"not computed: {exc}"
    return result
