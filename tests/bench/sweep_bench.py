"""The sweep benchmark of issue 9: a Monte Carlo of the ``step`` scenario at h = 1 ms (1000 runs
by default; the plant's Table 2 coefficients uniform within +-20 %, relative), timed as

(a) ``orchestrator sweep`` on 1 job and on every core (whole process, table written), with
    instance reuse through fmi2Reset and with fresh instances per run (``--no-reuse``);
(b) the same spec on a Dask ``LocalCluster`` (one single-threaded worker process per core) with
    ``ce150_orchestrator.dask.sweep_on_dask``, cluster start-up excluded;
(c) the FMPy master of ``tests/closed_loop/fmpy_master.py`` in a ``multiprocessing`` pool of one
    process per core, on the same sampled values (read from the orchestrator's table), over the
    first ``--fmpy-runs`` runs (its runs/s is a rate; a full 1000-run FMPy pool takes minutes);

and prints runs/s and the ratios next to the issue's goals (scaling >= 1.8x on 2 cores, >= 30x
the FMPy pool, Dask overhead <= 10 %). No assertions: a measurement. Run with
``cargo xtask bench`` (after the single-run benchmark) or ``tests/.venv/bin/python
tests/bench/sweep_bench.py --stop-time 10``.
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS))
REPO = TESTS.parent
FMU_DIR = REPO / "target" / "fmu"
ORCHESTRATOR = REPO / "target" / "release" / "orchestrator"
PLANT = ("a1", "b1", "a2", "b2", "tau_g", "I_psi", "I_phi", "b_psi", "b_phi")


def spec_text(runs: int, stop_time: float) -> str:
    lines = [
        'scenario = "step"', 'controller = "fisc"', 'preset = "paper"',
        f"stop_time = {stop_time!r}", "step_size = 0.001",
        "[monte_carlo]", f"samples = {runs}", "seed = 2026",
    ]
    for name in PLANT:
        lines += [f'[monte_carlo.vary."plant.{name}"]', 'distribution = "uniform"',
                  "low = -0.2", "high = 0.2", "relative = true"]
    return "\n".join(lines) + "\n"


def timed(run) -> float:
    started = time.perf_counter()
    run()
    return time.perf_counter() - started


def orchestrator_sweep(spec: Path, table: Path, jobs: int, reuse: bool) -> float:
    command = [str(ORCHESTRATOR), "sweep", str(spec), "--jobs", str(jobs), "--output-file",
               str(table), "--system-dir", str(FMU_DIR), "--no-figures", "-q"]
    if not reuse:
        command.append("--no-reuse")
    return timed(lambda: subprocess.run(command, check=True))


def _fmpy_run(values: dict) -> float:
    from closed_loop import fmpy_master

    run = fmpy_master.run_closed_loop(
        str(FMU_DIR / "CE150.fmu"), str(FMU_DIR / "FISC.fmu"), scenario="step", preset="paper",
        h=0.001, stop_time=values.pop("__stop_time"), plant_start_values=values)
    return float(run.time[-1])


def fmpy_pool(table: Path, runs: int, stop_time: float, processes: int) -> float:
    with table.open() as f:
        rows = list(csv.DictReader(f))[:runs]
    work = [{**{name: float(row[f"plant.{name}"]) for name in PLANT}, "__stop_time": stop_time}
            for row in rows]
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        pool.map(_fmpy_run, work[:processes])  # warm up: imports in each process
        return timed(lambda: pool.map(_fmpy_run, work, chunksize=1))


def dask_sweep(spec: str, workers: int) -> tuple[float, bytes]:
    from dask.distributed import Client, LocalCluster

    from ce150_orchestrator.dask import sweep_on_dask

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        # Warm up: the package imported and the FMUs opened in every worker.
        sweep_on_dask(spec_text(2 * workers, 0.01), client, chunk_size=1,
                      system_dirs=[str(FMU_DIR)], raw=True)
        out = {}
        seconds = timed(lambda: out.setdefault("table", sweep_on_dask(
            spec, client, system_dirs=[str(FMU_DIR)], raw=True)))
        return seconds, out["table"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--stop-time", type=float, default=50.0)
    parser.add_argument("--fmpy-runs", type=int, default=40)
    parser.add_argument("--skip-fmpy", action="store_true")
    parser.add_argument("--skip-dask", action="store_true")
    args = parser.parse_args()
    cores = os.cpu_count() or 1
    spec = spec_text(args.runs, args.stop_time)
    steps = args.runs * round(args.stop_time / 0.001)
    print(f"Monte Carlo of step: {args.runs} runs x {args.stop_time} s at h = 1 ms "
          f"({steps:.3g} steps), {cores} cores")
    rates = {}
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        spec_file = scratch / "mc.toml"
        spec_file.write_text(spec)
        for jobs in sorted({1, cores}):
            for reuse in (True, False):
                table = scratch / f"runs-{jobs}-{reuse}.csv"
                seconds = orchestrator_sweep(spec_file, table, jobs, reuse)
                label = f"orchestrator sweep, {jobs} job{'s' if jobs > 1 else ''}" + (
                    "" if reuse else ", fresh instances")
                rates[label] = args.runs / seconds
        reference = (scratch / f"runs-{cores}-True.csv").read_bytes()
        same = all((scratch / f"runs-{j}-{r}.csv").read_bytes() == reference
                   for j in {1, cores} for r in (True, False))
        print(f"tables identical across jobs and reuse: {same}")
        if not args.skip_dask:
            try:
                seconds, table = dask_sweep(spec, cores)
                rates[f"Dask LocalCluster, {cores} workers"] = args.runs / seconds
                print(f"Dask table equals the CLI's: {table == reference}")
            except ImportError as e:
                print(f"Dask skipped: {e}")
        if not args.skip_fmpy:
            n = min(args.fmpy_runs, args.runs)
            seconds = fmpy_pool(scratch / f"runs-{cores}-True.csv", n, args.stop_time, cores)
            rates[f"FMPy master, multiprocessing pool of {cores} (first {n} runs)"] = n / seconds
    width = max(map(len, rates))
    for label, rate in rates.items():
        print(f"  {label:<{width}}  {rate:9.2f} runs/s")
    one = rates.get("orchestrator sweep, 1 job")
    every = rates.get(f"orchestrator sweep, {cores} jobs", one)
    print("ratios:")
    if one and every:
        print(f"  scaling, {cores} jobs / 1 job: {every / one:.2f}x (goal >= 1.8x on 2 cores)")
    fresh = rates.get("orchestrator sweep, 1 job, fresh instances")
    if one and fresh:
        print(f"  reuse (fmi2Reset) / fresh instances, 1 job: {one / fresh:.3f}x")
    dask = next((r for k, r in rates.items() if k.startswith("Dask")), None)
    if dask and every:
        print(f"  Dask overhead: {100 * (every / dask - 1):.1f} % (goal <= 10 %)")
    fmpy = next((r for k, r in rates.items() if k.startswith("FMPy")), None)
    if fmpy and every:
        print(f"  orchestrator / FMPy pool: {every / fmpy:.1f}x (goal >= 30x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
