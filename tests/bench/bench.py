"""The single-run benchmark (issues 4 and 16): the ``step`` scenario (paper preset, 50 s,
h = 1 ms, 50,000 steps) run by

(a) the orchestrator CLI, wall time of the whole process (``orchestrator scenario step ...
    --quiet --output-file X.csv``: FMU unpacking, library loading, the run, the results CSV),
    and the same under ``--algorithm jacobi`` (ecos's exchange);
(b) the orchestrator in-process: ``Master::run`` over the packaged FMUs with no output sink,
    keeping the same columns in memory as the monolithic loop (``examples/in_process.rs``:
    the 33 columns of the default recording, and time, psi, phi, u1, u2);
(c) the FMPy master of ``tests/closed_loop/fmpy_master.py`` (Python, ``FMU2Slave``, Gauss-Seidel,
    results in memory; loading and instantiation included);
(d) ecos (``ecospy``: N native steps in one call, with its own CSV writer; loading included);
(e) the monolithic Rust loop of ``orchestrator/study/examples/monolithic.rs``, which calls the model
    code directly without FMI (the loop's own wall time, ``monolithic_seconds``), recording the
    same 33 columns and only psi, phi, u1, u2;

all measured in one run, best of ``--repeat`` (3) each, one process per run. Then Model Exchange,
with wall time and right-hand-side evaluations: the continuous closed loop (CE150 ME + FISC ME
under the orchestrator's Dormand-Prince, rtol 1e-10, results every 10 ms) and the plant alone
under the orchestrator and under FMPy's CVode (same tolerance, constant inputs near the trim).
Prints the wall times and the ratios next to the goals of issue 16 (in-process closed loop with
no output within 1.15x of the monolithic loop with the same columns) and of issue 4 (at least as
fast as ecos). No assertions on time: this is a measurement; it prints the machine's load
average, which the timings depend on. It does check that the monolithic loop flew the
orchestrator's trajectory (else the comparison would be of different work) and says so.

Run with ``cargo xtask bench`` (packages the FMUs and builds the release binaries first), or
directly with the test venv: ``tests/.venv/bin/python tests/bench/bench.py``.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS))

from closed_loop import runs  # noqa: E402

REPO = runs.REPO
FMU_DIR = REPO / "target" / "fmu"
MONOLITHIC = REPO / "target" / "release" / "examples" / "monolithic"
IN_PROCESS = REPO / "target" / "release" / "examples" / "in_process"
IN_PROCESS_LINE = re.compile(r"^in_process_seconds ([0-9.eE+-]+)$", re.MULTILINE)
SIMULATED_LINE = re.compile(r"simulated .* in ([0-9.]+) ms")
MONOLITHIC_LINE = re.compile(r"^monolithic_seconds ([0-9.eE+-]+)$", re.MULTILINE)

ORCHESTRATOR_PROCESS = "orchestrator CLI (process)"
ORCHESTRATOR_IN_PROCESS = "orchestrator in-process"
ORCHESTRATOR_IN_PROCESS_ANGLES = "in-process, 5 columns"
ORCHESTRATOR_JACOBI = "orchestrator CLI, jacobi"
FMPY = "FMPy master"
ECOS = "ecos"
MONOLITHIC_LOOP = "monolithic Rust loop"
MONOLITHIC_ANGLES = "monolithic, 5 columns"


@dataclass
class Measurement:
    """The best wall time of a contender (``None`` if it could not run) and how it was taken."""

    seconds: float | None
    note: str


def best_of(repeat: int, run: Callable[[], None]) -> float:
    """The smallest wall time of ``repeat`` calls of ``run()``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def run_process(command: list[str]) -> str:
    """Runs ``command`` in the repository; returns its stdout; a failure raises."""
    done = subprocess.run(command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} exited with {done.returncode}: {done.stderr}")
    return done.stdout


def shown(command: list[str]) -> str:
    """A command line for the notes, with the binary's and the scratch files' names only."""
    return " ".join(Path(c).name if i == 0 or "/" in c else c for i, c in enumerate(command))


def example_seconds(command: list[str], line: re.Pattern[str]) -> float:
    """One run of a benchmark example: the seconds its ``line`` reports."""
    stdout = run_process(command)
    match = line.search(stdout)
    if match is None:
        raise RuntimeError(f"{shown(command)}: no {line.pattern!r} line in {stdout!r}")
    return float(match.group(1))


def measure_orchestrator(repeat: int, scratch: Path) -> dict[str, Measurement]:
    """(a), (b) and the Jacobi run."""
    if not runs.ORCHESTRATOR.exists():
        missing = f"not built ({runs.ORCHESTRATOR.relative_to(REPO)} is missing)"
        return {name: Measurement(None, missing)
                for name in (ORCHESTRATOR_PROCESS, ORCHESTRATOR_IN_PROCESS,
                             ORCHESTRATOR_IN_PROCESS_ANGLES, ORCHESTRATOR_JACOBI)}
    out: dict[str, Measurement] = {}
    csv = scratch / "orchestrator.csv"

    command = runs.orchestrator_command(csv, "step", "paper")
    try:
        out[ORCHESTRATOR_PROCESS] = Measurement(
            best_of(repeat, lambda: run_process(command)), shown(command))
    except RuntimeError as error:
        out[ORCHESTRATOR_PROCESS] = Measurement(None, f"failed: {error}")

    for name, record, columns in ((ORCHESTRATOR_IN_PROCESS, "all", "the 33 default columns"),
                                  (ORCHESTRATOR_IN_PROCESS_ANGLES, "angles",
                                   "time, psi, phi, u1, u2")):
        command = [str(IN_PROCESS), "--runs", "1", "--record", record,
                   "--system-dir", str(FMU_DIR)]
        if not IN_PROCESS.exists():
            out[name] = Measurement(None, f"not built ({IN_PROCESS.relative_to(REPO)} is "
                                          "missing: cargo build --release -p ce150-study "
                                          "--examples)")
            continue
        try:
            seconds = min(example_seconds(command, IN_PROCESS_LINE) for _ in range(repeat))
            out[name] = Measurement(seconds, f"{shown(command)} (Master::run with no output "
                                             f"sink: initialization, 50000 Gauss-Seidel steps, "
                                             f"termination; keeps {columns} in memory)")
        except RuntimeError as error:
            out[name] = Measurement(None, f"failed: {error}")

    command = runs.orchestrator_command(scratch / "jacobi.csv", "step", "paper",
                                        algorithm="jacobi")
    try:
        out[ORCHESTRATOR_JACOBI] = Measurement(
            best_of(repeat, lambda: run_process(command)),
            f"{shown(command)} (process; ecos's exchange)")
    except RuntimeError as error:
        out[ORCHESTRATOR_JACOBI] = Measurement(None, f"failed: {error}")
    return out


def measure_fmpy(repeat: int, ce150: Path, fisc: Path) -> Measurement:
    """(c)."""
    from closed_loop import fmpy_master

    seconds = best_of(repeat, lambda: fmpy_master.run_closed_loop(
        str(ce150), str(fisc), scenario="step", preset="paper", h=runs.H,
        stop_time=runs.STOP_TIME))
    return Measurement(seconds, "Python, FMU2Slave, Gauss-Seidel, 6 FMI calls per step, "
                                "results in memory")


def measure_ecos(repeat: int, ce150: Path, fisc: Path, scratch: Path) -> Measurement:
    """(d)."""
    try:
        from closed_loop import ecos_master

        csv = scratch / "ecos.csv"
        seconds = best_of(repeat, lambda: ecos_master.run_step_with_csv(
            str(ce150), str(fisc), csv, preset="paper", h=runs.H, stop_time=runs.STOP_TIME))
        return Measurement(seconds, "ecospy, fixed-step Jacobi (TBB parallel), N native steps "
                                    "in one call + its CSV writer (22 columns)")
    except (ImportError, OSError, RuntimeError) as error:
        return Measurement(None, f"failed: {error}")


def monolithic_seconds(command: list[str]) -> float:
    """One run of the monolithic binary: its ``monolithic_seconds`` line."""
    return example_seconds(command, MONOLITHIC_LINE)


def measure_monolithic(repeat: int, scratch: Path) -> tuple[dict[str, Measurement], str]:
    """(e), recording the orchestrator's 33 columns and only psi, phi, u1, u2; and a note on
    whether its trajectory is the orchestrator's.

    Each measurement is one run of the loop in a fresh process (``--runs 1``), best of
    ``repeat`` processes, as the orchestrator's in-process time is one run in a fresh process:
    repeated runs within one process reuse the memory of the result columns (glibc's heap keeps
    it), which hides the page faults of first touching it (13 MB for 33 columns, about 10 ms
    here).
    """
    names = (MONOLITHIC_LOOP, MONOLITHIC_ANGLES)
    if not MONOLITHIC.exists():
        missing = (f"not built ({MONOLITHIC.relative_to(REPO)} is missing: "
                   "cargo build --release -p ce150-study --examples)")
        return {name: Measurement(None, missing) for name in names}, ""
    out: dict[str, Measurement] = {}
    csv = scratch / "monolithic.csv"
    for name, record, columns in ((MONOLITHIC_LOOP, "all", "the orchestrator's 33 columns"),
                                  (MONOLITHIC_ANGLES, "angles", "time, psi, phi, u1, u2")):
        command = [str(MONOLITHIC), "--runs", "1", "--record", record]
        try:
            # The CSV is written after the timed loop; once is enough for the check.
            if record == "all":
                monolithic_seconds(command + ["--output-file", str(csv)])
            seconds = min(monolithic_seconds(command) for _ in range(repeat))
            out[name] = Measurement(seconds, f"{shown(command)} (one run of the loop per "
                                             f"process, in-process time; records {columns})")
        except RuntimeError as error:
            out[name] = Measurement(None, f"failed: {error}")
    check = same_trajectory(csv, scratch / "orchestrator.csv") if csv.exists() else ""
    return out, check


def same_trajectory(monolithic_csv: Path, orchestrator_csv: Path) -> str:
    """Whether the monolithic loop recorded what the orchestrator did (a sentence)."""
    if not orchestrator_csv.exists():
        return "trajectory check: no orchestrator CSV to compare with"
    import numpy as np

    mono, orch = runs.read_csv(monolithic_csv), runs.read_csv(orchestrator_csv)
    worst = 0.0
    for name, column in mono.items():
        if name not in orch or orch[name].shape != column.shape:
            return f"WARNING: the monolithic loop's {name} does not match the orchestrator's rows"
        worst = max(worst, float(np.max(np.abs(orch[name] - column))))
    verdict = "the same work" if worst <= 1e-12 else "WARNING: NOT the same trajectory"
    return (f"trajectory check: monolithic vs orchestrator, max |difference| over its "
            f"{len(mono)} columns = {worst:.3g} ({verdict})")


def load_average() -> str:
    """The 1, 5 and 15 minute load averages (the timings depend on them)."""
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


def ratio(numerator: Measurement | None, denominator: Measurement | None) -> float | None:
    if numerator is None or denominator is None:
        return None
    if numerator.seconds is None or denominator.seconds is None or denominator.seconds <= 0:
        return None
    return numerator.seconds / denominator.seconds


def print_report(results: dict[str, Measurement], repeat: int, check: str) -> None:
    steps = round(runs.STOP_TIME / runs.H)
    print(f"step scenario, paper preset, 0..{runs.STOP_TIME:g} s, h = {runs.H:g} s "
          f"({steps} steps), best of {repeat}; load average {load_average()}")
    print()
    header = f"{'contender':<28} {'wall time [s]':>14} {'per step [us]':>14}"
    print(header)
    print("-" * len(header))
    for name, m in results.items():
        wall = "-" if m.seconds is None else f"{m.seconds:.4f}"
        per_step = "-" if m.seconds is None else f"{m.seconds / steps * 1e6:.2f}"
        print(f"{name:<28} {wall:>14} {per_step:>14}")
    print()

    goals = [
        ("in-process / monolithic, 5 columns (issue 16)",
         ratio(results.get(ORCHESTRATOR_IN_PROCESS_ANGLES), results.get(MONOLITHIC_ANGLES)),
         "<= 1.15", lambda r: r <= 1.15),
        ("in-process / monolithic, 33 columns",
         ratio(results.get(ORCHESTRATOR_IN_PROCESS), results.get(MONOLITHIC_LOOP)),
         "(same columns; no goal)", None),
        ("ecos / orchestrator CLI (process)", ratio(results.get(ECOS),
                                                   results.get(ORCHESTRATOR_PROCESS)),
         ">= 1 (issue 4)", lambda r: r >= 1),
        ("ecos / orchestrator CLI, jacobi (process)", ratio(results.get(ECOS),
                                                           results.get(ORCHESTRATOR_JACOBI)),
         "(same exchange as ecos)", None),
        ("FMPy master / orchestrator CLI (process)", ratio(results.get(FMPY),
                                                          results.get(ORCHESTRATOR_PROCESS)),
         "(no goal)", None),
        ("FMPy master / monolithic loop", ratio(results.get(FMPY), results.get(MONOLITHIC_LOOP)),
         "(ceiling: a master with no cost)", None),
    ]
    header = f"{'ratio':<44} {'measured':>9}  {'goal':<32} met"
    print(header)
    print("-" * len(header))
    for label, value, goal, met in goals:
        measured = "-" if value is None else f"{value:.2f}x"
        verdict = "" if value is None or met is None else ("yes" if met(value) else "NO")
        print(f"{label:<44} {measured:>9}  {goal:<32} {verdict}")
    print()
    for name, m in results.items():
        print(f"  {name}: {m.note}")
    if check:
        print(f"  {check}")


ME_STATISTICS = re.compile(r"(\d+) steps \((\d+) rejected\), (\d+) right-hand-side evaluations")
ME_RTOL = "1e-10"


def measure_model_exchange(repeat: int, ce150: Path, scratch: Path) -> list[tuple[str, float, str]]:
    """(wall time, RHS evaluations) of the ME runs; RHS evaluations are what the orchestrator
    reports and, for FMPy, the number of fmi2GetDerivatives calls (counted in a separate run)."""
    rows = []
    refs = scratch / "refs.csv"
    # The bundled system has no system connectors: its open inputs are the controller's.
    refs.write_text("time,controller.psi_ref,controller.phi_ref\n"
                    f"0,0.5,0.5\n{runs.STOP_TIME},0.5,0.5\n")
    common = ["--interface-type", "me", "--relative-tolerance", ME_RTOL,
              "--stop-time", str(runs.STOP_TIME)]
    commands = {
        "orchestrator ME, closed loop": [
            str(runs.ORCHESTRATOR), "run", str(FMU_DIR / "ce150-fisc.ssp"), *common,
            "--step-size", "0.01", "--input-file", str(refs),
            "--output-file", str(scratch / "me_loop.csv")],
        "orchestrator ME, plant alone": [
            str(runs.ORCHESTRATOR), "simulate", str(ce150), *common, "--output-interval", "0.01",
            "--start-value", "u1=0.45", "--start-value", "u2=-0.17",
            "--output-file", str(scratch / "me_plant.csv")],
    }
    for name, command in commands.items():
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["?"])[-1]
            rows.append((name, float("nan"), f"failed: {last}"))
            continue
        match = ME_STATISTICS.search(done.stderr)
        evaluations = match.group(3) if match else "?"
        seconds = best_of(repeat, lambda c=command: run_process(c))
        rows.append((name, seconds, evaluations))
    try:
        from fmpy import simulate_fmu

        def plant(logger=None):
            simulate_fmu(str(ce150), fmi_type="ModelExchange", solver="CVode",
                         relative_tolerance=float(ME_RTOL), stop_time=runs.STOP_TIME,
                         output_interval=0.01, start_values={"u1": 0.45, "u2": -0.17},
                         fmi_call_logger=logger)

        calls = [0]

        def count(message: str) -> None:
            if "fmi2GetDerivatives" in message:
                calls[0] += 1

        plant(count)
        rows.append(("FMPy CVode ME, plant alone", best_of(repeat, plant), str(calls[0])))
    except ImportError as error:
        rows.append(("FMPy CVode ME, plant alone", float("nan"), f"not run: {error}"))
    return rows


def print_model_exchange(rows: list[tuple[str, float, str]]) -> None:
    print()
    print(f"Model Exchange, 0..{runs.STOP_TIME:g} s, rtol {ME_RTOL}, results every 10 ms "
          "(process wall time)")
    header = f"{'contender':<32} {'wall time [s]':>14} {'RHS evaluations':>16}"
    print(header)
    print("-" * len(header))
    for name, seconds, evaluations in rows:
        print(f"{name:<32} {seconds:>14.4f} {evaluations:>16}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per contender (best is kept)")
    parser.add_argument("--skip-fmpy", action="store_true",
                        help="leave out the FMPy master (the slowest contender)")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")

    ce150, fisc = FMU_DIR / "CE150.fmu", FMU_DIR / "FISC.fmu"
    for fmu in (ce150, fisc):
        if not fmu.exists():
            print(f"{fmu} is missing: run `cargo xtask fmus` first", file=sys.stderr)
            return 1

    scratch = Path(tempfile.mkdtemp(prefix="ce150-bench-"))
    try:
        results = measure_orchestrator(args.repeat, scratch)
        if args.skip_fmpy:
            results[FMPY] = Measurement(None, "skipped (--skip-fmpy)")
        else:
            results[FMPY] = measure_fmpy(args.repeat, ce150, fisc)
        results[ECOS] = measure_ecos(args.repeat, ce150, fisc, scratch)
        monolithic, check = measure_monolithic(args.repeat, scratch)
        results.update(monolithic)
        print_report(results, args.repeat, check)
        print_model_exchange(measure_model_exchange(args.repeat, ce150, scratch))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
