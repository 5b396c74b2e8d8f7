"""Alpaca JSONL records -> token ids and labels, with the loss on the completion only.

A record's prompt is laid out exactly as :func:`toolkit.generators.prompt.render_prompt` lays out a
request (``### Instruction:``, any ``### Example input/output:`` pairs, ``### Input:``, ``### Response:``;
both call :func:`~toolkit.generators.prompt.layout_prompt`), so the model is trained on the text it
sees at inference, zero-shot, one-shot or repair (``btgen mix`` writes the latter two); prompt and answer go through the model's chat template as one
user and one assistant message. Labels are ``-100`` on every prompt token: only the answer (and
the template's end-of-turn token after it) is learnt.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..errors import BtgenError, error

IGNORE = -100
FIELDS = ("instruction", "input", "output")


def read_jsonl(path: str | Path, limit: int | None = None) -> list[dict]:
    """Records of an Alpaca JSONL file; D-style mistakes become L004 with the line number."""
    path = Path(path)
    if not path.is_file():
        raise BtgenError(error("L004", f"dataset file {path} not found", file=str(path)))
    records = []
    with path.open(encoding="utf-8") as handle:
        for number, line in enumerate(handle, 1):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as exc:
                raise BtgenError(error("L004", f"not JSON: {exc.msg}", file=str(path), line=number)) from None
            if not isinstance(record, dict) or any(not isinstance(record.get(k, ""), str) for k in FIELDS) \
                    or not record.get("output"):
                raise BtgenError(error("L004", "a record needs string fields instruction, input and a non-empty "
                                               "output", file=str(path), line=number))
            examples = record.get("examples", [])
            if not isinstance(examples, list) or any(
                    not isinstance(e, dict) or not all(isinstance(e.get(k), str) for k in ("input", "output"))
                    for e in examples):
                raise BtgenError(error("L004", "examples must be a list of {input, output} strings",
                                       file=str(path), line=number))
            records.append(record)
            if limit is not None and len(records) >= limit:
                break
    if not records:
        raise BtgenError(error("L004", f"{path} holds no records", file=str(path)))
    return records


def prompt_text(record: dict, instruction: str | None = None) -> str:
    """The user message for a record: the inference prompt's layout.

    ``instruction`` replaces the record's own (``btgen train --instruction compact`` trains every
    generate record with :data:`~toolkit.generators.prompt.COMPACT_INSTRUCTION`); a repair record
    (``"kind": "repair"``) keeps the repair instruction, as the generator prompts repairs with it. A
    record's optional ``examples`` (``[{"input", "output"}]``) are its worked examples, laid out as
    ``--shots`` lays them out.
    """
    from ..generators.prompt import layout_prompt

    text = record.get("instruction", "")
    if instruction is not None and record.get("kind", "generate") != "repair":
        text = instruction
    return layout_prompt(text, record.get("input", ""), record.get("examples") or ())


@dataclass
class Example:
    input_ids: list[int]
    labels: list[int]

    def __len__(self) -> int:
        return len(self.input_ids)


def encode(record: dict, tokenizer, instruction: str | None = None) -> Example:
    """Token ids of prompt + answer and the labels (prompt masked)."""
    user = {"role": "user", "content": prompt_text(record, instruction)}
    answer = record["output"].strip()
    if getattr(tokenizer, "chat_template", None):
        prompt_ids = tokenizer.apply_chat_template([user], add_generation_prompt=True, tokenize=True,
                                                   return_dict=True)["input_ids"]
        full_ids = tokenizer.apply_chat_template([user, {"role": "assistant", "content": answer}], tokenize=True,
                                                 return_dict=True)["input_ids"]
        prompt_ids, full_ids = list(prompt_ids), list(full_ids)
        if full_ids[:len(prompt_ids)] != prompt_ids:  # a template that rewrites the prompt: align by length
            prompt_ids = full_ids[:len(prompt_ids)]
    else:
        prompt_ids = tokenizer(user["content"])["input_ids"]
        full_ids = prompt_ids + tokenizer(answer)["input_ids"] + [tokenizer.eos_token_id]
    # the template's trailing newline after the end-of-turn token is not worth learning
    while len(full_ids) > len(prompt_ids) + 1 and tokenizer.decode(full_ids[-1:]).strip() == "":
        full_ids = full_ids[:-1]
    labels = [IGNORE] * len(prompt_ids) + full_ids[len(prompt_ids):]
    return Example(full_ids, labels)


def fit_length(lengths: list[int], cap: int = 2048, multiple: int = 8) -> int:
    """The max sequence length for a dataset: its longest example (rounded up), at most ``cap``."""
    longest = max(lengths) if lengths else multiple
    return min(cap, -(-longest // multiple) * multiple)


def prepare(records: list[dict], tokenizer, max_length: int | None = None, cap: int = 2048,
            instruction: str | None = None):
    """``(examples, max_length, dropped)``: examples longer than ``max_length`` are left out."""
    examples = [encode(r, tokenizer, instruction) for r in records]
    length = max_length or fit_length([len(e) for e in examples if len(e) <= cap] or [cap], cap=cap)
    kept = [e for e in examples if len(e) <= length]
    return kept, length, len(examples) - len(kept)


def collate(batch: list[Example], pad_id: int, multiple: int = 1):
    """Right-padded tensors: input_ids, attention_mask, labels, ``multiple`` dividing the width.

    On a CPU every new tensor shape makes oneDNN build new kernels (seconds, single-threaded), so
    the training loop pads to a multiple of 64: a few widths recur instead of one per batch.
    """
    import torch

    width = max(len(e) for e in batch)
    width = -(-width // multiple) * multiple
    ids = torch.full((len(batch), width), pad_id, dtype=torch.long)
    mask = torch.zeros((len(batch), width), dtype=torch.long)
    labels = torch.full((len(batch), width), IGNORE, dtype=torch.long)
    for i, example in enumerate(batch):
        n = len(example)
        ids[i, :n] = torch.tensor(example.input_ids)
        mask[i, :n] = 1
        labels[i, :n] = torch.tensor(example.labels)
    return ids, mask, labels
