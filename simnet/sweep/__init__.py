"""Sweeps: many scenario variants × seeds, run serially or on Dask, resumable.

Modules, in the order data flows through them:

- :mod:`simnet.sweep.spec` — the sweep file format (validated, line-numbered errors);
- :mod:`simnet.sweep.expand` — variants × grid × zip × seeds → validated runs;
- :mod:`simnet.sweep.keys` — run keys (hash of the resolved scenario and the version);
- :mod:`simnet.sweep.task` — the worker function that runs one scenario;
- :mod:`simnet.sweep.summary` — ``metrics.json`` flattened to the table's metric columns;
- :mod:`simnet.sweep.executors` — serial and Dask (LocalCluster or a scheduler address);
- :mod:`simnet.sweep.driver` — skip finished keys, run, retry once, record;
- :mod:`simnet.sweep.store` — the SQLite results store (written by the driver only);
- :mod:`simnet.sweep.export`, :mod:`simnet.sweep.aggregate`, :mod:`simnet.sweep.plot` —
  the results table, means and 95 % intervals over seeds, figures.

Nothing here imports Dask until a Dask executor is started.
"""
