"""Speed-sweep scaling benchmark (issue 5): the inline-6 example swept over a few speeds
on a local Dask cluster of 1 worker and of 2 workers (one thread each), after warm-up
(every worker has imported vengine and run once, so the numba cache is loaded).

Prints the wall time of each sweep (median of ``--runs``; cluster start-up not included,
printed apart) and the parallel efficiency T1 / (n T_n). Every timed sweep writes to a
fresh folder, so nothing is resumed. On a machine shared with other work the times are
noisy: the load average is printed with them, and the fraction of the sweep's wall time
that the workers spent in the speeds' own runs (sum of ``run_wall_time`` / (n T_n): what
the orchestration loses, scheduling, transfer, writing parts, model build and imbalance,
whatever the machine's load), and the CPU share the workers got (their CPU time / (n
T_n): below 100 % the machine's other load took the rest).

Usage: ``python benchmarks/sweep.py [--speeds 1400:2400:200rpm] [--cycles 4] [--step 1deg]
[--runs 3] [--workers 1,2] [--model examples/inline6/engine.toml]``
"""

from __future__ import annotations

import argparse
import logging
import os
import statistics
import tempfile
import time
from pathlib import Path

from vengine.model.engine import load_engine
from vengine.results.dataset import settings_json
from vengine.run import steady_settings
from vengine.sweep import parse_speeds, run_point, run_sweep
from vengine.units import to_si


def bench(model: str, speeds: list[float], cycles: int, step_deg: float | None, runs: int,
          n_workers: int) -> tuple[float, list[float], float, list[float], list[float]]:
    """(cluster start-up [s], wall times of the timed sweeps [s], warm-up [s], busy
    fractions: the speeds' own run times / (workers x sweep wall time), CPU shares: CPU
    time of the worker processes / (workers x sweep wall time))."""
    from distributed import Client, LocalCluster

    m = load_engine(model)
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR,
                           scheduler_kwargs={"dashboard_address": ":0"})
    client = Client(cluster)
    start = time.perf_counter() - t0
    try:
        t0 = time.perf_counter()
        warm_settings = settings_json(steady_settings(m, 1, 5.0))
        client.run(run_point, m.source, m.model_hash, speeds[0], 1, 5.0, warm_settings)
        warm = time.perf_counter() - t0
        times, busy, cpu = [], [], []
        for _ in range(runs):
            with tempfile.TemporaryDirectory() as d:
                c0 = sum(client.run(time.process_time).values())
                t0 = time.perf_counter()
                res = run_sweep(model, speeds, cycles=cycles, step_deg=step_deg,
                                out=Path(d) / "sweep.nc", client=client)
                times.append(time.perf_counter() - t0)
                busy.append(sum(p.wall_time for p in res.points) / (n_workers * times[-1]))
                c1 = sum(client.run(time.process_time).values())
                cpu.append((c1 - c0) / (n_workers * times[-1]))
                if res.failed:
                    raise SystemExit(f"sweep failed: {[p.error for p in res.failed]}")
        return start, times, warm, busy, cpu
    finally:
        client.close()
        cluster.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", default="examples/inline6/engine.toml")
    ap.add_argument("--speeds", default="1400:2400:200rpm")
    ap.add_argument("--cycles", type=int, default=4)
    ap.add_argument("--step", default=None, help="crank-angle step (default: the model's)")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--workers", default="1,2")
    a = ap.parse_args()
    speeds = parse_speeds(a.speeds)
    step_deg = None if a.step is None else to_si(a.step, "rad", "--step") * 57.29577951308232
    counts = [int(n) for n in a.workers.split(",")]
    print(f"{len(speeds)} speeds ({a.speeds}), {a.cycles} cycles each, step "
          f"{a.step or 'of the model'}; {os.cpu_count()} cores; {a.runs} timed runs each")
    result = {}
    for n in counts:
        load0 = os.getloadavg()[0]
        start, times, warm, busy, cpu = bench(a.model, speeds, a.cycles, step_deg, a.runs, n)
        result[n] = statistics.median(times)
        each = ", ".join(f"{t:.2f}" for t in times)
        print(f"{n} worker(s): median {result[n]:.2f} s (runs {each}); cluster start "
              f"{start:.1f} s, warm-up {warm:.1f} s; load average "
              f"{load0:.1f} -> {os.getloadavg()[0]:.1f}; workers busy running speeds "
              f"{statistics.median(busy):.1%} of the time, CPU share of a core each "
              f"{statistics.median(cpu):.1%}")
    if 1 in result:
        for n in counts:
            if n > 1:
                eff = result[1] / (n * result[n])
                print(f"parallel efficiency on {n} workers: T1/({n} T{n}) = {eff:.1%}")


if __name__ == "__main__":
    main()
