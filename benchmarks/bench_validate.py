"""Validation throughput over the migrated TSE corpus, beside BT.CPP's own parser.

For every well-formed file of ../shared/corpus/tse-btcpp the tree is migrated to
v4 and its palette inferred (outside the timed region). Then, in the same run:

* btgen: ``validate_text`` (safe parse + every check) of the migrated text;
* BT.CPP 4.8.2 through behaviortreepy: ``create_tree_from_text`` with the
  inferred leaves registered as port-less simple actions/conditions/decorators.
  That registration declares no ports, so BT.CPP can only load the trees whose
  custom nodes carry no attributes; both sides are timed on that common subset
  too, so the ratio compares like with like.

Also times the hostile inputs of the parser tests (each must be refused in well
under a second). Usage::

    python benchmarks/bench_validate.py [--corpus ../shared/corpus/tse-btcpp] [--repeat 3]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from toolkit.errors import BtgenError  # noqa: E402
from toolkit.infer import infer_palette  # noqa: E402
from toolkit.migrate import migrate_text  # noqa: E402
from toolkit.tree.parse import parse_document  # noqa: E402
from toolkit.tree.xmlsafe import parse_xml  # noqa: E402
from toolkit.verify.validator import ValidationOptions, validate_text  # noqa: E402


def prepare(corpus: Path):
    items = []
    for path in sorted(corpus.glob("*.xml")):
        raw = path.read_bytes()
        try:
            migrated = migrate_text(raw, source=str(path)).text
            palette = infer_palette([parse_document(migrated, source=str(path))], name=path.stem)
        except BtgenError:
            continue
        items.append((path.name, migrated, palette))
    return items


def btcpp_factory(palette):
    import behaviortreepy as bt

    factory = bt.BehaviorTreeFactory()
    ok = lambda node: bt.NodeStatus.SUCCESS  # noqa: E731
    for node in palette.nodes.values():
        if node.kind == "condition":
            factory.register_simple_condition(node.name, ok)
        elif node.kind == "decorator":
            factory.register_simple_decorator(node.name, lambda status, node: status)
        elif node.kind in ("action",):
            factory.register_simple_action(node.name, ok)
        else:
            return None  # custom controls cannot be registered through the bindings
    return factory


def timed(function, items, repeat):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for item in items:
            function(item)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--corpus", type=Path, default=REPO.parent / "shared" / "corpus" / "tse-btcpp")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    import behaviortreepy  # noqa: F401  (fail early with a clear ImportError)

    items = prepare(args.corpus)
    options = ValidationOptions(graph_checks=True)
    ours = lambda item: validate_text(item[1], item[2], options=options)  # noqa: E731
    t_ours = timed(ours, items, args.repeat)
    valid = sum(ours(item).valid for item in items)
    print(f"btgen validate: {len(items)} migrated TSE trees, {valid} valid against their inferred palettes, "
          f"{len(items) / t_ours:,.0f} trees/s")

    keep = []
    loadable = []
    for item in items:
        factory = btcpp_factory(item[2])
        if factory is None:
            continue
        keep.append(factory)
        try:
            keep.append(factory.create_tree_from_text(item[1]))
            loadable.append((item, factory))
        except Exception:
            pass

    def btcpp(entry):
        (_, text, _), factory = entry
        keep.append(factory.create_tree_from_text(text))

    common = [entry[0] for entry in loadable]
    t_btcpp = timed(btcpp, loadable, args.repeat)
    t_ours_common = timed(ours, common, args.repeat)
    print(f"BT.CPP create_tree_from_text: loads {len(loadable)} of them "
          f"(port-less registration), {len(loadable) / t_btcpp:,.0f} trees/s")
    print(f"btgen on the same {len(common)} trees: {len(common) / t_ours_common:,.0f} trees/s "
          f"= {t_btcpp / t_ours_common:.2f}x BT.CPP's throughput")
    keep.clear()

    hostile = {
        "billion laughs": '<?xml version="1.0"?><!DOCTYPE l [<!ENTITY a "aaaaaaaaaa">'
                          + "".join(f'<!ENTITY a{i} "{"&a;" * 10}">' for i in range(9)) + ']><root>&a8;</root>',
        "external entity": '<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><root>&x;</root>',
        "100,000-deep nesting": "<root>" + "<S>" * 100_000 + "</S>" * 100_000 + "</root>",
        "50 MB file": "<root>" + " " * (50 * 1024 * 1024) + "</root>",
    }
    for label, text in hostile.items():
        data = text.encode()
        start = time.perf_counter()
        try:
            parse_xml(data)
            outcome = "ACCEPTED (bug)"
        except BtgenError as exc:
            outcome = exc.diagnostics[0].code
        print(f"hostile input {label:22s}: refused as {outcome} in {1000 * (time.perf_counter() - start):.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
