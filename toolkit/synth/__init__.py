"""Synthetic instruction/tree dataset pipeline (see the dataset issue).

Its trees will be produced only through :mod:`toolkit.tree` and checked with
:mod:`toolkit.verify.validator` against the palettes in ``specs/primitives``.
"""
