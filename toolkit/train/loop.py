"""The LoRA training loop, resumable.

One command for both kinds of machine: on CPU the base model is trained in fp32 (or under bf16
autocast with ``precision="bf16"``); with CUDA and bitsandbytes present the base model is loaded
in 4-bit NF4 (QLoRA) with bf16 compute, unless ``qlora=False``; ``qlora=True`` runs QLoRA on a
CPU as well (the GPU's code path, so the tests can run it; bf16 LoRA stays the CPU's recipe), with
fp32 compute where the CPU lacks bf16 instructions (:func:`qlora_compute`).
Gradient accumulation turns micro-batches of ``batch_size`` into the effective batch
(``effective_batch``, 16 by default).
Examples are padded per micro-batch, so short trees cost short steps.

What makes a CPU step affordable (measured on 2 cores, SmolLM2-135M, 4 x 576 tokens): bf16
autocast (AMX) instead of fp32, 28 s -> 21 s; LoRA dropout 0 (its Bernoulli masks were 28% of
the step), and the vocabulary projection computed only where a label is learnt (the answer is a
sixth of the sequence), 21 s -> 14 s; and the compact instruction
(:data:`~toolkit.generators.prompt.COMPACT_INSTRUCTION`, ``instruction="compact"``, the default),
which drops ~290 of the ~600 tokens of every example. The instruction used is written to
``adapter/btgen.json`` so that the generator prompts the model with the text it learnt.

Checkpoints (``OUT/checkpoints/step-N/``: the adapter in fp32 with its config, so that the folder
loads as an adapter (``-O adapter=OUT/checkpoints/step-N``) while training goes on; optimizer,
scheduler and the step) are written every ``save_steps`` optimizer steps and at every epoch end; the two newest are kept.
Running the same command again resumes from the newest one: the data order of every epoch is
fixed by the seed, so a resumed run takes the same steps as one that never stopped. The final
adapter goes to ``OUT/adapter/`` (fp16 safetensors and a model card), the step log to
``OUT/log.jsonl``, the summary to ``OUT/summary.json``.
"""

from __future__ import annotations

import json
import math
import platform
import random
import shutil
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import BtgenError, error

TARGETS = ("q_proj", "k_proj", "v_proj", "o_proj", "gate_proj", "up_proj", "down_proj")
MAX_ADAPTER_BYTES = 25 * 1024 * 1024
#: a checkpoint's adapter weights (fp32), named as PEFT loads them
CHECKPOINT_WEIGHTS = "adapter_model.safetensors"
#: how an adapter of the embedded model names its base (the hub id of the same weights; never fetched)
EMBEDDED_NAME = "HuggingFaceTB/SmolLM2-135M-Instruct"
#: micro-batch widths on a CPU are rounded up to this, so oneDNN's kernels for a width are reused
PAD_MULTIPLE = 64


@dataclass
class TrainConfig:
    data: str
    out: str = "runs/btgenbot2-lora"
    test: str | None = None
    base_model: str | None = None
    epochs: float = 5.0
    lr: float = 1e-4
    warmup: float = 0.1
    r: int = 16
    alpha: int = 32
    dropout: float = 0.0        # LoRA dropout; masks are a large share of a CPU step
    targets: tuple = TARGETS
    batch_size: int = 4
    effective_batch: int = 16
    max_length: int | None = None
    max_length_cap: int = 2048
    max_steps: int | None = None
    limit: int | None = None
    save_steps: int = 50
    eval_samples: int = 16
    eval_max_new_tokens: int = 384
    precision: str = "fp32"     # fp32 | bf16 (autocast); CUDA QLoRA computes in bf16
    qlora: bool | None = None   # None: when CUDA and bitsandbytes are present; True: also on a CPU
    seed: int = 0
    resume: bool = True
    threads: int | None = None
    instruction: str = "compact"  # compact | dataset (each record's own instruction)
    #: start a new run from this adapter's weights (a curriculum stage, e.g. on `btgen mix` data)
    init_adapter: str | None = None


@dataclass
class TrainResult:
    out: Path
    adapter: Path
    step: int
    total_steps: int
    seconds_per_step: float
    summary: dict = field(default_factory=dict)


#: CPU flags under which torch's bf16 matrix products run on fast kernels (oneDNN); without one of
#: them a bf16 autocast step falls back to a reference loop, tens of times slower than fp32
BF16_CPU_FLAGS = ("avx512_bf16", "amx_bf16")


def cpu_has_bf16(cpuinfo: str | None = None) -> bool | None:
    """Whether this CPU has bf16 instructions (:data:`BF16_CPU_FLAGS`); None where that cannot be
    told (no ``/proc/cpuinfo``). ``cpuinfo``: the file's text, for tests."""
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace")
        except OSError:
            return None
    flags = set()
    for line in cpuinfo.splitlines():
        if line.startswith("flags"):
            flags.update(line.split(":", 1)[-1].split())
    if not flags:
        return None
    return any(flag in flags for flag in BF16_CPU_FLAGS)


def qlora_compute(device: str, cpuinfo: str | None = None) -> str:
    """The compute precision of QLoRA's 4-bit layers: bf16 (the GPU's recipe), except on a CPU known
    to lack bf16 instructions, where bf16 products run a reference loop (a two-step smoke run took
    over five minutes on an AVX2-only EPYC) and fp32 keeps the same 4-bit code path at full speed."""
    return "fp32" if device == "cpu" and cpu_has_bf16(cpuinfo) is False else "bf16"


def bf16_warning(device: str, precision: str, cpuinfo: str | None = None) -> str | None:
    """The L006 warning when bf16 autocast is asked for on a CPU without bf16 instructions, else None."""
    if device != "cpu" or precision != "bf16" or cpu_has_bf16(cpuinfo) is not False:
        return None
    return ("warning L006: --precision bf16 on a CPU without bf16 instructions (no avx512_bf16 or amx_bf16): "
            "torch's bf16 matrix products fall back to a reference loop, tens of times slower than fp32; "
            "hint: use --precision fp32 on this machine")


def _say(progress, message: str) -> None:
    if progress is not None:
        progress(message)


def _fmt(seconds: float) -> str:
    seconds = max(0, int(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}h{m:02d}m" if h else f"{m}m{s:02d}s"


def latest_checkpoint(out: Path) -> Path | None:
    folder = out / "checkpoints"
    found = sorted((p for p in folder.glob("step-*") if (p / "state.json").is_file()),
                   key=lambda p: int(p.name.split("-")[1])) if folder.is_dir() else []
    return found[-1] if found else None


def _hardware(device: str) -> str:
    if device == "cuda":
        import torch

        return torch.cuda.get_device_name(0)
    import os

    return f"CPU ({platform.processor() or platform.machine()}, {os.cpu_count()} cores)"


def _load_base(config: TrainConfig, device: str, qlora: bool, compute: str = "bf16"):
    import torch
    from transformers import AutoModelForCausalLM

    from ..model.load import load_tokenizer, resolve_base

    base, local = resolve_base(config.base_model)
    tokenizer = load_tokenizer(base, local)
    kwargs = {"local_files_only": local}
    if qlora:
        from transformers import BitsAndBytesConfig

        kwargs["quantization_config"] = BitsAndBytesConfig(load_in_4bit=True, bnb_4bit_quant_type="nf4",
                                                           bnb_4bit_compute_dtype=torch.bfloat16 if compute == "bf16"
                                                           else torch.float32,
                                                           bnb_4bit_use_double_quant=True)
        # bitsandbytes quantizes on CPU too (0.46 and later), which is how CI tests this path
        kwargs["device_map"] = {"": 0 if device == "cuda" else "cpu"}
    else:
        kwargs["dtype"] = torch.float32
    from contextlib import nullcontext

    from ..model.load import no_weight_bars

    with no_weight_bars() if local else nullcontext():
        model = AutoModelForCausalLM.from_pretrained(base, **kwargs)
    if qlora:
        from peft import prepare_model_for_kbit_training

        model = prepare_model_for_kbit_training(model)
    elif device == "cuda":
        model = model.to("cuda")
    from ..model.load import EMBEDDED_ALIASES

    # the card and the adapter's config name the model, not this machine's cache path
    return model, tokenizer, EMBEDDED_NAME if config.base_model in EMBEDDED_ALIASES else base


def _checkpoint_on_sigterm():
    """Make SIGTERM stop training like Ctrl-C (a checkpoint, then exit): a run started in the
    background (``nohup btgen train ... &``) ignores SIGINT, and ``kill`` sends SIGTERM. Returns the
    function that puts the previous handler back (a no-op outside the main thread)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return lambda: None

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    return lambda: signal.signal(signal.SIGTERM, previous)


def init_adapter_weights(model, config: TrainConfig) -> Path:
    """Load ``config.init_adapter``'s LoRA weights into ``model``; the adapter must have the run's
    rank and target modules (L005 otherwise), and a folder or its ``adapter_model.safetensors``."""
    folder = Path(config.init_adapter).expanduser()
    weights = folder / CHECKPOINT_WEIGHTS if folder.is_dir() else folder
    if not weights.is_file():
        raise BtgenError(error("L005", f"--init-adapter {folder}: no {CHECKPOINT_WEIGHTS} there",
                               hint="give an adapter folder (a run's adapter/ or checkpoints/step-N)"))
    settings_file = weights.with_name("adapter_config.json")
    if settings_file.is_file():
        settings = json.loads(settings_file.read_text())
        wanted = {"r": config.r, "target_modules": sorted(config.targets)}
        found = {"r": settings.get("r"), "target_modules": sorted(settings.get("target_modules") or [])}
        if found != wanted:
            raise BtgenError(error("L005", f"--init-adapter {folder} has r={found['r']} on "
                                           f"{','.join(found['target_modules'])}; this run has r={config.r} on "
                                           f"{','.join(wanted['target_modules'])}",
                                   hint="pass the adapter's --r and --targets"))
    from peft import set_peft_model_state_dict
    from safetensors.torch import load_file

    result = set_peft_model_state_dict(model, load_file(str(weights)))
    unmatched = [k for k in getattr(result, "unexpected_keys", []) or [] if "lora_" in k]
    if unmatched:
        raise BtgenError(error("L005", f"--init-adapter {folder}: {len(unmatched)} weights match no layer of "
                                       f"the base model (e.g. {unmatched[0]})", hint="train on the adapter's base model"))
    return folder


def _save_config(model, folder: Path, base: str, instruction: str | None) -> None:
    """The adapter's config, naming ``base`` (only in the file: peft looks the live name up on the hub),
    and ``btgen.json`` with the instruction it is trained on."""
    model.peft_config["default"].save_pretrained(str(folder))
    path = folder / "adapter_config.json"
    data = json.loads(path.read_text())
    data["base_model_name_or_path"] = base
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    (folder / "btgen.json").write_text(json.dumps({"instruction": instruction}, indent=2) + "\n")


def _save_adapter_fp16(model, folder: Path, base: str, instruction: str | None) -> int:
    """The adapter weights in fp16 safetensors with their config; returns the file size."""
    import torch
    from peft import get_peft_model_state_dict
    from safetensors.torch import save_file

    folder.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().to("cpu", torch.float16).contiguous() for k, v in get_peft_model_state_dict(model).items()}
    save_file(state, str(folder / "adapter_model.safetensors"), metadata={"format": "pt"})
    _save_config(model, folder, base, instruction)
    return (folder / "adapter_model.safetensors").stat().st_size


def instruction_text(config: TrainConfig) -> str | None:
    """The instruction every example is trained with; None keeps each record's own."""
    from ..generators.prompt import COMPACT_INSTRUCTION

    if config.instruction == "compact":
        return COMPACT_INSTRUCTION
    if config.instruction == "dataset":
        return None
    raise BtgenError(error("L005", f"instruction must be compact or dataset, not {config.instruction!r}"))


def label_loss(model, ids, mask, labels):
    """Summed cross-entropy over the learnt tokens, with the vocabulary projection only at their positions.

    A causal LM's head applied to every position is most of the memory and a large share of the
    compute when the prompt is masked; the hidden states are selected first, which gives the same
    loss as projecting everything.
    """
    import torch

    inner = model.get_base_model()
    body, head = getattr(inner, inner.base_model_prefix, None), inner.get_output_embeddings()
    targets = labels[:, 1:]
    keep = targets != -100
    if body is None or head is None:  # an architecture without the usual body/head split
        logits = model(input_ids=ids, attention_mask=mask).logits[:, :-1][keep].float()
    else:
        hidden = body(input_ids=ids, attention_mask=mask).last_hidden_state
        logits = head(hidden[:, :-1][keep]).float()
    return torch.nn.functional.cross_entropy(logits, targets[keep], reduction="sum"), int(keep.sum())


def train(config: TrainConfig, progress=lambda m: print(m, file=sys.stderr, flush=True)) -> TrainResult:
    """Train (or resume) a LoRA adapter as ``config`` says; returns where it went and how fast it was."""
    import torch
    from peft import LoraConfig, get_peft_model, set_peft_model_state_dict
    from safetensors.torch import load_file, save_file
    from transformers import get_linear_schedule_with_warmup

    from .data import collate, prepare, read_jsonl

    out = Path(config.out)
    if config.batch_size < 1 or config.effective_batch < config.batch_size:
        raise BtgenError(error("L005", "batch size must be at least 1 and at most the effective batch"))
    if config.precision not in ("fp32", "bf16"):
        raise BtgenError(error("L005", f"precision must be fp32 or bf16, not {config.precision!r}"))
    if config.threads:
        torch.set_num_threads(int(config.threads))
    checkpoint = latest_checkpoint(out) if config.resume else None
    if checkpoint is None and not config.resume and (out / "checkpoints").is_dir():
        raise BtgenError(error("L005", f"{out} already holds checkpoints",
                               hint="leave out --no-resume to continue that run, or choose another --out"))
    device = "cuda" if torch.cuda.is_available() else "cpu"
    # looked up, not imported: on a CPU importing bitsandbytes reaches for the hub (transformers
    # imports it when it loads the 4-bit model)
    import importlib.util

    have_bitsandbytes = importlib.util.find_spec("bitsandbytes") is not None
    qlora = device == "cuda" and have_bitsandbytes if config.qlora is None else config.qlora
    if qlora and not have_bitsandbytes:
        raise BtgenError(error("L005", "QLoRA 4-bit needs bitsandbytes",
                               hint="pip install bitsandbytes, or leave out --qlora"))
    random.seed(config.seed)
    torch.manual_seed(config.seed)

    records = read_jsonl(config.data, limit=config.limit)
    test_path = config.test
    if test_path is None:
        sibling = Path(config.data).with_name("test.jsonl")
        test_path = str(sibling) if sibling.is_file() and sibling.resolve() != Path(config.data).resolve() else None
    test_records = read_jsonl(test_path)[: config.eval_samples] if test_path and config.eval_samples > 0 else []

    started_load = time.perf_counter()
    compute = qlora_compute(device) if qlora else config.precision
    model, tokenizer, base = _load_base(config, device, qlora, compute)
    instruction = instruction_text(config)
    examples, max_length, dropped = prepare(records, tokenizer, config.max_length, config.max_length_cap,
                                            instruction)
    if not examples:
        raise BtgenError(error("L004", f"every example is longer than {max_length} tokens",
                               hint="raise --max-length"))
    lora = LoraConfig(r=config.r, lora_alpha=config.alpha, lora_dropout=config.dropout,
                      target_modules=list(config.targets), task_type="CAUSAL_LM", bias="none")
    model = get_peft_model(model, lora)
    trainable = sum(p.numel() for p in model.parameters() if p.requires_grad)
    accumulation = max(1, config.effective_batch // config.batch_size)
    per_epoch = max(1, math.ceil(len(examples) / (config.batch_size * accumulation)))
    total_steps = max(1, math.ceil(per_epoch * config.epochs))
    if config.max_steps is not None:
        total_steps = min(total_steps, int(config.max_steps))
    if checkpoint is None and config.init_adapter:
        _say(progress, f"starting from the weights of {init_adapter_weights(model, config)}")
    optimizer = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=config.lr,
                                  weight_decay=0.0)
    scheduler = get_linear_schedule_with_warmup(optimizer, int(round(config.warmup * total_steps)), total_steps)
    step, evaluations, train_seconds = 0, [], 0.0
    if checkpoint is not None:
        state = json.loads((checkpoint / "state.json").read_text())
        weights = checkpoint / CHECKPOINT_WEIGHTS
        if not weights.is_file():  # checkpoints written before they were loadable adapters
            weights = checkpoint / "adapter.safetensors"
        set_peft_model_state_dict(model, load_file(str(weights)))
        optimizer.load_state_dict(torch.load(checkpoint / "optimizer.pt", weights_only=True))
        scheduler.load_state_dict(torch.load(checkpoint / "scheduler.pt", weights_only=True))
        step, evaluations, train_seconds = state["step"], state.get("evaluations", []), state.get("train_seconds", 0.0)
        _say(progress, f"resuming {out} from {checkpoint.name} (step {step} of {total_steps})")
    method = (f"QLoRA (4-bit NF4, {compute} compute) on {device}" if qlora else
              f"LoRA ({'bf16 autocast' if config.precision == 'bf16' else 'fp32'}) on {device}")
    slow = bf16_warning(device, compute)
    if slow:
        _say(progress, slow)
    _say(progress, f"training {base} with {method}: {len(examples)} examples ({dropped} longer than "
                   f"{max_length} tokens left out), {trainable / 1e6:.2f}M trainable parameters, "
                   f"batch {config.batch_size} x {accumulation}, {per_epoch} steps per epoch, {total_steps} steps; "
                   f"loaded in {time.perf_counter() - started_load:.1f} s")
    out.mkdir(parents=True, exist_ok=True)
    log = (out / "log.jsonl").open("a", encoding="utf-8")
    pad_id = tokenizer.pad_token_id if tokenizer.pad_token_id is not None else tokenizer.eos_token_id
    use_autocast = compute == "bf16"

    def order(epoch: int) -> list[int]:
        indices = list(range(len(examples)))
        random.Random(config.seed * 1000 + epoch).shuffle(indices)
        return indices

    def save_checkpoint() -> None:
        folder = out / "checkpoints" / f"step-{step}"
        work = folder.with_name(folder.name + ".tmp")
        shutil.rmtree(work, ignore_errors=True)
        work.mkdir(parents=True)
        from peft import get_peft_model_state_dict

        save_file({k: v.detach().cpu().contiguous() for k, v in get_peft_model_state_dict(model).items()},
                  str(work / CHECKPOINT_WEIGHTS), metadata={"format": "pt"})
        _save_config(model, work, base, instruction)
        torch.save(optimizer.state_dict(), work / "optimizer.pt")
        torch.save(scheduler.state_dict(), work / "scheduler.pt")
        (work / "state.json").write_text(json.dumps({"step": step, "evaluations": evaluations,
                                                     "train_seconds": train_seconds}))
        shutil.rmtree(folder, ignore_errors=True)
        work.rename(folder)
        for old in sorted((p for p in folder.parent.glob("step-*") if not p.name.endswith(".tmp")),
                          key=lambda p: int(p.name.split("-")[1]))[:-2]:
            shutil.rmtree(old, ignore_errors=True)

    def run_eval(epoch: float) -> None:
        if not test_records:
            return
        from .evaluate import evaluate_records

        metrics = evaluate_records(model, tokenizer, test_records, config.eval_max_new_tokens,
                                   instruction=instruction)
        evaluations.append({"epoch": round(epoch, 3), "step": step, "metrics": metrics})
        log.write(json.dumps({"eval": evaluations[-1]}) + "\n")
        log.flush()
        valid = metrics["valid"]
        _say(progress, f"eval after epoch {epoch:g}: XML syntax {metrics['xml_syntax']:.1f}%, valid "
                       f"{'-' if valid is None else f'{valid:.1f}%'} on {metrics['count']} test records "
                       f"({metrics['seconds']:.0f} s)")

    model.train()
    session_start, session_steps = time.perf_counter(), 0
    stop_on_term = _checkpoint_on_sigterm()
    try:
        while step < total_steps:
            epoch, offset = divmod(step, per_epoch)
            indices = order(epoch)
            micro = config.batch_size
            first = offset * micro * accumulation
            chunk = indices[first: first + micro * accumulation]
            t0 = time.perf_counter()
            optimizer.zero_grad(set_to_none=True)
            total_loss, total_tokens = 0.0, 0
            chunk = sorted(chunk, key=lambda j: len(examples[j]))  # similar lengths share a micro-batch
            batches = [chunk[i:i + micro] for i in range(0, len(chunk), micro)]
            label_tokens = sum(sum(1 for t in examples[j].labels if t != -100) for j in chunk) or 1
            for batch in batches:
                ids, mask, labels = collate([examples[j] for j in batch], pad_id, PAD_MULTIPLE if device == "cpu" else 8)
                ids, mask, labels = ids.to(device), mask.to(device), labels.to(device)
                with torch.autocast(device_type=device, dtype=torch.bfloat16, enabled=use_autocast):
                    loss_sum, learnt = label_loss(model, ids, mask, labels)
                (loss_sum / label_tokens).backward()
                total_loss += float(loss_sum.detach())
                total_tokens += learnt
            torch.nn.utils.clip_grad_norm_([p for p in model.parameters() if p.requires_grad], 1.0)
            optimizer.step()
            scheduler.step()
            step += 1
            session_steps += 1
            took = time.perf_counter() - t0
            train_seconds += took
            rate = (time.perf_counter() - session_start) / session_steps
            loss = total_loss / max(total_tokens, 1)
            log.write(json.dumps({"step": step, "epoch": round(step / per_epoch, 4), "loss": round(loss, 5),
                                  "lr": scheduler.get_last_lr()[0], "seconds": round(took, 3)}) + "\n")
            log.flush()
            _say(progress, f"step {step}/{total_steps} epoch {step / per_epoch:.2f} loss {loss:.4f} "
                           f"lr {scheduler.get_last_lr()[0]:.2e} {took:.1f} s/step ETA {_fmt(rate * (total_steps - step))}")
            epoch_end = step % per_epoch == 0
            if epoch_end:
                run_eval(step / per_epoch)
            if epoch_end or step % config.save_steps == 0 or step == total_steps:
                save_checkpoint()
    except KeyboardInterrupt:
        save_checkpoint()
        log.close()
        _say(progress, f"interrupted: checkpoint step-{step} saved; run the same command to resume")
        raise
    finally:
        stop_on_term()
    if step % per_epoch != 0 and not evaluations:
        run_eval(step / per_epoch)
    log.close()
    adapter = out / "adapter"
    size = _save_adapter_fp16(model, adapter, base, instruction)
    if size > MAX_ADAPTER_BYTES:
        _say(progress, f"warning: the adapter is {size / 1e6:.1f} MB, over the 25 MB the repository ships")
    sps = train_seconds / step if step else 0.0
    summary = {"config": {**asdict(config), "targets": list(config.targets)}, "base": base, "method": method,
               "test_data": test_path if test_records else None,
               "train_examples": len(examples), "dropped": dropped, "max_length": max_length,
               "trainable_params": trainable, "accumulation": accumulation,
               "effective_batch": config.batch_size * accumulation, "step": step, "total_steps": total_steps,
               "epochs_done": step / per_epoch, "train_seconds": train_seconds, "seconds_per_step": sps,
               "hardware": _hardware(device), "adapter_bytes": size, "evaluations": evaluations,
               "torch": torch.__version__}
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
    from .card import write_card

    write_card(adapter, summary)
    _say(progress, f"adapter saved to {adapter} ({size / 1e6:.1f} MB fp16); {step} steps, {sps:.2f} s/step")
    return TrainResult(out, adapter, step, total_steps, sps, summary)
