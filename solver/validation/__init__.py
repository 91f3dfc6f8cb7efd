"""Validation against published experiments: Taylor impact tests and plate ballistic limits.

Pure parts that do not depend on how a run is executed:

- :mod:`solver.validation.data`: the published shots and V50s (package data), in SI;
- :mod:`solver.validation.taylor`: final length, mushroom diameter, W and the profile of a rod from
  its final particle positions;
- :mod:`solver.validation.ballistic`: the ballistic-limit search (bisection on V0, resumable) and
  the reader of finished runs of a folder;
- :mod:`solver.validation.closed_form`: Taylor's (1948) one-dimensional estimate.

The suite of ``python -m solver validate`` (the runs and the report, ``docs/validation.md``):

- :mod:`solver.validation.suite`: every experiment as a solver command, with its measurement;
- :mod:`solver.validation.execute`: one experiment through its own command;
- :mod:`solver.validation.cache`: each result stored under a key of its inputs (resuming);
- :mod:`solver.validation.campaign`: the resumable run of the suite;
- :mod:`solver.validation.scoring`: % differences, goals, why a goal is missed;
- :mod:`solver.validation.report`, :mod:`solver.validation.figures`: the Markdown and PNGs.

The plan of the validation runs: ``docs/validation_plan.md``.
"""
