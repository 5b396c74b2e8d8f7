"""The optional paraphrase pass: a registered generator rewrites a template description.

``btgen synth --paraphrase SPEC`` sends :data:`PROMPT` (with the description)
to the generator as the request's ``prompt`` (a ``command:`` program gets it
in the JSON on stdin, an ``openai:`` model as its prompt) and takes the first
candidate's raw text. The pipeline keeps a paraphrase only when the mention
check still passes on it, so a paraphrase can change the words but never drop
a behaviour; otherwise the template text stays. Paraphrased records say
``"paraphrased": true``. A generator is not deterministic in general, so a
build with ``--paraphrase`` is reproducible only as far as the generator is.
"""

from __future__ import annotations

from ..generators.base import GenerationRequest

PROMPT = (
    "Rewrite the robot task below in your own words, as an operator would say it. Keep every place, object, "
    "number, condition, fallback, retry and repetition; add nothing. Answer with the rewritten task only.\n\n"
    "Task: {description}\n\nRewritten task:"
)


def paraphrase(generator, description: str, seed: int) -> str | None:
    """The generator's rewrite of ``description``, or None when it gave none."""
    request = GenerationRequest(kind="generate", task_id="synth-paraphrase", description=description,
                                prompt=PROMPT.format(description=description), seed=seed, temperature=0.7)
    result = generator.generate(request)
    if result.error or not result.candidates:
        return None
    text = " ".join((result.candidates[0].text or "").split())
    if not text or "<root" in text or len(text) > 4 * len(description) + 200:
        return None
    return text.strip('"')
