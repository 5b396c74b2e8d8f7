"""btgen: make behavior trees written by language models safe to run on robots.

The package is import-light on purpose: importing :mod:`toolkit` loads nothing
heavy, so the ``btgen`` CLI starts fast. Sub-packages:

* :mod:`toolkit.palette`  robot palettes (YAML or TreeNodesModel), one loader.
* :mod:`toolkit.builtins` the BehaviorTree.CPP 4.10 built-in node catalog.
* :mod:`toolkit.tree`     the tree model, the one safe XML parser, serialization.
* :mod:`toolkit.verify`   the inference-time validator, graph checks, XSD compiler.
* :mod:`toolkit.migrate`  BT.CPP v3 to v4 migration.
* :mod:`toolkit.infer`    palettes implied by trees that come without a model file.
* :mod:`toolkit.cli`      the ``btgen`` command.
"""

__version__ = "0.1.0"
