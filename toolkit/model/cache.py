"""Convert the embedded GGUF once into a safetensors folder, then load from that folder.

The folder is ``$BTGEN_CACHE/models/smollm2-135m-instruct`` (``BTGEN_CACHE`` defaults to
``~/.cache/btgen``). transformers dequantizes the Q4_1 GGUF to fp32 when it loads it; the
quantizer it attaches (``model.hf_quantizer``, ``config.quantization_config``) must be cleared
before ``save_pretrained``, or the saved folder claims to be a GGUF-quantized checkpoint and
cannot be reloaded. The conversion writes into a temporary folder beside the target and
renames it into place, so an interrupted conversion never leaves a half-written cache, and two
processes converting at once both end with the same complete folder. Progress goes to stderr.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from ..errors import BtgenError, error
from .locate import GGUF_NAME, embedded_gguf

EMBEDDED_NAME = "smollm2-135m-instruct"
#: written last into a finished folder: what it was made from
MARKER = "btgen-conversion.json"


def cache_root() -> Path:
    """``$BTGEN_CACHE`` or ``~/.cache/btgen``."""
    env = os.environ.get("BTGEN_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "btgen"


def embedded_dir() -> Path:
    return cache_root() / "models" / EMBEDDED_NAME


def is_converted(folder: Path) -> bool:
    return (folder / MARKER).is_file() and (folder / "config.json").is_file() and \
        any(folder.glob("*.safetensors"))


def _say(message: str, quiet: bool) -> None:
    if not quiet:
        print(f"btgen: {message}", file=sys.stderr, flush=True)


def convert_gguf(gguf: Path, target: Path, quiet: bool = False) -> Path:
    """Convert ``gguf`` to a safetensors folder ``target`` (atomically); returns ``target``."""
    import torch
    from transformers import AutoModelForCausalLM, AutoTokenizer

    started = time.perf_counter()
    target.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    try:
        _say(f"converting the embedded model {gguf.name} to {target} (once)", quiet)
        tokenizer = AutoTokenizer.from_pretrained(str(gguf.parent), gguf_file=gguf.name)
        model = AutoModelForCausalLM.from_pretrained(str(gguf.parent), gguf_file=gguf.name, dtype=torch.float32)
        _say(f"  dequantized {sum(p.numel() for p in model.parameters()) / 1e6:.1f}M parameters "
             f"in {time.perf_counter() - started:.1f} s", quiet)
        model.hf_quantizer = None
        if hasattr(model.config, "quantization_config"):
            del model.config.quantization_config
        model.save_pretrained(str(work))
        tokenizer.save_pretrained(str(work))
        (work / MARKER).write_text(json.dumps({"source": gguf.name, "size": gguf.stat().st_size,
                                               "seconds": round(time.perf_counter() - started, 2)}) + "\n")
        try:
            os.replace(work, target)
        except OSError:
            if is_converted(target):  # another process finished first: keep its folder
                shutil.rmtree(work, ignore_errors=True)
            else:
                raise
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    _say(f"  saved in {time.perf_counter() - started:.1f} s", quiet)
    return target


def ensure_embedded(quiet: bool = False) -> Path:
    """The folder of the embedded model, converting the GGUF first when it is missing."""
    target = embedded_dir()
    if is_converted(target):
        return target
    if target.exists():  # a folder without the marker is not ours or not finished
        _say(f"removing the incomplete cache folder {target}", quiet)
        shutil.rmtree(target)
    gguf = embedded_gguf()
    try:
        return convert_gguf(gguf, target, quiet=quiet)
    except BtgenError:
        raise
    except OSError as exc:
        raise BtgenError(error("L002", f"cannot write the model cache {target}: {exc}",
                               hint="set BTGEN_CACHE to a writable folder")) from None
    except Exception as exc:  # noqa: BLE001 - any failure of the conversion is one diagnostic
        raise BtgenError(error("L002", f"converting {GGUF_NAME} failed: {type(exc).__name__}: {exc}")) from None
