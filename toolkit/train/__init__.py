"""``btgen train``: LoRA fine-tuning of the tree model on an Alpaca JSONL dataset.

* :mod:`.data`   reads ``{"instruction", "input", "output"}`` records, renders them in the inference
  prompt's layout through the model's chat template, and masks the prompt out of the loss;
* :mod:`.loop`   the training loop: LoRA (peft) on CPU in fp32 or bf16 autocast, QLoRA 4-bit on CUDA
  when bitsandbytes is installed; gradient accumulation, warmup, resumable checkpoints, ETA;
* :mod:`.evaluate` per-epoch evaluation on the test split (validity without constraints, text metrics);
* :mod:`.card`   the model card written beside the final fp16 adapter.
"""
