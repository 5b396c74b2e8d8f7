"""Verification: the inference-time validator, graph checks and the XSD compiler.

* :mod:`toolkit.verify.validator` checks a tree against a palette the way
  BT.CPP 4.10's ``createTreeFromText`` would, plus the prompt's action list.
* :mod:`toolkit.verify.graph` adds checks BT.CPP does not do (blackboard
  data flow, unreachable children, size and depth limits).
* :mod:`toolkit.verify.xsd` compiles a palette into an XSD 1.0 schema.
"""
