"""Many seeds and conditions of a task on Ray (``cogarch sweep``).

- :mod:`~cogarch.sweep.task`: what a sweep needs of a task (:class:`~cogarch.sweep.task.
  SweepTask`: its configuration, its run, its metrics), found by name (registered,
  or declared under the entry-point group ``cogarch.sweep_tasks``);
- :mod:`~cogarch.sweep.plan`: the grid of conditions and the seeds, validated before anything
  runs;
- :mod:`~cogarch.sweep.runner`: one Ray task per (condition, seed), each an ordinary run
  directory made by the task's run;
- :mod:`~cogarch.sweep.aggregate`: per metric and condition, mean, sd, min, max and the values
  per seed (``sweep.json``);
- :mod:`~cogarch.sweep.report`: the self-contained ``sweep.html``.
"""
