"""Synthetic instruction/tree dataset pipeline (``btgen synth``) and text metrics (``btgen eval-text``).

One job per module:

* :mod:`.seeds`: mined trees from the corpora, migrated to v4, cleaned, validated against their inferred palette;
* :mod:`.grammar`: tree patterns sampled over a palette with controlled size and depth;
* :mod:`.describe` (with :mod:`.words`, ``lexicon.yaml``, ``templates.yaml``): a tree's description, by jinja2 templates;
* :mod:`.mentions`: does a description mention every behaviour of its tree;
* :mod:`.paraphrase`: the optional rewrite of descriptions by a registered generator;
* :mod:`.leakage`: the benchmark must not be in the data;
* :mod:`.pipeline`: sources, checks, grouped split, files; :mod:`.card`: the dataset card;
* :mod:`.textmetrics`: ROUGE, BLEU, node-type F1 and tree edit distance of predicted trees.

Trees are produced only through :mod:`toolkit.tree` and checked with :mod:`toolkit.verify.validator`.
"""
