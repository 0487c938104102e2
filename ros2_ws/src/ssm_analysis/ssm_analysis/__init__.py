"""Analysis of ssm-sim runs: metrics (``metrics``), figures (``figures``), command lines
(``cli``: scripts/analyze, ``compare``: scripts/compare). Data come from ``ssm_bag.reader``;
radians and SI units throughout, degrees only on plot axes.
"""
