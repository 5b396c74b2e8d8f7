"""``btgen serve``: an OpenAI-compatible HTTP server for the embedded model (or any generator)."""

from __future__ import annotations

import argparse
import sys

from . import examples


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "serve",
        help="serve the model over an OpenAI-compatible HTTP API",
        description="Serve a generator (btgenbot2, the embedded model, by default) as an OpenAI-compatible "
                    "chat-completions endpoint: POST /v1/chat/completions and GET /v1/models. The prompt is the "
                    "last user message; the offered actions are read from its 'Actions:' line, with their ports "
                    "from --palette (bound to --world) when given, so decoding is grammar-constrained exactly as "
                    "in `btgen generate`. Stop with Ctrl-C.",
        epilog=examples(
            "btgen serve",
            "btgen serve --host 127.0.0.1 --port 8080 --palette mobile_base --world warehouse",
            "btgen serve -O dtype=bf16 -O adapter=runs/lora/adapter",
            "pytest conformance/ --generator openai:btgenbot2 --generator-option base_url=http://127.0.0.1:8080/v1",
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8080, help="port (default 8080; 0 picks a free one)")
    parser.add_argument("--generator", "-g", default="btgenbot2", metavar="SPEC",
                        help="generator to serve (default btgenbot2)")
    parser.add_argument("--option", "-O", action="append", default=[], metavar="KEY=VALUE",
                        help="generator option, e.g. dtype=bf16, adapter=DIR, base_model=DIR (repeatable)")
    parser.add_argument("--palette", "-p", metavar="P", help="palette whose ports the prompts' actions have")
    parser.add_argument("--world", metavar="WORLD", help="world whose names bind the palette's world-bound ports")
    parser.add_argument("--model-id", default="btgenbot2", help="model name reported by /v1/models")
    parser.add_argument("--time-budget", type=float, default=120.0, metavar="SECONDS",
                        help="time per request (default 120)")
    parser.add_argument("--quiet", action="store_true", help="no log line per request")
    parser.set_defaults(func=run)


def run(args) -> int:
    from ..generators import get_generator
    from ..model.server import ModelServer
    from .generate import _options

    palette = None
    if args.palette:
        from ..palette import find_palette

        palette = find_palette(args.palette)
        if args.world:
            from ..sim.world import load_world

            palette = palette.bind(load_world(args.world).bindings())
    generator = get_generator(args.generator, **_options(args.option))
    if palette is not None and hasattr(generator, "use_palette"):
        generator.use_palette(palette)
    if hasattr(generator, "decoder"):
        generator.decoder()  # load (and convert, the first time) before accepting requests
        info = generator.model_info
        print(f"btgen serve: model {info.get('model')}" + "".join(f"; {n}" for n in info.get("notes") or []),
              file=sys.stderr)
    server = ModelServer(generator, args.host, args.port, palette, args.model_id, args.time_budget, args.quiet)
    host, port = server.server_address[:2]
    print(f"btgen serve: listening on http://{host}:{port}/v1 (POST /v1/chat/completions, GET /v1/models)",
          file=sys.stderr, flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
        generator.close()
    return 0
