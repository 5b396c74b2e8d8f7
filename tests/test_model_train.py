"""``btgen train``: data encoding, and a two-step LoRA smoke run on a tiny dataset made here, then a resume.

The run trains the embedded model for real (two optimizer steps of batch 1 x 2 on short
examples), evaluates on a one-record test split, writes the fp16 adapter and its card, and a
second command with one more step resumes from the checkpoint instead of starting over.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from safetensors import safe_open

from toolkit.cli import main
from toolkit.errors import BtgenError
from toolkit.model.cache import ensure_embedded
from toolkit.model.load import load_model, load_tokenizer
from toolkit.generators.prompt import COMPACT_INSTRUCTION
from toolkit.train.data import IGNORE, collate, encode, fit_length, prepare, prompt_text, read_jsonl
from toolkit.train.loop import MAX_ADAPTER_BYTES, label_loss, latest_checkpoint

INSTRUCTION = "Write the behavior tree as BehaviorTree.CPP v4 XML."
PLACES = ["dock", "packing", "shelf_a", "charger"]


def tree(*places: str) -> str:
    moves = "".join(f'\n      <MoveTo location="{p}"/>' for p in places)
    return f'<root BTCPP_format="4">\n  <BehaviorTree ID="MainTree">\n    <Sequence>{moves}\n    </Sequence>\n' \
           f'  </BehaviorTree>\n</root>'


def record(*places: str) -> dict:
    text = "Drive to " + ", then ".join(places) + ".\n\nActions: [MoveTo (parameters: location)]"
    return {"instruction": INSTRUCTION, "input": text, "output": tree(*places), "palette": "mobile_base",
            "world": "warehouse"}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiny")
    train = [record(a, b) for a in PLACES for b in PLACES if a != b][:6]
    (folder / "train.jsonl").write_text("".join(json.dumps(r) + "\n" for r in train))
    (folder / "test.jsonl").write_text(json.dumps(record("charger", "dock")) + "\n")
    return folder


@pytest.fixture(scope="module")
def tokenizer():
    return load_tokenizer(str(ensure_embedded()), True)


def test_loss_is_on_the_answer_only(tokenizer):
    example = encode(record("dock", "packing"), tokenizer)
    answer = [t for t, label in zip(example.input_ids, example.labels) if label != IGNORE]
    text = tokenizer.decode(answer)
    assert text.startswith('<root BTCPP_format="4">') and text.rstrip().endswith("</root><|im_end|>")
    prompt = tokenizer.decode([t for t, label in zip(example.input_ids, example.labels) if label == IGNORE])
    assert "### Input:\nDrive to dock, then packing." in prompt and "<root" not in prompt
    assert prompt_text(record("dock")).endswith("### Response:\n")


def test_compact_instruction_replaces_the_records_own(tokenizer):
    text = prompt_text(record("dock"), COMPACT_INSTRUCTION)
    assert text.startswith("### Instruction:\n" + COMPACT_INSTRUCTION + "\n\n### Input:\nDrive to dock.")
    assert INSTRUCTION not in text
    assert len(encode(record("dock"), tokenizer, COMPACT_INSTRUCTION)) < len(encode(record("dock"), tokenizer)) + 10


def test_widths_are_padded_to_the_multiple(tokenizer):
    batch = [encode(record("dock"), tokenizer), encode(record("dock", "packing", "charger"), tokenizer)]
    ids, mask, labels = collate(batch, 0, multiple=64)
    assert ids.shape[1] % 64 == 0 and ids.shape[1] - max(len(e) for e in batch) < 64
    assert int(mask.sum()) == sum(len(e) for e in batch) and int((labels != IGNORE).sum()) == \
        sum(1 for e in batch for t in e.labels if t != IGNORE)


def test_label_loss_equals_the_loss_over_all_logits(tokenizer):
    """The head applied only where labels are learnt gives the loss of the full projection."""
    import torch
    from peft import LoraConfig, get_peft_model
    from transformers import AutoModelForCausalLM

    model = AutoModelForCausalLM.from_pretrained(str(ensure_embedded()), dtype=torch.float32)
    model = get_peft_model(model, LoraConfig(r=4, lora_alpha=8, target_modules=["q_proj"], task_type="CAUSAL_LM"))
    batch = [encode(record("dock"), tokenizer), encode(record("charger", "packing"), tokenizer)]
    ids, mask, labels = collate(batch, tokenizer.pad_token_id, multiple=64)
    with torch.no_grad():
        ours, learnt = label_loss(model, ids, mask, labels)
        logits = model(input_ids=ids, attention_mask=mask).logits[:, :-1]
        full = torch.nn.functional.cross_entropy(logits.reshape(-1, logits.size(-1)), labels[:, 1:].reshape(-1),
                                                 ignore_index=IGNORE, reduction="sum")
    assert learnt == int((labels[:, 1:] != IGNORE).sum())
    assert torch.allclose(ours, full, rtol=1e-4), (float(ours), float(full))


def test_max_length_is_fitted_and_long_examples_are_left_out(tokenizer):
    records = [record("dock"), record(*PLACES, *PLACES)]
    kept, length, dropped = prepare(records, tokenizer)
    assert dropped == 0 and length == fit_length([len(e) for e in kept]) and length % 8 == 0
    kept, length, dropped = prepare(records, tokenizer, max_length=len(kept[0]) + 1)
    assert dropped == 1 and len(kept) == 1


def test_bad_dataset_lines_are_diagnostics(tmp_path):
    path = tmp_path / "bad.jsonl"
    path.write_text(json.dumps(record("dock")) + "\n{not json\n")
    with pytest.raises(BtgenError) as caught:
        read_jsonl(path)
    assert caught.value.diagnostics[0].code == "L004" and caught.value.diagnostics[0].line == 2
    path.write_text(json.dumps({"instruction": "x", "input": "y"}) + "\n")
    with pytest.raises(BtgenError):
        read_jsonl(path)


def test_two_step_smoke_run_then_resume(dataset, tmp_path, capsys):
    out = tmp_path / "run"
    args = ["train", str(dataset / "train.jsonl"), "--out", str(out), "--batch-size", "1", "--effective-batch", "2",
            "--eval-samples", "1", "--eval-max-new-tokens", "12", "--epochs", "1"]
    assert main(args + ["--max-steps", "2"]) == 0
    err = capsys.readouterr().err
    assert "step 2/2" in err and "ETA" in err and "4.88M trainable parameters" in err
    log = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]
    assert [entry["step"] for entry in log if "step" in entry] == [1, 2]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["step"] == 2 and summary["seconds_per_step"] > 0 and summary["evaluations"]
    assert summary["config"]["r"] == 16 and summary["config"]["alpha"] == 32 and summary["config"]["lr"] == 1e-4
    adapter = out / "adapter"
    weights = adapter / "adapter_model.safetensors"
    assert weights.stat().st_size < MAX_ADAPTER_BYTES
    with safe_open(str(weights), "pt") as handle:
        assert {str(handle.get_tensor(k).dtype) for k in handle.keys()} == {"torch.float16"}
    card = (adapter / "README.md").read_text()
    assert "r=16, alpha=32" in card and "s per step" in card
    assert json.loads((adapter / "btgen.json").read_text())["instruction"] == COMPACT_INSTRUCTION
    # the config names the model, not this machine's cache path
    assert json.loads((adapter / "adapter_config.json").read_text())["base_model_name_or_path"] == \
        "HuggingFaceTB/SmolLM2-135M-Instruct"
    assert latest_checkpoint(out).name == "step-2"
    # a checkpoint is itself a loadable adapter, with the instruction it was trained on
    early = load_model(adapter=str(latest_checkpoint(out)))
    assert early.adapter == str(latest_checkpoint(out)) and early.instruction == COMPACT_INSTRUCTION

    assert main(args + ["--max-steps", "3"]) == 0  # the same command, one step more: resumes
    err = capsys.readouterr().err
    assert "resuming" in err and "step 3/3" in err and "step 1/3" not in err
    assert latest_checkpoint(out).name == "step-3"
    with pytest.raises(BtgenError) as caught:
        from toolkit.train.loop import TrainConfig, train

        train(TrainConfig(data=str(dataset / "train.jsonl"), out=str(out), resume=False))
    assert caught.value.diagnostics[0].code == "L005"

    import torch

    # a second stage starts from the adapter's weights: with lr 0 it ends with them unchanged
    stage = tmp_path / "stage2"
    assert main(["train", str(dataset / "train.jsonl"), "--out", str(stage), "--batch-size", "1",
                 "--effective-batch", "2", "--eval-samples", "0", "--max-steps", "1", "--lr", "0",
                 "--init-adapter", str(adapter)]) == 0
    assert f"starting from the weights of {adapter}" in capsys.readouterr().err
    assert f"| started from | the adapter `{adapter}`" in (stage / "adapter" / "README.md").read_text()
    with safe_open(str(weights), "pt") as first, \
            safe_open(str(stage / "adapter" / "adapter_model.safetensors"), "pt") as second:
        assert sorted(first.keys()) == sorted(second.keys())
        assert all(torch.equal(first.get_tensor(k), second.get_tensor(k)) for k in first.keys())
    with pytest.raises(BtgenError) as caught:
        train(TrainConfig(data=str(dataset / "train.jsonl"), out=str(tmp_path / "stage3"), r=8,
                          init_adapter=str(adapter), max_steps=1, eval_samples=0))
    assert caught.value.diagnostics[0].code == "L005" and "r=16" in caught.value.diagnostics[0].message

    loaded = load_model(adapter=str(adapter))  # the trained adapter loads and merges
    assert loaded.adapter == str(adapter) and "adapter" in loaded.describe()
    assert loaded.instruction == COMPACT_INSTRUCTION  # so btgenbot2 prompts it with what it learnt


def test_qlora_without_bitsandbytes_is_a_diagnostic(dataset, tmp_path):
    import importlib.util

    from toolkit.train.loop import TrainConfig, train

    if importlib.util.find_spec("bitsandbytes") is not None:
        pytest.skip("bitsandbytes is importable here")
    with pytest.raises(BtgenError) as caught:
        train(TrainConfig(data=str(dataset / "train.jsonl"), out=str(tmp_path / "q"), qlora=True, max_steps=1))
    assert caught.value.diagnostics[0].code == "L005" and "bitsandbytes" in caught.value.diagnostics[0].hint


def test_qlora_smoke_run_on_cpu(dataset, tmp_path):
    """QLoRA's code path (4-bit NF4 base through bitsandbytes, prepare_model_for_kbit_training,
    bf16 compute) is the GPU's; bitsandbytes quantizes on CPU too, so CI runs it for two real
    steps (in fp32 compute where the CPU lacks bf16 instructions), and the fp16 adapter it writes
    loads onto the full-precision base for inference.

    bitsandbytes lives outside the virtualenv (the Makefile puts it in ``.venv/qlora``), so the
    run is a subprocess with that folder on PYTHONPATH; offline, so its import-time look for a hub
    kernel fails at once."""
    import os
    import subprocess
    import sys

    import torch

    site = Path(os.environ.get("BTGEN_QLORA_SITE", Path(sys.prefix) / "qlora"))
    if not (site / "bitsandbytes").is_dir():
        pytest.skip(f"bitsandbytes is not in {site} (make test installs it there)")
    out = tmp_path / "qlora"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")]),
           "HF_HUB_OFFLINE": "1", "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "2")}
    run = subprocess.run([sys.executable, "-c", "import sys; from toolkit.cli import main; sys.exit(main())",
                          "train", str(dataset / "train.jsonl"),
                          "--out", str(out), "--qlora", "--batch-size", "1", "--effective-batch", "2",
                          "--eval-samples", "1", "--eval-max-new-tokens", "8", "--max-steps", "2"],
                         env=env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr[-3000:]
    from toolkit.train.loop import qlora_compute

    method = f"QLoRA (4-bit NF4, {qlora_compute('cpu')} compute) on cpu"
    assert method in run.stderr and "step 2/2" in run.stderr
    log = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]
    losses = [entry["loss"] for entry in log if "loss" in entry]
    assert len(losses) == 2 and all(0 < loss < 20 for loss in losses)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"].startswith("QLoRA") and summary["test_data"].endswith("test.jsonl")
    card = (out / "adapter" / "README.md").read_text()
    assert f"| method | {method} |" in card and "test.jsonl" in card
    weights = out / "adapter" / "adapter_model.safetensors"
    with safe_open(str(weights), "pt") as handle:
        tensors = {k: handle.get_tensor(k) for k in handle.keys()}
    assert {str(t.dtype) for t in tensors.values()} == {"torch.float16"}
    # LoRA's B matrices start at zero: two steps moved them
    assert any(float(t.abs().max()) > 0 for k, t in tensors.items() if "lora_B" in k)
    loaded = load_model(adapter=str(out / "adapter"))  # in this process: no bitsandbytes
    assert loaded.adapter == str(out / "adapter")
    assert all(p.dtype == torch.float32 for p in loaded.model.parameters())


def test_model_prompt_swaps_in_the_adapters_instruction():
    from toolkit.generators import request_for_task
    from toolkit.generators.btgenbot2 import model_prompt
    from toolkit.generators.prompt import INSTRUCTION as STANDARD
    from toolkit.sim.task import load_task

    request = request_for_task(load_task("nav-easy-01"))
    assert model_prompt(request, None) == request.prompt
    swapped = model_prompt(request, COMPACT_INSTRUCTION)
    assert swapped == request.prompt.replace(STANDARD, COMPACT_INSTRUCTION, 1) and STANDARD not in swapped
    repair = type(request)(kind="repair", description="x", actions=request.actions, tree="<root/>", failure={})
    assert model_prompt(repair, COMPACT_INSTRUCTION) == repair.rendered_prompt()


def test_sigterm_stops_training_like_ctrl_c():
    """Regression: a run started with `nohup btgen train ... &` ignores SIGINT, and `kill` (SIGTERM)
    ended it without a checkpoint. While training, SIGTERM raises KeyboardInterrupt (which saves one)."""
    import os
    import signal

    from toolkit.train.loop import _checkpoint_on_sigterm

    before = signal.getsignal(signal.SIGTERM)
    restore = _checkpoint_on_sigterm()
    try:
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGTERM)
    finally:
        restore()
    assert signal.getsignal(signal.SIGTERM) is before


def test_qlora_computes_in_fp32_on_a_cpu_without_bf16_instructions():
    """Regression: QLoRA's bf16 compute on an AVX2-only EPYC made the two-step smoke run take over
    five minutes of the suite; where the CPU lacks bf16 its 4-bit layers compute in fp32."""
    from toolkit.train.loop import qlora_compute

    avx2 = "processor\t: 0\nflags\t\t: fpu avx2 fma\n"
    amx = "processor\t: 0\nflags\t\t: fpu avx2 avx512f avx512_bf16 amx_bf16 amx_tile\n"
    assert qlora_compute("cpu", avx2) == "fp32"
    assert qlora_compute("cpu", amx) == "bf16"
    assert qlora_compute("cpu", "no flags here") == "bf16"  # unknown: the recipe's default
    assert qlora_compute("cuda", avx2) == "bf16"


def test_bf16_on_a_cpu_without_bf16_instructions_is_warned_about():
    """Regression: on an AVX2-only CPU (AMD EPYC) --precision bf16 ran torch's reference matrix
    product, and a first step had not finished after 11 minutes of CPU time (fp32: 14 s)."""
    from toolkit.train.loop import bf16_warning, cpu_has_bf16

    avx2 = "processor\t: 0\nflags\t\t: fpu sse sse2 avx avx2 fma\n"
    amx = "processor\t: 0\nflags\t\t: fpu avx2 avx512f avx512_bf16 amx_bf16 amx_tile\n"
    assert cpu_has_bf16(avx2) is False and cpu_has_bf16(amx) is True and cpu_has_bf16("no flags here") is None
    message = bf16_warning("cpu", "bf16", avx2)
    assert message.startswith("warning L006") and "--precision fp32" in message
    assert bf16_warning("cpu", "bf16", amx) is None
    assert bf16_warning("cpu", "fp32", avx2) is None and bf16_warning("cuda", "bf16", avx2) is None
