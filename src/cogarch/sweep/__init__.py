"""Many seeds and conditions of the experiment on Ray (``cogarch sweep``).

- :mod:`~cogarch.sweep.plan`: the grid of conditions and the seeds, validated before anything
  runs;
- :mod:`~cogarch.sweep.runner`: one Ray task per (condition, seed), each an ordinary run
  directory made by :class:`~cogarch.tabletop.experiment.protocol.Experiment`;
- :mod:`~cogarch.sweep.aggregate`: per metric and condition, mean, sd, min, max and the values
  per seed (``sweep.json``);
- :mod:`~cogarch.sweep.report`: the self-contained ``sweep.html``.
"""
