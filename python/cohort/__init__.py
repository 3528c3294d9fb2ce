"""cohort from Python: multi-agent control specs loaded, edited, checked, run and swept.

The extension module ``cohort._cohort`` does the work (the same code as the ``cohort`` command
line); this package re-exports it:

- ``load(path)`` / ``load(text=...)`` -> ``Spec``; ``Spec.set(path, value)``, ``Spec.check()``,
  ``Spec.text``;
- ``run(spec, out=None, format=None, threads=None, progress=False)`` -> ``Run`` with ``status``,
  ``summary``, ``out``, and the tables ``agents`` and ``edges`` (Arrow PyCapsule streams:
  ``polars.DataFrame(run.agents)``, ``pyarrow.table(run.agents)``);
- ``sweep(path_or_text, threads=None, out=None, shard=None)`` -> ``Table`` of the rows of
  ``runs.parquet`` (with ``shard=(k, n)``, k from 1, the rows of ``cohort sweep --shard k/n``);
- ``merge_shards(tables)`` -> ``Table``: the shards' rows joined into the whole sweep's;
- ``list_plugins()``;
- ``Simulation(spec)``: a run stepped from Python (``advance``, ``observe``, ``set_input``,
  ``snapshot``/``restore``, ``reset``);
- ``protocol(name, reads, writes, period)``: a decorator that makes a function a law a spec
  names (``{"PythonLaw": (law: name)}``), called every ``period`` seconds;
- ``cohort.envs.ParallelEnv``: a PettingZoo environment of a spec (``pip install
  cohort-sim[envs]``);
- the exceptions ``SpecError`` (with ``file``, ``line``, ``column``, ``message``),
  ``PathError`` (a ``SpecError`` of ``Spec.set``, with ``path``) and ``RunError``.
"""

from cohort._cohort import (
    PathError,
    Run,
    RunError,
    Simulation,
    Snapshot,
    Spec,
    SpecError,
    Table,
    __version__,
    list_plugins,
    load,
    merge_shards,
    run,
    sweep,
)
from cohort.laws import protocol

__all__ = [
    "PathError",
    "Run",
    "RunError",
    "Simulation",
    "Snapshot",
    "Spec",
    "SpecError",
    "Table",
    "__version__",
    "list_plugins",
    "load",
    "merge_shards",
    "protocol",
    "run",
    "sweep",
]
