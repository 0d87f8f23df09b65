"""The sweep benchmark (issues 9 and 16): the Monte Carlo of ``sweeps/02-monte-carlo-plant.toml``
(the ``step`` scenario, 50 s at h = 1 ms, the plant's coefficients uniform around Table 2) with
``samples = --runs`` (200) and without its trajectories and figures, timed as

(a) ``orchestrator sweep`` on 1 job and on every core (whole process, table written), with
    instance reuse through fmi2Reset and (1 job) with fresh instances per run (``--no-reuse``);
(b) the same spec on a Dask ``LocalCluster`` (one single-threaded worker process per core) with
    ``ce150_orchestrator.dask.sweep_on_dask``, cluster start-up excluded; its table must be the
    CLI's bytes;
(c) the FMPy master of ``tests/closed_loop/fmpy_master.py`` in a ``multiprocessing`` pool of one
    process per core, on the same sampled values (read from the orchestrator's table), over the
    first ``--fmpy-runs`` runs (a rate; a full FMPy pool takes many minutes);
(d) the monolithic Rust loop (``examples/monolithic.rs --record angles``: 5 columns), best of 3
    processes, for the per-step ratio;
(e) the whole spec with ``samples = --monte-carlo-runs`` (10,000; trajectories and figures
    included, as it ships) on every core;

and prints runs/s, us per step per core, and the ratios next to the goals of issue 16. No
assertions: a measurement, printed with the machine's load average before and after (the
ratios mean something only on an idle machine). Run with ``cargo xtask bench`` or
``tests/.venv/bin/python tests/bench/sweep_bench.py --runs 40 --monte-carlo-runs 0``.
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing
import os
import re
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
MONOLITHIC = REPO / "target" / "release" / "examples" / "monolithic"
SPEC = REPO / "sweeps" / "02-monte-carlo-plant.toml"
STEP_SIZE = 0.001


def spec_text(runs: int, keep_outputs: bool) -> str:
    """sweeps/02 with ``samples = runs``; without its [output] section unless ``keep_outputs``."""
    text = re.sub(r"(?m)^samples = \d+$", f"samples = {runs}", SPEC.read_text())
    if not keep_outputs:
        text = re.sub(r"(?ms)^\[output\]$.*?(?=^\[pass\]$)", "", text)
    return text


def stop_time() -> float:
    match = re.search(r"(?m)^stop_time = ([0-9.eE+-]+)$", SPEC.read_text())
    return float(match.group(1)) if match else 50.0


def load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


def timed(run) -> float:
    started = time.perf_counter()
    run()
    return time.perf_counter() - started


def orchestrator_sweep(spec: Path, table: Path, jobs: int, reuse: bool = True,
                       figures: bool = False) -> float:
    command = [str(ORCHESTRATOR), "sweep", str(spec), "--jobs", str(jobs), "--output-file",
               str(table), "--system-dir", str(FMU_DIR), "-q"]
    if not figures:
        command.append("--no-figures")
    if not reuse:
        command.append("--no-reuse")
    return timed(lambda: subprocess.run(command, check=True))


def monolithic_per_step() -> float | None:
    """Seconds per step of the monolithic loop with 5 columns, best of 3 processes."""
    if not MONOLITHIC.exists():
        return None
    best = None
    for _ in range(3):
        out = subprocess.run([str(MONOLITHIC), "--runs", "1", "--record", "angles"],
                             check=True, capture_output=True, text=True).stdout
        seconds = float(re.search(r"(?m)^monolithic_seconds ([0-9.eE+-]+)$", out).group(1))
        best = seconds if best is None else min(best, seconds)
    return best / round(stop_time() / STEP_SIZE)


def _fmpy_run(values: dict) -> float:
    from closed_loop import fmpy_master

    x1 = values.pop("__x1")
    run = fmpy_master.run_closed_loop(
        str(FMU_DIR / "CE150.fmu"), str(FMU_DIR / "FISC.fmu"), scenario="step", preset="paper",
        h=STEP_SIZE, stop_time=values.pop("__stop_time"),
        plant_start_values={**values, "x[1]": x1})
    return float(run.time[-1])


def fmpy_pool(table: Path, runs: int, processes: int) -> float:
    with table.open() as f:
        rows = list(csv.DictReader(f))[:runs]
    work = []
    for row in rows:
        values = {name.removeprefix("plant."): float(value) for name, value in row.items()
                  if name.startswith("plant.") and name != "plant.x[1]"}
        values["__x1"] = float(row["plant.x[1]"])
        values["__stop_time"] = stop_time()
        work.append(values)
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        pool.map(_fmpy_run, [dict(w, __stop_time=0.01) for w in work[:processes]])  # warm up
        return timed(lambda: pool.map(_fmpy_run, work, chunksize=1))


def dask_sweep(spec: str, workers: int) -> tuple[float, bytes]:
    from dask.distributed import Client, LocalCluster

    from ce150_orchestrator.dask import sweep_on_dask

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        # Warm up: the package imported and the FMUs opened in every worker.
        warm = re.sub(r"(?m)^samples = \d+$", f"samples = {2 * workers}", spec)
        warm = warm.replace('preset = "paper"', 'preset = "paper"\nstop_time = 0.01', 1)
        sweep_on_dask(warm, client, chunk_size=1, system_dirs=[str(FMU_DIR)], raw=True)
        out = {}
        seconds = timed(lambda: out.setdefault("table", sweep_on_dask(
            spec, client, system_dirs=[str(FMU_DIR)], raw=True)))
        return seconds, out["table"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--fmpy-runs", type=int, default=20)
    parser.add_argument("--monte-carlo-runs", type=int, default=10_000,
                        help="runs of the whole spec on every core (0: skip)")
    parser.add_argument("--skip-fmpy", action="store_true")
    parser.add_argument("--skip-dask", action="store_true")
    args = parser.parse_args()
    cores = os.cpu_count() or 1
    steps_per_run = round(stop_time() / STEP_SIZE)
    print(f"Monte Carlo of {SPEC.relative_to(REPO)}: {args.runs} runs x {stop_time():g} s at "
          f"h = {STEP_SIZE:g} s ({args.runs * steps_per_run:.3g} steps), no trajectories or "
          f"figures; {cores} cores; load average {load()}")
    seconds: dict[str, float] = {}
    notes: list[str] = []
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        spec = spec_text(args.runs, keep_outputs=False)
        spec_file = scratch / "mc.toml"
        spec_file.write_text(spec)
        configurations = [(1, True), (cores, True), (1, False)]
        for jobs, reuse in dict.fromkeys(configurations):
            table = scratch / f"runs-{jobs}-{reuse}.csv"
            label = f"orchestrator sweep, {jobs} job{'s' if jobs > 1 else ''}" + (
                "" if reuse else ", fresh instances")
            seconds[label] = orchestrator_sweep(spec_file, table, jobs, reuse)
        reference = (scratch / f"runs-{cores}-True.csv").read_bytes()
        same = all((scratch / f"runs-{j}-{r}.csv").read_bytes() == reference
                   for j, r in configurations)
        notes.append(f"tables identical across jobs and reuse: {same}")
        dask_label = f"Dask LocalCluster, {cores} workers"
        if not args.skip_dask:
            try:
                seconds[dask_label], table = dask_sweep(spec, cores)
                notes.append(f"Dask table equals the CLI's bytes: {table == reference}")
            except ImportError as e:
                notes.append(f"Dask skipped: {e}")
        fmpy_label = None
        if not args.skip_fmpy and args.fmpy_runs > 0:
            n = min(args.fmpy_runs, args.runs)
            fmpy_label = f"FMPy master, pool of {cores} (first {n} runs)"
            fmpy_seconds = fmpy_pool(scratch / f"runs-{cores}-True.csv", n, cores)
            # As the time of all the runs at the pool's rate.
            seconds[fmpy_label] = fmpy_seconds * args.runs / n
        monolithic = monolithic_per_step()
        full = None
        if args.monte_carlo_runs > 0:
            full_spec = scratch / "mc-full.toml"
            full_spec.write_text(spec_text(args.monte_carlo_runs, keep_outputs=True))
            full = orchestrator_sweep(full_spec, scratch / "mc-full.csv", cores, figures=True)

    print()
    header = f"{'contender':<44} {'wall [s]':>9} {'runs/s':>9} {'us/step/core':>13}"
    print(header)
    print("-" * len(header))
    for label, wall in seconds.items():
        jobs = 1 if "1 job" in label else cores
        per_step = wall * jobs / (args.runs * steps_per_run) * 1e6
        print(f"{label:<44} {wall:>9.2f} {args.runs / wall:>9.2f} {per_step:>13.3f}")
    if monolithic is not None:
        print(f"{'monolithic loop, 5 columns (one run)':<44} {'':>9} {'':>9} "
              f"{monolithic * 1e6:>13.3f}")
    if full is not None:
        print(f"{f'whole spec, {args.monte_carlo_runs} runs, {cores} jobs':<44} {full:>9.2f} "
              f"{args.monte_carlo_runs / full:>9.2f} "
              f"{full * cores / (args.monte_carlo_runs * steps_per_run) * 1e6:>13.3f}")
    print()

    one = seconds.get("orchestrator sweep, 1 job")
    every = seconds.get(f"orchestrator sweep, {cores} jobs", one)
    fresh = seconds.get("orchestrator sweep, 1 job, fresh instances")
    dask = seconds.get(dask_label)
    fmpy = seconds.get(fmpy_label) if fmpy_label else None
    per_step_one = one / (args.runs * steps_per_run) if one else None
    ratios = [
        (f"sweep per step (1 job) / monolithic (5 columns)",
         per_step_one / monolithic if per_step_one and monolithic else None, "<= 1.5x",
         lambda r: r <= 1.5),
        (f"{args.monte_carlo_runs}-run Monte Carlo, {cores} jobs [s]", full, "<= 120 s",
         lambda r: r <= 120),
        (f"scaling, {cores} jobs / 1 job", one / every if one and every else None, ">= 1.85x",
         lambda r: r >= 1.85),
        (f"Dask LocalCluster ({cores} workers) overhead [%]",
         100 * (dask / every - 1) if dask and every else None, "<= 15 %", lambda r: r <= 15),
        ("orchestrator (every core) / FMPy pool", fmpy / every if fmpy and every else None,
         "(no goal)", None),
        ("reuse (fmi2Reset) / fresh instances, 1 job", fresh / one if fresh and one else None,
         "(no goal)", None),
    ]
    header = f"{'ratio':<48} {'measured':>10}  {'goal':<10} met"
    print(header)
    print("-" * len(header))
    for label, value, goal, met in ratios:
        measured = "-" if value is None else f"{value:.2f}"
        verdict = "" if value is None or met is None else ("yes" if met(value) else "NO")
        print(f"{label:<48} {measured:>10}  {goal:<10} {verdict}")
    print()
    for note in notes:
        print(f"  {note}")
    print(f"  load average at the end: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
