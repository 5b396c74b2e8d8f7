"""The model card written beside a trained adapter (``README.md``): what, on what, how long, where."""

from __future__ import annotations

import json
from pathlib import Path


def write_card(folder: Path, summary: dict) -> Path:
    cfg = summary["config"]
    lines = [
        "# btgenbot2 LoRA adapter",
        "",
        "A PEFT LoRA adapter for behavior-tree generation (BehaviorTree.CPP v4 XML), trained by `btgen train`.",
        "",
        "| | |",
        "| --- | --- |",
        f"| base model | {summary['base']} |",
        *([f"| started from | the adapter `{cfg['init_adapter']}` (`--init-adapter`) |"] if cfg.get("init_adapter") else []),
        f"| training data | `{cfg['data']}` ({summary['train_examples']} examples, {summary['dropped']} left out "
        f"as longer than {summary['max_length']} tokens) |",
        # the split evaluated on: --test, or test.jsonl found beside the training file
        f"| test data | `{summary.get('test_data') or cfg.get('test') or '-'}` |",
        f"| method | {summary['method']} |",
        f"| LoRA | r={cfg['r']}, alpha={cfg['alpha']}, dropout={cfg['dropout']}, targets {', '.join(cfg['targets'])} |",
        f"| trainable parameters | {summary['trainable_params']:,} |",
        f"| optimizer | AdamW, lr {cfg['lr']}, warmup ratio {cfg['warmup']}, linear decay |",
        f"| batch | {cfg['batch_size']} x {summary['accumulation']} accumulation = {summary['effective_batch']} |",
        f"| steps | {summary['step']} of {summary['total_steps']} ({summary['epochs_done']:.2f} of {cfg['epochs']} epochs) |",
        f"| time | {summary['train_seconds']:.0f} s on {summary['hardware']}, {summary['seconds_per_step']:.2f} s per step |",
        f"| adapter file | fp16 safetensors, {summary['adapter_bytes'] / 1e6:.1f} MB |",
        "",
        "## Evaluation (test split, unconstrained greedy decoding)",
        "",
    ]
    evals = summary.get("evaluations") or []
    if not evals:
        lines.append("No evaluation was run.")
    for item in evals:
        metrics = item["metrics"]
        text = metrics.get("text_metrics")
        extra = ""
        if isinstance(text, dict):
            extra = f", ROUGE-L {text['rougeL']:.1f}, BLEU {text['bleu']:.1f}"
        valid = metrics.get("valid")
        lines.append(f"- epoch {item['epoch']}: {metrics['count']} records, XML syntax {metrics['xml_syntax']:.1f}%, "
                     f"valid {'-' if valid is None else f'{valid:.1f}%'} of {metrics['valid_checked']} checkable"
                     + extra)
    lines += ["", "Use it with `btgen generate \"...\" --palette P -O adapter=THIS_FOLDER` or "
                  "`--generator btgenbot2 --generator-option adapter=THIS_FOLDER`.", "",
              "```json", json.dumps(cfg, indent=2, default=str), "```", ""]
    path = Path(folder) / "README.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path
