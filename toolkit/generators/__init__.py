"""Tree generators: requests, the prompt, and the registry behind ``--generator SPEC``.

:func:`get_generator` resolves ``reference``, ``file:DIR``, ``command:CMD``,
``openai:MODEL``, ``retrieval`` and entry points of the group
``btgen.generators``; :func:`request_for_task` builds the request for a
benchmark task (never with its reference tree); :func:`render_prompt` gives
the exact text a model sees.
"""

from .base import (ActionSpec, Candidate, GenerationRequest, GenerationResult, Generator, PortSpec,
                   request_for_task)
from .prompt import INSTRUCTION, alpaca_input, render_prompt
from .registry import ENTRY_POINT_GROUP, available_generators, get_generator

__all__ = ["ActionSpec", "Candidate", "ENTRY_POINT_GROUP", "GenerationRequest", "GenerationResult", "Generator",
           "INSTRUCTION", "PortSpec", "alpaca_input", "available_generators", "get_generator", "render_prompt",
           "request_for_task"]
