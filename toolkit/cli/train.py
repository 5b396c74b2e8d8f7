"""``btgen train``: LoRA (CPU) / QLoRA (CUDA) fine-tuning on an Alpaca JSONL dataset, resumable."""

from __future__ import annotations

import argparse

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "train",
        help="fine-tune the tree model with LoRA (QLoRA on a GPU), resumable",
        description="Fine-tune a LoRA adapter on an Alpaca JSONL dataset ({instruction, input, output}), with the "
                    "loss on the answer only, in the prompt layout `btgen generate` uses. Defaults are the "
                    "BTGenBot-2 recipe: r=16, alpha=32, all seven projection modules, lr 1e-4, warmup 0.1, "
                    "5 epochs, effective batch 16, max length fitted to the dataset. On CPU: LoRA in fp32 (or "
                    "--precision bf16 autocast); with CUDA and bitsandbytes: QLoRA 4-bit. Checkpoints go to "
                    "OUT/checkpoints; running the same command again resumes. After each epoch the test split is "
                    "decoded without constraints and scored. The final fp16 adapter and its model card go to "
                    "OUT/adapter.",
        epilog=examples(
            "btgen train datasets/btgen-synth/train.jsonl --out runs/lora",
            "btgen train datasets/btgen-synth/train.jsonl --out runs/lora   # again: resumes",
            "btgen train data/train.jsonl --test data/test.jsonl --epochs 1 --max-length 768 --precision bf16",
            "btgen train data/train.jsonl --base-model meta-llama/Llama-3.2-1B-Instruct --batch-size 16  # on a GPU",
            "btgen train data/train.jsonl --max-steps 2 --limit 64 --eval-samples 0   # a smoke run",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("data", metavar="TRAIN.jsonl", help="training records (Alpaca JSONL)")
    parser.add_argument("--test", metavar="TEST.jsonl", help="test split (default: test.jsonl beside TRAIN)")
    parser.add_argument("--out", "-o", default="runs/btgenbot2-lora", help="run folder (default runs/btgenbot2-lora)")
    parser.add_argument("--base-model", metavar="MODEL", help="folder or hub id (default: the embedded SmolLM2-135M)")
    parser.add_argument("--epochs", type=float, default=5.0, help="epochs (default 5)")
    parser.add_argument("--lr", type=float, default=1e-4, help="peak learning rate (default 1e-4)")
    parser.add_argument("--warmup", type=float, default=0.1, help="warmup ratio (default 0.1)")
    parser.add_argument("--r", type=int, default=16, help="LoRA rank (default 16)")
    parser.add_argument("--alpha", type=int, default=32, help="LoRA alpha (default 32)")
    parser.add_argument("--dropout", type=float, default=0.0,
                        help="LoRA dropout (default 0: on a CPU its masks cost more than a quarter of a step)")
    parser.add_argument("--instruction", choices=("compact", "dataset"), default="compact",
                        help="train with the short instruction the generator then prompts with (default), or "
                             "with each record's own instruction")
    parser.add_argument("--targets", default=",".join(("q_proj", "k_proj", "v_proj", "o_proj", "gate_proj",
                                                       "up_proj", "down_proj")),
                        help="comma-separated target modules (default: the seven projections)")
    parser.add_argument("--batch-size", type=int, default=4, help="micro-batch (default 4)")
    parser.add_argument("--effective-batch", type=int, default=16, help="batch after accumulation (default 16)")
    parser.add_argument("--max-length", type=int, help="max tokens per example (default: the dataset's longest, "
                                                       "at most 2048); longer examples are left out")
    parser.add_argument("--max-steps", type=int, help="stop after this many optimizer steps")
    parser.add_argument("--limit", type=int, help="use only the first N training records")
    parser.add_argument("--save-steps", type=int, default=50, help="checkpoint every N steps (default 50)")
    parser.add_argument("--eval-samples", type=int, default=16, help="test records decoded per epoch (default 16)")
    parser.add_argument("--eval-max-new-tokens", type=int, default=384, help="token budget per test answer")
    parser.add_argument("--precision", choices=("fp32", "bf16"), default="fp32",
                        help="CPU: fp32 (default) or bf16 autocast")
    parser.add_argument("--qlora", dest="qlora", action="store_true", default=None,
                        help="QLoRA 4-bit (needs bitsandbytes; also runs on a CPU, to test the path); "
                             "default: with CUDA and bitsandbytes present")
    parser.add_argument("--no-qlora", dest="qlora", action="store_false", help="plain LoRA even on a GPU")
    parser.add_argument("--no-resume", dest="resume", action="store_false",
                        help="refuse to continue a run folder that holds checkpoints")
    parser.add_argument("--seed", type=int, default=0, help="data order and initialization seed (default 0)")
    parser.add_argument("--init-adapter", metavar="ADAPTER",
                        help="start a new run from this adapter's weights (e.g. a second stage on `btgen mix` data)")
    parser.add_argument("--threads", type=int, help="torch CPU threads (default: torch's choice)")
    parser.set_defaults(func=run)


def run(args) -> int:
    from ..train.loop import TrainConfig, train

    config = TrainConfig(data=args.data, out=args.out, test=args.test, base_model=args.base_model,
                         epochs=args.epochs, lr=args.lr, warmup=args.warmup, r=args.r, alpha=args.alpha,
                         dropout=args.dropout, targets=tuple(t.strip() for t in args.targets.split(",") if t.strip()),
                         batch_size=args.batch_size, effective_batch=args.effective_batch,
                         max_length=args.max_length, max_steps=args.max_steps, limit=args.limit,
                         save_steps=args.save_steps, eval_samples=args.eval_samples,
                         eval_max_new_tokens=args.eval_max_new_tokens, precision=args.precision, qlora=args.qlora,
                         instruction=args.instruction, init_adapter=args.init_adapter,
                         seed=args.seed, resume=args.resume, threads=args.threads)
    result = train(config)
    print(result.adapter)
    return 0
