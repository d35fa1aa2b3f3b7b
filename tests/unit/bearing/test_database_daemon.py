"""A database build inside a daemonic worker process (a Dask worker) runs serially.

Daemonic processes may not start children, so the parallel build's process pool would
fail there ("daemonic processes are not allowed to have children"): found by an HD speed
sweep on a fresh machine.
"""

from __future__ import annotations

import multiprocessing as mp

import numpy as np

from vengine.bearing.database import DatabaseGrid, build_database

GRID = DatabaseGrid(eps=(0.0, 0.3, 0.5, 0.7), gamma=(0.0,), delta=(0.0,))


def _build_in_child(queue) -> None:
    try:
        tables = build_database([0.5], GRID, workers=2)[0]
        queue.put(("ok", float(np.nanmax(np.abs(tables.tables["D"])))))
    except BaseException as exc:  # reported to the parent, which fails the test
        queue.put(("error", f"{type(exc).__name__}: {exc}"))


def test_build_in_a_daemonic_process_runs_serially():
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_build_in_child, args=(queue,), daemon=True)
    proc.start()
    status, value = queue.get(timeout=240)
    proc.join(timeout=30)
    assert status == "ok", value
    # the same numbers as a build in this (non-daemonic) process
    here = build_database([0.5], GRID, workers=1)[0]
    assert np.isclose(value, float(np.nanmax(np.abs(here.tables["D"]))), rtol=1e-12)
